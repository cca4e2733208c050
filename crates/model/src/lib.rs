//! What a model is to the pipeline (spec → system → trajectory → analysis), in one small
//! trait, and the one generic runner that drives any model through its schedule.
//!
//! The shape follows HOOMD-blue: a *state*, advanced by the model's integrator (its methods
//! and forces, which the model owns), and *operations* — writers of observables, of the 3-D
//! scene, of checkpoints — that fire on *triggers* ([`schedule`]). A model is built once from
//! its spec (by the model's own build stage); the built [`Model::System`] carries everything
//! its run and its analysis need, so after the build no stage reads a spec: the runner asks
//! the system for its schedule, checkpoints hold the system and the state, and a recording
//! holds the system for its analysis.
//!
//! Architecture invariant: this crate knows no model and does no I/O; writing files is a
//! [`run::Sink`]'s (the MCAP one is `record::model`).

pub mod run;
pub mod schedule;

use serde::Serialize;
use serde::de::DeserializeOwned;

/// A position or vector \[model length units\].
pub type Vec3 = [f64; 3];

/// The step count and time of a state.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Clock {
    /// Steps taken since the start of the run.
    pub step: u64,
    /// Simulated time \[model time units\].
    pub time: f64,
}

/// How the generic 3-D scene draws a model: beads, lines between bead pairs, and a floor.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneStyle {
    /// Name of the scene entity that holds the beads.
    pub entity: String,
    /// Bead pairs drawn as lines (springs, bonds).
    pub pairs: Vec<[u32; 2]>,
    /// RGBA colour of each bead.
    pub colours: Vec<[f64; 4]>,
    /// Sphere diameter.
    pub bead_diameter: f64,
    /// Floor height, if the scene has a floor.
    pub floor_height: Option<f64>,
    /// Half-width of the drawn floor square.
    pub floor_half_width: f64,
}

/// The state stopped being finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the state is not finite at step {step} ({what})")]
pub struct Blowup {
    /// The step at which it was detected.
    pub step: u64,
    /// What was not finite.
    pub what: String,
}

/// A model: what the generic stages need to run, record, resume and hand it to its analysis.
///
/// Life cycle: `initial_state(system)` (or a checkpoint's state) → `assemble` → `advance` in
/// stretches between the operations' steps, `check` where the schedule says → `state` for
/// checkpoints; `observe` and `positions` for the generic writers (a model's own writers, its
/// [`run::Sink`], read the simulation directly).
pub trait Model {
    /// The `kind` the model's files declare (spec, built system, MCAP metadata, checkpoint).
    const KIND: &'static str;
    /// The built system: parameters, topology, schedule — everything the run and its analysis
    /// need.
    type System: Serialize + DeserializeOwned + Clone;
    /// The dynamic state a checkpoint holds with the system; assembling a simulation from it
    /// continues the run bit for bit.
    type State: Serialize + DeserializeOwned + Clone;
    /// A running simulation: the state and the integrator's working data.
    type Sim;
    /// How advancing or checking fails (a blow-up, with the step).
    type Error;

    /// The state a run starts from.
    fn initial_state(system: &Self::System) -> Self::State;
    /// A simulation of `system` from `state`.
    fn assemble(system: &Self::System, state: Self::State) -> Self::Sim;
    /// Advances `steps` steps, or stops at the first step whose state is not finite.
    fn advance(sim: &mut Self::Sim, steps: u64) -> Result<(), Self::Error>;
    /// When an [`schedule::Operation::Check`] fires: whether the run is over (`Ok(true)`, e.g.
    /// the state settled), or an error (a blow-up the stepping does not see). By default the
    /// run goes on.
    fn check(_system: &Self::System, _sim: &mut Self::Sim) -> Result<bool, Self::Error> {
        Ok(false)
    }
    /// When an [`schedule::Operation::Measure`]`(k)` fires: take measurement k into the
    /// simulation's accumulators. By default there are none.
    fn measure(_system: &Self::System, _sim: &mut Self::Sim, _k: u8) {}
    /// When an [`schedule::Operation::Phase`] fires: change the configuration as the system
    /// plans it for this step. By default a model has one phase.
    fn phase(_system: &Self::System, _sim: &mut Self::Sim) {}
    /// The current state (for a checkpoint).
    fn state(sim: &Self::Sim) -> Self::State;
    /// The step and time of the simulation.
    fn clock(sim: &Self::Sim) -> Clock;
    /// When the operations fire and where the run ends, as the built system plans it (a
    /// caller may add operations, e.g. checkpoints, before it runs).
    fn schedule(system: &Self::System) -> schedule::Schedule;
    /// Names (with units in brackets) of the observables, in the order
    /// [`Model::observe`] writes them.
    fn observable_names(system: &Self::System) -> Vec<String>;
    /// The observables of the current state into `out` (cleared first); a model whose
    /// observables average its measurements since the last ones restarts those averages.
    fn observe(system: &Self::System, sim: &mut Self::Sim, out: &mut Vec<f64>);
    /// The bead positions the scene draws.
    fn positions(sim: &Self::Sim) -> &[Vec3];
    /// How the scene draws them.
    fn scene_style(system: &Self::System) -> SceneStyle;
}
