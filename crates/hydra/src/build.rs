//! Builds a [`crate::network::Network`] from a [`crate::spec::HydraSpec`].
//!
//! The steps, each in its own module:
//! 1. [`topology`]: rings of beads and the four spring families with rest lengths from the
//!    unstretched straight tube, and each spring's region;
//! 2. [`pose`]: the stretched, bent initial pose (straight shoulder at the shoulder angle from
//!    the clamped head ring, a circular bend, a straight stretched body down to the floor);
//! 3. [`normalise`]: the equal-energy normalisation — k₀ chosen so that the pose stores the
//!    energy of the reference tube, whatever α;
//! 4. environment: per-bead drag, effective gravity, floor, time step.
//!
//! [`trial`] checks the step by integrating the first steps of the run.

pub mod normalise;
pub mod pose;
pub mod topology;
pub mod trial;

use crate::network::{BuildReport, Damping, Floor, Network, RunPlan};
use crate::spec::{GravityReading, HydraSpec};
use model_build::CODE_VERSION;

/// Why a network could not be built from a valid spec.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// The unit derivation failed.
    #[error("units: {0}")]
    Units(String),
    /// The pose cannot be constructed with these lengths and angles.
    #[error("pose: {0}")]
    Pose(String),
    /// The derived numbers are out of range.
    #[error("{0}")]
    Derived(String),
    /// A number derived from the spec is out of range; `field` is the input to change.
    #[error("field `{field}` = {value}: {detail}")]
    Input {
        /// Dotted path of the input field that makes the derived number fail.
        field: String,
        /// Its value.
        value: String,
        /// The derived number, its inputs and what is allowed.
        detail: String,
    },
}

impl BuildError {
    /// The dotted input field this error is about, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            BuildError::Input { field, .. } => Some(field),
            _ => None,
        }
    }
}

/// Checks a number right after it is derived: finite and at least 0, or an error that names
/// the input fields it is computed from (the first is the one reported as the field), never
/// the derived name alone.
fn derived(name: &str, value: f64, inputs: &[(&str, f64)]) -> Result<(), BuildError> {
    if value.is_finite() && value >= 0.0 {
        return Ok(());
    }
    let (field, input) = inputs.first().copied().unwrap_or(("-", f64::NAN));
    let listed: Vec<String> = inputs.iter().map(|(f, v)| format!("{f} = {v}")).collect();
    Err(BuildError::Input {
        field: field.to_string(),
        value: input.to_string(),
        detail: format!(
            "{name}, derived from {}, is {value}: allowed inputs for which it is a finite number >= 0",
            listed.join(", ")
        ),
    })
}

/// The dashpots (η = τ_KV·k per spring, after the equal-energy normalisation) and the
/// anisotropic drag (γ_t, γ_n with mean γ and ratio γ_n/γ_t = `drag_anisotropy`) of a spec;
/// empty parts where the spec keeps the thesis's model.
fn damping(spec: &HydraSpec, springs: &[crate::network::Spring], gamma: f64, n: usize) -> Damping {
    let tau = spec.elasticity.retardation_time;
    let dashpots = if tau > 0.0 {
        springs.iter().map(|s| tau * s.stiffness).collect()
    } else {
        Vec::new()
    };
    let ratio = spec.environment.drag_anisotropy;
    let axial_drag = if ratio != 1.0 {
        let tangential = 2.0 * gamma / (1.0 + ratio);
        vec![[tangential, ratio * tangential]; n]
    } else {
        Vec::new()
    };
    Damping {
        dashpots,
        axial_drag,
    }
}

