//! Runs a [`network::Network`]: the glue between the built model, the engine and the writers.
//!
//! [`assemble`] turns the network into an [`integrate::Simulation`] (springs, effective
//! gravity, floor; damped Verlet with the network's drag and anchors). [`run`] then steps it,
//! and on its triggers (every `state_every`, `observables_every`, `scene_every` steps, and at
//! step 0 and the last step) hands frames to a [`trajectory::Sink`]. [`resume`] continues from
//! a [`Checkpoint`] so that the trajectory is bit-identical to an uninterrupted one.
//!
//! Architecture invariant: no file formats here (the sink owns them), no spec parsing.

pub mod micelle;
pub mod observe;
pub mod stretch;
pub mod trial;

use integrate::dissipation::{AxialDrag, Dashpot, Dissipation};
use integrate::floor::WcaFloor;
use integrate::force::{Force, ForceSet};
use integrate::gravity::ConstantForce;
use integrate::springs::HarmonicSprings;
use integrate::verlet::DampedVerlet;
use integrate::{BlowUp, Simulation, State};
use network::{Network, Region};
use observe::Observer;
pub use trajectory::Checkpoint;
use trajectory::{Sink, StateFrame};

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

/// Options of one run.
#[derive(Clone, Default)]
pub struct RunOptions {
    /// Run this many steps instead of the network's plan.
    pub steps: Option<u64>,
    /// Set from outside (e.g. a signal handler) to stop the run at the next check.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Every this many steps, hand a [`Checkpoint`] to the function (which writes it).
    pub checkpoint: Option<(u64, std::sync::Arc<CheckpointFn>)>,
}

