//! `somersault run`: spec or network → MCAP trajectory, with a printed summary. Every output
//! (trajectory, CSV, checkpoint) is checked and created before the first step; the CSV is
//! streamed like the trajectory and ends with the run's status.

use crate::outputs::{self, Output};
use crate::staged::{self, Staged};
use crate::{source, summary};
use record::writer::{Recorder, RunStatus};
use std::path::Path;
use trajectory::{MemorySink, Observables, Sink, StateFrame};

/// The recorder (if any), the CSV (if any) plus an in-memory copy of the observables for the
/// summary.
struct Tee {
    recorder: Option<Recorder>,
    csv: Option<Staged>,
    memory: MemorySink,
}

impl Sink for Tee {
    type Error = record::RecordError;
    fn state(&mut self, frame: &StateFrame) -> Result<(), Self::Error> {
        self.recorder.as_mut().map_or(Ok(()), |r| r.state(frame))
    }
    fn observables(&mut self, sample: &Observables) -> Result<(), Self::Error> {
        let _ = self.memory.observables(sample);
        if let Some(csv) = &mut self.csv {
            csv.write(&analyze::csv::observables_row(sample))
                .map_err(|source| record::RecordError::Io {
                    path: csv.partial().display().to_string(),
                    source,
                })?;
        }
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
    /// A spec or network file, with overrides, and whether its step is checked by trial.
    Input(&'a Path, &'a [String], source::Trial),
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
    /// Replace existing outputs and discard leftover `.part` files.
    pub force: bool,
}

/// Checks every output against the input and each other, then creates them (checkpoint probe,
/// CSV, trajectory) so that a path that cannot be written fails before the first step.
fn open_outputs(
    input: &Path,
    args: &RunArgs,
    header: impl FnOnce() -> record::writer::RunHeader,
) -> Result<(Option<Recorder>, Option<Staged>), String> {
    let checkpoint = match (args.checkpoint_every, args.out) {
        (Some(_), Some(out)) => Some(out.with_extension("ckpt")),
        (Some(_), None) => {
            return Err(
                "--checkpoint-every needs --out (the checkpoint is written next to it)".into(),
            );
        }
        _ => None,
    };
    let mut planned = Vec::new();
    planned.extend(args.out.map(|p| Output::staged(p, "--out")));
    planned.extend(args.csv.map(|p| Output::staged(p, "--csv")));
    planned.extend(
        checkpoint
            .as_deref()
            .map(|p| Output::staged(p, "the checkpoint OUT.ckpt")),
    );
    outputs::check(&[input], &planned, args.force)?;
    if let Some(path) = &checkpoint {
        staged::probe(path)?;
    }
    let mut csv = args.csv.map(Staged::create).transpose()?;
    if let Some(c) = &mut csv
        && let Err(e) = c.write(analyze::csv::OBSERVABLES_HEADER)
    {
        let shown = c.partial().display().to_string();
        if let Some(c) = csv {
            c.discard();
        }
        return Err(format!("{shown}: {e}"));
    }
    let recorder = match args.out {
        Some(path) => match Recorder::create(path, &header()) {
            Ok(r) => Some(r),
            Err(e) => {
                if let Some(c) = csv {
                    c.discard();
                }
                return Err(e.to_string());
            }
        },
        None => None,
    };
    Ok((recorder, csv))
}

/// Runs (or resumes) and records.
pub fn run(source: Source, args: &RunArgs) -> Result<(), String> {
    let input = match source {
        Source::Input(input, _, _) | Source::Checkpoint(input) => input,
    };
    // SIGINT and SIGTERM stop the run at the next check; the file is then finished cleanly.
    // Installed first, so that no signal between creating the outputs and the first step
    // leaves them unfinished.
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, stop.clone())
            .map_err(|e| format!("cannot install the signal handler: {e}"))?;
    }
    let (net, spec_text, checkpoint) = match source {
        Source::Input(input, sets, trial) => {
            let (net, text) = source::network_from(input, sets, trial)?;
            (net, text, None)
        }
        Source::Checkpoint(path) => {
            let cp = record::checkpoint::read(path).map_err(|e| e.to_string())?;
            (cp.network.clone(), None, Some(cp))
        }
    };
    let (steps, quiet) = (args.steps, args.quiet);
    crate::limits::start_hydra(&net, steps, quiet)?;
    let (recorder, csv) = open_outputs(input, args, || {
        record::hydra::header(&net, spec_text.as_deref())
    })?;
    let mut tee = Tee {
        recorder,
        csv,
        memory: MemorySink::default(),
    };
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
        Err(e @ runner::RunError::Sink { step, .. }) => RunStatus {
            outcome: "failed".into(),
            steps: *step,
            message: e.to_string(),
        },
    };
    // Both files are finished whatever happened, each with the status; an error finishing one
    // never hides the run's own error (a failed write's OS cause is in that one).
    let written = tee.recorder.take().map(|r| r.finish(&status));
    let csv_written = tee.csv.take().map(|mut c| {
        let line = format!(
            "# status: {} after {} steps{}\n",
            status.outcome,
            status.steps,
            if status.message.is_empty() {
                String::new()
            } else {
                format!(": {}", status.message.replace('\n', " "))
            }
        );
        match c.write(&line) {
            Ok(()) => c.finish(),
            Err(e) => Err(format!(
                "{}: {e} (what was written before is kept there)",
                c.partial().display()
            )),
        }
    });
    let mut problems = Vec::new();
    let mut kept = Vec::new();
    match &written {
        Some(Ok(p)) => kept.push(format!("trajectory up to this point: {}", p.display())),
        Some(Err(e)) => problems.push(format!(
            "{e} (the unfinished trajectory is kept as {})",
            args.out
                .map(|p| Recorder::partial_path(p).display().to_string())
                .unwrap_or_default()
        )),
        None => {}
    }
    match &csv_written {
        Some(Ok(p)) => kept.push(format!("CSV up to this point: {}", p.display())),
        Some(Err(e)) => problems.push(e.clone()),
        None => {}
    }
    let outcome = match outcome {
        Ok(o) if problems.is_empty() => o,
        Ok(_) => return Err(problems.join("; ")),
        Err(e) => {
            let mut message = e.to_string();
            if !kept.is_empty() {
                message += &format!(" ({})", kept.join(", "));
            }
            for p in problems {
                message += &format!("; also: {p}");
            }
            return Err(message);
        }
    };
    summary::print(
        &net,
        &tee.memory.observables,
        &outcome.state.x,
        elapsed,
        outcome.steps,
    );
    if let Some(Ok(p)) = written {
        println!("trajectory: {}", p.display());
    }
    Ok(())
}
