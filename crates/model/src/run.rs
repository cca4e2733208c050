//! The one generic runner: any [`Model`] through its [`Schedule`], into a [`Sink`].
//!
//! Per step order, at every step s from the start state's to the schedule's end: the
//! operations whose trigger fires at s, in the schedule's order (so a checkpoint listed after
//! the writers holds a state whose records are already written); then the model advances to
//! the next step where an operation fires or the run ends, in one stretch (which lets a model
//! keep its threads busy between operations). A run that starts from a checkpoint at step s
//! fires the operations of s again, so its file holds the trajectory from s on, as the
//! uninterrupted run's does.

use crate::schedule::{Operation, Schedule};
use crate::{Blowup, Clock, Model, Vec3};

/// Where a run's records go.
pub trait Sink<M: Model> {
    /// The observables at `clock`, in [`Model::observable_names`]'s order.
    fn observables(&mut self, clock: Clock, values: &[f64]) -> Result<(), String>;
    /// A scene frame at `clock`.
    fn scene(&mut self, clock: Clock, x: &[Vec3]) -> Result<(), String>;
    /// A checkpoint of `system` at `state`.
    fn checkpoint(&mut self, system: &M::System, state: &M::State) -> Result<(), String>;
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// It reached the schedule's end.
    Completed,
    /// `stop` asked it to end (at this step, after the step's operations).
    Stopped(u64),
}

/// Why a run failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The model's state stopped being finite.
    #[error(transparent)]
    Blowup(#[from] Blowup),
    /// A sink could not write.
    #[error("at step {step}: {message}")]
    Sink {
        /// The step whose records failed.
        step: u64,
        /// The sink's error.
        message: String,
    },
    /// The schedule is not valid.
    #[error("schedule: {0}")]
    Schedule(String),
}

/// Runs `sim` (of `system`) to the end of the system's schedule, firing its operations into
/// `sink`; `stop` is asked after each step's operations whether to end early.
pub fn run<M: Model>(
    system: &M::System,
    sim: &mut M::Sim,
    sink: &mut dyn Sink<M>,
    stop: &dyn Fn() -> bool,
) -> Result<Outcome, RunError> {
    let schedule: &Schedule = M::schedule(system);
    schedule.check().map_err(RunError::Schedule)?;
    let mut values = Vec::new();
    loop {
        let clock = M::clock(M::state(sim));
        let sink_err = |message: String| RunError::Sink {
            step: clock.step,
            message,
        };
        for (op, trigger) in &schedule.operations {
            if !trigger.fires(clock.step) {
                continue;
            }
            match op {
                Operation::Observe => {
                    M::observe(system, sim, &mut values);
                    sink.observables(clock, &values).map_err(sink_err)?;
                }
                Operation::Scene => sink.scene(clock, M::positions(sim)).map_err(sink_err)?,
                Operation::Checkpoint => {
                    sink.checkpoint(system, M::state(sim)).map_err(sink_err)?
                }
            }
        }
        if clock.step >= schedule.steps {
            return Ok(Outcome::Completed);
        }
        if stop() {
            return Ok(Outcome::Stopped(clock.step));
        }
        let next = schedule.next_stop(clock.step);
        M::advance(sim, next - clock.step)?;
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
    }
}
