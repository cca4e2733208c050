//! The built Hydra network: what `model-build` produces and `integrate` runs.
//!
//! A [`Network`] is plain data: bead positions of the initial pose, masses, per-bead drag,
//! anchors, the spring list with each spring's family and region, the external fields
//! (effective gravity, floor) and the run plan (time step, steps, output cadence). It is
//! written to disk with [`file::write`] as postcard behind a versioned header, so a user can
//! build once and run many times.
//!
//! Its file (`file.rs`), the upgrade of older formats (`legacy.rs`) and the scene style of its
//! recordings (`scene.rs`) are submodules.

mod check;
pub mod file;
pub mod legacy;
pub mod scene;

use serde::{Deserialize, Serialize};

/// Body region of a bead or spring.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Region {
    /// The stiffer upper part next to the head (the first `shoulder_rings` rings).
    Shoulder,
    /// The rest of the body column down to the basal tip.
    Body,
}

/// Kind of spring connection (section 2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Family {
    /// Neighbouring beads within a ring.
    Ring,
    /// Opposite vertices of a ring ("internal structure").
    Internal,
    /// Bead j of ring i to bead j of ring i+1.
    Axial,
    /// Bead j of ring i to beads j±1 of ring i+1 (shear resistance).
    Diagonal,
    /// Bead j of ring i to bead j of ring i+2 (optional; wall bending across two segments).
    NextRing,
}

/// A Hookean spring U = ½ k (|x_i − x_j| − l₀)².
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spring {
    /// First bead.
    pub i: u32,
    /// Second bead.
    pub j: u32,
    /// Stiffness k \[su\].
    pub stiffness: f64,
    /// Rest length l₀ \[su\], from the unstretched straight tube.
    pub rest_length: f64,
    /// Connection kind.
    pub family: Family,
    /// Region the spring's stiffness belongs to.
    pub region: Region,
    /// True for the springs that cross from the last shoulder ring to the first body ring.
    pub junction: bool,
}

/// The repulsive WCA floor at z = `height` that pushes beads up only (eq. 2.10–2.12).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Floor {
    /// Height of the floor plane \[su\].
    pub height: f64,
    /// WCA length σ \[su\]; the force vanishes at 2^(1/6) σ above the plane.
    pub sigma: f64,
    /// WCA energy ε \[su\].
    pub epsilon: f64,
}

/// Dissipation beyond the isotropic per-bead drag (model variants, `docs/model.md` §10).
/// Both parts empty: the thesis's model.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Damping {
    /// Kelvin–Voigt dashpot coefficient η of each spring, in the order of
    /// [`Network::springs`] (force −η ((v_i − v_j)·r̂) r̂ on bead i) \[su\]; empty: no dashpots.
    pub dashpots: Vec<f64>,
    /// Anisotropic drag per bead, (γ_t, γ_n) along and normal to the local tube axis, which
    /// then replaces [`Network::drag`] in the integrator \[su\]; empty: isotropic drag.
    pub axial_drag: Vec<[f64; 2]>,
}

pub use choices::ForceIndices;

impl RunPlan {
    /// (state, observables, scene) cadences in steps at `step`.
    pub fn cadence(&self, step: u64) -> (u64, u64, u64) {
        if step < self.early_until_step {
            (
                self.state_every_early,
                self.observables_every_early,
                self.scene_every_early,
            )
        } else {
            (self.state_every, self.observables_every, self.scene_every)
        }
    }
}

/// How long to run and how often to record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunPlan {
    /// Time step Δt \[su\].
    pub time_step: f64,
    /// Number of steps.
    pub steps: u64,
    /// Record the full state every this many steps.
    pub state_every: u64,
    /// Record observables every this many steps.
    pub observables_every: u64,
    /// Record a 3-D scene frame every this many steps.
    pub scene_every: u64,
    /// Before this step the `*_early` cadences apply.
    pub early_until_step: u64,
    /// State cadence before `early_until_step`.
    pub state_every_early: u64,
    /// Observables cadence before `early_until_step`.
    pub observables_every_early: u64,
    /// Scene cadence before `early_until_step`.
    pub scene_every_early: u64,
    /// Velocity-update variant.
    pub force_indices: ForceIndices,
    /// Steps of relaxation with both end rings held before the release at t = 0.
    pub relax_steps: u64,
    /// Stop when every bead's speed stays below this (0: never) [su/su].
    pub settle_speed: f64,
    /// ... for this many steps.
    pub settle_steps: u64,
}

