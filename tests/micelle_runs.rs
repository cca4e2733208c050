//! Micelle engine (chapter 5): Langevin equipartition, the layer thermostat, forces as the
//! gradient of the potentials, Newton's third law, neighbour lists against brute force, thread
//! independence, walls, bit-identical resume. The layer stress is in `micelle_stress.rs`.

use integrate::Vec3;
use integrate::langevin::{LangevinParams, LangevinSim, LangevinState, zone};
use integrate::layers::{LayerThermostat, Layers, ThermostatMode};
use integrate::noise::NoiseSource;
use integrate::pair::forces::PairForces;
use integrate::pair::potential::{CutoffShift, PairParams, PairPotential};
use integrate::simbox::SimBox;
use micelle::trajectory::{MicelleCheckpoint, MicelleMemory};
use workspace_tests::micelles::{
    cross, default_spec, like, no_interactions, periodic_cube, run_small, small_spec, uniform,
    uniform_positions,
};

#[test]
fn langevin_without_interactions_gives_equipartition() {
    let n = 2000;
    let bx = periodic_cube(20.0);
    let x = uniform_positions(n, 20.0, 7);
    let forces = no_interactions(n);
    let kt = 1.7;
    let params = LangevinParams {
        dt: 0.01,
        friction: 1.0,
        kt,
        mass: 2.0,
    };
    let state = LangevinState {
        x,
        v: vec![[0.0; 3]; n],
        zone: vec![zone::FREE; n],
        step: 0,
        time: 0.0,
    };
    let mut sim = LangevinSim::new(state, forces, bx, params, NoiseSource::new(3, 1), None);
    // from rest: 10 relaxation times (m/Γ = 2) of burn-in
    for _ in 0..2000 {
        sim.step().expect("step");
    }
    let (mut sum, mut samples) = (0.0, 0);
    for k in 0..20_000 {
        sim.step().expect("step");
        // samples one relaxation time apart are nearly independent
        if k % 200 == 0 {
            let ke: f64 = sim
                .state
                .v
                .iter()
                .map(|v| 0.5 * params.mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))
                .sum();
            sum += ke / n as f64;
            samples += 1;
        }
    }
    let mean = sum / samples as f64;
    // per-particle kinetic energy has standard deviation sqrt(3/2) kT; n particles and
    // `samples` (correlation e^-1 between neighbours, so at most ~2x fewer independent ones)
    let sigma = (1.5f64).sqrt() * kt / ((n * samples) as f64 / 2.0).sqrt();
    assert!(
        (mean - 1.5 * kt).abs() < 4.0 * sigma,
        "<KE> = {mean}, expected {} ± {sigma}",
        1.5 * kt
    );
}

#[test]
fn layer_thermostat_sets_each_layer_temperature_and_keeps_the_flow() {
    let layers = Layers {
        z0: 2.5,
        thickness: 1.0,
        count: 25,
    };
    let mut seed = 11;
    let n = 5000;
    let x: Vec<Vec3> = (0..n)
        .map(|_| {
            [
                90.0 * uniform(&mut seed),
                30.0 * uniform(&mut seed),
                2.5 + 25.0 * uniform(&mut seed),
            ]
        })
        .collect();
    // a linear shear flow plus hot, anisotropic thermal motion
    let v0: Vec<Vec3> = x
        .iter()
        .map(|p| {
            [
                0.01 * (p[2] - 2.5) + 3.0 * (uniform(&mut seed) - 0.5),
                2.0 * (uniform(&mut seed) - 0.5),
                1.0 * (uniform(&mut seed) - 0.5),
            ]
        })
        .collect();
    let free = vec![true; n];
    let mean_flow = |v: &[Vec3]| {
        let mut m = integrate::layers::LayerMoments::default();
        m.gather(&layers, &x, v, &free);
        (0..25)
            .map(|k| (m.mean_velocity(k), m.relative_v2(k), m.count[k]))
            .collect::<Vec<_>>()
    };
    let before = mean_flow(&v0);
    let mut v = v0.clone();
    LayerThermostat::new(layers, ThermostatMode::Relative, 1).apply(&x, &mut v, &free, 1.0, 1.0);
    let after = mean_flow(&v);
    for k in 0..25 {
        let (u0, _, n0) = before[k];
        let (u1, rel, n1) = after[k];
        assert_eq!(n0, n1);
        for a in 0..3 {
            assert!((u0[a] - u1[a]).abs() < 1e-12, "layer {k}: flow changed");
        }
        // eq. 5.6: ½ Σ m w² = 3/2 N_L kT
        let t = rel / (3.0 * n1 as f64);
        assert!((t - 1.0).abs() < 1e-12, "layer {k}: T = {t}");
    }
    // the printed form rescales the whole velocity, flow included
    let mut w = v0.clone();
    LayerThermostat::new(layers, ThermostatMode::AsPrinted, 1).apply(&x, &mut w, &free, 1.0, 1.0);
    let printed = mean_flow(&w);
    assert!((printed[24].0[0] - before[24].0[0]).abs() > 1e-3);
}

