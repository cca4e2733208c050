//! What a Hydra run produces: [`StateFrame`] (full precision, for analysis and restart),
//! [`Observables`] (one sample of the measured quantities, plottable) and [`Checkpoint`] (as
//! data; `record::checkpoint` owns its file format).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use trajectory::Memory;

/// Full-precision state of every bead at one step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateFrame {
    /// Step index.
    pub step: u64,
    /// Time [su].
    pub time: f64,
    /// Positions [su].
    pub x: Vec<[f64; 3]>,
    /// Velocities [su].
    pub v: Vec<[f64; 3]>,
}

/// One sample of the run's observables (all in simulation units; `time_ms` in milliseconds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Observables {
    /// Step index.
    pub step: u64,
    /// Time [su].
    pub time: f64,
    /// Physical time [ms].
    pub time_ms: f64,
    /// Kinetic energy of the free beads.
    pub kinetic: f64,
    /// Total potential energy: springs + gravity + floor.
    pub potential: f64,
    /// Spring energy of the shoulder springs.
    pub potential_shoulder: f64,
    /// Spring energy of the body (basal) springs, junction springs included.
    pub potential_basal: f64,
    /// Effective-gravity potential energy (zero at z = 0).
    pub potential_gravity: f64,
    /// WCA floor energy.
    pub potential_floor: f64,
    /// Height H of the basal tip's centre of mass (mean of the last ring's beads).
    pub tip_height: f64,
    /// Horizontal position L of the basal tip's centre of mass along the body's initial direction (x).
    pub tip_x: f64,
    /// Sideways position of the basal tip (y).
    pub tip_y: f64,
    /// Magnitude of the total force the junction springs exert on the last shoulder ring.
    pub junction_force: f64,
    /// Component of that force along the body axis at the junction (positive: pulls the
    /// shoulder towards the body, i.e. tension; negative: pushes it, compression).
    pub junction_force_axial: f64,
    /// Centre-of-mass velocity of the shoulder beads [x, y, z].
    pub shoulder_velocity: [f64; 3],
    /// Centre-of-mass velocity of the body (basal region) beads [x, y, z].
    pub basal_velocity: [f64; 3],
    /// Momentum of the basal region minus momentum of the shoulder region, x component.
    pub momentum_difference_x: f64,
    /// Power dissipated by Stokes drag, Σ γ_i |v_i|² over free beads (its time integral is the
    /// drag work of eq. 3.2); with anisotropic drag Σ γ_t (v·t̂)² + γ_n |v_⊥|².
    pub drag_power: f64,
    /// Power dissipated by the Kelvin–Voigt dashpots, Σ η ((v_i − v_j)·r̂)² (0 without them).
    #[serde(default)]
    pub dashpot_power: f64,
}

impl Observables {
    /// The first observable that is not a finite number, with its value: a state that is
    /// finite can still overflow f64 in its energies or forces (stiffnesses far out of range).
    pub fn first_non_finite(&self) -> Option<(&'static str, f64)> {
        self.fields().into_iter().find(|(_, v)| !v.is_finite())
    }

    /// Every observable but the step, by name, in the order of the struct (vectors by
    /// component).
    pub fn fields(&self) -> [(&'static str, f64); 22] {
        let [svx, svy, svz] = self.shoulder_velocity;
        let [bvx, bvy, bvz] = self.basal_velocity;
        [
            ("time", self.time),
            ("time_ms", self.time_ms),
            ("kinetic", self.kinetic),
            ("potential", self.potential),
            ("potential_shoulder", self.potential_shoulder),
            ("potential_basal", self.potential_basal),
            ("potential_gravity", self.potential_gravity),
            ("potential_floor", self.potential_floor),
            ("tip_height", self.tip_height),
            ("tip_x", self.tip_x),
            ("tip_y", self.tip_y),
            ("junction_force", self.junction_force),
            ("junction_force_axial", self.junction_force_axial),
            ("shoulder_velocity[0]", svx),
            ("shoulder_velocity[1]", svy),
            ("shoulder_velocity[2]", svz),
            ("basal_velocity[0]", bvx),
            ("basal_velocity[1]", bvy),
            ("basal_velocity[2]", bvz),
            ("momentum_difference_x", self.momentum_difference_x),
            ("drag_power", self.drag_power),
            ("dashpot_power", self.dashpot_power),
        ]
    }
}

/// Everything needed to continue a run exactly: the network, the state, the integrator's
/// remembered force F_{n−1} (the printed scheme uses it) and the settling counter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The network being run.
    pub network: crate::network::Network,
    /// Step of the state.
    pub step: u64,
    /// Time of the state [su].
    pub time: f64,
    /// Positions.
    pub x: Vec<[f64; 3]>,
    /// Velocities.
    pub v: Vec<[f64; 3]>,
    /// Forces at the previous step.
    pub f_prev: Vec<[f64; 3]>,
    /// Since which step every bead has been slower than the settle speed, if so.
    pub slow_since: Option<u64>,
}

/// A sink that keeps a Hydra run in memory.
pub type MemorySink = Memory<StateFrame, Observables>;
