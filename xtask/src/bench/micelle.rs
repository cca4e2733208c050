//! The micelle parts of `cargo xtask bench`: the default system, somersault on 1 and 2 threads
//! against LAMMPS serial and on 2 ranks, and the production run against the bare shear loop.

use super::{Options, Timed, lammps_log, pool, rounds, section_time, stats};
use std::cell::RefCell;
use std::fmt::Write;
use std::time::Instant;

/// The micelle ratios against LAMMPS on two cores (2 threads vs 2 ranks, medians), when
/// LAMMPS ran.
#[derive(Default)]
pub(super) struct Ratios {
    /// Monomer-steps per second of a whole step.
    pub step: Option<f64>,
    /// The pair forces alone: LAMMPS's `Pair` time per step over ours per evaluation.
    pub pair: Option<f64>,
}

/// The default system equilibrated (our capped warm-up plus 1000 steps, untimed) and, unless
/// `--no-lammps`, a LAMMPS input of `steps` steps from the same state in a temporary folder.
struct Prepared {
    sys: micelle::system::MicelleSystem,
    start: integrate::langevin::LangevinState,
    dir: std::path::PathBuf,
    lammps_note: String,
}

fn prepare(o: &Options) -> Result<Prepared, String> {
    let path = crate::root().join("data/micelle/default.toml");
    let spec = micelle::spec::MicelleSpec::load(&path, &[]).map_err(|e| e.to_string())?;
    let sys = micelle::build::build(&spec).map_err(|e| e.to_string())?;
    let mut sim = micelle::run::assemble(&sys, micelle::run::initial_state(&sys), None);
    sim.advance(sys.plan.warmup_steps)
        .map_err(|e| e.to_string())?;
    micelle::run::end_warmup(&mut sim, &sys);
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
    Ok(Prepared {
        sys,
        start,
        dir,
        lammps_note,
    })
}

/// LAMMPS's loop time of `in.micelle` in `dir` on `ranks` ranks, with the `Pair` row of its
/// timing pushed to `pair_times[ranks - 1]`.
fn lammps_run(
    dir: &std::path::Path,
    ranks: usize,
    pair_times: &RefCell<[Vec<f64>; 2]>,
) -> Result<f64, String> {
    let (t, log) = lammps_log(dir, "in.micelle", ranks)?;
    let pair = section_time(&log, "Pair")
        .ok_or_else(|| format!("LAMMPS ({ranks} ranks): no `Pair` row in its timing"))?;
    pair_times.borrow_mut()[ranks - 1].push(pair);
    Ok(t)
}

