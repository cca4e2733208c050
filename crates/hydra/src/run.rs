//! The Hydra model as an instance of [`model::Model`], so that the one generic runner
//! ([`model::run::run`]) drives it: [`run()`] and [`resume`] are this model through that runner
//! into a [`trajectory::Sink`] (`run.rs`), [`assemble()`] builds its simulation from a network
//! (`assemble.rs`), and a program of one's own (e.g.
//! `examples/custom_force.rs`) runs a Hydra simulation with forces of its own the same way.
//!
//! The schedule ([`schedule`]) is the network's run plan as operations on triggers: a check
//! every 100 steps (bounds, settling), the state, observables and scene writers on their early
//! and late cadences and at the first and last step, checkpoints, progress about every 1 % of
//! the run. The per-step order is the schedule's: check, observables, scene, state,
//! checkpoint, progress.

pub mod assemble;
pub mod entry;
pub mod observe;
pub mod stretch;
pub mod trial;

pub use crate::trajectory::Checkpoint;
pub use assemble::{GROUP_BODY, GROUP_SHOULDER, assemble, dissipation_of, forces_of, springs_of};
pub use entry::{RunOutcome, resume, run};

use crate::network::Network;
use integrate::{BlowUp, State, VerletSim};
use model::schedule::{Operation, Schedule, Trigger};
use model::{Clock, SceneStyle, Vec3};
use observe::Observer;
use serde::{Deserialize, Serialize};

/// Steps between two checks of the state (bounds, settling).
pub const CHECK_EVERY: u64 = 100;

/// The Hydra model.
pub struct Hydra;

/// What a checkpoint holds besides the network: the state, the integrator's remembered force
/// F_{n−1} (the printed scheme uses it) and the settling counter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HydraState {
    /// Positions.
    pub x: Vec<Vec3>,
    /// Velocities.
    pub v: Vec<Vec3>,
    /// Step.
    pub step: u64,
    /// Time \[su\].
    pub time: f64,
    /// Forces at the previous step.
    pub f_prev: Vec<Vec3>,
    /// Since which step every bead has been slower than the settle speed, if so.
    pub slow_since: Option<u64>,
}

impl HydraState {
    /// What `cp` holds besides its network.
    pub fn of(cp: &crate::trajectory::Checkpoint) -> Self {
        Self {
            x: cp.x.clone(),
            v: cp.v.clone(),
            step: cp.step,
            time: cp.time,
            f_prev: cp.f_prev.clone(),
            slow_since: cp.slow_since,
        }
    }

    /// The checkpoint of `network` at this state.
    pub fn into_checkpoint(self, network: Network) -> crate::trajectory::Checkpoint {
        crate::trajectory::Checkpoint {
            network,
            step: self.step,
            time: self.time,
            x: self.x,
            v: self.v,
            f_prev: self.f_prev,
            slow_since: self.slow_since,
        }
    }
}

/// A running Hydra simulation: the engine's, what the observables need, and the settling
/// counter.
pub struct HydraSim {
    /// The simulation (state, integrator, forces).
    pub sim: VerletSim,
    observer: Observer,
    slow_since: Option<u64>,
    /// The step the run ends at (settling only ends a run before it).
    pub end: u64,
}

impl HydraSim {
    /// `sim` of `net`, running to `end`, settled-counting from `slow_since`.
    pub fn new(net: &Network, sim: VerletSim, slow_since: Option<u64>, end: u64) -> Self {
        Self {
            sim,
            observer: Observer::new(net),
            slow_since,
            end,
        }
    }

    /// The observables of the current state.
    pub fn observe(&self, net: &Network) -> crate::trajectory::Observables {
        self.observer.sample(&self.sim, &net.units)
    }
}

/// The plan of `net` run to `end`, with checkpoints every `checkpoint_every` steps (0: none)
/// before the end, and one at the end if the run stops before the plan's end (so that it can
/// be resumed).
pub fn schedule(net: &Network, end: u64, checkpoint_every: u64) -> Schedule {
    let plan = &net.plan;
    let early = plan.early_until_step;
    let windows = |early_every: u64, every: u64| {
        [(early_every, 0, early), (every, early, u64::MAX)]
            .into_iter()
            .filter(|&(period, from, until)| period > 0 && from < until)
            .map(|(period, from, until)| Trigger::Window {
                period,
                from,
                until,
            })
    };
    let mut operations = vec![(
        Operation::Check,
        Trigger::Window {
            period: CHECK_EVERY,
            from: 1,
            until: u64::MAX,
        },
    )];
    for (op, early_every, every) in [
        (
            Operation::Observe,
            plan.observables_every_early,
            plan.observables_every,
        ),
        (Operation::Scene, plan.scene_every_early, plan.scene_every),
        (Operation::State, plan.state_every_early, plan.state_every),
    ] {
        operations.push((op, Trigger::At(0)));
        operations.extend(windows(early_every, every).map(|t| (op, t)));
        operations.push((op, Trigger::At(end)));
    }
    if checkpoint_every > 0 {
        // not at the start: a fresh run's first state is its spec's, a resumed one's is the
        // checkpoint it came from
        operations.push((
            Operation::Checkpoint,
            Trigger::Window {
                period: checkpoint_every,
                from: 1,
                until: end,
            },
        ));
        if end < plan.steps {
            operations.push((Operation::Checkpoint, Trigger::At(end)));
        }
    }
    let progress = Trigger::Window {
        period: (end / 100).max(1),
        from: 1,
        until: u64::MAX,
    };
    operations.push((Operation::Progress, progress));
    Schedule {
        steps: end,
        operations,
    }
}

