//! `somersault run`: spec or network → MCAP trajectory, with a printed summary.

use crate::{source, summary};
use record::writer::{Recorder, RunStatus};
use std::path::Path;
use trajectory::{MemorySink, Observables, Sink, StateFrame};

/// The recorder (if any) plus an in-memory copy of the observables for the summary.
struct Tee {
    recorder: Option<Recorder>,
    memory: MemorySink,
}

impl Sink for Tee {
    type Error = record::RecordError;
    fn state(&mut self, frame: &StateFrame) -> Result<(), Self::Error> {
        self.recorder.as_mut().map_or(Ok(()), |r| r.state(frame))
    }
    fn observables(&mut self, sample: &Observables) -> Result<(), Self::Error> {
        let _ = self.memory.observables(sample);
        self.recorder
            .as_mut()
            .map_or(Ok(()), |r| r.observables(sample))
    }
    fn scene(&mut self, time: f64, x: &[[f64; 3]]) -> Result<(), Self::Error> {
        self.recorder.as_mut().map_or(Ok(()), |r| r.scene(time, x))
    }
}

/// What to run.
pub enum Source<'a> {
    /// A spec or network file, with overrides.
    Input(&'a Path, &'a [String]),
    /// A checkpoint to continue.
    Checkpoint(&'a Path),
}

/// Options shared by `run` and `resume`.
pub struct RunArgs<'a> {
    pub out: Option<&'a Path>,
    pub steps: Option<u64>,
    pub csv: Option<&'a Path>,
    pub checkpoint_every: Option<u64>,
    pub quiet: bool,
}

/// Runs (or resumes) and records.
pub fn run(source: Source, args: &RunArgs) -> Result<(), String> {
    let (net, spec_text, checkpoint) = match source {
        Source::Input(input, sets) => {
            let (net, text) = source::network_from(input, sets)?;
            (net, text, None)
        }
        Source::Checkpoint(path) => {
            let cp = record::checkpoint::read(path).map_err(|e| e.to_string())?;
            (cp.network.clone(), None, Some(cp))
        }
    };
    let (steps, quiet) = (args.steps, args.quiet);
    crate::limits::start_hydra(&net, steps, quiet)?;
    let recorder = match args.out {
        Some(path) => Some(
            Recorder::create(path, &record::hydra::header(&net, spec_text.as_deref()))
                .map_err(|e| e.to_string())?,
        ),
        None => None,
    };
    let mut tee = Tee {
        recorder,
        memory: MemorySink::default(),
    };
    // SIGINT and SIGTERM stop the run at the next check; the file is then finished cleanly.
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, stop.clone())
            .map_err(|e| format!("cannot install the signal handler: {e}"))?;
    }
    let checkpoint_fn: Option<(u64, std::sync::Arc<runner::CheckpointFn>)> =
        match (args.checkpoint_every, args.out) {
            (Some(every), Some(out)) => {
                let path = out.with_extension("ckpt");
                let save: std::sync::Arc<runner::CheckpointFn> =
                    std::sync::Arc::new(move |cp: &runner::Checkpoint| {
                        record::checkpoint::write(cp, &path).map_err(|e| Box::new(e) as _)
                    });
                Some((every, save))
            }
            (Some(_), None) => {
                return Err(
                    "--checkpoint-every needs --out (the checkpoint is written next to it)".into(),
                );
            }
            _ => None,
        };
    let options = runner::RunOptions {
        steps,
        stop: Some(stop),
        checkpoint: checkpoint_fn,
    };
    let started = std::time::Instant::now();
    let mut progress = |k: u64, total: u64| {
        if !quiet && k.is_multiple_of((total / 10).max(1)) {
            eprintln!("  step {k}/{total}");
        }
    };
    let outcome = match &checkpoint {
        Some(cp) => runner::resume(cp, &mut tee, &options, &mut progress),
        None => runner::run(&net, &mut tee, &options, &mut progress),
    };
    let elapsed = started.elapsed().as_secs_f64();
    let status = match &outcome {
        Ok(o) => RunStatus {
            outcome: "completed".into(),
            steps: o.steps,
            message: o
                .settled_at
                .map(|k| {
                    format!("settled (every bead slower than the spec's settle_speed) at step {k}")
                })
                .unwrap_or_default(),
        },
        Err(runner::RunError::BlowUp(b)) => RunStatus {
            outcome: "blow-up".into(),
            steps: b.step,
            message: b.to_string(),
        },
        Err(e @ runner::RunError::Interrupted { step, .. }) => RunStatus {
            outcome: "interrupted".into(),
            steps: *step,
            message: e.to_string(),
        },
        Err(e) => RunStatus {
            outcome: "failed".into(),
            steps: 0,
            message: e.to_string(),
        },
    };
    let written = match tee.recorder.take() {
        Some(r) => Some(r.finish(&status).map_err(|e| e.to_string())?),
        None => None,
    };
    let outcome = outcome.map_err(|e| match &written {
        Some(p) => format!("{e} (trajectory up to this point: {})", p.display()),
        None => e.to_string(),
    })?;
    summary::print(
        &net,
        &tee.memory.observables,
        &outcome.state.x,
        elapsed,
        outcome.steps,
    );
    if let Some(path) = args.csv {
        summary::write_csv(path, &tee.memory.observables)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if let Some(p) = written {
        println!("trajectory: {}", p.display());
    }
    Ok(())
}
