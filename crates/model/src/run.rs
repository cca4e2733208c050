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
}