/// Numbers computed while building, kept for reports and checks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BuildReport {
    /// Individual spring stiffness of the body k₀ after equal-energy normalisation \[su\].
    pub k0: f64,
    /// Stiffness multiplier α of the shoulder.
    pub alpha: f64,
    /// Target stored energy of the equal-energy normalisation \[su\].
    pub target_energy: f64,
    /// Spring energy of the initial pose \[su\] (equals `target_energy` up to rounding).
    pub pose_energy: f64,
    /// Spring energy of the initial pose in shoulder springs \[su\].
    pub pose_energy_shoulder: f64,
    /// Strain of shoulder and body in the pose.
    pub strain_shoulder: f64,
    /// Strain of the body in the pose.
    pub strain_body: f64,
    /// Unstretched length \[su\].
    pub length: f64,
    /// Tube radius \[su\].
    pub radius: f64,
    /// Stability limit 2/ω_max of the explicit step for the stiffest bead (Gershgorin bound) \[su\].
    pub stability_limit: f64,
    /// Effective gravity magnitude per unit bead mass used \[su\].
    pub gravity_per_bead: f64,
    /// Elastogravity number M g_eff L² / B of the body (B estimated for a thin-walled tube).
    pub elastogravity_body: f64,
    /// Largest η w Δt/2 of a dashpot (w = 1/m_i + 1/m_j): the split sub-flows follow the
    /// dashpots accurately when it is small (0 without dashpots).
    pub dashpot_decay: f64,
}

/// Analysis criteria carried with the network (from the spec's `analysis` table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Criteria {
    /// Stands inverted: tip above this fraction of the straight-tube tip height ...
    pub stand_fraction: f64,
    /// ... for this long at the end of the run \[su\].
    pub stand_hold: f64,
    /// Kink threshold between consecutive segments \[deg\].
    pub kink_angle_deg: f64,
    /// End-of-contraction rule: tip speed below this fraction of its peak.
    pub contraction_speed_fraction: f64,
    /// Completion rule: fraction of the rise covered.
    pub completion_fraction: f64,
    /// Half-width of the junction-force window around t_c \[ms\].
    pub junction_window_ms: f64,
    /// Smallest rise (fraction of the straight-tube height) that counts as rising.
    pub min_rise_fraction: f64,
}

/// What a run of the network is, for reports and analysis (the spec's name and the choices
/// that identify a run of the phase diagram), carried so that no stage after the build reads
/// the spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunLabel {
    /// The spec's name.
    pub name: String,
    /// Initial strain ε of the whole body.
    pub strain: f64,
    /// Density excess Δρ of the body over the medium.
    pub density_excess: f64,
    /// Whether effective gravity acts.
    pub gravity: bool,
}

/// The built network and everything needed to run it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Network {
    /// Number of rings along the body (head ring first).
    pub rings: u32,
    /// Beads per ring.
    pub beads_per_ring: u32,
    /// Number of rings (from the head) that form the shoulder.
    pub shoulder_rings: u32,
    /// Initial pose \[su\]; bead index = ring · beads_per_ring + position in ring.
    pub positions: Vec<[f64; 3]>,
    /// Bead masses \[su\].
    pub masses: Vec<f64>,
    /// Per-bead Stokes drag coefficient γ \[su\] (with anisotropic drag, the mean of γ_t and γ_n).
    pub drag: Vec<f64>,
    /// Dashpots and anisotropic drag (model variants).
    pub damping: Damping,
    /// Beads held fixed for the whole run (the head ring).
    pub anchored: Vec<bool>,
    /// External constant force on each bead (effective gravity) \[su\].
    pub external_force: Vec<[f64; 3]>,
    /// The springs.
    pub springs: Vec<Spring>,
    /// The floor, if any.
    pub floor: Option<Floor>,
    /// Run parameters.
    pub plan: RunPlan,
    /// The derived units.
    pub units: units::Units,
    /// Numbers from the build.
    pub report: BuildReport,
    /// Criteria the analysis applies to runs of this network.
    pub criteria: Criteria,
    /// What a run of it is.
    pub label: RunLabel,
    /// The resolved spec (TOML) the network was built from.
    pub spec_toml: String,
    /// The code version that built it.
    pub code_version: String,
}

impl Network {
    /// Number of beads.
    pub fn bead_count(&self) -> usize {
        self.positions.len()
    }

    /// Ring index of bead `b`.
    pub fn ring_of(&self, b: usize) -> u32 {
        (b / self.beads_per_ring as usize) as u32
    }

    /// Region of bead `b`.
    pub fn region_of(&self, b: usize) -> Region {
        if self.ring_of(b) < self.shoulder_rings {
            Region::Shoulder
        } else {
            Region::Body
        }
    }

    /// Bead indices of ring `r`.
    pub fn ring_beads(&self, r: u32) -> std::ops::Range<usize> {
        let n = self.beads_per_ring as usize;
        r as usize * n..(r as usize + 1) * n
    }

    /// Bead indices of the basal tip (the last ring).
    pub fn basal_ring(&self) -> std::ops::Range<usize> {
        self.ring_beads(self.rings - 1)
    }
}