#[test]
fn pair_forces_are_minus_the_gradient_of_the_potentials() {
    for params in [like(), cross()] {
        for shift in [CutoffShift::None, CutoffShift::Energy, CutoffShift::Force] {
            let p = PairPotential::new(PairParams { shift, ..params });
            let mut r = 0.9;
            while r < params.cutoff - 0.01 {
                let h = 1e-5 * r;
                let fd = -(p.energy(r + h) - p.energy(r - h)) / (2.0 * h);
                let f = p.force_over_r(r * r) * r;
                // central differences: error ~ h² V'''/6, relative ~1e-9 here; round-off
                // ε |V| / h; both far below 1e-6 of the force scale at this r
                let scale = f.abs().max(p.raw(r).1.abs()).max(1e-3);
                assert!(
                    (fd - f).abs() <= 1e-6 * scale,
                    "{params:?} {shift:?} r = {r}: F = {f}, -dV/dr = {fd}"
                );
                r += 0.037;
            }
            if shift == CutoffShift::Force {
                let rc = params.cutoff;
                assert!(p.energy(rc - 1e-9).abs() < 1e-6);
                assert!(p.force_over_r((rc - 1e-9) * (rc - 1e-9)).abs() < 1e-6);
            }
        }
    }
}

#[test]
fn list_forces_equal_brute_force_and_sum_to_zero() {
    // one slab (serial), slabs around a periodic axis (an even number, and the odd cell count
    // rounded down), and slabs along an axis without wrap-around
    for (lengths, periodic, slabs) in [
        ([20.0, 17.0, 16.0], [true; 3], 1),
        ([42.0, 11.0, 11.0], [true; 3], 8),
        ([37.0, 11.0, 12.0], [true, true, false], 6),
        ([37.0, 11.0, 12.0], [false, true, true], 7),
    ] {
        check_list_forces(SimBox { lengths, periodic }, slabs);
    }
}

