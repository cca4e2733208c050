//! Operations and their triggers: when a run writes observables, scene frames, states and
//! checkpoints, when the model checks itself, and where the run ends. Plain data, carried by a
//! built system (or made from it by the model).
//!
//! The operations whose trigger includes `At(steps)` (the end of the schedule) are the run's
//! *end operations*: a run that ends earlier — the model's check says it is over, or it is
//! asked to stop — fires them at the step where it ends, so its file ends with that state.

use serde::{Deserialize, Serialize};

/// What an operation does when its trigger fires.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Operation {
    /// Write the model's observables.
    Observe,
    /// Write a frame of the 3-D scene.
    Scene,
    /// Write a checkpoint (system and state) that `resume` continues from.
    Checkpoint,
    /// Write the full state (positions, velocities) as a trajectory frame.
    State,
    /// Let the model check its state ([`crate::Model::check`]): a blow-up, or the run is over.
    Check,
    /// Report progress (no record).
    Progress,
    /// Let the model take its measurement number k ([`crate::Model::measure`]): an analyzer
    /// that accumulates into the state (e.g. a profile averaged until the next observables).
    Measure(u8),
    /// Let the model change its configuration at this step ([`crate::Model::phase`], e.g. the
    /// end of a warm-up, the start of shear). It fires at a resumed run's first step too (it
    /// configures the state; it writes nothing), and never at the schedule's end (nothing is
    /// run in the new configuration).
    Phase,
}

impl Operation {
    /// Whether it goes to the sink (a writer, or progress), not to the model.
    pub fn is_writer(self) -> bool {
        !matches!(self, Self::Check | Self::Measure(_) | Self::Phase)
    }

    /// A bit of its own, for the runner's "fired at this step" set.
    pub(crate) fn bit(self) -> u32 {
        match self {
            Self::Observe => 1,
            Self::Scene => 1 << 1,
            Self::Checkpoint => 1 << 2,
            Self::State => 1 << 3,
            Self::Check => 1 << 4,
            Self::Progress => 1 << 5,
            Self::Phase => 1 << 6,
            Self::Measure(k) => 1 << (8 + u32::from(k).min(23)),
        }
    }
}

/// When an operation fires.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Trigger {
    /// At every step s with s mod `period` = `phase` (`period` ≥ 1).
    Periodic {
        /// Steps between firings.
        period: u64,
        /// Offset of the first firing.
        phase: u64,
    },
    /// Once, at this step.
    At(u64),
    /// At every step s with `from` ≤ s < `until` and s mod `period` = 0 (`period` ≥ 1): a
    /// cadence that holds for one phase of a run.
    Window {
        /// Steps between firings.
        period: u64,
        /// First step of the window.
        from: u64,
        /// First step after it.
        until: u64,
    },
}

impl Trigger {
    /// Every `period` steps from step 0.
    pub fn every(period: u64) -> Self {
        Self::Periodic { period, phase: 0 }
    }

    /// Whether it fires at `step`.
    pub fn fires(&self, step: u64) -> bool {
        match *self {
            Self::Periodic { period, phase } => step % period.max(1) == phase % period.max(1),
            Self::At(s) => s == step,
            Self::Window {
                period,
                from,
                until,
            } => (from..until).contains(&step) && step.is_multiple_of(period.max(1)),
        }
    }

    /// The first step > `step` at which it fires, if any.
    pub fn next_after(&self, step: u64) -> Option<u64> {
        match *self {
            Self::Periodic { period, phase } => {
                let (p, ph) = (period.max(1), phase % period.max(1));
                let next = step - step % p + ph;
                Some(if next > step { next } else { next + p })
            }
            Self::At(s) => (s > step).then_some(s),
            Self::Window {
                period,
                from,
                until,
            } => {
                let p = period.max(1);
                let at = step.max(from.saturating_sub(1));
                let next = (at / p).checked_add(1)?.checked_mul(p)?;
                (next < until).then_some(next)
            }
        }
    }
}

/// A run's plan: its length and its operations, fired in the listed order at each step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    /// The step the run ends at.
    pub steps: u64,
    /// The operations and their triggers.
    pub operations: Vec<(Operation, Trigger)>,
}

impl Schedule {
    /// The first step > `step` where an operation fires or the run ends.
    pub fn next_stop(&self, step: u64) -> u64 {
        self.operations
            .iter()
            .filter_map(|(_, t)| t.next_after(step))
            .fold(self.steps, u64::min)
    }

    /// The end operations (see the module doc), in order: the writers (and progress) with a
    /// trigger at the schedule's end; a check, measurement or phase change there is not one.
    pub fn end_operations(&self) -> impl Iterator<Item = Operation> + '_ {
        self.operations
            .iter()
            .filter(|(op, t)| *t == Trigger::At(self.steps) && op.is_writer())
            .map(|(op, _)| *op)
    }

    /// Checks the schedule; an error names the field and what is allowed.
    pub fn check(&self) -> Result<(), String> {
        for (k, (op, t)) in self.operations.iter().enumerate() {
            if let Operation::Measure(m) = op
                && *m > 23
            {
                return Err(format!(
                    "operations[{k}] (Measure({m})): allowed are measurements 0 to 23"
                ));
            }
            if let Trigger::Periodic { period: 0, .. } | Trigger::Window { period: 0, .. } = t {
                return Err(format!(
                    "operations[{k}] ({op:?}): period 0; a period is a whole number of steps ≥ 1"
                ));
            }
        }
        Ok(())
    }
}