/// Builds the network for `spec`.
pub fn build(spec: &HydraSpec) -> Result<Network, BuildError> {
    let units = spec.units.derive().map_err(|e| BuildError::Input {
        field: format!("units.{}", e.field),
        value: spec::show(e.value),
        detail: e.allowed.clone(),
    })?;
    let geometry = topology::Geometry::from_spec(spec, &units);
    let mut springs = topology::springs(&geometry, spec);
    let (eps_shoulder, eps_body) = pose::strain_split(spec, &geometry);
    let positions = pose::initial_pose(spec, &geometry, eps_shoulder, eps_body)?;
    let target = normalise::target_energy(spec, &units, &geometry);
    let strain = ("elasticity.strain", spec.elasticity.strain);
    let young = (
        "elasticity.reference.young_body_pa",
        spec.elasticity.reference.young_body_pa,
    );
    derived(
        "the target energy of the normalisation",
        target,
        &[young, strain],
    )?;
    let (k0, pose_energy, pose_energy_shoulder) =
        normalise::apply(&mut springs, &positions, target)?;
    derived("the body stiffness k0", k0, &[strain, young])?;

    let n = geometry.bead_count();
    let bead_mass = spec.tube.bead_mass;
    let masses = vec![bead_mass; n];
    let drag_per_bead = units.drag_sim / n as f64 * spec.environment.drag_scale;
    derived(
        "the drag per bead",
        drag_per_bead,
        &[
            ("environment.drag_scale", spec.environment.drag_scale),
            ("units.viscosity_pa_s", spec.units.viscosity_pa_s),
            ("units.length_m", spec.units.length_m),
        ],
    )?;
    let drag = vec![drag_per_bead; n];
    let damping = damping(spec, &springs, drag_per_bead, n);
    let anchored_beads = (spec.pose.anchored_rings * spec.tube.beads_per_ring) as usize;
    let anchored: Vec<bool> = (0..n).map(|b| b < anchored_beads).collect();

    // Effective gravity: buoyancy-corrected g_eff = g (ρ − ρ_w)/ρ = g Δ/(1 + Δ).
    let delta = spec.environment.density_excess;
    let g_eff = if spec.environment.gravity {
        units.gravity_sim * delta / (1.0 + delta)
    } else {
        0.0
    };
    let per_bead_g = spec.environment.gravity_scale
        * match spec.environment.gravity_reading {
            GravityReading::BeadWeight => g_eff,
            GravityReading::OneOverN => g_eff / n as f64,
        };
    // Weight uses the Hydra's own mass per bead (sim_mass / N), not the inertial bead mass, so
    // that choosing a small inertial mass (the overdamped limit) leaves the weight unchanged.
    let weight_mass = spec.units.sim_mass / n as f64;
    derived(
        "the weight per bead",
        weight_mass * per_bead_g,
        &[
            ("environment.gravity_scale", spec.environment.gravity_scale),
            ("environment.density_excess", delta),
            ("units.gravity_m_s2", spec.units.gravity_m_s2),
            ("units.sim_mass", spec.units.sim_mass),
        ],
    )?;
    let external_force = vec![[0.0, 0.0, -weight_mass * per_bead_g]; n];

    let stability_limit = topology::stability_limit(&springs, &masses);
    // the stiffest dashpot's decay rate η w (w = 1/m_i + 1/m_j over free beads)
    let dashpot_rate = springs
        .iter()
        .zip(&damping.dashpots)
        .map(|(s, eta)| {
            let w = |b: u32| {
                if anchored[b as usize] {
                    0.0
                } else {
                    1.0 / masses[b as usize]
                }
            };
            eta * (w(s.i) + w(s.j))
        })
        .fold(0.0, f64::max);
    let time_step = if spec.integrator.time_step > 0.0 {
        spec.integrator.time_step
    } else {
        let by_springs = spec.integrator.stability_fraction * stability_limit;
        if dashpot_rate > 0.0 {
            by_springs.min(2.0 * spec.integrator.dashpot_limit / dashpot_rate)
        } else {
            by_springs
        }
    };
    // Elastic springs: the same measured bound as the auto step's fraction (docs/model.md
    // §5.1: the floor impacts, not the springs, set it). With dashpots the impacts are damped
    // and the sweep does not apply: the variants' fixed steps (docs/model.md §10) run at up to
    // 0.47 of the limit, so there only the linear bound 2/omega_max holds.
    let (max_fraction, why) = if spec.elasticity.retardation_time > 0.0 {
        (
            1.0,
            "the linear bound: with dashpots the measured sweep does not apply",
        )
    } else {
        (
            crate::spec::MAX_STABILITY_FRACTION,
            "the largest fraction a measured sweep shows stable, docs/model.md section 5.1",
        )
    };
    if spec.integrator.time_step > 0.0 && time_step >= max_fraction * stability_limit {
        return Err(BuildError::Input {
            field: "integrator.time_step".into(),
            value: time_step.to_string(),
            detail: format!(
                "allowed a step of at most {max_fraction} x the stability limit 2/omega_max = {stability_limit:.5} su of the stiffest bead, i.e. {:.5} su ({why}); use a smaller step or time_step = 0 (auto)",
                max_fraction * stability_limit
            ),
        });
    }
    derived(
        "the time step",
        time_step,
        &[
            (
                "integrator.stability_fraction",
                spec.integrator.stability_fraction,
            ),
            ("tube.bead_mass", spec.tube.bead_mass),
        ],
    )?;
    let every = |interval: f64| ((interval / time_step).round() as u64).max(1);
    let planned = (spec.integrator.duration / time_step).ceil() + spec.pose.relax_steps as f64;
    let limit = spec::budget::Budget::current().steps;
    if planned > limit as f64 {
        return Err(BuildError::Input {
            field: "integrator.duration".into(),
            value: spec.integrator.duration.to_string(),
            detail: format!(
                "allowed a duration for which the run plans at most the step limit of {limit} steps; this one plans {planned:.3e} steps of {time_step:.3e} su (estimated {} at {:.1e} bead-steps/s); shorten the run or raise the limit with --max-steps N",
                spec::budget::duration(spec::estimate::wall_time(
                    planned,
                    n as f64,
                    crate::estimate::HYDRA_BEAD_STEPS_PER_S
                )),
                crate::estimate::HYDRA_BEAD_STEPS_PER_S
            ),
        });
    }
    let steps = (spec.integrator.duration / time_step).ceil() as u64;
    let plan = RunPlan {
        time_step,
        steps,
        state_every: every(spec.output.state_interval),
        observables_every: every(spec.output.observables_interval),
        scene_every: every(spec.output.scene_interval),
        early_until_step: (spec.output.early_until / time_step).round() as u64,
        state_every_early: every(spec.output.state_interval_early),
        observables_every_early: every(spec.output.observables_interval_early),
        scene_every_early: every(spec.output.scene_interval_early),
        force_indices: spec.integrator.force_indices,
        relax_steps: spec.pose.relax_steps,
        settle_speed: spec.integrator.settle_speed,
        settle_steps: (spec.integrator.settle_hold / time_step).ceil() as u64,
    };
    let bending_body = topology::bending_stiffness(&geometry, k0, spec);
    let total_weight = n as f64 * weight_mass * per_bead_g;
    let report = BuildReport {
        k0,
        alpha: spec.elasticity.alpha,
        target_energy: target,
        pose_energy,
        pose_energy_shoulder,
        strain_shoulder: eps_shoulder,
        strain_body: eps_body,
        length: geometry.length,
        radius: geometry.radius,
        stability_limit,
        gravity_per_bead: per_bead_g,
        elastogravity_body: total_weight * geometry.length.powi(2) / bending_body,
        dashpot_decay: 0.5 * dashpot_rate * time_step,
    };
    let network = Network {
        rings: spec.tube.rings,
        beads_per_ring: spec.tube.beads_per_ring,
        shoulder_rings: spec.tube.shoulder_rings,
        positions,
        masses,
        drag,
        damping,
        anchored,
        external_force,
        springs,
        floor: Some(Floor {
            height: 0.0,
            sigma: spec.environment.floor.sigma,
            epsilon: spec.environment.floor.epsilon,
        }),
        plan,
        units,
        report,
        criteria: crate::network::Criteria {
            stand_fraction: spec.analysis.stand_fraction,
            stand_hold: spec.analysis.stand_hold,
            kink_angle_deg: spec.analysis.kink_angle_deg,
            contraction_speed_fraction: spec.analysis.contraction_speed_fraction,
            completion_fraction: spec.analysis.completion_fraction,
            junction_window_ms: spec.analysis.junction_window_ms,
            min_rise_fraction: spec.analysis.min_rise_fraction,
        },
        label: crate::network::RunLabel {
            name: spec.name.clone(),
            strain: spec.elasticity.strain,
            density_excess: spec.environment.density_excess,
            gravity: spec.environment.gravity,
        },
        spec_toml: spec.to_toml(),
        code_version: CODE_VERSION.to_string(),
    };
    network.check().map_err(BuildError::Derived)?;
    Ok(network)
}