/// List forces against a sum over all pairs, Newton's third law, and the same bits on 1, 2
/// and 3 threads.
fn check_list_forces(bx: SimBox, slabs: usize) {
    let mut seed = 5;
    let mut x: Vec<Vec3> = Vec::new();
    let target = (0.11 * bx.volume()) as usize;
    while x.len() < target {
        let p = [0, 1, 2].map(|k| bx.lengths[k] * uniform(&mut seed));
        if x.iter().all(|q| {
            let d = bx.delta(&p, q);
            d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > 0.95 * 0.95
        }) {
            x.push(p);
        }
    }
    let n = x.len();
    let types: Vec<u8> = (0..n).map(|i| (i % 2) as u8).collect();
    let (l, c) = (PairPotential::new(like()), PairPotential::new(cross()));
    // analytic potentials (the vector-lane loop), the same with a third, absent type (which
    // the lane loop does not take: the scalar loop, same formula), and tabulated ones
    let analytic = vec![l.clone(), c.clone(), c.clone(), l.clone()];
    let (lt, ct) = (tabulated(like()), tabulated(cross()));
    let tables = vec![lt.clone(), ct.clone(), ct.clone(), lt.clone()];
    let three_types: Vec<PairPotential> = (0..9)
        .map(|k| match (k / 3, k % 3) {
            (0, 0) | (1, 1) | (2, 2) => l.clone(),
            _ => c.clone(),
        })
        .collect();
    let on = |table: &[PairPotential], threads: usize| {
        let nt = if table.len() == 9 { 3 } else { 2 };
        let mut forces = PairForces::new(types.clone(), nt, table.to_vec(), 0.4);
        let mut f = vec![[0.0; 3]; n];
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| forces.compute(&x, &bx, &vec![false; n], &mut f));
        assert_eq!(forces.list.slabs(), slabs, "{bx:?}");
        f
    };
    let f = on(&analytic, 1);
    for threads in [2, 3] {
        assert!(
            f == on(&analytic, threads),
            "{threads} threads differ from one ({bx:?})"
        );
    }
    assert!(
        f == on(&three_types, 1),
        "the lane loop and the scalar loop differ ({bx:?})"
    );
    let ft = on(&tables, 1);
    assert!(
        ft == on(&tables, 2),
        "tabulated: 2 threads differ from one ({bx:?})"
    );
    let mut total = [0.0; 3];
    let mut scale = 0.0f64;
    for i in 0..n {
        let mut brute = [0.0; 3];
        // the tables' error per pair: 1e-6 of max(|F|, k_BT/σ) (`tables_match_...`)
        let mut table_error = 0.0;
        for j in 0..n {
            if i == j {
                continue;
            }
            let mut d = [0, 1, 2].map(|a| x[i][a] - x[j][a]);
            for a in 0..3 {
                if bx.periodic[a] {
                    d[a] -= bx.lengths[a] * (d[a] / bx.lengths[a]).round();
                }
            }
            let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let p = if types[i] == types[j] { &l } else { &c };
            let s = p.force_over_r(r2);
            for a in 0..3 {
                brute[a] += s * d[a];
            }
            if r2 < p.cutoff2 {
                table_error += 1e-6 * (s * r2.sqrt()).abs().max(1.0);
            }
        }
        let m = brute.iter().map(|c| c.abs()).fold(0.0, f64::max).max(1.0);
        scale = scale.max(m);
        for a in 0..3 {
            // same pairs, summation in another order: round-off only
            assert!(
                (f[i][a] - brute[a]).abs() <= 1e-10 * m,
                "{bx:?} monomer {i}: list {:?} vs brute {brute:?}",
                f[i]
            );
            assert!(
                (ft[i][a] - brute[a]).abs() <= table_error,
                "{bx:?} monomer {i}: tabulated {:?} vs brute {brute:?}",
                ft[i]
            );
            total[a] += f[i][a];
        }
    }
    for a in 0..3 {
        assert!(total[a].abs() <= 1e-9 * scale * n as f64, "Σ F = {total:?}");
    }
}

#[test]
fn same_spec_and_seed_give_identical_trajectories_with_one_and_two_threads() {
    let spec = small_spec();
    let with = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| run_small(&spec))
    };
    let (one, two) = (with(1), with(2));
    assert!(one.states.len() >= 3);
    assert_eq!(one.states, two.states);
    assert_eq!(one.observables, two.observables);
    // and the shear phase really ran with walls
    let last = one.states.last().expect("state");
    assert!(last.zone.contains(&zone::TOP));
    assert!(last.zone.contains(&zone::BOTTOM));
}

#[test]
fn a_stretch_of_steps_with_the_workers_awake_gives_the_bits_of_single_steps() {
    let spec = small_spec();
    let sys = micelle::build::build(&spec).expect("build");
    let start = micelle::run::initial_state(&sys);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let (single, stretch) = pool.install(|| {
        let mut single = micelle::run::assemble(&sys, start.clone(), None);
        let mut stretch = micelle::run::assemble(&sys, start.clone(), None);
        for sim in [&mut single, &mut stretch] {
            sim.force_cap = Some(sys.plan.warmup_force_cap);
            sim.refresh();
        }
        for _ in 0..300 {
            single.step().expect("step");
        }
        stretch.advance(300).expect("stretch");
        (single.state, stretch.state)
    });
    assert_eq!(stretch.step, 300);
    assert_eq!(single, stretch);
}

