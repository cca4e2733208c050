//! Effective stiffness of the tube under axial stretch (section 2.2, fig. 2.3).
//!
//! The network's springs are laid on the unstretched straight tube; every bead starts at the
//! affinely stretched position, ring 0 is held at x = 0 and the last ring at x = (1 + ε)L
//! (rigid clamps), and every other bead relaxes (overdamped, no gravity, no floor) until the
//! largest force on a free bead is below `tolerance`. Then k_eff = 2E/(εL)², the stiffness of the
//! equivalent single spring that stores the same energy at the same extension.

use crate::network::{Network, Spring};
use integrate::force::{Force, ForceSet};
use integrate::verlet::{DampedVerlet, ForceIndices};
use integrate::{State, VerletSim};

/// Result of one stretch measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StretchResult {
    /// Strain applied.
    pub strain: f64,
    /// Relaxed spring energy.
    pub energy: f64,
    /// k_eff = 2E/(εL)².
    pub k_eff: f64,
    /// Largest force on a free bead at the end.
    pub residual_force: f64,
    /// Relaxation steps used.
    pub steps: u64,
}

/// Measures k_eff of `springs` on the straight tube `straight` (rings × per_ring beads along x)
/// at `strain`.
pub fn effective_stiffness(
    net: &Network,
    springs: &[Spring],
    straight: &[[f64; 3]],
    strain: f64,
    tolerance: f64,
    max_steps: u64,
) -> StretchResult {
    let n = straight.len();
    let length = net.report.length;
    // affine start
    let x: Vec<[f64; 3]> = straight
        .iter()
        .map(|p| [p[0] * (1.0 + strain), p[1], p[2]])
        .collect();
    let mut held = vec![false; n];
    for b in net.ring_beads(0).chain(net.basal_ring()) {
        held[b] = true;
    }
    let mut list = integrate::springs::HarmonicSprings::new();
    for s in springs {
        list.add(s.i, s.j, s.stiffness, s.rest_length, 0);
    }
    let k_max = super::assemble::topology_stability(springs, n);
    // Overdamped relaxation: unit mass, drag near critical for the stiffest local mode.
    let mass = 1.0;
    let gamma = 2.0 * (k_max * mass).sqrt();
    let dt = 0.5 * (mass / k_max).sqrt();
    let integrator = DampedVerlet::new(
        dt,
        vec![mass; n],
        vec![gamma; n],
        held.clone(),
        ForceIndices::Corrected,
    );
    let forces: Vec<Box<dyn Force>> = vec![Box::new(list)];
    let mut sim = VerletSim::new(State::at_rest(x), integrator, ForceSet::new(forces), 1e9);
    let mut steps = 0;
    let mut residual = f64::INFINITY;
    while steps < max_steps {
        if sim.advance(500, 0).is_err() {
            break;
        }
        steps += 500;
        residual = sim
            .integrator
            .forces()
            .iter()
            .zip(&held)
            .filter(|(_, h)| !**h)
            .map(|(f, _)| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt())
            .fold(0.0, f64::max);
        if residual < tolerance {
            break;
        }
    }
    let energy = sim.potential_energy();
    StretchResult {
        strain,
        energy,
        k_eff: 2.0 * energy / (strain * length).powi(2),
        residual_force: residual,
        steps,
    }
}
