//! The Hydra parts of `cargo xtask bench`: the default network against LAMMPS serial, its
//! profile, the 32-run sweep on 1 and 2 threads, the spring bands in vector lanes, and the
//! model variants' cost per run.

use super::{Options, Timed, lammps_loop, pool, rounds, stats};
use std::fmt::Write;
use std::time::Instant;

pub(super) fn hydra(o: &Options, md: &mut String) -> Result<Option<f64>, String> {
    let path = crate::root().join("data/hydra/default.toml");
    let spec = hydra::spec::HydraSpec::load(&path, &[]).map_err(|e| e.to_string())?;
    let net = hydra::build::build(&spec).map_err(|e| e.to_string())?;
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
        let mut sim = hydra::run::assemble(&net, Vec::new());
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
pub(super) fn hydra_profile(
    net: &hydra::network::Network,
    steps: u64,
    median: f64,
    md: &mut String,
) {
    use integrate::force::Force;
    let mut springs = hydra::run::springs_of(net);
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

/// A phase-diagram sweep of 32 runs (4 α × 8 density excesses), one run per thread.
pub(super) fn sweep(o: &Options, md: &mut String) -> Result<Option<f64>, String> {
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
            let spec = hydra::spec::HydraSpec::load(&path, &sets).map_err(|e| e.to_string())?;
            nets.push(hydra::build::build(&spec).map_err(|e| e.to_string())?);
        }
    }
    let sweep = || {
        let t0 = Instant::now();
        nets.par_iter().try_for_each(|net| {
            let mut sink = hydra::trajectory::MemorySink::default();
            hydra::run::run(net, &mut sink, &Default::default(), &mut |_, _| {})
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

/// What advancing runs together in vector lanes could gain (issue 23): the default network's
/// spring bands timed with the positions of one run and with those of 2, 4 and 8 runs
/// interleaved lane by lane (the band kernel unchanged over arrays that many times as long,
/// so each lane's arithmetic is a single run's), per band element and lane; the repetitions
/// are taken in turn. Returns the best gain of a lane layout over one run per pass.
pub(super) fn lanes(o: &Options, md: &mut String) -> Result<f64, String> {
    let path = crate::root().join("data/hydra/default.toml");
    let spec = hydra::spec::HydraSpec::load(&path, &[]).map_err(|e| e.to_string())?;
    let net = hydra::build::build(&spec).map_err(|e| e.to_string())?;
    let mut springs = hydra::run::springs_of(&net);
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

/// What each model variant of `data/reproduce/variants.toml` costs per run: the default spec
/// with the variant's overrides, 100 su of its bare loop (3 repetitions, taken in turn), and
/// the cost of a full 2 000 su run extrapolated from it, against the base spec.
pub(super) fn variants(md: &mut String) -> Result<(), String> {
    let v = crate::reproduce::variants::Variants::load(
        &crate::root().join("data/reproduce/variants.toml"),
    )?;
    let path = crate::root().join("data/hydra/default.toml");
    let span = 100.0;
    let mut nets = Vec::new();
    for var in &v.variant {
        let spec = hydra::spec::HydraSpec::load(&path, &var.sets).map_err(|e| e.to_string())?;
        let net = hydra::build::build(&spec).map_err(|e| e.to_string())?;
        nets.push((var.name.clone(), net));
    }
    let mut timers: Vec<Box<dyn FnMut() -> Result<f64, String> + '_>> = nets
        .iter()
        .map(|(_, net)| {
            let steps = (span / net.plan.time_step).round() as u64;
            Box::new(move || {
                let mut sim = hydra::run::assemble(net, Vec::new());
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