#[test]
fn a_wall_frozen_monomer_moves_exactly_with_its_wall() {
    let spec = small_spec();
    let sys = micelle::build::build(&spec).expect("build");
    let state = LangevinState {
        x: sys.x.clone(),
        v: sys.v.clone(),
        zone: vec![zone::FREE; sys.x.len()],
        step: sys.plan.equilibration_steps,
        time: 0.0,
    };
    // assemble at the first shear step, then freeze the walls as the runner does
    let mut sim = micelle::run::assemble(&sys, state, None);
    sim.start_walls(integrate::langevin::Walls {
        thickness: sys.plan.wall_thickness,
        top_velocity: sys.plan.top_wall_velocity,
    });
    let top = sim
        .state
        .zone
        .iter()
        .position(|z| *z == zone::TOP)
        .expect("top");
    let bottom = sim
        .state
        .zone
        .iter()
        .position(|z| *z == zone::BOTTOM)
        .expect("bottom");
    let (x_top, x_bottom) = (sim.state.x[top], sim.state.x[bottom]);
    let steps = 40;
    for _ in 0..steps {
        sim.step().expect("step");
    }
    let dt = sys.plan.dt;
    let lx = sys.box_lengths[0];
    let mut expected = x_top[0];
    for _ in 0..steps {
        // two half drifts per step, folded into the box as the integrator does
        expected += 0.5 * dt * sys.plan.top_wall_velocity;
        expected += 0.5 * dt * sys.plan.top_wall_velocity;
    }
    expected -= lx * (expected / lx).floor();
    let moved = sim.state.x[top];
    assert!(
        (moved[0] - expected).abs() < 1e-12,
        "{moved:?} vs {expected}"
    );
    assert_eq!(moved[1], x_top[1]);
    assert_eq!(moved[2], x_top[2]);
    assert_eq!(sim.state.x[bottom], x_bottom);
    assert_eq!(sim.state.v[top], [sys.plan.top_wall_velocity, 0.0, 0.0]);
}

#[test]
fn a_resumed_micelle_run_is_bit_identical() {
    let spec = small_spec();
    let sys = micelle::build::build(&spec).expect("build");
    let saved: std::sync::Arc<std::sync::Mutex<Vec<MicelleCheckpoint>>> = Default::default();
    let keep = saved.clone();
    let options = micelle::run::MicelleRunOptions {
        steps: None,
        stop: None,
        checkpoint: Some((
            100,
            std::sync::Arc::new(move |cp: &MicelleCheckpoint| {
                keep.lock().expect("lock").push(cp.clone());
                Ok(())
            }),
        )),
    };
    let mut whole = MicelleMemory::default();
    micelle::run::run(&sys, &mut whole, &options, &mut |_, _| {}).expect("run");
    let cps = saved.lock().expect("lock").clone();
    // inside the warm-up, at the start of the shear, inside the shear
    assert_eq!(
        cps.iter().map(|c| c.frame.step).collect::<Vec<_>>(),
        vec![100, 200, 300]
    );
    for cp in &cps {
        // through the file format, as `somersault micelle resume` does
        let path = std::env::temp_dir().join(format!(
            "somersault-micelle-{}-{}.ckpt",
            std::process::id(),
            cp.frame.step
        ));
        micelle::record::checkpoint::write(cp, &path).expect("write");
        let back = micelle::record::checkpoint::read(&path).expect("read");
        let _ = std::fs::remove_file(&path);
        let mut resumed = MicelleMemory::default();
        micelle::run::resume(&back, &mut resumed, &Default::default(), &mut |_, _| {})
            .expect("resume");
        let from = cp.frame.step;
        let tail: Vec<_> = whole
            .states
            .iter()
            .filter(|s| s.step > from)
            .cloned()
            .collect();
        assert_eq!(resumed.states, tail, "states after step {from}");
        let obs: Vec<_> = whole
            .observables
            .iter()
            .filter(|o| o.step > from)
            .cloned()
            .collect();
        assert_eq!(resumed.observables, obs, "observables after step {from}");
    }
}

