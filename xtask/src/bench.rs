//! `cargo xtask bench [--hydra-steps N] [--micelle-steps N] [--reps N] [--hydra-reps N]
//! [--sweep-duration SU] [--no-lammps] [--only hydra|sweep|lanes|variants|micelle]`: speed, measured side by side in one run on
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

use std::fmt::Write;
use std::process::Command;
use std::time::Instant;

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
}

impl Part {
    fn name(self) -> &'static str {
        match self {
            Part::Hydra => "hydra",
            Part::Sweep => "sweep",
            Part::Lanes => "lanes",
            Part::Variants => "variants",
            Part::Micelle => "micelle",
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

/// What bounds each figure (from profiling with `perf record` and microbenchmarks). It holds
/// no numbers of this run: those are written above it (profile, band fill, bead order); the
/// figures it quotes are from the experiments named, whose commands the issue notes give.
const BOUNDS: &str = "\n## What bounds it\n\n- Hydra: most of a step is the spring kernel (the profile above): one vectorised pass per spring offset (bands i → i + d over coordinate arrays), per element six position loads, two coefficient loads, a pair factor m = k (r − l₀)/r and six read-modify-written force accumulators. 1/r comes from an inverse square root by Newton's method (a bit-pattern guess and four steps of multiplications and fused multiply-adds, within 4 ulp), so the CPU's divide unit, which a square root and a division per spring queue on, is out of the loop. The plan evaluates the beads in the cheapest numbering it finds: for the tube, position by position instead of ring by ring, where every spring family is one dense band (no k = 0 fillers between families, no generic springs where rings close), and a run keeps its coordinate arrays in that order between observer steps, so there is no copy per step. Measured on this machine while building it (not rerun by this command; issue 7's notes give the commands): the default run took 0.52 s with √ and ÷, 0.40 s with the Newton inverse square root, 0.36 s with the position-by-position order as well. Taking the arithmetic away (timing only, wrong physics: no square root or division at all) left 0.385 s with the old order; halving the Newton steps or dropping the rest-length loads made no difference within noise, so the kernel is bound neither by its arithmetic nor by its coefficient stream but by its loads and stores and their ordering (the machine's counters are not exposed in this virtual machine, so the split between L1 misses and store-to-load checks could not be measured). 256-bit vectors instead of 512-bit made the run 35 % slower. Every array the kernel touches lives in 4 KiB-aligned buffers, staggered modulo 4 KiB (the integrator's position arrays where the spring plan's own would be), which avoids stores that straddle cache lines and false store-to-load dependencies (4K aliasing) between arrays; staggers from 8 to 168 doubles changed the run by at most 10 %, 40 doubles being among the fastest. In the springs' own loop (a harness timing only `assign_plus_columns`, issue 7's notes), three wrong-physics variants each took off only part of the time: no Newton steps at all 13 %, every load and store aligned 8 %, no scalar remainder loops 5 %; so no single one of arithmetic, misalignment or loop tails is the bound. At 500 beads everything fits in the L2 cache. The rest of a step is short passes over the beads: the fused velocity/position update, the sum of the two force shares (gravity added in it) and the floor. Timings on this virtual machine drift between runs (compare the min and median columns); the engines are timed in turn so that a slow spell hits each of them, but a ratio near a target can still land on either side of it from one run to the next.\n- Hydra on 2 MPI ranks: 500 beads are too few for domain decomposition; LAMMPS is slower on 2 ranks than on 1.\n- Micelles: each pair is evaluated once (half neighbour list, Newton's third law) over particles sorted by (slab, type, cell); slabs of one list radius are processed even ones first, then odd ones, so threads never share a particle and the forces do not depend on the thread count. Tables in r² end in a zero interval, so list entries in the skin cost no branch. A step has seven parallel regions (integration pass, list check, position gather, the two slab phases, force scatter, final kick); a run keeps the pool's other workers polling for work between them (`integrate::awake`, through `MicelleSim::advance`), because a rayon worker that goes to sleep between two regions takes about as long to wake on this virtual machine as a slab takes to compute: with sleeping workers each slab phase on 2 threads took about 15 % longer than half its slabs' summed time although the slabs were balanced to a few per cent, with polling workers about 5 % (measured while building it, 2000 steps: 5.3 s → 4.6 s on 2 threads). The pair loop is most of a step; neighbour-list builds (every few dozen steps at this temperature and skin) and the Gaussian noise (Box–Muller: a logarithm, a square root, a sine and a cosine per pair of numbers) are most of the rest. LAMMPS's `fix langevin` draws uniform numbers, which are cheaper.\n";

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
    let wanted = |part: &str| o.only.as_deref().is_none_or(|p| p == part);
    let hydra_ratio = if wanted("hydra") {
        hydra(&o, &mut md)?
    } else {
        None
    };
    let sweep_ratio = if wanted("sweep") {
        sweep(&o, &mut md)?
    } else {
        None
    };
    if wanted("lanes") {
        lanes(&o, &mut md)?;
    }
    if wanted("variants") {
        variants(&mut md)?;
    }
    let (micelle_ratio, production_share) = if wanted("micelle") {
        (
            micelle(&o, &mut md)?,
            Some(micelle_production(&o, &mut md)?),
        )
    } else {
        (None, None)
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
        ("Sweep: ≥ 1.8× from 1 to 2 threads", sweep_ratio, 1.8),
        (
            "Micelles: ≥ LAMMPS's monomer-steps/s with 2 threads vs 2 ranks",
            micelle_ratio,
            1.0,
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

/// What each model variant of `data/reproduce/variants.toml` costs per run: the default spec
/// with the variant's overrides, 100 su of its bare loop (3 repetitions, taken in turn), and
/// the cost of a full 2 000 su run extrapolated from it, against the base spec.
fn variants(md: &mut String) -> Result<(), String> {
    let v = crate::reproduce::variants::Variants::load(
        &crate::root().join("data/reproduce/variants.toml"),
    )?;
    let path = crate::root().join("data/hydra/default.toml");
    let span = 100.0;
    let mut nets = Vec::new();
    for var in &v.variant {
        let spec = spec::hydra::HydraSpec::load(&path, &var.sets).map_err(|e| e.to_string())?;
        let net = model_build::build(&spec).map_err(|e| e.to_string())?;
        nets.push((var.name.clone(), net));
    }
    let mut timers: Vec<Box<dyn FnMut() -> Result<f64, String> + '_>> = nets
        .iter()
        .map(|(_, net)| {
            let steps = (span / net.plan.time_step).round() as u64;
            Box::new(move || {
                let mut sim = runner::assemble(net, Vec::new());
                let t0 = Instant::now();
                sim.advance(steps, 100).map_err(|e| e.to_string())?;
                Ok(t0.elapsed().as_secs_f64())
            }) as Box<dyn FnMut() -> Result<f64, String> + '_>
        })
        .collect();
    let mut contenders: Vec<Timed<'_>> = timers.iter_mut().map(|t| &mut **t as Timed<'_>).collect();
    let mut times = rounds(3, &mut contenders)?;
    let medians: Vec<f64> = times.iter_mut().map(|t| stats(t).1).collect();
    let base = medians.first().copied().unwrap_or(f64::NAN);
    md.push_str("## Model variants

The default spec under each variant of `data/reproduce/variants.toml` (the first is the base spec): 100 su of the bare loop, 3 repetitions taken in turn; a 2 000 su run extrapolated (20×). Dashpots and anisotropic drag take the per-bead path and set their own step.

| variant | Δt [su] | steps per 2 000 su | 100 su, median [s] | 2 000 su run [s] | × base |
|---|---|---|---|---|---|
");
    for ((name, net), med) in nets.iter().zip(&medians) {
        let line = format!(
            "| `{name}` | {:.5} | {} | {med:.3} | {:.2} | {:.1} |",
            net.plan.time_step,
            (2000.0 / net.plan.time_step).ceil(),
            20.0 * med,
            med / base
        );
        println!("{line}");
        let _ = writeln!(md, "{line}");
    }
    md.push('\n');
    Ok(())
}

fn hydra(o: &Options, md: &mut String) -> Result<Option<f64>, String> {
    let path = crate::root().join("data/hydra/default.toml");
    let spec = spec::hydra::HydraSpec::load(&path, &[]).map_err(|e| e.to_string())?;
    let net = model_build::build(&spec).map_err(|e| e.to_string())?;
    let steps = o.hydra_steps;
    let dir = std::env::temp_dir().join(format!("somersault-bench-h-{}", std::process::id()));
    if o.lammps {
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        lammps::write(&dir, "hydra.data", &lammps::hydra::data_file(&net))?;
        lammps::write(
            &dir,
            "in.hydra",
            &lammps::hydra::input_script(&net, steps, steps),
        )?;
    }
    let mut ours = || {
        let mut sim = runner::assemble(&net, Vec::new());
        let t0 = Instant::now();
        sim.advance(steps, 100).map_err(|e| e.to_string())?;
        Ok(t0.elapsed().as_secs_f64())
    };
    let mut serial = || lammps_loop(&dir, "in.hydra", 1);
    let mut two = || lammps_loop(&dir, "in.hydra", 2);
    let mut contenders: Vec<Timed<'_>> = vec![&mut ours];
    if o.lammps {
        contenders.push(&mut serial);
        contenders.push(&mut two);
    }
    let times = rounds(o.hydra_reps, &mut contenders);
    if o.lammps {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let mut stats_of: Vec<(f64, f64)> = times?.iter_mut().map(|t| stats(t)).collect();
    let (min, med) = stats_of.remove(0);
    let line = format!(
        "default Hydra: {} beads, {} springs, {steps} steps, 1 thread: min {min:.3} s, median {med:.3} s, {:.3e} bead-steps/s",
        net.bead_count(),
        net.springs.len(),
        steps as f64 * net.bead_count() as f64 / med
    );
    println!("{line}");
    let _ = writeln!(
        md,
        "## Hydra\n\nThe default network ({} beads, {} springs), {steps} steps at Δt = {:.5} su, bare loop; {} repetitions per engine, taken in turn.\n\n| engine | min [s] | median [s] | bead-steps/s (median) |\n|---|---|---|---|\n| somersault, 1 thread | {min:.3} | {med:.3} | {:.3e} |",
        net.bead_count(),
        net.springs.len(),
        net.plan.time_step,
        o.hydra_reps,
        steps as f64 * net.bead_count() as f64 / med
    );
    let ratio = if let [(_, serial), (_, two)] = stats_of[..] {
        for (ranks, (lmin, lmed)) in [1, 2].iter().zip(&stats_of) {
            println!("default Hydra, LAMMPS, {ranks} rank(s): min {lmin:.3} s, median {lmed:.3} s");
            let _ = writeln!(
                md,
                "| LAMMPS, {ranks} MPI rank(s) | {lmin:.3} | {lmed:.3} | {:.3e} |",
                steps as f64 * net.bead_count() as f64 / lmed
            );
        }
        let _ = writeln!(
            md,
            "\nsomersault (1 thread) is {:.2}× as fast as LAMMPS serial and {:.2}× as fast as LAMMPS on 2 ranks.\n",
            serial / med,
            two / med
        );
        Some(serial / med)
    } else {
        md.push('\n');
        None
    };
    if o.only.is_none() {
        hydra_profile(&net, steps, med, md);
    }
    Ok(ratio)
}

/// The Hydra run's flat profile (one more run under `perf record`) and how full the spring
/// bands are, for "what bounds it".
fn hydra_profile(net: &network::Network, steps: u64, median: f64, md: &mut String) {
    use integrate::force::Force;
    let mut springs = runner::springs_of(net);
    let mut f = vec![[0.0; 3]; net.bead_count()];
    springs.accumulate(&net.positions, &mut f);
    // band elements per step (springs in bands plus fillers), for the kernel's time per element
    let elements = springs.band_elements();
    if let (Some(banded), Some(fill)) = (springs.banded_fraction(), springs.band_fill()) {
        let _ = writeln!(
            md,
            "Spring plan: {:.1} % of the springs are in vectorised bands; {:.1} % of the band elements evaluated each step are springs, the rest k = 0 fillers that cost as much.\n",
            100.0 * banded,
            100.0 * fill
        );
    }
    let order = springs
        .bead_order(net.bead_count())
        .map(|order| order.to_vec());
    let _ = writeln!(
        md,
        "Bead order of the evaluation: {}.\n",
        match order {
            Some(order) => format!(
                "permuted (slot 1 holds bead {}: the plan found a cheaper numbering than the natural one; the runs keep their coordinate arrays in it)",
                order.get(1).copied().unwrap_or_default()
            ),
            None => "natural".into(),
        }
    );
    let steps_arg = steps.to_string();
    let args = [
        "bench",
        "--only",
        "hydra",
        "--no-lammps",
        "--hydra-reps",
        "3",
        "--hydra-steps",
        &steps_arg,
    ];
    match crate::profile::perf_top(&args, 8) {
        Ok(rows) => {
            md.push_str("Profile of one more somersault run (`perf record`, share of samples by function):\n\n| function | share |\n|---|---|\n");
            for (share, name) in &rows {
                let _ = writeln!(md, "| `{name}` | {share:.1} % |");
            }
            md.push('\n');
            let kernel = rows.iter().find(|(_, n)| n.ends_with("band_kernel"));
            if let (Some((share, _)), Some(elements)) = (kernel, elements) {
                let ns = share / 100.0 * median / (steps as f64 * elements as f64) * 1e9;
                let _ = writeln!(
                    md,
                    "The band kernel's share of the median run time is {ns:.2} ns per band element ({elements} elements a step).\n"
                );
            }
        }
        Err(why) => {
            let _ = writeln!(md, "No profile in this run: {why}.\n");
        }
    }
}

/// LAMMPS's loop time for `script` in `dir` on `ranks` MPI ranks.
fn lammps_loop(dir: &std::path::Path, script: &str, ranks: usize) -> Result<f64, String> {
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
    loop_time(&log)
        .filter(|_| out.status.success())
        .ok_or_else(|| {
            format!(
                "LAMMPS ({ranks} ranks, {script}) failed:\n{}",
                log.lines().rev().take(15).collect::<Vec<_>>().join("\n")
            )
        })
}

/// A phase-diagram sweep of 32 runs (4 α × 8 density excesses), one run per thread.
fn sweep(o: &Options, md: &mut String) -> Result<Option<f64>, String> {
    use rayon::prelude::*;
    let path = crate::root().join("data/hydra/default.toml");
    let mut nets = Vec::new();
    for alpha in [1.0, 3.0, 10.0, 30.0] {
        for d in 1..=8 {
            let sets = vec![
                format!("elasticity.alpha={alpha}"),
                format!("environment.density_excess={}", d as f64 * 0.02),
                format!("integrator.duration={}", o.sweep_duration),
            ];
            let spec = spec::hydra::HydraSpec::load(&path, &sets).map_err(|e| e.to_string())?;
            nets.push(model_build::build(&spec).map_err(|e| e.to_string())?);
        }
    }
    let sweep = || {
        let t0 = Instant::now();
        nets.par_iter().try_for_each(|net| {
            let mut sink = trajectory::MemorySink::default();
            runner::run(net, &mut sink, &Default::default(), &mut |_, _| {})
                .map(|_| ())
                .map_err(|e| e.to_string())
        })?;
        Ok(t0.elapsed().as_secs_f64())
    };
    let (one, two) = (pool(1)?, pool(2)?);
    let times = rounds(
        o.reps,
        &mut [&mut || one.install(sweep), &mut || two.install(sweep)],
    )?;
    let mut med = Vec::new();
    for (threads, mut t) in [1usize, 2].into_iter().zip(times) {
        let (min, m) = stats(&mut t);
        println!(
            "sweep of {} runs, {threads} thread(s): min {min:.2} s, median {m:.2} s",
            nets.len()
        );
        med.push((threads, min, m));
    }
    let _ = writeln!(
        md,
        "## Sweeps\n\nA phase-diagram sweep of {} runs (α ∈ {{1, 3, 10, 30}} × Δρ ∈ {{2, …, 16}} %, {} su each, observables recorded in memory), one run per thread; {} repetitions each, taken in turn.\n\n| threads | min [s] | median [s] |\n|---|---|---|",
        nets.len(),
        o.sweep_duration,
        o.reps
    );
    for (t, min, m) in &med {
        let _ = writeln!(md, "| {t} | {min:.2} | {m:.2} |");
    }
    let _ = writeln!(md, "\n1 → 2 threads: {:.2}× faster.\n", med[0].2 / med[1].2);
    Ok(Some(med[0].2 / med[1].2))
}

/// LAMMPS's loop time \[s\] from its log.
fn loop_time(log: &str) -> Option<f64> {
    log.lines()
        .find(|l| l.starts_with("Loop time of"))
        .and_then(|l| l.split_whitespace().nth(3))
        .and_then(|v| v.parse().ok())
}

fn micelle(o: &Options, md: &mut String) -> Result<Option<f64>, String> {
    let path = crate::root().join("data/micelle/default.toml");
    let spec = spec::micelle::MicelleSpec::load(&path, &[]).map_err(|e| e.to_string())?;
    let sys = model_build::micelle::build(&spec).map_err(|e| e.to_string())?;
    let n = sys.x.len();
    // an equilibrated state: our (capped) warm-up plus 1000 steps, untimed
    let mut sim =
        runner::micelle::assemble(&sys, &spec, runner::micelle::initial_state(&sys), None);
    sim.advance(sys.plan.warmup_steps)
        .map_err(|e| e.to_string())?;
    runner::micelle::end_warmup(&mut sim, &sys);
    sim.advance(1000).map_err(|e| e.to_string())?;
    let start = sim.state.clone();
    let steps = o.micelle_steps;
    let dir = std::env::temp_dir().join(format!("somersault-bench-{}", std::process::id()));
    let mut lammps_note = String::new();
    if o.lammps {
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        lammps::write(
            &dir,
            "micelle.data",
            &lammps::micelle::data_file(&sys, &start.x, &start.v),
        )?;
        lammps::write(&dir, "micelle.table", &lammps::micelle::table_file(&sys))?;
        lammps::write(
            &dir,
            "in.micelle",
            &lammps::micelle::input_script(&sys, steps, steps, sys.seed),
        )?;
    } else {
        lammps_note = " (LAMMPS not run: --no-lammps)".into();
    }
    let ours = || {
        let mut s = runner::micelle::assemble(&sys, &spec, start.clone(), None);
        let t0 = Instant::now();
        let builds = s.forces.list.builds();
        s.advance(steps).map_err(|e| e.to_string())?;
        let t = t0.elapsed().as_secs_f64();
        let builds = s.forces.list.builds() - builds;
        BUILDS.store(builds, std::sync::atomic::Ordering::Relaxed);
        println!("  {builds} list builds in {steps} steps");
        Ok(t)
    };
    let (one, two) = (pool(1)?, pool(2)?);
    let mut ours_one = || one.install(ours);
    let mut ours_two = || two.install(ours);
    let mut serial = || lammps_loop(&dir, "in.micelle", 1);
    let mut ranks_two = || lammps_loop(&dir, "in.micelle", 2);
    let mut contenders: Vec<Timed<'_>> = vec![&mut ours_one, &mut ours_two];
    let mut names = vec![
        "somersault, 1 thread(s)".to_string(),
        "somersault, 2 thread(s)".to_string(),
    ];
    if o.lammps {
        contenders.push(&mut serial);
        contenders.push(&mut ranks_two);
        names.push("LAMMPS, 1 MPI rank(s)".into());
        names.push("LAMMPS, 2 MPI rank(s)".into());
    }
    let times = rounds(o.reps, &mut contenders);
    if o.lammps {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let mut rows: Vec<(String, f64, f64)> = Vec::new();
    for (name, mut t) in names.into_iter().zip(times?) {
        let (min, med) = stats(&mut t);
        println!("micelle, {name}: min {min:.2} s, median {med:.2} s");
        rows.push((name, min, med));
    }
    let _ = writeln!(
        md,
        "## Micelles\n\nThe default system ({n} monomers, 90 × 30 × 30 σ³, ρ = 0.160, shifted-force cut-offs 3.0 / 4.75 σ, skin {}, Δt = {}), {steps} steps from an equilibrated state, periodic box, Langevin{lammps_note}; {} repetitions per engine, taken in turn.\n\n| engine | min [s] | median [s] | monomer-steps/s (median) |\n|---|---|---|---|",
        sys.plan.skin, sys.plan.dt, o.reps
    );
    for (name, min, med) in &rows {
        let _ = writeln!(
            md,
            "| {name} | {min:.2} | {med:.2} | {:.3e} |",
            n as f64 * steps as f64 / med
        );
    }
    let builds = BUILDS.load(std::sync::atomic::Ordering::Relaxed);
    let _ = writeln!(
        md,
        "\nThe neighbour list was rebuilt {builds} times in {steps} steps (last repetition)."
    );
    let find = |p: &str| rows.iter().find(|r| r.0.starts_with(p)).map(|r| r.2);
    let mut two_core = None;
    if let (Some(s1), Some(s2)) = (find("somersault, 1"), find("somersault, 2")) {
        let _ = writeln!(md, "\nsomersault 1 → 2 threads: {:.2}× faster.", s1 / s2);
        if let (Some(l1), Some(l2)) = (find("LAMMPS, 1"), find("LAMMPS, 2")) {
            let _ = writeln!(
                md,
                "somersault / LAMMPS speed: {:.2}× on one core (1 thread vs 1 rank), {:.2}× on two (2 threads vs 2 ranks).",
                l1 / s1,
                l2 / s2
            );
            two_core = Some(l2 / s2);
        }
    }
    Ok(two_core)
}

/// List builds in the last timed micelle repetition.
static BUILDS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// The production run against the bare loop, on 2 threads: the default spec's shear phase
/// (walls, layer thermostat) for `micelle_steps` steps from the same equilibrated state, bare
/// (`MicelleSim::advance` in one stretch) and through the runner with the default cadences,
/// recorded to an MCAP file with a checkpoint half way, as `somersault micelle run` records.
/// Returns the production run's share of the bare loop's speed (medians).
fn micelle_production(o: &Options, md: &mut String) -> Result<f64, String> {
    use runner::micelle::{MicelleOptions, assemble, end_warmup, initial_state, start_shear};
    let steps = o.micelle_steps;
    let path = crate::root().join("data/micelle/default.toml");
    let base = spec::micelle::MicelleSpec::load(&path, &[]).map_err(|e| e.to_string())?;
    // equilibrate for the warm-up plus 1000 steps (untimed), then shear for `steps`
    let equilibration = base.equilibration.warmup_steps + 1000;
    let sets = [
        format!("equilibration.steps={equilibration}"),
        format!("shear.steps={steps}"),
        "analysis.discard_steps=0".to_string(),
    ];
    let spec = spec::micelle::MicelleSpec::load(&path, &sets).map_err(|e| e.to_string())?;
    let sys = model_build::micelle::build(&spec).map_err(|e| e.to_string())?;
    let n = sys.x.len();
    let two = pool(2)?;
    let (start, reference, builds) = two.install(|| -> Result<_, String> {
        let mut sim = assemble(&sys, &spec, initial_state(&sys), None);
        sim.advance(sys.plan.warmup_steps)
            .map_err(|e| e.to_string())?;
        end_warmup(&mut sim, &sys);
        sim.advance(equilibration - sys.plan.warmup_steps)
            .map_err(|e| e.to_string())?;
        Ok((
            sim.state.clone(),
            sim.forces.list.reference().to_vec(),
            sim.forces.list.builds(),
        ))
    })?;
    let dir = std::env::temp_dir().join(format!("somersault-bench-prod-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut bare = || {
        two.install(|| {
            let mut s = assemble(&sys, &spec, start.clone(), Some((&reference, builds)));
            start_shear(&mut s, &sys, &spec);
            let t0 = Instant::now();
            s.advance(steps).map_err(|e| e.to_string())?;
            Ok(t0.elapsed().as_secs_f64())
        })
    };
    let checkpoint = dir.join("production.ckpt");
    let mut production = || {
        two.install(|| {
            let cp = trajectory::micelle::MicelleCheckpoint {
                system: sys.clone(),
                frame: trajectory::micelle::MicelleFrame {
                    step: start.step,
                    time: start.time,
                    x: start.x.clone(),
                    v: start.v.clone(),
                    zone: start.zone.clone(),
                },
                block: Default::default(),
                list_reference: reference.clone(),
                list_builds: builds,
            };
            let out = dir.join("production.mcap");
            let _ = std::fs::remove_file(&out);
            let at = checkpoint.clone();
            let save: std::sync::Arc<runner::micelle::MicelleCheckpointFn> =
                std::sync::Arc::new(move |cp| {
                    record::checkpoint::write_micelle(cp, &at).map_err(|e| Box::new(e) as _)
                });
            let options = MicelleOptions {
                common: runner::RunOptions::default(),
                checkpoint: Some(((equilibration + steps / 2).max(1), save)),
            };
            let t0 = Instant::now();
            let mut rec =
                record::micelle::MicelleRecorder::create(&out, &sys, model_build::CODE_VERSION)
                    .map_err(|e| e.to_string())?;
            let done = runner::micelle::resume(&cp, &spec, &mut rec, &options, &mut |_, _| {})
                .map_err(|e| e.to_string())?;
            rec.finish("finished", done.state.step, "")
                .map_err(|e| e.to_string())?;
            Ok(t0.elapsed().as_secs_f64())
        })
    };
    let times = rounds(o.reps, &mut [&mut bare, &mut production]);
    let _ = std::fs::remove_dir_all(&dir);
    let mut times = times?;
    let (bare_min, bare_med) = stats(&mut times[0]);
    let (prod_min, prod_med) = stats(&mut times[1]);
    let share = bare_med / prod_med;
    println!(
        "micelle shear, bare loop: min {bare_min:.2} s, median {bare_med:.2} s; production run: min {prod_min:.2} s, median {prod_med:.2} s ({:.1} % of the bare loop's speed)",
        100.0 * share
    );
    let c = &spec.output;
    let _ = writeln!(
        md,
        "\n## Micelle production run\n\nThe same system's shear phase (frozen walls, moving top wall, layer thermostat), {steps} steps from a state equilibrated for {equilibration} steps (untimed), 2 threads; {} repetitions of each, taken in turn. The bare loop is `MicelleSim::advance` in one stretch; the production run is the runner as `somersault micelle run` drives it, with the default spec's cadences (a profile sample every {} steps, observables with chain statistics every {}, a scene every {}, the state every {} and at the end) recorded to an MCAP file, plus a checkpoint half way.\n\n| run | min [s] | median [s] | monomer-steps/s (median) |\n|---|---|---|---|\n| bare shear loop | {bare_min:.2} | {bare_med:.2} | {:.3e} |\n| production run | {prod_min:.2} | {prod_med:.2} | {:.3e} |\n\nThe production run goes at {:.1} % of the bare loop's speed.",
        o.reps,
        spec.analysis.profile_every,
        c.observables_every,
        c.scene_every,
        c.state_every,
        n as f64 * steps as f64 / bare_med,
        n as f64 * steps as f64 / prod_med,
        100.0 * share
    );
    Ok(share)
}

/// What advancing runs together in vector lanes could gain (issue 23): the default network's
/// spring bands timed with the positions of one run and with those of 2, 4 and 8 runs
/// interleaved lane by lane (the band kernel unchanged over arrays that many times as long,
/// so each lane's arithmetic is a single run's), per band element and lane; the repetitions
/// are taken in turn. Returns the best gain of a lane layout over one run per pass.
fn lanes(o: &Options, md: &mut String) -> Result<f64, String> {
    let path = crate::root().join("data/hydra/default.toml");
    let spec = spec::hydra::HydraSpec::load(&path, &[]).map_err(|e| e.to_string())?;
    let net = model_build::build(&spec).map_err(|e| e.to_string())?;
    let mut springs = runner::springs_of(&net);
    let elements = springs
        .band_elements_for(net.bead_count())
        .ok_or("the default network has no spring bands")? as f64;
    let counts = [1usize, 2, 4, 8];
    // the same lane-steps for every layout: steps / lanes passes of `lanes` lanes
    let steps = o.hydra_steps.max(8);
    let mut timers: Vec<Box<dyn FnMut() -> Result<f64, String>>> = counts
        .iter()
        .map(|&l| {
            let x = net.positions.clone();
            let mut s = springs.clone();
            Box::new(move || Ok(s.time_band_lanes(&x, l, steps / l as u64)))
                as Box<dyn FnMut() -> Result<f64, String>>
        })
        .collect();
    let mut contenders: Vec<Timed<'_>> = timers.iter_mut().map(|t| &mut **t as Timed<'_>).collect();
    let mut times = rounds(o.hydra_reps, &mut contenders)?;
    let _ = writeln!(
        md,
        "\n## Runs in vector lanes\n\nThe default network's spring bands ({elements} band elements), timed with one run's positions and with those of 2, 4 and 8 runs interleaved lane by lane (slot s of run l at s · lanes + l: every band's arrays that many times as long, the band kernel unchanged, so each lane's arithmetic is exactly a single run's), {steps} lane-steps each, 1 thread; {} repetitions, taken in turn.\n\n| runs in lanes | min [ns] | median [ns] per band element and run | gain over one run (medians) |\n|---|---|---|---|",
        o.hydra_reps
    );
    let mut single = f64::NAN;
    let mut best: f64 = 0.0;
    for (&l, t) in counts.iter().zip(&mut times) {
        let (min, med) = stats(t);
        let per = |s: f64| s * 1e9 / ((steps / l as u64) as f64 * l as f64 * elements);
        if l == 1 {
            single = per(med);
        }
        let gain = single / per(med);
        best = best.max(gain);
        println!(
            "spring bands, {l} run(s) in lanes: min {:.2} ns, median {:.2} ns per element and run ({gain:.2}×)",
            per(min),
            per(med)
        );
        let _ = writeln!(
            md,
            "| {l} | {:.2} | {:.2} | {gain:.2}× |",
            per(min),
            per(med)
        );
    }
    let _ = writeln!(
        md,
        "\nA batch in lanes does every run's arithmetic as the run alone does it (the bit-identity a lane engine must keep), so it can only save what a layout saves: loop overheads, tails and misaligned loads. Here that is at most {best:.2}× on the spring pass, most of a step; the rest of a step is element-wise passes over the same arrays, which lanes make longer, not fewer. So a lane batch of runs cannot reach much more than {best:.2}× the throughput of the same runs one after the other on this machine."
    );
    Ok(best)
}
