//! somersault against LAMMPS (Debian's `lammps`, binary `lmp`; `scripts/test` installs it):
//! the same micelle configuration gives the same pair energy and forces in both engines.

use integrate::pair::forces::PairForces;
use integrate::simbox::SimBox;
use std::path::Path;
use std::process::Command;

fn lmp() -> String {
    std::env::var("SOMERSAULT_LMP").unwrap_or_else(|_| "lmp".into())
}

/// Runs LAMMPS on `script` in `dir`, returning its log.
fn run_lammps(dir: &Path, script: &str) -> String {
    let out = Command::new(lmp())
        .current_dir(dir)
        .args(["-in", script, "-log", "log.lammps", "-screen", "none"])
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run LAMMPS ({}): {e}; install Debian's `lammps` (scripts/test does)",
                lmp()
            )
        });
    let log = std::fs::read_to_string(dir.join("log.lammps")).unwrap_or_default();
    assert!(out.status.success(), "LAMMPS failed:\n{log}");
    log
}

#[test]
fn micelle_energy_and_forces_agree_with_lammps() {
    let spec = workspace_tests::small_micelle_spec(&[
        "equilibration.steps=1500",
        "equilibration.warmup_steps=1000",
        "shear.steps=0",
        "analysis.discard_steps=0",
        "output.state_every=0",
        "output.scene_every=0",
    ]);
    let sys = micelle::build::build(&spec).expect("build");
    let mut mem = micelle::trajectory::MicelleMemory::default();
    micelle::run::run(&sys, &mut mem, &Default::default(), &mut |_, _| {}).expect("equilibrate");
    let frame = mem.states.last().expect("state");
    // fold into the box exactly as the data file does, then evaluate analytically
    let bx = SimBox {
        lengths: sys.box_lengths,
        periodic: [true; 3],
    };
    let x: Vec<[f64; 3]> = frame
        .x
        .iter()
        .map(|p| {
            let mut q = *p;
            bx.wrap(&mut q);
            q
        })
        .collect();
    let like = lammps::micelle::potential(&sys.like, sys.shift);
    let cross = lammps::micelle::potential(&sys.cross, sys.shift);
    let mut pair = PairForces::new(
        sys.types.clone(),
        2,
        vec![like.clone(), cross.clone(), cross, like],
        sys.plan.skin,
    );
    let n = x.len();
    let mut f = vec![[0.0; 3]; n];
    pair.compute(&x, &bx, &vec![false; n], &mut f);
    let energy = pair.energy(&x, &bx);

    let dir = std::env::temp_dir().join(format!("somersault-lammps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    lammps::write(
        &dir,
        "micelle.data",
        &lammps::micelle::data_file(&sys, &x, &frame.v),
    )
    .expect("data");
    lammps::write(&dir, "micelle.table", &lammps::micelle::table_file(&sys)).expect("table");
    lammps::write(&dir, "in.forces", &lammps::micelle::forces_script(&sys)).expect("script");
    let log = run_lammps(&dir, "in.forces");
    // thermo: a header line "Step PotEng", then "0 <pe>"
    let pe: f64 = log
        .lines()
        .skip_while(|l| !l.trim_start().starts_with("Step"))
        .nth(1)
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no potential energy in the LAMMPS log:\n{log}"));
    let dump = std::fs::read_to_string(dir.join("forces.dump")).expect("forces.dump");
    let mut theirs = vec![[f64::NAN; 3]; n];
    for line in dump
        .lines()
        .skip_while(|l| !l.starts_with("ITEM: ATOMS"))
        .skip(1)
    {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|t| t.parse().expect("number"))
            .collect();
        theirs[v[0] as usize - 1] = [v[1], v[2], v[3]];
    }
    let rms = (f
        .iter()
        .map(|a| a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let worst = f
        .iter()
        .zip(&theirs)
        .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
        .fold(0.0, f64::max);
    eprintln!(
        "{n} monomers: energy somersault {energy:.12e}, LAMMPS {pe:.12e} (relative {:.2e}); worst force component difference {worst:.3e} = {:.2e} of the RMS force {rms:.3}",
        (pe - energy).abs() / energy.abs(),
        worst / rms
    );
    // LAMMPS interpolates its spline table (20 000 points in r): error ~ h⁴ f⁗, far below 1e-6
    assert!(
        (pe - energy).abs() <= 1e-6 * energy.abs(),
        "energy: {energy} vs {pe}"
    );
    assert!(
        worst <= 1e-6 * rms,
        "forces differ by {worst} (RMS force {rms})"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn default_hydra_tip_trajectory_agrees_with_lammps() {
    let net = workspace_tests::default_network(&[]);
    lammps::hydra::check(&net).expect("exportable");
    let every = 500u64;
    let steps = net.plan.steps;
    let dir = std::env::temp_dir().join(format!("somersault-lammps-hydra-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    lammps::write(&dir, "hydra.data", &lammps::hydra::data_file(&net)).expect("data");
    lammps::write(
        &dir,
        "in.hydra",
        &lammps::hydra::input_script(&net, steps, every),
    )
    .expect("script");
    run_lammps(&dir, "in.hydra");
    let text = std::fs::read_to_string(dir.join("tip.txt")).expect("tip.txt");
    let theirs: Vec<(u64, [f64; 3])> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .map(|t| t.parse().expect("number"))
                .collect();
            (v[0] as u64, [v[1], v[2], v[3]])
        })
        .collect();
    // somersault, same network and time step, the tip sampled at the same steps
    let mut sim = hydra::run::assemble(&net, Vec::new());
    let basal = net.basal_ring();
    let tip = |x: &[[f64; 3]]| {
        let mut m = [0.0; 3];
        for b in basal.clone() {
            for k in 0..3 {
                m[k] += x[b][k] / basal.len() as f64;
            }
        }
        m
    };
    let length = net.report.length;
    let (mut worst, mut at) = (0.0f64, 0u64);
    let mut compared = 0;
    for (step, t) in &theirs {
        while sim.state.step < *step {
            sim.step().expect("step");
        }
        let ours = tip(&sim.state.x);
        let d =
            ((ours[0] - t[0]).powi(2) + (ours[1] - t[1]).powi(2) + (ours[2] - t[2]).powi(2)).sqrt();
        if d > worst {
            (worst, at) = (d, *step);
        }
        compared += 1;
    }
    eprintln!(
        "{compared} tip samples over {steps} steps: largest distance {worst:.4e} su at step {at} = {:.3e} of the body length {length}",
        worst / length
    );
    assert!(compared > 700, "only {compared} samples");
    // the engines differ in how drag enters velocity Verlet, an O(Δt) difference
    assert!(worst < 0.01 * length, "tips {worst} su apart at step {at}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn exported_micelle_shear_phase_runs_in_lammps_with_the_walls_moving() {
    // a small system, equilibrated briefly by somersault, exported from its last state
    let spec = workspace_tests::small_micelle_spec(&[
        "equilibration.steps=3000",
        "equilibration.warmup_steps=1000",
        "output.state_every=500",
    ]);
    let sys = micelle::build::build(&spec).expect("build");
    let mut mem = micelle::trajectory::MicelleMemory::default();
    let options = micelle::run::MicelleRunOptions {
        steps: Some(3000),
        ..Default::default()
    };
    micelle::run::run(&sys, &mut mem, &options, &mut |_, _| {}).expect("run");
    let last = mem.states.last().expect("a state");
    let dir = std::env::temp_dir().join(format!("somersault-shear-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let steps = 400;
    lammps::write(
        &dir,
        "micelle.data",
        &lammps::micelle::data_file(&sys, &last.x, &last.v),
    )
    .expect("data");
    lammps::write(&dir, "micelle.table", &lammps::micelle::table_file(&sys)).expect("table");
    lammps::write(
        &dir,
        "in.micelle",
        &lammps::micelle::input_script(&sys, 100, 100, 7),
    )
    .expect("in.micelle");
    lammps::write(
        &dir,
        "in.shear",
        &lammps::micelle::shear_script(
            &sys,
            steps,
            steps,
            7,
            &lammps::micelle::ShearExport::of(&sys),
        ),
    )
    .expect("in.shear");
    run_lammps(&dir, "in.micelle");
    let log = run_lammps(&dir, "in.shear");
    // thermo: "Step c_flow PotEng KinEng c_top_vx c_bottom_vx c_top_com[1]", then one line per output
    let rows: Vec<Vec<f64>> = log
        .lines()
        .skip_while(|l| !l.trim_start().starts_with("Step"))
        .skip(1)
        .take_while(|l| !l.starts_with("Loop time"))
        .map(|l| {
            l.split_whitespace()
                .filter_map(|v| v.parse().ok())
                .collect()
        })
        .collect();
    let end = rows
        .last()
        .unwrap_or_else(|| panic!("no thermo output:\n{log}"));
    assert_eq!(end[0], steps as f64, "the shear run did not finish:\n{log}");
    let u = sys.plan.top_wall_velocity;
    assert!(u > 0.0);
    // the walls move as solids: the top at the wall velocity, the bottom at rest
    assert!(
        (end[4] - u).abs() <= 1e-9 * u,
        "top wall vx {} vs {u}",
        end[4]
    );
    assert!(end[5].abs() <= 1e-12, "bottom wall vx {}", end[5]);
    // the centre of mass (unwrapped) of the top wall moved by u t
    let moved = end[6] - rows[0][6];
    let expected = u * steps as f64 * sys.plan.dt;
    assert!(
        (moved - expected).abs() <= 1e-6 * expected,
        "top wall moved {moved}, expected {expected}"
    );
    assert!(
        end[1].is_finite() && end[1] > 0.0,
        "flow temperature {}",
        end[1]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `lmp -in script` on `ranks` MPI ranks in `dir` (mpirun from Debian's openmpi-bin).
fn run_lammps_ranks(dir: &Path, script: &str, ranks: usize) -> String {
    let out = Command::new("mpirun")
        .current_dir(dir)
        .args(["--allow-run-as-root", "--oversubscribe", "-np"])
        .arg(ranks.to_string())
        .arg(lmp())
        .args(["-in", script, "-log", "log.lammps", "-screen", "none"])
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run mpirun: {e}; install Debian's `openmpi-bin` (scripts/test does)")
        });
    let log = std::fs::read_to_string(dir.join("log.lammps")).unwrap_or_default();
    assert!(
        out.status.success(),
        "LAMMPS on {ranks} ranks failed:\n{log}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    log
}

/// The blocks of a `fix ave/chunk` or `fix ave/time` file: for each block, the rows'
/// columns after the row number.
fn lammps_blocks(text: &str) -> Vec<Vec<Vec<f64>>> {
    let mut blocks: Vec<Vec<Vec<f64>>> = Vec::new();
    let mut left = 0;
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let v: Vec<f64> = line
            .split_whitespace()
            .filter_map(|c| c.parse().ok())
            .collect();
        if left == 0 {
            // a block header: step, rows (and a count for chunks)
            left = v.get(1).map_or(0, |n| *n as usize);
            blocks.push(Vec::new());
        } else if let Some(b) = blocks.last_mut() {
            b.push(v[1..].to_vec());
            left -= 1;
        }
    }
    blocks
}

#[test]
fn exported_shear_on_two_ranks_gives_our_layer_profiles_within_their_run_to_run_scatter() {
    // a small box, sheared fast enough that the flow stands out of the noise; friction 1 so
    // that the thermal velocities forget the start within the run
    let spec = workspace_tests::small_micelle_spec(&[
        "equilibration.steps=2000",
        "equilibration.warmup_steps=1000",
        "shear.steps=8000",
        "shear.shear_rate=0.1",
        "dynamics.friction=1.0",
        "analysis.discard_steps=0",
        "output.observables_every=1000",
        "output.state_every=0",
        "output.scene_every=0",
    ]);
    let sys = micelle::build::build(&spec).expect("build");
    let equilibration = sys.plan.equilibration_steps;
    // our run up to the start of the shear, kept as a checkpoint
    let start = workspace_tests::micelle_checkpoint_at(&sys, equilibration);
    // the shear twice from there with independent noise (seeds 1 and 2): our run-to-run scatter
    let ours = |seed: u64| {
        let mut cp = start.clone();
        cp.system.seed = seed;
        let mut mem = micelle::trajectory::MicelleMemory::default();
        micelle::run::resume(
            &cp,
            &mut mem,
            &micelle::run::MicelleRunOptions::default(),
            &mut |_, _| {},
        )
        .expect("shear");
        let blocks: Vec<_> = mem
            .observables
            .into_iter()
            .filter(|o| o.profile_samples > 0)
            .collect();
        assert_eq!(blocks.len(), 8, "a block every 1000 shear steps");
        blocks
    };
    let (a, b) = (ours(1), ours(2));
    // LAMMPS on 2 ranks from the same state
    let dir = std::env::temp_dir().join(format!("somersault-profiles-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let f = &start.frame;
    lammps::write(
        &dir,
        "equilibrated.data",
        &lammps::micelle::data_file(&sys, &f.x, &f.v),
    )
    .expect("data");
    lammps::write(&dir, "micelle.table", &lammps::micelle::table_file(&sys)).expect("table");
    let export = lammps::micelle::ShearExport::of(&sys);
    assert_eq!(
        export.thermostat,
        Some((true, 1)),
        "the default layer thermostat"
    );
    let steps = sys.plan.shear_steps;
    lammps::write(
        &dir,
        "in.shear",
        &lammps::micelle::shear_script(&sys, steps, steps, 11, &export),
    )
    .expect("in.shear");
    run_lammps_ranks(&dir, "in.shear", 2);
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).expect(name);
    let chunks = lammps_blocks(&read("profile.chunk"));
    let temps = lammps_blocks(&read("temperature.profile"));
    let layers = sys.plan.layers;
    assert_eq!(chunks.len(), 8, "8 blocks of layer profiles");
    assert!(chunks.iter().chain(&temps).all(|b| b.len() == layers));
    // run means per layer: ours (two seeds) and LAMMPS's (columns: centre, count, vx, density)
    let mean = |rows: &dyn Fn(usize) -> Vec<f64>| -> Vec<f64> {
        let n = 8.0;
        (0..layers)
            .map(|k| (0..8).map(|j| rows(j)[k]).sum::<f64>() / n)
            .collect()
    };
    let ours_vx =
        |o: &[micelle::trajectory::MicelleObservables]| mean(&|j: usize| o[j].layer_vx.clone());
    let ours_rho = |o: &[micelle::trajectory::MicelleObservables]| {
        mean(&|j: usize| o[j].layer_density.clone())
    };
    let lmp_col = |c: usize| mean(&|j: usize| chunks[j].iter().map(|r| r[c]).collect());
    let (vx_a, vx_b, vx_l) = (ours_vx(&a), ours_vx(&b), lmp_col(2));
    let (rho_a, rho_b, rho_l) = (ours_rho(&a), ours_rho(&b), lmp_col(3));
    // LAMMPS's profile is one more independent run if its squared distance from ours is of
    // the size of ours from our second run: the ratio of the two sums over layers is then
    // F-distributed with (layers, layers) degrees of freedom; 10 is beyond its 99.9 % point
    // for 11 layers (7.8), leaving room for neighbouring layers not being independent
    let ratio = |x: &[f64], y: &[f64], l: &[f64]| {
        let d2 = |p: &[f64], q: &[f64]| p.iter().zip(q).map(|(p, q)| (p - q).powi(2)).sum::<f64>();
        d2(x, l) / d2(x, y)
    };
    let u = sys.plan.top_wall_velocity;
    eprintln!("layer vx, ours (seeds 1, 2) and LAMMPS, wall at {u}:");
    for k in 0..layers {
        eprintln!(
            "  {k:2}: {:+.4} {:+.4} {:+.4}   density {:.4} {:.4} {:.4}",
            vx_a[k], vx_b[k], vx_l[k], rho_a[k], rho_b[k], rho_l[k]
        );
    }
    let (rv, rr) = (ratio(&vx_a, &vx_b, &vx_l), ratio(&rho_a, &rho_b, &rho_l));
    eprintln!("distance ratios: vx {rv:.2}, density {rr:.2}");
    assert!(
        rv < 10.0,
        "LAMMPS's vx profile is {rv:.1}× as far from ours as ours from ours"
    );
    assert!(
        rr < 10.0,
        "LAMMPS's density profile is {rr:.1}× as far from ours as ours from ours"
    );
    // the flow is there: the top layers are faster than the bottom ones, in both
    let top = |v: &[f64]| v[layers - 3..].iter().sum::<f64>() - v[..3].iter().sum::<f64>();
    assert!(
        top(&vx_a) > 0.5 * u && top(&vx_l) > 0.5 * u,
        "no shear flow"
    );
    // the layer thermostat sets each layer's temperature (3 N_L degrees of freedom) to k_BT
    // at every step, in both engines
    for (k, t) in mean(&|j: usize| temps[j].iter().map(|r| r[0]).collect())
        .iter()
        .enumerate()
    {
        assert!((t - sys.kt).abs() < 1e-9, "LAMMPS layer {k}: T = {t}");
    }
    for (k, t) in mean(&|j: usize| a[j].layer_temperature.clone())
        .iter()
        .enumerate()
    {
        assert!((t - sys.kt).abs() < 1e-9, "our layer {k}: T = {t}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
