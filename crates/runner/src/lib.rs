//! Runs a [`network::Network`]: the glue between the built model, the engine and the writers.
//!
//! [`assemble`] turns the network into an [`integrate::Simulation`] (springs, effective
//! gravity, floor; damped Verlet with the network's drag and anchors). [`run`] then steps it
//! through the generic runner ([`model::run::run`], the Hydra model of [`hydra`]) on the
//! network's plan (every `state_every`, `observables_every`, `scene_every` steps, and at step 0
//! and the last step) and hands frames to a [`trajectory::Sink`]. [`resume`] continues from a
//! [`Checkpoint`] so that the trajectory is bit-identical to an uninterrupted one.
//!
//! Architecture invariant: no file formats here (the sink owns them), no spec parsing.

pub mod hydra;
pub mod micelle;
pub mod observe;
pub mod stretch;
pub mod trial;

use hydra::{Hydra, HydraSim, HydraState};
use integrate::dissipation::{AxialDrag, Dashpot, Dissipation};
use integrate::floor::WcaFloor;
use integrate::force::{Force, ForceSet};
use integrate::gravity::ConstantForce;
use integrate::springs::HarmonicSprings;
use integrate::verlet::DampedVerlet;
use integrate::{BlowUp, Simulation, State};
use model::run::{Outcome, Start};
use model::schedule::Operation;
use network::{Network, Region};
pub use trajectory::Checkpoint;
use trajectory::{Observables, Sink, StateFrame};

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
pub fn assemble(net: &Network, extra: Vec<Box<dyn Force>>) -> Simulation {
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
    Simulation::new(
        State::at_rest(net.positions.clone()),
        integrator,
        forces,
        bound,
    )
}

/// Options of one run of either model; `C` is the model's checkpoint ([`Checkpoint`] for
/// Hydra, [`trajectory::micelle::MicelleCheckpoint`] for micelles).
pub struct RunOptions<C = Checkpoint> {
    /// Stop at this step instead of the plan's end.
    pub steps: Option<u64>,
    /// Set from outside (e.g. a signal handler) to stop the run at the next check.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Every this many steps, hand a checkpoint to the function (which writes it).
    pub checkpoint: Option<(u64, std::sync::Arc<CheckpointFn<C>>)>,
}

impl<C> Default for RunOptions<C> {
    fn default() -> Self {
        Self {
            steps: None,
            stop: None,
            checkpoint: None,
        }
    }
}

impl<C> Clone for RunOptions<C> {
    fn clone(&self) -> Self {
        Self {
            steps: self.steps,
            stop: self.stop.clone(),
            checkpoint: self.checkpoint.clone(),
        }
    }
}

/// Receives checkpoints (the caller owns the file format and the writing).
pub type CheckpointFn<C = Checkpoint> =
    dyn Fn(&C) -> Result<(), Box<dyn std::error::Error + Send + Sync>> + Send + Sync;

