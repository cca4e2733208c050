//! `somersault micelle run | resume | analyze`: the wormlike-micelle model of chapter 5.

use crate::outputs::{self, Output};
use crate::staged::{self, Staged};
use record::micelle::MicelleRecorder;
use spec::micelle::MicelleSpec;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use trajectory::micelle::{MicelleFrame, MicelleObservables, MicelleSink};

/// What `micelle run` and `micelle resume` write.
pub struct MicelleArgs<'a> {
    pub out: &'a Path,
    pub steps: Option<u64>,
    pub checkpoint_every: Option<u64>,
    pub threads: Option<usize>,
    pub quiet: bool,
    /// Replace existing outputs and discard leftover `.part` files.
    pub force: bool,
}

/// The recorder plus the last observables, for the summary.
struct Tee {
    recorder: MicelleRecorder,
    last: Option<MicelleObservables>,
}

impl MicelleSink for Tee {
    type Error = record::RecordError;
    fn state(&mut self, frame: &MicelleFrame) -> Result<(), Self::Error> {
        self.recorder.state(frame)
    }
    fn observables(&mut self, sample: &MicelleObservables) -> Result<(), Self::Error> {
        self.last = Some(sample.clone());
        self.recorder.observables(sample)
    }
    fn scene(&mut self, time: f64, x: &[[f64; 3]], zone: &[u8]) -> Result<(), Self::Error> {
        self.recorder.scene(time, x, zone)
    }
}

