//! Spec → micelle system: equal numbers of A and B monomers placed uniformly at random in the
//! box without overlaps (random sequential addition with a minimum separation), Maxwell
//! velocities at k_BT with zero total momentum, and the pair terms of eq. 5.1–5.2.
//!
//! Placement draws from ChaCha8 keyed by the spec's seed, so a spec and seed give the same
//! system on every machine. Types alternate with the placement order (A, B, A, …), so both are
//! spread homogeneously, as section 5.4.1 asks.

use crate::spec::MicelleSpec;
use crate::system::{
    CutoffShift, MicellePlan, MicelleSampling, MicelleSystem, PairTerms, TYPE_A, TYPE_B,
};
use model_build::{maxwell, placement, random};

/// Why a micelle system could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MicelleBuildError {
    /// Placement gave up.
    #[error(
        "could place only {placed} of {wanted} monomers {min_separation} σ apart in {attempts} attempts: lower system.min_separation or system.density"
    )]
    Placement {
        /// Placed so far.
        placed: usize,
        /// Wanted.
        wanted: usize,
        /// The separation asked for.
        min_separation: f64,
        /// Attempts made.
        attempts: u64,
    },
}

/// Number of monomers: round(ρV), made even.
pub fn monomer_count(spec: &MicelleSpec) -> usize {
    let [lx, ly, lz] = spec.system.box_lengths;
    let n = (spec.system.density * lx * ly * lz).round() as usize;
    n - n % 2
}

/// The pair terms (A–A = B–B, A–B) and cut-off treatment of a spec (eq. 5.1–5.2).
pub fn terms(spec: &MicelleSpec) -> (PairTerms, PairTerms, CutoffShift) {
    let p = &spec.potentials;
    let like = PairTerms {
        lj: 0.0,
        sigma: 1.0,
        yukawa: p.like.epsilon,
        range: p.like.range,
        cutoff: p.like.cutoff,
    };
    let cross = PairTerms {
        lj: p.cross.epsilon,
        sigma: p.cross.sigma,
        yukawa: p.cross.yukawa_strength,
        range: p.cross.yukawa_range,
        cutoff: p.cross.cutoff,
    };
    (like, cross, p.cutoff_shift)
}

/// Builds the system of `spec`.
pub fn build(spec: &MicelleSpec) -> Result<MicelleSystem, MicelleBuildError> {
    let n = monomer_count(spec);
    let s = &spec.system;
    // sized with the spec's memory estimate: never more cells than monomers, however small
    // the separation
    let cells = crate::estimate::placement_cells(spec);
    let x = placement::place(
        &mut random::stream(spec.seed, random::PLACEMENT),
        s.box_lengths,
        s.min_separation,
        cells,
        n,
    )
    .map_err(|e| MicelleBuildError::Placement {
        placed: e.placed,
        wanted: e.wanted,
        min_separation: s.min_separation,
        attempts: e.attempts,
    })?;
    let v = maxwell::velocities(
        &mut random::stream(spec.seed, random::VELOCITIES),
        n,
        s.kt,
        s.mass,
    );
    let types = (0..n)
        .map(|i| if i % 2 == 0 { TYPE_A } else { TYPE_B })
        .collect();
    let (like, cross, shift) = terms(spec);
    let p = &spec.potentials;
    let sh = &spec.shear;
    let bulk = spec.system.box_lengths[2] - 2.0 * sh.wall_thickness;
    let plan = MicellePlan {
        dt: spec.dynamics.dt,
        friction: spec.dynamics.friction,
        skin: spec.dynamics.skin,
        equilibration_steps: spec.equilibration.steps,
        warmup_steps: spec.equilibration.warmup_steps,
        warmup_force_cap: spec.equilibration.warmup_force_cap,
        warmup_friction: spec.equilibration.warmup_friction,
        shear_steps: sh.steps,
        wall_thickness: sh.wall_thickness,
        top_wall_velocity: sh.shear_rate * bulk,
        layer_thickness: sh.layer_thickness,
        layers: ((bulk / sh.layer_thickness) + 1e-9).floor() as usize,
        thermostat: sh.thermostat,
        thermostat_every: sh.thermostat_every,
        friction_reference: sh.friction_reference,
    };
    let (o, a) = (&spec.output, &spec.analysis);
    let sampling = MicelleSampling {
        observables_every: o.observables_every,
        state_every: o.state_every,
        scene_every: o.scene_every,
        profile_every: a.profile_every,
        stress_every: a.stress_every,
        bond_cutoff: a.bond_cutoff,
        discard_steps: a.discard_steps,
        checkpoint_every: o.checkpoint_every,
    };
    Ok(MicelleSystem {
        box_lengths: spec.system.box_lengths,
        types,
        x,
        v,
        mass: spec.system.mass,
        kt: spec.system.kt,
        like,
        cross,
        shift,
        table: p.table.as_ref().map(|t| {
            (
                t.inner_radius,
                t.split_radius,
                t.intervals_inner,
                t.intervals_outer,
            )
        }),
        seed: spec.seed,
        plan,
        sampling,
        spec_toml: spec.to_toml(),
    })
}