/// `--only pair`: the pair forces alone against LAMMPS's `Pair` time (whose runs are timed
/// here too, serial and on 2 ranks); prints the section.
pub(super) fn pair_only(o: &Options) -> Result<(), String> {
    let Prepared {
        sys, start, dir, ..
    } = prepare(o)?;
    let pair_times: RefCell<[Vec<f64>; 2]> = RefCell::default();
    if o.lammps {
        for _ in 0..o.reps {
            for ranks in [1, 2] {
                lammps_run(&dir, ranks, &pair_times)?;
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    let mut md = String::new();
    let ratio = pair_alone(
        &sys,
        &start,
        o.micelle_steps,
        o.reps,
        &pair_times.into_inner(),
        &mut md,
    )?;
    println!("{md}");
    if let Some(r) = ratio {
        println!("pair forces alone, LAMMPS (2 ranks) / somersault (2 threads): {r:.2}×");
    }
    Ok(())
}

pub(super) fn micelle(o: &Options, md: &mut String) -> Result<Ratios, String> {
    let Prepared {
        sys,
        start,
        dir,
        lammps_note,
    } = prepare(o)?;
    let n = sys.x.len();
    let steps = o.micelle_steps;
    let ours = || {
        let mut s = micelle::run::assemble(&sys, start.clone(), None);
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
    // LAMMPS's `Pair` section of each run's timing breakdown, per rank count
    let pair_times: RefCell<[Vec<f64>; 2]> = RefCell::default();
    let mut serial = || lammps_run(&dir, 1, &pair_times);
    let mut ranks_two = || lammps_run(&dir, 2, &pair_times);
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
    let mut ratios = Ratios::default();
    if let (Some(s1), Some(s2)) = (find("somersault, 1"), find("somersault, 2")) {
        let _ = writeln!(md, "\nsomersault 1 → 2 threads: {:.2}× faster.", s1 / s2);
        if let (Some(l1), Some(l2)) = (find("LAMMPS, 1"), find("LAMMPS, 2")) {
            let _ = writeln!(
                md,
                "somersault / LAMMPS speed: {:.2}× on one core (1 thread vs 1 rank), {:.2}× on two (2 threads vs 2 ranks).",
                l1 / s1,
                l2 / s2
            );
            ratios.step = Some(l2 / s2);
        }
    }
    let pair_times = pair_times.into_inner();
    ratios.pair = pair_alone(&sys, &start, steps, o.reps, &pair_times, md)?;
    Ok(ratios)
}

/// The pair forces alone, on 1 and 2 threads: `steps / 5` evaluations (at least one) on the
/// equilibrated state with its neighbour list current, as `LangevinSim` calls them each step
/// (positions into slot order, the two slab phases, forces back to particle order), against
/// LAMMPS's `Pair` time per step in the runs above; with the system's tables (the default
/// spec's, and LAMMPS's form) and with the analytic potentials (the spec without
/// `[potentials.table]`: the vector-lane loop). Returns LAMMPS's (2 ranks) over ours
/// (2 threads, the system's potentials), medians.
fn pair_alone(
    sys: &micelle::system::MicelleSystem,
    start: &integrate::langevin::LangevinState,
    steps: u64,
    reps: usize,
    lammps_pair: &[Vec<f64>; 2],
    md: &mut String,
) -> Result<Option<f64>, String> {
    use integrate::pair::forces::PairForces;
    use integrate::pair::potential::PairPotential;
    let evaluations = steps.div_ceil(5);
    let n = start.x.len();
    let mut sim = micelle::run::assemble(sys, start.clone(), None);
    sim.forces.rebuild(&start.x, &sim.bx);
    let entries = sim.forces.list.entries().len();
    let tabulated = sim.forces.table.iter().any(PairPotential::is_tabulated);
    // the same list, the potentials analytic
    let mut analytic = sim.forces.clone();
    for p in &mut analytic.table {
        *p = PairPotential::new(p.params);
    }
    let skip = vec![false; n];
    let timed = |forces: &mut PairForces, threads: usize| -> Result<f64, String> {
        let mut f = vec![[0.0; 3]; n];
        // the other workers kept polling between the regions, as `LangevinSim::advance` does
        pool(threads)?.install(|| {
            integrate::awake::awake(|| {
                let t0 = Instant::now();
                for _ in 0..evaluations {
                    forces.compute_with_current_list(&start.x, &skip, &mut f);
                }
                Ok(t0.elapsed().as_secs_f64() / evaluations as f64)
            })
        })
    };
    // [system's potentials, analytic] × [1, 2 threads], taken in turn
    let mut times = [[Vec::new(), Vec::new()], [Vec::new(), Vec::new()]];
    for _ in 0..reps {
        for (threads, t) in [1, 2].into_iter().zip(&mut times[0]) {
            t.push(timed(&mut sim.forces, threads)?);
        }
        if tabulated {
            for (threads, t) in [1, 2].into_iter().zip(&mut times[1]) {
                t.push(timed(&mut analytic, threads)?);
            }
        }
    }
    // how far the tables are from the analytic forces, on this state
    let (mut f_sys, mut f_exact) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
    sim.forces
        .compute_with_current_list(&start.x, &skip, &mut f_sys);
    analytic.compute_with_current_list(&start.x, &skip, &mut f_exact);
    let largest = |f: &[[f64; 3]]| f.iter().flatten().fold(0.0f64, |m, c| m.max(c.abs()));
    let deviation = f_sys
        .iter()
        .zip(&f_exact)
        .map(|(a, b)| (0..3).fold(0.0f64, |m, k| m.max((a[k] - b[k]).abs())))
        .fold(0.0f64, f64::max);
    let form = if tabulated { "tables" } else { "analytic" };
    let _ = writeln!(
        md,
        "\n### Pair forces alone\n\n{evaluations} evaluations of the pair forces on the equilibrated state with its neighbour list current ({entries} list entries, each pair once: {:.1} per monomer, skin included), as a step calls them (positions into slot order, the two slab phases, forces back to particle order, the pool's other workers polling between them as in a run); {reps} repetitions on each thread count, taken in turn. LAMMPS's figure is the `Pair` row of its timing breakdown in the runs above, per step. The system's potentials are evaluated from its {form}; the analytic rows evaluate the same potentials exactly (eq. 5.1–5.2, the spec without `[potentials.table]`), in vector lanes.\n\n| engine | min [ms/step] | median [ms/step] | ns per list entry (median) |\n|---|---|---|---|",
        entries as f64 / n as f64
    );
    let mut ours = Vec::new();
    let [system_rows, analytic_rows] = &mut times;
    for (label, rows) in [(form, system_rows), ("analytic", analytic_rows)] {
        for (threads, t) in [1, 2].into_iter().zip(rows.iter_mut()) {
            if t.is_empty() {
                continue;
            }
            let (min, med) = stats(t);
            let _ = writeln!(
                md,
                "| somersault ({label}), {threads} thread(s) | {:.3} | {:.3} | {:.2} |",
                1e3 * min,
                1e3 * med,
                1e9 * med * threads as f64 / entries as f64
            );
            println!(
                "micelle pair forces alone ({label}), {threads} thread(s): {:.3} ms per evaluation ({entries} entries)",
                1e3 * med
            );
            if label == form {
                ours.push(med);
            }
        }
    }
    let mut lammps = Vec::new();
    for (ranks, t) in [1, 2].into_iter().zip(lammps_pair) {
        if t.is_empty() {
            continue;
        }
        let (min, med) = stats(&mut t.clone());
        let _ = writeln!(
            md,
            "| LAMMPS `Pair` (tables), {ranks} MPI rank(s) | {:.3} | {:.3} | {:.2} |",
            1e3 * min / steps as f64,
            1e3 * med / steps as f64,
            1e9 * med * ranks as f64 / steps as f64 / entries as f64
        );
        lammps.push(med / steps as f64);
    }
    let _ = writeln!(
        md,
        "\nns per list entry counts core time (times the threads or ranks); LAMMPS's lists are its own (full neighbour pairs within cut-off + skin, Newton on), so its column uses our entry count as a common yardstick."
    );
    if tabulated {
        let _ = writeln!(
            md,
            "The tables' forces differ from the analytic ones on this state by at most {deviation:.2e} k_BT/σ per component (the largest component is {:.2e}).",
            largest(&f_exact)
        );
    }
    Ok((lammps.len() == 2).then(|| lammps[1] / ours[1]))
}

/// List builds in the last timed micelle repetition.
static BUILDS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// The production run against the bare loop, on 2 threads: the default spec's shear phase
/// (walls, layer thermostat) for `micelle_steps` steps from the same equilibrated state, bare
/// (`LangevinSim::advance` in one stretch) and through the runner with the default cadences,
/// recorded to an MCAP file with a checkpoint half way, as `somersault micelle run` records.
/// Returns the production run's share of the bare loop's speed (medians).
pub(super) fn production(o: &Options, md: &mut String) -> Result<f64, String> {
    use micelle::run::{MicelleRunOptions, assemble, end_warmup, initial_state, start_shear};
    let steps = o.micelle_steps;
    let path = crate::root().join("data/micelle/default.toml");
    let base = micelle::spec::MicelleSpec::load(&path, &[]).map_err(|e| e.to_string())?;
    // equilibrate for the warm-up plus 1000 steps (untimed), then shear for `steps`
    let equilibration = base.equilibration.warmup_steps + 1000;
    let sets = [
        format!("equilibration.steps={equilibration}"),
        format!("shear.steps={steps}"),
        "analysis.discard_steps=0".to_string(),
    ];
    let spec = micelle::spec::MicelleSpec::load(&path, &sets).map_err(|e| e.to_string())?;
    let sys = micelle::build::build(&spec).map_err(|e| e.to_string())?;
    let n = sys.x.len();
    let two = pool(2)?;
    let (start, reference, builds) = two.install(|| -> Result<_, String> {
        let mut sim = assemble(&sys, initial_state(&sys), None);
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
            let mut s = assemble(&sys, start.clone(), Some((&reference, builds)));
            start_shear(&mut s, &sys);
            let t0 = Instant::now();
            s.advance(steps).map_err(|e| e.to_string())?;
            Ok(t0.elapsed().as_secs_f64())
        })
    };
    let checkpoint = dir.join("production.ckpt");
    let mut production = || {
        two.install(|| {
            let cp = micelle::trajectory::MicelleCheckpoint {
                system: sys.clone(),
                frame: micelle::trajectory::MicelleFrame {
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
            let save: std::sync::Arc<runner::CheckpointFn<micelle::trajectory::MicelleCheckpoint>> =
                std::sync::Arc::new(move |cp| {
                    micelle::record::checkpoint::write(cp, &at).map_err(|e| Box::new(e) as _)
                });
            let options = MicelleRunOptions {
                checkpoint: Some(((equilibration + steps / 2).max(1), save)),
                ..Default::default()
            };
            let t0 = Instant::now();
            let mut rec =
                micelle::record::MicelleRecorder::create(&out, &sys, model_build::CODE_VERSION)
                    .map_err(|e| e.to_string())?;
            let done = micelle::run::resume(&cp, &mut rec, &options, &mut |_, _| {})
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
        "\n## Micelle production run\n\nThe same system's shear phase (frozen walls, moving top wall, layer thermostat), {steps} steps from a state equilibrated for {equilibration} steps (untimed), 2 threads; {} repetitions of each, taken in turn. The bare loop is `LangevinSim::advance` in one stretch; the production run is the runner as `somersault micelle run` drives it, with the default spec's cadences (a profile sample every {} steps, observables with chain statistics every {}, a scene every {}, the state every {} and at the end) recorded to an MCAP file, plus a checkpoint half way.\n\n| run | min [s] | median [s] | monomer-steps/s (median) |\n|---|---|---|---|\n| bare shear loop | {bare_min:.2} | {bare_med:.2} | {:.3e} |\n| production run | {prod_min:.2} | {prod_med:.2} | {:.3e} |\n\nThe production run goes at {:.1} % of the bare loop's speed.",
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
