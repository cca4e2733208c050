//! The one generic runner: any [`Model`] through its [`Schedule`], into a [`Sink`].
//!
//! Per step order, at every step s from the start state's to the schedule's end: the
//! operations whose trigger fires at s, in the schedule's order, each at most once (an
//! operation listed with several triggers fires once if any fires; a checkpoint listed after
//! the writers holds a state whose records are already written); a [`Operation::Check`] asks
//! the model ([`Model::check`]) and may end the run; then, unless the run ends at s, the model
//! advances to the next step where an operation fires or the run ends, in one stretch (which
//! lets a model keep its threads busy between operations). A run that ends before the
//! schedule's end (the model's check, or `stop`) first fires the end operations
//! ([`Schedule::end_operations`]) that have not fired at that step.
//!
//! A model's own operations ([`Operation::Check`], [`Operation::Measure`],
//! [`Operation::Phase`]) go to the model, the others to the sink; when the model fails (a
//! blow-up in a stretch or a check), the sink is told ([`Sink::failed`]) before the error is
//! returned.
//!
//! [`Start::Fire`] fires the operations of the start step (a fresh run records its first
//! state; a generic resume rewrites the checkpoint's step, so that its file holds the
//! trajectory from there on); [`Start::After`] begins after it (a resume whose file continues
//! where the checkpointed records ended); a phase change at the start step still happens.

use crate::Model;
use crate::schedule::{Operation, Schedule};

/// What the operations write to: a model's recorder. It is handed the simulation when an
/// operation fires and reads from it what the operation records.
pub trait Sink<M: Model> {
    /// How writing fails.
    type Error;
    /// Operation `op` fired at the simulation's current step ([`Operation::Check`],
    /// [`Operation::Measure`] and [`Operation::Phase`] are the model's and never reach a sink).
    fn fire(
        &mut self,
        op: Operation,
        system: &M::System,
        sim: &mut M::Sim,
    ) -> Result<(), Self::Error>;

    /// The model failed (its error is what the run returns): the sink's last chance to record
    /// what led to it. By default nothing.
    fn failed(&mut self, _system: &M::System, _sim: &mut M::Sim) {}
}

/// How a run ended without an error.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// It reached the schedule's end.
    Completed,
    /// The model's check ended it at this step (e.g. the state settled).
    Finished(u64),
    /// It was asked to stop; the last completed step.
    Stopped(u64),
}

/// Whether the operations of the start step fire.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// They fire (a fresh run; a resume that rewrites the checkpoint's step).
    Fire,
    /// The run begins after the start step (a resume that continues a file).
    After,
}

/// Why a run failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError<E, S> {
    /// The model failed (a blow-up).
    #[error(transparent)]
    Model(E),
    /// A sink failed at `step`.
    #[error("at step {step}: {source}")]
    Sink {
        /// The step.
        step: u64,
        /// The sink's error.
        source: S,
    },
    /// The schedule is not valid.
    #[error("schedule: {0}")]
    Schedule(String),
}