/// Receives checkpoints (the caller owns the file format and the writing).
pub type CheckpointFn =
    dyn Fn(&Checkpoint) -> Result<(), Box<dyn std::error::Error + Send + Sync>> + Send + Sync;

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
pub fn run<S: Sink>(
    net: &Network,
    sink: &mut S,
    options: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<RunOutcome, RunError> {
    let mut sim = assemble(net, Vec::new());
    if net.plan.relax_steps > 0 {
        relax(net, &mut sim, net.plan.relax_steps)?;
    }
    drive(net, sim, None, sink, options, progress)
}

/// Continues a run from a checkpoint: the states, observables and scene frames it hands to
/// `sink` are bit for bit those the uninterrupted run produces from that step on.
pub fn resume<S: Sink>(
    checkpoint: &Checkpoint,
    sink: &mut S,
    options: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<RunOutcome, RunError> {
    let net = &checkpoint.network;
    let state = State {
        x: checkpoint.x.clone(),
        v: checkpoint.v.clone(),
        step: checkpoint.step,
        time: checkpoint.time,
    };
    let mut sim = assemble(net, Vec::new());
    sim.state = state;
    sim.integrator
        .prime_with_previous(&sim.state, &mut sim.forces, &checkpoint.f_prev);
    drive(
        net,
        sim,
        Some(checkpoint.slow_since),
        sink,
        options,
        progress,
    )
}

/// The stepping loop shared by [`run`] and [`resume`].
fn drive<S: Sink>(
    net: &Network,
    mut sim: Simulation,
    slow_since: Option<Option<u64>>,
    sink: &mut S,
    options: &RunOptions,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<RunOutcome, RunError> {
    let observer = Observer::new(net);
    let total = options.steps.unwrap_or(net.plan.steps);
    let plan = &net.plan;
    let sink_err = |step: u64| {
        move |e: S::Error| RunError::Sink {
            step,
            source: Box::new(e),
        }
    };
    let report_every = (total / 100).max(1);
    let check_every = 100;
    let emit = |sim: &Simulation, sink: &mut S, force_all: bool| -> Result<(), RunError> {
        let step = sim.state.step;
        let (state_every, observables_every, scene_every) = plan.cadence(step);
        if force_all || step.is_multiple_of(observables_every) {
            let sample = observer.sample(sim, &net.units);
            // a finite state whose energies or forces overflow f64 is a blow-up too: nothing
            // measured from it means anything, and the recording stays readable
            if let Some((name, value)) = sample.first_non_finite() {
                return Err(RunError::BlowUp(BlowUp {
                    step,
                    time: sim.state.time,
                    bead: None,
                    cause: format!(
                        "the observable {name} is {value} (not a finite number) while every position and velocity is finite: energies or forces overflow f64, so the stiffnesses or units are far outside any physical range"
                    ),
                }));
            }
            sink.observables(&sample).map_err(sink_err(step))?;
        }
        if force_all || step.is_multiple_of(scene_every) {
            sink.scene(sim.state.time, &sim.state.x)
                .map_err(sink_err(step))?;
        }
        if force_all || step.is_multiple_of(state_every) {
            let frame = StateFrame {
                step,
                time: sim.state.time,
                x: sim.state.x.clone(),
                v: sim.state.v.clone(),
            };
            sink.state(&frame).map_err(sink_err(step))?;
        }
        Ok(())
    };
    // a fresh run records its first state; a resumed one starts after the checkpoint's state
    let resumed = slow_since.is_some();
    if !resumed {
        emit(&sim, sink, true)?;
    }
    let settle2 = plan.settle_speed * plan.settle_speed;
    let mut slow_since: Option<u64> = slow_since.flatten();
    while sim.state.step < total {
        // every step up to the next one at which anything below fires, in one stretch (the
        // integrator fuses the steps of a stretch; the states are the same bits)
        let at = sim.state.step;
        let (state_every, observables_every, scene_every) = plan.cadence(at);
        let checkpoint_every = options.checkpoint.as_ref().map_or(0, |(every, _)| *every);
        let mut next = total;
        for every in [
            check_every,
            report_every,
            state_every,
            observables_every,
            scene_every,
            checkpoint_every,
        ] {
            if let Some(whole) = at.checked_div(every) {
                next = next.min((whole + 1) * every);
            }
        }
        if at < plan.early_until_step {
            next = next.min(plan.early_until_step);
        }
        sim.advance_to(next)?;
        let k = sim.state.step;
        if k.is_multiple_of(check_every) {
            sim.check_bounds()?;
            if plan.settle_speed > 0.0 {
                let fastest = sim
                    .state
                    .v
                    .iter()
                    .map(|v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                    .fold(0.0, f64::max);
                if fastest < settle2 {
                    let since = *slow_since.get_or_insert(k);
                    if k - since >= plan.settle_steps && k < total {
                        emit(&sim, sink, true)?;
                        return Ok(RunOutcome {
                            state: sim.state.clone(),
                            steps: k,
                            settled_at: Some(k),
                        });
                    }
                } else {
                    slow_since = None;
                }
            }
            if options
                .stop
                .as_ref()
                .is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
            {
                // hand the last state over so the file ends with it, then stop
                emit(&sim, sink, true)?;
                return Err(RunError::Interrupted {
                    step: sim.state.step,
                    time: sim.state.time,
                });
            }
        }
        emit(&sim, sink, k == total)?;
        // a run stopped before the plan's end (`RunOptions::steps`) also leaves a checkpoint at
        // its last step, so that `resume` can continue it
        let cut_short = k == total && total < plan.steps;
        if let Some((every, save)) = options.checkpoint.as_ref()
            && *every > 0
            && ((k.is_multiple_of(*every) && k < total) || cut_short)
        {
            let cp = Checkpoint {
                network: net.clone(),
                step: k,
                time: sim.state.time,
                x: sim.state.x.clone(),
                v: sim.state.v.clone(),
                f_prev: sim.integrator.previous_forces().to_vec(),
                slow_since,
            };
            save(&cp).map_err(|source| RunError::Sink { step: k, source })?;
        }
        if k.is_multiple_of(report_every) {
            progress(k, total);
        }
    }
    Ok(RunOutcome {
        state: sim.state.clone(),
        steps: sim.state.step,
        settled_at: None,
    })
}

/// Relaxes the pose with the basal ring held as well as the anchors, then zeroes velocities
/// and restarts the clock: "both ends held until the basal ring is released at t = 0".
fn relax(net: &Network, sim: &mut Simulation, steps: u64) -> Result<(), BlowUp> {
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
