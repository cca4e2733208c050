//! Runs a built model: the glue between a built system, the engine and the writers. Each model
//! is an instance of [`model::Model`] driven by the one generic runner ([`model::run::run`])
//! in its own crate (`hydra::run`, `micelle::run`). What is common to every model is here:
//! the [`RunOptions`] of a run, its [`RunError`], and the way through the generic runner with a
//! stop flag ([`through_runner`]).
//!
//! Architecture invariant: no model, no file formats here (the sink owns them), no spec
//! parsing.

use integrate::BlowUp;
use model::run::{Outcome, Start};

/// Options of one run of any model; `C` is the model's checkpoint (e.g.
/// `hydra::trajectory::Checkpoint`).
pub struct RunOptions<C> {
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
pub type CheckpointFn<C> =
    dyn Fn(&C) -> Result<(), Box<dyn std::error::Error + Send + Sync>> + Send + Sync;

/// How a run ended.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The state blew up.
    #[error(transparent)]
    BlowUp(#[from] BlowUp),
    /// The run was asked to stop (SIGINT/SIGTERM); everything up to `step` was handed to the sink.
    #[error("interrupted at step {step} (t = {time:.4} {unit})")]
    Interrupted {
        /// The last completed step.
        step: u64,
        /// Its time.
        time: f64,
        /// The model's time unit (e.g. `su`, `τ`).
        unit: &'static str,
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

/// `sim` of model `M` through the generic runner on `schedule` into `writers`, stopping when the
/// options' stop flag is set; its errors in this crate's terms.
pub fn through_runner<M, K, C>(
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
