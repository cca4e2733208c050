//! The equal-energy normalisation of chapter 3: every α stores the same energy at strain ε.
//!
//! The target is the continuum energy of the reference tube (body modulus
//! `reference.young_body_pa`, shoulder `reference.alpha` times stiffer) stretched by ε with the
//! spec's strain split: with k_b = k_eff(Y_body) for the whole length L,
//! series:  E* = ½ (εL)² · k_b L / (L_b + L_s/α_ref),
//! uniform: E* = ½ ε² · k_b L (L_b + α_ref L_s);
//! interpolated (ε_b = ρ ε_s with ρ = α_ref^p): E* = ½ k_b L (L_b ε_b² + α_ref L_s ε_s²),
//! ε_s = εL/(L_s + ρ L_b) — series at p = 1, uniform at p = 0.
//! Spring energy is linear in the stiffnesses, so k₀ = E* / E_pose(k₀ = 1) makes the pose store
//! exactly E* (to rounding).

use super::BuildError;
use super::topology::Geometry;
use crate::network::{Region, Spring};
use crate::spec::{HydraSpec, StrainSplit};

/// The stored energy every α is normalised to \[su\].
pub fn target_energy(spec: &HydraSpec, units: &units::Units, g: &Geometry) -> f64 {
    let reference = &spec.elasticity.reference;
    let k_b = units.stiffness_for_young(reference.young_body_pa);
    let (ls, lb) = g.region_lengths();
    let l = g.length;
    let eps = spec.elasticity.strain;
    match spec.elasticity.strain_split {
        StrainSplit::Series => 0.5 * (eps * l).powi(2) * k_b * l / (lb + ls / reference.alpha),
        StrainSplit::Uniform => 0.5 * eps * eps * k_b * l * (lb + reference.alpha * ls),
        StrainSplit::Interpolated => {
            let rho = reference.alpha.powf(spec.elasticity.split_exponent);
            let es = eps * l / (ls + rho * lb);
            let eb = rho * es;
            0.5 * k_b * l * (lb * eb * eb + reference.alpha * ls * es * es)
        }
    }
}

/// Spring energy of a configuration, total and in shoulder springs.
pub fn spring_energy(springs: &[Spring], x: &[[f64; 3]]) -> (f64, f64) {
    let mut total = 0.0;
    let mut shoulder = 0.0;
    for s in springs {
        let (p, q) = (x[s.i as usize], x[s.j as usize]);
        let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
        let e = 0.5 * s.stiffness * (d - s.rest_length).powi(2);
        total += e;
        if s.region == Region::Shoulder {
            shoulder += e;
        }
    }
    (total, shoulder)
}

/// Scales all stiffnesses by k₀ so the pose stores `target`; returns (k₀, energy, shoulder energy).
pub fn apply(
    springs: &mut [Spring],
    pose: &[[f64; 3]],
    target: f64,
) -> Result<(f64, f64, f64), BuildError> {
    let (unit_energy, _) = spring_energy(springs, pose);
    if !(unit_energy > 0.0 && unit_energy.is_finite()) {
        return Err(BuildError::Derived(format!(
            "the pose stores no spring energy ({unit_energy}); the equal-energy normalisation needs a strained pose"
        )));
    }
    let k0 = target / unit_energy;
    for s in springs.iter_mut() {
        s.stiffness *= k0;
    }
    let (total, shoulder) = spring_energy(springs, pose);
    Ok((k0, total, shoulder))
}
