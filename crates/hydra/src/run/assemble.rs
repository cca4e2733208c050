//! A network as the engine's simulation: its springs, effective gravity and floor as forces,
//! its dashpots and anisotropic drag as the integrator's split sub-flows, damped Verlet with
//! its drag and anchors ([`assemble`]), and the relaxation of the pose before the release.

use crate::network::{Network, Region};
use integrate::dissipation::{AxialDrag, Dashpot, Dissipation};
use integrate::floor::WcaFloor;
use integrate::force::{Force, ForceSet};
use integrate::gravity::ConstantForce;
use integrate::springs::HarmonicSprings;
use integrate::verlet::DampedVerlet;
use integrate::{BlowUp, State, VerletSim};

/// Energy group of shoulder springs in [`HarmonicSprings`].
pub const GROUP_SHOULDER: u8 = 0;
/// Energy group of body springs.
pub const GROUP_BODY: u8 = 1;

/// The network's springs as a force.
pub fn springs_of(net: &Network) -> HarmonicSprings {
    let mut springs = HarmonicSprings::new();
    for s in &net.springs {
        let group = if s.region == Region::Shoulder {
            GROUP_SHOULDER
        } else {
            GROUP_BODY
        };
        springs.add(s.i, s.j, s.stiffness, s.rest_length, group);
    }
    springs
}

/// The standard forces of a network: springs, effective gravity (if any), floor (if any).
pub fn forces_of(net: &Network) -> Vec<Box<dyn Force>> {
    let mut forces: Vec<Box<dyn Force>> = vec![Box::new(springs_of(net))];
    forces.push(Box::new(ConstantForce::new(net.external_force.clone())));
    if let Some(floor) = net.floor {
        forces.push(Box::new(WcaFloor {
            height: floor.height,
            sigma: floor.sigma,
            epsilon: floor.epsilon,
        }));
    }
    forces
}

/// The network's dashpots and anisotropic drag as the integrator's split sub-flows.
pub fn dissipation_of(net: &Network) -> Dissipation {
    let d = &net.damping;
    let dashpots = net
        .springs
        .iter()
        .zip(&d.dashpots)
        .filter(|(_, eta)| **eta > 0.0)
        .map(|(s, &eta)| Dashpot {
            i: s.i,
            j: s.j,
            eta,
        })
        .collect();
    let axial = (!d.axial_drag.is_empty()).then(|| AxialDrag {
        ring_size: net.beads_per_ring as usize,
        tangential: d.axial_drag.iter().map(|g| g[0]).collect(),
        normal: d.axial_drag.iter().map(|g| g[1]).collect(),
    });
    Dissipation::new(dashpots, axial, &net.masses, &net.anchored)
}

/// Builds the simulation of a network at its initial pose, with `extra` forces added.
pub fn assemble(net: &Network, extra: Vec<Box<dyn Force>>) -> VerletSim {
    let mut forces = ForceSet::new(forces_of(net));
    for f in extra {
        forces.push(f);
    }
    let variant = net.plan.force_indices;
    // anisotropic drag replaces the isotropic drag of eq. 2.17 (it is one of the split sub-flows)
    let drag = if net.damping.axial_drag.is_empty() {
        net.drag.clone()
    } else {
        vec![0.0; net.bead_count()]
    };
    let mut integrator = DampedVerlet::new(
        net.plan.time_step,
        net.masses.clone(),
        drag,
        net.anchored.clone(),
        variant,
    );
    integrator.set_dissipation(dissipation_of(net));
    integrator.stability_hint = net.report.stability_limit;
    let bound = 100.0 * net.report.length.max(1.0);
    VerletSim::new(
        State::at_rest(net.positions.clone()),
        integrator,
        forces,
        bound,
    )
}

/// Relaxes the pose with the basal ring held as well as the anchors, then zeroes velocities
/// and restarts the clock: "both ends held until the basal ring is released at t = 0".
pub(crate) fn relax(net: &Network, sim: &mut VerletSim, steps: u64) -> Result<(), BlowUp> {
    let mut held = net.anchored.clone();
    for b in net.basal_ring() {
        held[b] = true;
    }
    sim.integrator.set_frozen(held, &mut sim.state);
    sim.advance(steps, 100)?;
    sim.integrator
        .set_frozen(net.anchored.clone(), &mut sim.state);
    sim.state.v.iter_mut().for_each(|v| *v = [0.0; 3]);
    sim.state.step = 0;
    sim.state.time = 0.0;
    Ok(())
}

/// Largest Σk over the springs on one bead (the stiffest local mode's stiffness).
pub(crate) fn topology_stability(springs: &[crate::network::Spring], beads: usize) -> f64 {
    let mut sum = vec![0.0; beads];
    for s in springs {
        sum[s.i as usize] += s.stiffness;
        sum[s.j as usize] += s.stiffness;
    }
    sum.into_iter().fold(0.0, f64::max)
}