/// How a run ended.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The state blew up.
    #[error(transparent)]
    BlowUp(#[from] BlowUp),
    /// The run was asked to stop (SIGINT/SIGTERM); everything up to `step` was handed to the sink.
    #[error("interrupted at step {step} (t = {time:.4} su)")]
    Interrupted {
        /// The last completed step.
        step: u64,
        /// Its time.
        time: f64,
    },
    /// A writer failed.
    #[error("writing output failed at step {step}: {source}")]
    Sink {
        /// Step at which it failed.
        step: u64,
        /// The writer's error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

/// What a finished run leaves.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// The final state.
    pub state: State,
    /// Steps taken.
    pub steps: u64,
    /// The step at which the run stopped early because it had settled (every bead slower than
    /// the plan's `settle_speed` for `settle_steps`), if it did.
    pub settled_at: Option<u64>,
}

/// Runs `net` and feeds `sink`; `progress(step, total)` is called about every 1 % of the run.
pub fn run<S: Sink<StateFrame, Observables>>(
    net: &Network,
    sink: &mut S,
    options: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<RunOutcome, RunError> {
    let mut sim = assemble(net, Vec::new());
    if net.plan.relax_steps > 0 {
        relax(net, &mut sim, net.plan.relax_steps)?;
    }
    let sim = HydraSim::new(net, sim, None, net.plan.steps);
    drive(net, sim, Start::Fire, sink, options, progress)
}

/// Continues a run from a checkpoint: the states, observables and scene frames it hands to
/// `sink` are bit for bit those the uninterrupted run produces from that step on.
pub fn resume<S: Sink<StateFrame, Observables>>(
    checkpoint: &Checkpoint,
    sink: &mut S,
    options: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<RunOutcome, RunError> {
    let net = &checkpoint.network;
    let sim = <Hydra as model::Model>::assemble(net, HydraState::of(checkpoint));
    drive(net, sim, Start::After, sink, options, progress)
}

/// [`run`] and [`resume`]: the Hydra model through the generic runner, on the network's plan
/// ([`hydra::schedule`]) and the options, into `sink`.
fn drive<S: Sink<StateFrame, Observables>>(
    net: &Network,
    mut sim: HydraSim,
    start: Start,
    sink: &mut S,
    options: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<RunOutcome, RunError> {
    let end = options.steps.unwrap_or(net.plan.steps);
    sim.end = end;
    let checkpoint = options.checkpoint.as_ref();
    let schedule = hydra::schedule(net, end, checkpoint.map_or(0, |(every, _)| *every));
    let mut writers = Writers {
        sink,
        checkpoint: checkpoint.map(|(_, save)| &**save),
        progress,
        end,
    };
    let outcome =
        through_runner::<Hydra, _, _>(net, &mut sim, &schedule, &mut writers, options, start)?;
    let state = sim.sim.state;
    match outcome {
        Outcome::Completed => Ok(RunOutcome {
            steps: state.step,
            state,
            settled_at: None,
        }),
        Outcome::Finished(k) => Ok(RunOutcome {
            steps: k,
            state,
            settled_at: Some(k),
        }),
        Outcome::Stopped(step) => Err(RunError::Interrupted {
            step,
            time: state.time,
        }),
    }
}

/// `sim` of model `M` through the generic runner on `schedule` into `writers`, stopping when the
/// options' stop flag is set; its errors in this crate's terms.
pub(crate) fn through_runner<M, K, C>(
    system: &M::System,
    sim: &mut M::Sim,
    schedule: &model::schedule::Schedule,
    writers: &mut K,
    options: &RunOptions<C>,
    start: Start,
) -> Result<Outcome, RunError>
where
    M: model::Model<Error = BlowUp>,
    K: model::run::Sink<M, Error = RunError>,
{
    let stop = || {
        options
            .stop
            .as_ref()
            .is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
    };
    model::run::run::<M, K>(system, sim, schedule, writers, &stop, start).map_err(|e| match e {
        model::run::RunError::Model(blow_up) => RunError::BlowUp(blow_up),
        model::run::RunError::Sink { source, .. } => source,
        model::run::RunError::Schedule(message) => RunError::Sink {
            step: M::clock(sim).step,
            source: message.into(),
        },
    })
}

/// The Hydra writers of the generic runner's operations: a [`trajectory::Sink`] for the
/// observables, scene and state frames, the options' checkpoint function, the progress
/// callback.
struct Writers<'a, S: Sink<StateFrame, Observables>> {
    sink: &'a mut S,
    checkpoint: Option<&'a CheckpointFn>,
    progress: &'a mut dyn FnMut(u64, u64),
    end: u64,
}

impl<S: Sink<StateFrame, Observables>> model::run::Sink<Hydra> for Writers<'_, S> {
    type Error = RunError;

    fn fire(&mut self, op: Operation, net: &Network, sim: &mut HydraSim) -> Result<(), RunError> {
        let state = &sim.sim.state;
        let step = state.step;
        let sink_err = |e: S::Error| RunError::Sink {
            step,
            source: Box::new(e),
        };
        match op {
            Operation::Observe => {
                let sample = sim.observe(net);
                // a finite state whose energies or forces overflow f64 is a blow-up too:
                // nothing measured from it means anything, and the recording stays readable
                if let Some((name, value)) = sample.first_non_finite() {
                    return Err(RunError::BlowUp(BlowUp {
                        step,
                        time: state.time,
                        bead: None,
                        cause: format!(
                            "the observable {name} is {value} (not a finite number) while every position and velocity is finite: energies or forces overflow f64, so the stiffnesses or units are far outside any physical range"
                        ),
                    }));
                }
                self.sink.observables(&sample).map_err(sink_err)
            }
            Operation::Scene => self.sink.scene(state.time, &state.x, &[]).map_err(sink_err),
            Operation::State => {
                let frame = StateFrame {
                    step,
                    time: state.time,
                    x: state.x.clone(),
                    v: state.v.clone(),
                };
                self.sink.state(&frame).map_err(sink_err)
            }
            Operation::Checkpoint => {
                let Some(save) = self.checkpoint else {
                    return Ok(());
                };
                let cp = <Hydra as model::Model>::state(sim).into_checkpoint(net.clone());
                save(&cp).map_err(|source| RunError::Sink { step, source })
            }
            Operation::Progress => {
                (self.progress)(step, self.end);
                Ok(())
            }
            Operation::Check | Operation::Measure(_) | Operation::Phase => Ok(()),
        }
    }
}

/// Relaxes the pose with the basal ring held as well as the anchors, then zeroes velocities
/// and restarts the clock: "both ends held until the basal ring is released at t = 0".
pub(crate) fn relax(net: &Network, sim: &mut Simulation, steps: u64) -> Result<(), BlowUp> {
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
pub(crate) fn topology_stability(springs: &[network::Spring], beads: usize) -> f64 {
    let mut sum = vec![0.0; beads];
    for s in springs {
        sum[s.i as usize] += s.stiffness;
        sum[s.j as usize] += s.stiffness;
    }
    sum.into_iter().fold(0.0, f64::max)
}
