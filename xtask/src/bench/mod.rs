//! `cargo xtask bench [--hydra-steps N] [--micelle-steps N] [--reps N] [--hydra-reps N]
//! [--sweep-duration SU] [--no-lammps] [--only hydra|sweep|lanes|variants|micelle|pair]`: speed, measured side by side in one run on
//! this machine, min and median of several repetitions taken in turn, written to
//! `docs/performance.md` (not with `--only`, which times one part while working on it and only
//! prints).
//!
//! - Hydra: the default network, bare loop (no output), one thread.
//! - Micelles: the default 90 × 30 × 30 σ³ system at ρ = 0.160 from an equilibrated state (our
//!   warm-up and equilibration, untimed), somersault with 1 and 2 threads, and LAMMPS (`lmp`,
//!   the same configuration, tables, cut-offs, skin and time step, `fix langevin` + `fix nve`)
//!   serial and with `mpirun -np 2`; LAMMPS's own "Loop time" is used, so its start-up and
//!   file reading are not counted.
//! - Micelle production: the same system's shear phase (walls, layer thermostat) from an
//!   equilibrated state, once as a bare loop and once as `somersault micelle run` does it
//!   (the runner with the default spec's cadences: profile samples, observables with chain
//!   statistics, scene, state, a checkpoint, all recorded to an MCAP file), 2 threads.

mod hydra;
mod micelle;

use std::fmt::Write;
use std::process::Command;

/// `cargo xtask bench`'s options.
#[derive(clap::Args, Debug)]
#[command(args_override_self = true)]
pub struct Args {
    /// Steps of each timed Hydra run (the default network, bare loop, one thread; somersault
    /// and LAMMPS alike). At least 1.
    #[arg(long, value_name = "N", default_value_t = 100_000,
          value_parser = clap::value_parser!(u64).range(1..))]
    hydra_steps: u64,
    /// Steps of each timed micelle run (the default system from an equilibrated state; the
    /// warm-up and equilibration before it are not timed). At least 1.
    #[arg(long, value_name = "N", default_value_t = 10_000,
          value_parser = clap::value_parser!(u64).range(1..))]
    micelle_steps: u64,
    /// Repetitions of the sweep and micelle timings, taken in turn (A B C, A B C, …); the
    /// tables give their min and median. At least 1.
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = at_least_one)]
    reps: usize,
    /// Repetitions of the Hydra timings (short runs, and the ratio closest to its target, so
    /// more of them). At least 1.
    #[arg(long, value_name = "N", default_value_t = 7, value_parser = at_least_one)]
    hydra_reps: usize,
    /// The simulated duration of each of the sweep's 32 runs, in simulation units (su); a
    /// positive number.
    #[arg(long, value_name = "SU", default_value_t = 300.0, value_parser = positive_su)]
    sweep_duration: f64,
    /// Time somersault only: no LAMMPS runs (the targets that need them are then reported as
    /// not measured). By default LAMMPS (`lmp`, and `mpirun -np 2`) is timed too.
    #[arg(long)]
    no_lammps: bool,
    /// Time only this part and print it, without writing docs/performance.md (while working
    /// on one part). By default every part is timed and the file is written.
    #[arg(long, value_name = "PART", value_enum)]
    only: Option<Part>,
}

/// The parts of the benchmark, for `--only`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    /// The default Hydra network, somersault against LAMMPS (and a perf profile).
    Hydra,
    /// A sweep of 32 Hydra runs (4 α × 8 Δρ, one run per thread) on 1 and 2 threads.
    Sweep,
    /// The spring bands with one run's positions and with 2, 4 and 8 runs in vector lanes.
    Lanes,
    /// What each model variant of data/reproduce/variants.toml costs per run.
    Variants,
    /// The micelle system, somersault on 1 and 2 threads against LAMMPS serial and on 2 ranks,
    /// and its production run (the runner, recording) against the bare shear loop.
    Micelle,
    /// The micelle pair forces alone against LAMMPS's `Pair` time (part of `micelle`).
    Pair,
}

impl Part {
    fn name(self) -> &'static str {
        match self {
            Part::Hydra => "hydra",
            Part::Sweep => "sweep",
            Part::Lanes => "lanes",
            Part::Variants => "variants",
            Part::Micelle => "micelle",
            Part::Pair => "pair",
        }
    }
}