#[test]
fn the_default_spec_builds_equal_numbers_of_a_and_b_without_overlaps() {
    let spec = default_spec(&[]);
    let sys = micelle::build::build(&spec).expect("build");
    let n = sys.x.len();
    assert_eq!(n, 12960); // 0.160 × 90 × 30 × 30
    let a = sys.types.iter().filter(|t| **t == 0).count();
    assert_eq!(2 * a, n);
    let stats = micelle::chains::bonds(
        &sys.x,
        &vec![0; n]
            .iter()
            .enumerate()
            .map(|(i, _)| (i % 2) as u8)
            .collect::<Vec<_>>(),
        sys.box_lengths,
        [true; 3],
        spec.system.min_separation,
    );
    assert!(
        stats.is_empty(),
        "{} A-B pairs closer than min_separation",
        stats.len()
    );
}

/// The default spec's tables of `params` (data/micelle/default.toml).
fn tabulated(params: PairParams) -> PairPotential {
    PairPotential::tabulated(params, 0.6, 1.5, 4096, 1024)
}

#[test]
fn the_lane_exponential_is_within_two_units_in_the_last_place() {
    use integrate::pair::potential::exp_nonpositive;
    let mut worst = 0.0f64;
    let mut x = 0.0f64;
    // every scale of the argument: the Yukawa terms take r/R from 0 to about 20
    while x > -708.0 {
        for y in [x, x - 1e-3 * x.abs()] {
            if y < -708.0 {
                continue;
            }
            let (e, exact) = (exp_nonpositive(y), y.exp());
            // the library's exp is within a unit of the exact value; ε |exact| is one unit in
            // the last place of the result within a factor 2
            let ulps = ((e - exact) / (exact * f64::EPSILON)).abs();
            worst = worst.max(ulps);
        }
        x = if x == 0.0 { -1e-12 } else { x * 1.0007 - 1e-3 };
    }
    assert_eq!(exp_nonpositive(0.0), 1.0);
    assert!(exp_nonpositive(-800.0) >= 0.0 && exp_nonpositive(-800.0) < 1e-300);
    assert!(worst <= 2.0, "worst error {worst} ulp");
    eprintln!("exp_nonpositive: worst error {worst:.2} ulp");
}

#[test]
fn tables_match_the_analytic_potentials() {
    for params in [like(), cross()] {
        let exact = PairPotential::new(params);
        let table = PairPotential::tabulated(params, 0.6, 1.5, 4096, 1024);
        let (mut worst_f, mut worst_e, mut at) = (0.0f64, 0.0f64, 0.0);
        let mut r = 0.6;
        while r < params.cutoff {
            let (f, g) = (exact.force_over_r(r * r), table.force_over_r(r * r));
            let (e, h) = (exact.energy(r), table.energy(r));
            // relative to the force and energy at this distance, floored at the thermal scales
            // k_BT/σ and k_BT (the force crosses zero at the A–B bond length)
            let ef = (f - g).abs() * r / (f.abs() * r).max(1.0);
            if ef > worst_f {
                (worst_f, at) = (ef, r);
            }
            worst_e = worst_e.max((e - h).abs() / e.abs().max(1.0));
            r += 0.000_731;
        }
        // cubic Hermite: error <= h⁴ max|f⁗| / 384. For the A–B force f(s) ≈ 24 ε s⁻¹³ the
        // bound is 2e-9 kT/σ near the bond length (s = 1.13, h = 4.6e-4) and 5e-8 just past
        // the split (s = 2.25, h = 0.02); 1e-6 leaves room for the Yukawa terms and round-off
        assert!(
            worst_f < 1e-6,
            "{params:?}: force error {worst_f:e} at r = {at}"
        );
        assert!(worst_e < 1e-6, "{params:?}: energy error {worst_e:e}");
        eprintln!("{params:?}: worst relative force error {worst_f:e}, energy {worst_e:e}");
    }
}