/// Runs a micelle spec, or resumes a micelle checkpoint, and records it.
pub fn run(
    spec_path: Option<(&Path, &[String])>,
    checkpoint: Option<&Path>,
    args: &MicelleArgs,
) -> Result<(), String> {
    crate::limits::check_threads(args.threads)?;
    if let Some(n) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| format!("--threads {n}: {e}"))?;
    }
    let (spec, sys, cp) = match (spec_path, checkpoint) {
        (Some((path, sets)), _) => {
            let spec = MicelleSpec::load(path, sets).map_err(|e| e.to_string())?;
            let sys = model_build::micelle::build(&spec)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            (spec, sys, None)
        }
        (None, Some(path)) => {
            let cp = record::checkpoint::read_micelle(path).map_err(|e| e.to_string())?;
            let spec =
                MicelleSpec::from_toml(&cp.system.spec_toml, &path.display().to_string(), &[])
                    .map_err(|e| e.to_string())?;
            (spec, cp.system.clone(), Some(cp))
        }
        (None, None) => return Err("nothing to run".into()),
    };
    let from = cp.as_ref().map_or(0, |c| c.frame.step);
    crate::limits::start_micelle(&spec, args.steps, from, args.quiet)?;
    let every = args
        .checkpoint_every
        .or((spec.output.checkpoint_every > 0).then_some(spec.output.checkpoint_every));
    let checkpoint_path = every.map(|_| args.out.with_extension("ckpt"));
    let input = spec_path.map(|(p, _)| p).or(checkpoint).unwrap_or(args.out);
    let mut planned = vec![Output::staged(args.out, "--out")];
    planned.extend(
        checkpoint_path
            .as_deref()
            .map(|p| Output::staged(p, "the checkpoint OUT.ckpt")),
    );
    outputs::check(&[input], &planned, args.force)?;
    if let Some(p) = &checkpoint_path {
        staged::probe(p)?;
    }
    let recorder = MicelleRecorder::create(args.out, &sys, model_build::CODE_VERSION)
        .map_err(|e| e.to_string())?;
    let mut tee = Tee {
        recorder,
        last: None,
    };
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, stop.clone())
            .map_err(|e| format!("cannot install the signal handler: {e}"))?;
    }
    let checkpoint_fn: Option<(u64, Arc<runner::micelle::MicelleCheckpointFn>)> = every.map(|n| {
        let path = args.out.with_extension("ckpt");
        let save: Arc<runner::micelle::MicelleCheckpointFn> = Arc::new(move |cp| {
            record::checkpoint::write_micelle(cp, &path).map_err(|e| Box::new(e) as _)
        });
        (n, save)
    });
    let options = runner::micelle::MicelleOptions {
        common: runner::RunOptions {
            steps: args.steps,
            stop: Some(stop),
            checkpoint: None,
        },
        checkpoint: checkpoint_fn,
    };
    let total = args
        .steps
        .unwrap_or(sys.plan.equilibration_steps + sys.plan.shear_steps);
    let bar = if args.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(total);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] step {pos}/{len} ({per_sec}, {eta} left)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    };
    let started = std::time::Instant::now();
    let first = cp.as_ref().map_or(0, |c| c.frame.step);
    bar.set_position(first);
    let mut progress = |k: u64, _: u64| bar.set_position(k);
    let outcome = match &cp {
        Some(c) => runner::micelle::resume(c, &spec, &mut tee, &options, &mut progress),
        None => runner::micelle::run(&sys, &spec, &mut tee, &options, &mut progress),
    };
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    let (outcome_name, steps, message) = match &outcome {
        Ok(o) => ("completed", o.state.step, String::new()),
        Err(runner::RunError::BlowUp(b)) => ("blow-up", b.step, b.to_string()),
        Err(e @ runner::RunError::Interrupted { step, .. }) => {
            ("interrupted", *step, e.to_string())
        }
        Err(e @ runner::RunError::Sink { step, .. }) => ("failed", *step, e.to_string()),
    };
    let Tee { recorder, last } = tee;
    // an error finishing the file never hides the run's own error (which carries the OS
    // cause of a failed write)
    let written = recorder.finish(outcome_name, steps, &message);
    let written = match (outcome, written) {
        (Ok(_), Ok(w)) => w,
        (Ok(_), Err(e)) => return Err(e.to_string()),
        (Err(e), Ok(w)) => {
            return Err(format!(
                "{e} (trajectory up to this point: {})",
                w.display()
            ));
        }
        (Err(e), Err(f)) => {
            return Err(format!(
                "{e}; also: {f} (the unfinished trajectory is kept as {})",
                record::writer::Recorder::partial_path(args.out).display()
            ));
        }
    };
    let n = sys.x.len() as f64;
    let done = (steps - first) as f64;
    println!(
        "{} monomers, {} steps in {:.1} s: {:.3e} monomer-steps/s on {} threads",
        sys.x.len(),
        steps - first,
        elapsed,
        n * done / elapsed.max(1e-9),
        rayon::current_num_threads()
    );
    if let Some(o) = last {
        println!(
            "final: T = {:.3} kT, pair energy {:.3} kT/monomer, mean chain length {:.2}, two-bonded {:.3}, branched {:.4}",
            o.temperature,
            o.potential_per_monomer,
            o.mean_chain_length,
            o.two_bonded_fraction,
            o.branched_fraction
        );
    }
    println!("trajectory: {}", written.display());
    Ok(())
}

/// Measures a recorded micelle run: averaged layer profiles and chain statistics. A damaged
/// file is refused unless `readable_prefix`.
pub fn analyze(file: &Path, out: &Path, readable_prefix: bool, force: bool) -> Result<(), String> {
    outputs::check(&[file], &[Output::staged(out, "--out")], force)?;
    let json_out = Staged::create(out)?;
    let analysed = crate::cmd_analyze::read_and_analyse(file, readable_prefix, |rec, source| {
        analyze::micelle::result::analyse_recording(rec, source).map_err(|e| e.to_string())
    });
    let (rec, result, json) = match analysed {
        Ok(a) => a,
        Err(e) => {
            json_out.discard();
            return Err(e);
        }
    };
    staged::write_whole(json_out, &(json + "\n"))?;
    println!("{}", result.summary());
    if let Some(why) = &rec.damage {
        println!("note: the file is damaged or cut off; read up to there: {why}");
    }
    println!("result: {}", out.display());
    Ok(())
}