impl model::Model for Hydra {
    const KIND: &'static str = "hydra";
    type System = Network;
    type State = HydraState;
    type Sim = HydraSim;
    type Error = BlowUp;

    /// The network's pose, relaxed with the basal ring held when the plan says so (a blow-up
    /// while relaxing leaves the unrelaxed pose, which the run then reports).
    fn initial_state(net: &Network) -> HydraState {
        let mut sim = assemble::assemble(net, Vec::new());
        if net.plan.relax_steps > 0 {
            let _ = assemble::relax(net, &mut sim, net.plan.relax_steps);
        }
        let s = &sim.state;
        HydraState {
            x: s.x.clone(),
            v: s.v.clone(),
            step: s.step,
            time: s.time,
            f_prev: sim.integrator.previous_forces().to_vec(),
            slow_since: None,
        }
    }

    fn assemble(net: &Network, state: HydraState) -> HydraSim {
        let mut sim = assemble::assemble(net, Vec::new());
        sim.state = State {
            x: state.x,
            v: state.v,
            step: state.step,
            time: state.time,
        };
        sim.integrator
            .prime_with_previous(&sim.state, &mut sim.forces, &state.f_prev);
        HydraSim::new(net, sim, state.slow_since, net.plan.steps)
    }

    fn advance(sim: &mut HydraSim, steps: u64) -> Result<(), BlowUp> {
        let to = sim.sim.state.step + steps;
        sim.sim.advance_to(to)
    }

    /// Positions within their bound, and settling: the run is over once every bead has been
    /// slower than the plan's `settle_speed` for `settle_steps` (before the run's end).
    fn check(net: &Network, sim: &mut HydraSim) -> Result<bool, BlowUp> {
        sim.sim.check_bounds()?;
        let plan = &net.plan;
        if plan.settle_speed <= 0.0 {
            return Ok(false);
        }
        let k = sim.sim.state.step;
        let fastest = sim
            .sim
            .state
            .v
            .iter()
            .map(|v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            .fold(0.0, f64::max);
        if fastest < plan.settle_speed * plan.settle_speed {
            let since = *sim.slow_since.get_or_insert(k);
            Ok(k - since >= plan.settle_steps && k < sim.end)
        } else {
            sim.slow_since = None;
            Ok(false)
        }
    }

    fn state(sim: &HydraSim) -> HydraState {
        let s = &sim.sim.state;
        HydraState {
            x: s.x.clone(),
            v: s.v.clone(),
            step: s.step,
            time: s.time,
            f_prev: sim.sim.integrator.previous_forces().to_vec(),
            slow_since: sim.slow_since,
        }
    }

    fn clock(sim: &HydraSim) -> Clock {
        Clock {
            step: sim.sim.state.step,
            time: sim.sim.state.time,
        }
    }

    fn schedule(net: &Network) -> Schedule {
        schedule(net, net.plan.steps, 0)
    }

    fn observable_names(_: &Network) -> Vec<String> {
        OBSERVABLE_NAMES.iter().map(|s| s.to_string()).collect()
    }

    fn observe(net: &Network, sim: &mut HydraSim, out: &mut Vec<f64>) {
        out.clear();
        out.extend(sim.observe(net).fields().map(|(_, v)| v));
    }

    fn positions(sim: &HydraSim) -> &[Vec3] {
        &sim.sim.state.x
    }

    fn scene_style(net: &Network) -> SceneStyle {
        crate::network::scene::scene_style(net)
    }
}

/// The names of [`crate::trajectory::Observables::fields`], with their units.
const OBSERVABLE_NAMES: [&str; 22] = [
    "time [su]",
    "time_ms [ms]",
    "kinetic [su]",
    "potential [su]",
    "potential_shoulder [su]",
    "potential_basal [su]",
    "potential_gravity [su]",
    "potential_floor [su]",
    "tip_height [su]",
    "tip_x [su]",
    "tip_y [su]",
    "junction_force [su]",
    "junction_force_axial [su]",
    "shoulder_velocity_x [su]",
    "shoulder_velocity_y [su]",
    "shoulder_velocity_z [su]",
    "basal_velocity_x [su]",
    "basal_velocity_y [su]",
    "basal_velocity_z [su]",
    "momentum_difference_x [su]",
    "drag_power [su]",
    "dashpot_power [su]",
];
