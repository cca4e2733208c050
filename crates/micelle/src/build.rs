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
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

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
    let x = place(spec, n)?;
    let v = maxwell(spec, n);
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

fn rng(seed: u64, purpose: u64) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&purpose.to_le_bytes());
    key[16..].copy_from_slice(b"somersault build");
    ChaCha8Rng::from_seed(key)
}

fn uniform(r: &mut ChaCha8Rng) -> f64 {
    (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// Random sequential addition on a hash grid of cells ≥ the minimum separation.
fn place(spec: &MicelleSpec, n: usize) -> Result<Vec<[f64; 3]>, MicelleBuildError> {
    let l = spec.system.box_lengths;
    let d = spec.system.min_separation;
    let mut r = rng(spec.seed, 1);
    // sized with the spec's memory estimate: never more cells than monomers, however small d
    let cells = crate::estimate::placement_cells(spec);
    let ncell = cells[0] * cells[1] * cells[2];
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); ncell];
    let mut x: Vec<[f64; 3]> = Vec::with_capacity(n);
    let cell_of = |p: &[f64; 3]| -> [usize; 3] {
        [0, 1, 2].map(|k| ((p[k] / l[k] * cells[k] as f64) as usize).min(cells[k] - 1))
    };
    let max_attempts = 1000 * n as u64 + 1000;
    let mut attempts = 0u64;
    while x.len() < n {
        attempts += 1;
        if attempts > max_attempts {
            return Err(MicelleBuildError::Placement {
                placed: x.len(),
                wanted: n,
                min_separation: d,
                attempts,
            });
        }
        let p = [
            uniform(&mut r) * l[0],
            uniform(&mut r) * l[1],
            uniform(&mut r) * l[2],
        ];
        let c = cell_of(&p);
        let mut ok = true;
        'search: for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let q = [
                        (c[0] as i64 + dx).rem_euclid(cells[0] as i64) as usize,
                        (c[1] as i64 + dy).rem_euclid(cells[1] as i64) as usize,
                        (c[2] as i64 + dz).rem_euclid(cells[2] as i64) as usize,
                    ];
                    for &j in &grid[q[0] + cells[0] * (q[1] + cells[1] * q[2])] {
                        let o = x[j as usize];
                        let mut r2 = 0.0;
                        for k in 0..3 {
                            let mut dk = p[k] - o[k];
                            dk -= l[k] * (dk / l[k]).round();
                            r2 += dk * dk;
                        }
                        if r2 < d * d {
                            ok = false;
                            break 'search;
                        }
                    }
                }
            }
        }
        if ok {
            grid[c[0] + cells[0] * (c[1] + cells[1] * c[2])].push(x.len() as u32);
            x.push(p);
        }
    }
    Ok(x)
}

/// Maxwell velocities at k_BT with the total momentum removed.
fn maxwell(spec: &MicelleSpec, n: usize) -> Vec<[f64; 3]> {
    let mut r = rng(spec.seed, 2);
    let s = (spec.system.kt / spec.system.mass).sqrt();
    let mut normal = || {
        let u1 = 1.0 - uniform(&mut r);
        let u2 = uniform(&mut r);
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let mut v: Vec<[f64; 3]> = (0..n)
        .map(|_| [normal() * s, normal() * s, normal() * s])
        .collect();
    if n > 0 {
        let mut mean = [0.0; 3];
        for vi in &v {
            for k in 0..3 {
                mean[k] += vi[k] / n as f64;
            }
        }
        for vi in &mut v {
            for k in 0..3 {
                vi[k] -= mean[k];
            }
        }
    }
    v
}
