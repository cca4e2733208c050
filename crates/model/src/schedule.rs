//! Operations and their triggers: when a run writes observables, scene frames and
//! checkpoints, and where it ends. Plain data, carried by a built system.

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

    /// Checks the schedule; an error names the field and what is allowed.
    pub fn check(&self) -> Result<(), String> {
        for (k, (op, t)) in self.operations.iter().enumerate() {
            if let Trigger::Periodic { period: 0, .. } = t {
                return Err(format!(
                    "operations[{k}] ({op:?}): period 0; a period is a whole number of steps ≥ 1"
                ));
            }
        }
        Ok(())
    }
}