/// A repetition count: a whole number of at least 1.
fn at_least_one(v: &str) -> Result<usize, String> {
    match v.parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("expected a whole number of at least 1, got {v:?}")),
    }
}

/// A duration in su: a finite positive number.
fn positive_su(v: &str) -> Result<f64, String> {
    match v.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("expected a positive number of su, got {v:?}")),
    }
}

struct Options {
    sweep_duration: f64,
    hydra_steps: u64,
    micelle_steps: u64,
    reps: usize,
    /// Repetitions of the Hydra runs (short, and the closest to a target: more of them).
    hydra_reps: usize,
    lammps: bool,
    only: Option<String>,
}

fn parse(a: Args) -> Options {
    Options {
        sweep_duration: a.sweep_duration,
        hydra_steps: a.hydra_steps,
        micelle_steps: a.micelle_steps,
        reps: a.reps,
        hydra_reps: a.hydra_reps,
        lammps: !a.no_lammps,
        only: a.only.map(|p| p.name().to_string()),
    }
}

/// The end of `docs/performance.md`: what bounds each figure is explained by hand, with the
/// experiments behind it and the machine they ran on, in `docs/performance-bounds.md` (it
/// holds no numbers of this run, and measurements of other machines do not belong in code).
const BOUNDS: &str = "\n## What bounds it\n\nSee [performance-bounds.md](performance-bounds.md): what each figure above is bound by, with the experiments and profiles behind it.\n";

/// A pool of `threads` threads to time a parallel run in.
fn pool(threads: usize) -> Result<rayon::ThreadPool, String> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())
}

/// A timed run: seconds, or why it failed.
type Timed<'a> = &'a mut dyn FnMut() -> Result<f64, String>;