/// Runs `sim` (of `system`) through `schedule` (the model's, [`Model::schedule`], or one made
/// from it) into `sink`, from `start`, until the schedule's end, the model's check ends it, or
/// `stop()` returns true (asked between stretches).
pub fn run<M: Model, K: Sink<M>>(
    system: &M::System,
    sim: &mut M::Sim,
    schedule: &Schedule,
    sink: &mut K,
    stop: &dyn Fn() -> bool,
    start: Start,
) -> Result<Outcome, RunError<M::Error, K::Error>> {
    schedule.check().map_err(RunError::Schedule)?;
    let mut first = true;
    loop {
        let step = M::clock(sim).step;
        let at_end = step >= schedule.steps;
        let mut fired = 0u32;
        let fire = |op: Operation, sim: &mut M::Sim, sink: &mut K, fired: &mut u32| {
            *fired |= op.bit();
            sink.fire(op, system, sim)
                .map_err(|source| RunError::Sink { step, source })
        };
        let skip_writers = first && start == Start::After;
        for (op, trigger) in &schedule.operations {
            if !trigger.fires(step) || fired & op.bit() != 0 {
                continue;
            }
            match op {
                Operation::Phase => {
                    fired |= op.bit();
                    if !at_end {
                        M::phase(system, sim);
                    }
                }
                _ if skip_writers => {}
                Operation::Measure(k) => {
                    fired |= op.bit();
                    M::measure(system, sim, *k);
                }
                Operation::Check => {
                    fired |= op.bit();
                    let over = match M::check(system, sim) {
                        Ok(over) => over,
                        Err(e) => {
                            sink.failed(system, sim);
                            return Err(RunError::Model(e));
                        }
                    };
                    if over {
                        for end in schedule.end_operations() {
                            if fired & end.bit() == 0 {
                                fire(end, sim, sink, &mut fired)?;
                            }
                        }
                        return Ok(Outcome::Finished(step));
                    }
                }
                _ => fire(*op, sim, sink, &mut fired)?,
            }
        }
        first = false;
        if at_end {
            return Ok(Outcome::Completed);
        }
        if stop() {
            for end in schedule.end_operations() {
                if fired & end.bit() == 0 {
                    fire(end, sim, sink, &mut fired)?;
                }
            }
            return Ok(Outcome::Stopped(step));
        }
        let next = schedule.next_stop(step);
        if let Err(e) = M::advance(sim, next - step) {
            sink.failed(system, sim);
            return Err(RunError::Model(e));
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::schedule::Trigger;

    #[test]
    fn triggers_fire_where_they_say() {
        let t = Trigger::Periodic {
            period: 5,
            phase: 2,
        };
        let fired: Vec<u64> = (0..20).filter(|&s| t.fires(s)).collect();
        assert_eq!(fired, [2, 7, 12, 17]);
        // next_after walks exactly the steps it fires at
        let mut s = 0;
        let mut walked = Vec::new();
        while let Some(n) = t.next_after(s).filter(|&n| n < 20) {
            walked.push(n);
            s = n;
        }
        assert_eq!(walked, fired);
        assert_eq!(Trigger::At(7).next_after(3), Some(7));
        assert_eq!(Trigger::At(7).next_after(7), None);
        assert_eq!(Trigger::every(4).next_after(0), Some(4));
        // a window: its own steps only, and next_after walks them
        let w = Trigger::Window {
            period: 3,
            from: 4,
            until: 13,
        };
        let fired: Vec<u64> = (0..20).filter(|&s| w.fires(s)).collect();
        assert_eq!(fired, [6, 9, 12]);
        let (mut s, mut walked) = (0, Vec::new());
        while let Some(n) = w.next_after(s) {
            walked.push(n);
            s = n;
        }
        assert_eq!(walked, fired);
        let from_zero = Trigger::Window {
            period: 5,
            from: 0,
            until: u64::MAX,
        };
        assert!(from_zero.fires(0));
        assert_eq!(from_zero.next_after(0), Some(5));
        assert_eq!(from_zero.next_after(u64::MAX - 1), None);
    }

    /// A counter model that logs what reaches it, for the runner's contract.
    mod counter {
        use crate::run::{Outcome, RunError, Sink, Start, run};
        use crate::schedule::{Operation, Schedule, Trigger};
        use crate::{Clock, Model, SceneStyle, Vec3};

        pub struct Counter;
        pub struct Sim {
            pub step: u64,
            pub log: Vec<String>,
            pub fail_at: Option<u64>,
            pub over_at: Option<u64>,
        }

        impl Model for Counter {
            const KIND: &'static str = "counter";
            type System = Schedule;
            type State = u64;
            type Sim = Sim;
            type Error = String;
            fn initial_state(_: &Schedule) -> u64 {
                0
            }
            fn assemble(_: &Schedule, step: u64) -> Sim {
                Sim {
                    step,
                    log: Vec::new(),
                    fail_at: None,
                    over_at: None,
                }
            }
            fn advance(sim: &mut Sim, steps: u64) -> Result<(), String> {
                for _ in 0..steps {
                    sim.step += 1;
                    if sim.fail_at == Some(sim.step) {
                        return Err(format!("blew up at {}", sim.step));
                    }
                }
                Ok(())
            }
            fn check(_: &Schedule, sim: &mut Sim) -> Result<bool, String> {
                sim.log.push(format!("{} check", sim.step));
                Ok(sim.over_at.is_some_and(|s| sim.step >= s))
            }
            fn measure(_: &Schedule, sim: &mut Sim, k: u8) {
                sim.log.push(format!("{} measure {k}", sim.step));
            }
            fn phase(_: &Schedule, sim: &mut Sim) {
                sim.log.push(format!("{} phase", sim.step));
            }
            fn state(sim: &Sim) -> u64 {
                sim.step
            }
            fn clock(sim: &Sim) -> Clock {
                Clock {
                    step: sim.step,
                    time: sim.step as f64,
                }
            }
            fn schedule(s: &Schedule) -> Schedule {
                s.clone()
            }
            fn observable_names(_: &Schedule) -> Vec<String> {
                Vec::new()
            }
            fn observe(_: &Schedule, _: &mut Sim, out: &mut Vec<f64>) {
                out.clear();
            }
            fn positions(_: &Sim) -> &[Vec3] {
                &[]
            }
            fn scene_style(_: &Schedule) -> SceneStyle {
                SceneStyle::default()
            }
        }

        /// Logs every operation that reaches it.
        pub struct Log;
        impl Sink<Counter> for Log {
            type Error = String;
            fn fire(&mut self, op: Operation, _: &Schedule, sim: &mut Sim) -> Result<(), String> {
                sim.log.push(format!("{} {op:?}", sim.step));
                Ok(())
            }
            fn failed(&mut self, _: &Schedule, sim: &mut Sim) {
                sim.log.push(format!("{} failed", sim.step));
            }
        }

        pub fn schedule() -> Schedule {
            Schedule {
                steps: 10,
                operations: vec![
                    (Operation::State, Trigger::At(0)),
                    (
                        Operation::Check,
                        Trigger::Window {
                            period: 4,
                            from: 1,
                            until: u64::MAX,
                        },
                    ),
                    (
                        Operation::Measure(3),
                        Trigger::Window {
                            period: 2,
                            from: 5,
                            until: u64::MAX,
                        },
                    ),
                    (Operation::Observe, Trigger::every(4)),
                    (Operation::State, Trigger::every(5)),
                    (Operation::State, Trigger::At(10)),
                    (Operation::Phase, Trigger::At(4)),
                    (Operation::Phase, Trigger::At(10)),
                ],
            }
        }

        /// Runs the counter from `start_at`; `stop` says yes from the stop point whose step
        /// is `stop_at` on (the points of [`schedule`] are steps 0, 4, 5, 6, 8, and `stop` is
        /// asked once after each point's operations, so calls count the steps).
        pub fn go(
            start_at: u64,
            start: Start,
            stop_at: Option<u64>,
            tweak: impl FnOnce(&mut Sim),
        ) -> (Result<Outcome, RunError<String, String>>, Vec<String>) {
            let s = schedule();
            let mut sim = Counter::assemble(&s, start_at);
            tweak(&mut sim);
            let points = [0u64, 4, 5, 6, 8];
            let first = points.iter().position(|&p| p >= start_at).unwrap_or(0);
            let calls = std::cell::Cell::new(first);
            let stop = || {
                let k = calls.get();
                calls.set(k + 1);
                stop_at.is_some_and(|at| points.get(k).is_some_and(|&p| p >= at))
            };
            let result = run::<Counter, _>(&s, &mut sim, &s, &mut Log, &stop, start);
            (result, sim.log)
        }
    }

    #[test]
    fn the_runner_fires_each_operation_once_in_order_and_ends_with_the_end_operations() {
        use crate::run::{Outcome, Start};
        let (r, log) = counter::go(0, Start::Fire, None, |_| {});
        assert_eq!(r, Ok(Outcome::Completed));
        assert_eq!(
            log,
            [
                "0 State",
                "0 Observe",
                "4 check",
                "4 Observe",
                "4 phase",
                "5 State",
                "6 measure 3",
                "8 check",
                "8 measure 3",
                "8 Observe",
                "10 measure 3",
                "10 State",
            ]
            .map(String::from),
            "the step 10 phase is at the end: not run"
        );
    }

    #[test]
    fn a_resumed_run_skips_its_first_writers_but_not_its_phase() {
        use crate::run::{Outcome, Start};
        let (r, log) = counter::go(4, Start::After, None, |_| {});
        assert_eq!(r, Ok(Outcome::Completed));
        assert_eq!(log[0], "4 phase");
        assert_eq!(log[1], "5 State");
    }

    #[test]
    fn a_check_or_a_stop_ends_with_the_end_operations_and_a_failure_tells_the_sink() {
        use crate::run::{Outcome, RunError, Start};
        let (r, log) = counter::go(0, Start::Fire, None, |s| s.over_at = Some(8));
        assert_eq!(r, Ok(Outcome::Finished(8)));
        assert_eq!(log.last().map(String::as_str), Some("8 State"));
        assert!(!log.iter().any(|l| l == "8 Observe"), "{log:?}");
        let (r, log) = counter::go(0, Start::Fire, Some(5), |_| {});
        assert_eq!(r, Ok(Outcome::Stopped(5)));
        assert_eq!(log.last().map(String::as_str), Some("5 State"));
        assert_eq!(log.iter().filter(|l| l.starts_with("5 State")).count(), 1);
        let (r, log) = counter::go(0, Start::Fire, None, |s| s.fail_at = Some(7));
        assert_eq!(r, Err(RunError::Model("blew up at 7".into())));
        assert_eq!(log.last().map(String::as_str), Some("7 failed"));
    }
}