/// `reps` timings of each contender, taken in turn (A B C, A B C, …) rather than all of one
/// first: a slow spell of the machine then falls on every contender alike instead of on
/// whichever happened to run during it, so the ratios are fairer than the times.
fn rounds(reps: usize, contenders: &mut [Timed<'_>]) -> Result<Vec<Vec<f64>>, String> {
    let mut times = vec![Vec::with_capacity(reps); contenders.len()];
    for _ in 0..reps {
        for (timed, t) in contenders.iter_mut().zip(&mut times) {
            t.push(timed()?);
        }
    }
    Ok(times)
}

/// (min, median) of `times`.
fn stats(times: &mut [f64]) -> (f64, f64) {
    times.sort_by(f64::total_cmp);
    (times[0], times[times.len() / 2])
}

/// Runs the benchmark, prints it and writes `docs/performance.md`.
pub fn run(args: Args) -> Result<(), String> {
    let o = parse(args);
    let mut md = String::from(
        "# Performance\n\nWritten by `cargo xtask bench` from one run on this machine (every number below was measured by that run; rerun it to refresh). Times are min / median of the repetitions.\n\n",
    );
    let _ = writeln!(
        md,
        "Machine: {} cores; `{}`.\n",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        model_build::CODE_VERSION
    );
    if o.only.as_deref() == Some("pair") {
        return micelle::pair_only(&o);
    }
    let wanted = |part: &str| o.only.as_deref().is_none_or(|p| p == part);
    let hydra_ratio = if wanted("hydra") {
        hydra::hydra(&o, &mut md)?
    } else {
        None
    };
    let sweep_ratio = if wanted("sweep") {
        hydra::sweep(&o, &mut md)?
    } else {
        None
    };
    let lanes_gain = if wanted("lanes") {
        Some(hydra::lanes(&o, &mut md)?)
    } else {
        None
    };
    if wanted("variants") {
        hydra::variants(&mut md)?;
    }
    let (micelle_ratio, production_share) = if wanted("micelle") {
        (
            micelle::micelle(&o, &mut md)?,
            Some(micelle::production(&o, &mut md)?),
        )
    } else {
        (micelle::Ratios::default(), None)
    };
    if o.only.is_some() {
        return Ok(());
    }
    md.push_str("\n## Targets\n\n| target | this run | |\n|---|---|---|\n");
    for (what, got, want) in [
        (
            "Hydra: ≥ 5× as fast as LAMMPS (serial, medians)",
            hydra_ratio,
            5.0,
        ),
        (
            "Hydra: ≥ 6× as fast as LAMMPS (serial, medians; issue 23)",
            hydra_ratio,
            6.0,
        ),
        (
            "Runs in vector lanes: the spring pass's best gain per run over one run alone, an upper bound of a lane batch's throughput against its runs one by one (target of a batch of 8: ≥ 3×; issue 23)",
            lanes_gain,
            3.0,
        ),
        ("Sweep: ≥ 1.8× from 1 to 2 threads", sweep_ratio, 1.8),
        (
            "Micelles: ≥ LAMMPS's monomer-steps/s with 2 threads vs 2 ranks",
            micelle_ratio.step,
            1.0,
        ),
        (
            "Micelles: ≥ 2× LAMMPS's monomer-steps/s with 2 threads vs 2 ranks (issue 22)",
            micelle_ratio.step,
            2.0,
        ),
        (
            "Micelles, the pair forces alone: ≥ 2× LAMMPS's `Pair` time per step with 2 threads vs 2 ranks (issue 22)",
            micelle_ratio.pair,
            2.0,
        ),
        (
            "Micelles: production run (default cadences, MCAP) ≥ 90 % of the bare shear loop's monomer-steps/s",
            production_share,
            0.9,
        ),
    ] {
        let (value, verdict) = match got {
            Some(r) if r >= want => (format!("{r:.2}×"), "met"),
            Some(r) => (format!("{r:.2}×"), "missed"),
            None => ("not measured (--no-lammps)".to_string(), ""),
        };
        let _ = writeln!(md, "| {what} | {value} | {verdict} |");
    }
    md.push_str(BOUNDS);
    let path = crate::root().join("docs/performance.md");
    std::fs::write(&path, &md).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// LAMMPS's loop time for `script` in `dir` on `ranks` MPI ranks.
fn lammps_loop(dir: &std::path::Path, script: &str, ranks: usize) -> Result<f64, String> {
    lammps_log(dir, script, ranks).map(|(t, _)| t)
}

/// LAMMPS's loop time for `script` in `dir` on `ranks` MPI ranks, and its log.
fn lammps_log(dir: &std::path::Path, script: &str, ranks: usize) -> Result<(f64, String), String> {
    let mut cmd = if ranks == 1 {
        Command::new("lmp")
    } else {
        let mut c = Command::new("mpirun");
        c.args(["--allow-run-as-root", "--oversubscribe", "-np"])
            .arg(ranks.to_string())
            .arg("lmp");
        c
    };
    let out = cmd
        .current_dir(dir)
        .args(["-in", script, "-log", "log.lammps", "-screen", "none"])
        .output()
        .map_err(|e| format!("cannot run LAMMPS: {e}"))?;
    let log = std::fs::read_to_string(dir.join("log.lammps")).unwrap_or_default();
    match loop_time(&log).filter(|_| out.status.success()) {
        Some(t) => Ok((t, log)),
        None => Err(format!(
            "LAMMPS ({ranks} ranks, {script}) failed:\n{}",
            log.lines().rev().take(15).collect::<Vec<_>>().join("\n")
        )),
    }
}

/// LAMMPS's loop time \[s\] from its log.
fn loop_time(log: &str) -> Option<f64> {
    log.lines()
        .find(|l| l.starts_with("Loop time of"))
        .and_then(|l| l.split_whitespace().nth(3))
        .and_then(|v| v.parse().ok())
}

/// The average over ranks of a section's time \[s\] in LAMMPS's timing breakdown (the row
/// `Pair    | min | avg | max | %varavg | %total`).
fn section_time(log: &str, section: &str) -> Option<f64> {
    log.lines()
        .find(|l| l.split('|').next().map(str::trim) == Some(section))
        .and_then(|l| l.split('|').nth(2))
        .and_then(|v| v.trim().parse().ok())
}

#[cfg(test)]
mod tests {
    #[test]
    fn lammps_timing_rows_are_read() {
        let log = "Loop time of 27.3 on 2 procs for 10000 steps with 12960 atoms\n\nSection |  min time  |  avg time  |  max time  |%varavg| %total\n---------------------------------------------------------------\nPair    | 18.1       | 18.4       | 18.7       |   0.7 | 67.40\nNeigh   | 2.5        | 2.6        | 2.7        |   0.1 |  9.52\n";
        assert_eq!(super::loop_time(log), Some(27.3));
        assert_eq!(super::section_time(log, "Pair"), Some(18.4));
        assert_eq!(super::section_time(log, "Neigh"), Some(2.6));
        assert_eq!(super::section_time(log, "Bond"), None);
    }
}
