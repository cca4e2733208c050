//! Physics tests of the engine against what is known exactly: a damped spring, a bead in Stokes
//! drag, a bead resting on the WCA floor, energy conservation without drag.
//! Tolerances come from the method's error, stated next to each assertion.

use integrate::floor::WcaFloor;
use integrate::force::{Force, ForceSet};
use integrate::gravity::ConstantForce;
use integrate::springs::HarmonicSprings;
use integrate::verlet::{DampedVerlet, ForceIndices};
use integrate::{State, VerletSim};

/// A bead on a spring to an anchored bead, along x: largest deviation from the analytic
/// damped oscillation over 0 ≤ t ≤ 10.
fn damped_spring_error(dt: f64, variant: ForceIndices) -> f64 {
    let (m, k, gamma, l0, u0) = (1.0, 4.0, 0.4, 1.0, 0.3);
    let mut springs = HarmonicSprings::new();
    springs.add(0, 1, k, l0, 0);
    let forces: Vec<Box<dyn Force>> = vec![Box::new(springs)];
    let integrator =
        DampedVerlet::new(dt, vec![m, m], vec![0.0, gamma], vec![true, false], variant);
    let state = State::at_rest(vec![[0.0; 3], [l0 + u0, 0.0, 0.0]]);
    let mut sim = VerletSim::new(state, integrator, ForceSet::new(forces), 1e6);
    let beta = gamma / (2.0 * m);
    let wd = (k / m - beta * beta).sqrt();
    let exact =
        |t: f64| (-beta * t).exp() * (u0 * (wd * t).cos() + beta * u0 / wd * (wd * t).sin());
    let steps = (10.0 / dt).round() as u64;
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        sim.step().expect("stable");
        let t = sim.state.time;
        worst = worst.max((sim.state.x[1][0] - l0 - exact(t)).abs());
    }
    worst
}

#[test]
fn damped_spring_matches_analytic_solution_with_second_order_error() {
    let e: Vec<f64> = [0.02, 0.01, 0.005]
        .iter()
        .map(|&dt| damped_spring_error(dt, ForceIndices::Corrected))
        .collect();
    // A second-order method: halving dt divides the error by 4 (asymptotically; allow 3.6–4.4).
    workspace_tests::assert_second_order(&e);
    assert!(e[2] < 1e-4, "error at dt = 0.005: {}", e[2]);
}

#[test]
fn printed_force_indices_are_first_order() {
    // Eq. 2.17 as printed uses F_{n-1} + F_n: the force lags a step, which makes the scheme
    // first order (halving dt only halves the error) and less accurate than the corrected one.
    let printed: Vec<f64> = [0.01, 0.005]
        .iter()
        .map(|&dt| damped_spring_error(dt, ForceIndices::AsPrinted))
        .collect();
    let corrected = damped_spring_error(0.01, ForceIndices::Corrected);
    let ratio = printed[0] / printed[1];
    assert!(
        (1.6..2.4).contains(&ratio),
        "printed errors {printed:?}, ratio {ratio}"
    );
    assert!(
        printed[0] > 10.0 * corrected,
        "printed {} vs corrected {corrected}",
        printed[0]
    );
}

#[test]
fn free_bead_in_stokes_drag_decays_exponentially() {
    let (m, gamma, v0, dt) = (2.0, 0.5, 1.5, 0.01);
    let integrator = DampedVerlet::new(
        dt,
        vec![m],
        vec![gamma],
        vec![false],
        ForceIndices::Corrected,
    );
    let mut state = State::at_rest(vec![[0.0; 3]]);
    state.v[0] = [v0, 0.0, 0.0];
    let mut sim = VerletSim::new(state, integrator, ForceSet::new(Vec::new()), 1e6);
    let steps = 800; // t = 8 = 2 m/γ
    sim.advance(steps, 0).expect("stable");
    let t = sim.state.time;
    let c = 0.5 * dt * gamma / m;
    let v_exact = v0 * (-gamma * t / m).exp();
    // The update multiplies v by (1 − c)/(1 + c) each step: ln of that is −2c − 2c³/3 − …, so
    // the relative error of v after time t is (γt/m)·c²/3 to leading order.
    let predicted = gamma * t / m * c * c / 3.0;
    let rel = (sim.state.v[0][0] - v_exact).abs() / v_exact;
    assert!(
        (rel - predicted).abs() <= 0.02 * predicted,
        "relative error {rel}, predicted {predicted}"
    );
    // Position: x = (m v0/γ)(1 − e^{−γt/m}) up to a relative O(c²).
    let x_exact = m * v0 / gamma * (1.0 - (-gamma * t / m).exp());
    assert!(
        (sim.state.x[0][0] - x_exact).abs() <= 2.0 * c * c * m * v0 / gamma,
        "x {} vs {x_exact}",
        sim.state.x[0][0]
    );
}

#[test]
fn bead_under_gravity_comes_to_rest_at_the_floor_minimum() {
    let floor = WcaFloor {
        height: 0.0,
        sigma: 0.2,
        epsilon: 1.0,
    };
    let weight = 0.01;
    let forces: Vec<Box<dyn Force>> = vec![
        Box::new(ConstantForce::new(vec![[0.0, 0.0, -weight]])),
        Box::new(floor),
    ];
    let integrator = DampedVerlet::new(
        0.001,
        vec![1.0],
        vec![2.0],
        vec![false],
        ForceIndices::Corrected,
    );
    let mut sim = VerletSim::new(
        State::at_rest(vec![[0.0, 0.0, 0.5]]),
        integrator,
        ForceSet::new(forces),
        1e6,
    );
    sim.advance(200_000, 1000).expect("stable");
    let h = sim.state.x[0][2];
    let (_, up) = floor.at(h);
    assert!(
        (up - weight).abs() < 1e-9,
        "floor force {up} vs weight {weight} at h = {h}"
    );
    assert!(sim.state.v[0][2].abs() < 1e-9);
    // Linearised about the WCA minimum r_c = 2^(1/6)σ: F ≈ κ (r_c − h), κ = U''(r_c) = 36·2^(2/3) ε/σ².
    let rc = floor.cutoff();
    let kappa = 36.0 * 2f64.powf(2.0 / 3.0) * floor.epsilon / floor.sigma.powi(2);
    let predicted = rc - weight / kappa;
    // The quadratic correction is of order (w/κ)² · U'''/U'' ~ (7e-6)² · 10/σ: well below 1e-8.
    assert!(
        (h - predicted).abs() < 1e-8,
        "h = {h}, linearised prediction {predicted}"
    );
}

/// Total energy of a small undamped tube (10 rings, no gravity, no floor force) over `steps`,
/// with the time step at `fraction` of the stability limit 2/ω_max; also returns ω_max·Δt.
fn undamped_tube_energy(fraction: f64, steps: u64) -> (Vec<f64>, f64, f64) {
    undamped_tube(fraction, steps, "corrected")
}

fn undamped_tube_energy_variant(fraction: f64, steps: u64, variant: &str) -> Vec<f64> {
    undamped_tube(fraction, steps, variant).0
}

fn undamped_tube(fraction: f64, steps: u64, variant: &str) -> (Vec<f64>, f64, f64) {
    let net = workspace_tests::default_network(&[
        &format!("integrator.force_indices={variant}"),
        "tube.rings=10",
        "tube.shoulder_rings=3",
        "tube.bead_mass=1.0",
        "environment.drag_scale=0",
        "environment.gravity=false",
        "environment.floor.epsilon=0",
        &format!("integrator.stability_fraction={fraction}"),
    ]);
    let mut sim = hydra::run::assemble(&net, Vec::new());
    let mut energies = Vec::with_capacity(steps as usize);
    for _ in 0..steps {
        if sim.step().is_err() {
            // only the printed scheme gets here: its energy grows without bound
            energies.push(f64::INFINITY);
            break;
        }
        energies.push(sim.kinetic_energy() + sim.potential_energy());
    }
    let omega_dt = 2.0 / net.report.stability_limit * net.plan.time_step;
    (energies, net.report.pose_energy, omega_dt)
}

#[test]
fn energy_is_conserved_without_drag_to_second_order() {
    let (e1, e0, omega_dt) = undamped_tube_energy(0.1, 100_000);
    let max_dev = e1.iter().map(|x| (x - e0).abs()).fold(0.0, f64::max) / e0;
    // Velocity Verlet is symplectic: the energy error is bounded, not growing. For a harmonic
    // mode of frequency ω its relative amplitude is (ωΔt)²/4 / (1 − (ωΔt)²/4); ω_max bounds
    // every mode, so (ω_max Δt)²/4 bounds the fluctuation (here ω_max Δt = 0.2: 1 %).
    let bound = omega_dt * omega_dt / 4.0 / (1.0 - omega_dt * omega_dt / 4.0);
    assert!(
        max_dev < bound,
        "relative energy fluctuation {max_dev} above (ω_max Δt)²/4 = {bound}"
    );
    // O(Δt²): over the same stretch of physical time, halving Δt divides the rms energy error by 4.
    let (e2, _, _) = undamped_tube_energy(0.05, 1_000);
    let rms =
        |e: &[f64]| (e.iter().map(|x| (x - e0).powi(2)).sum::<f64>() / e.len() as f64).sqrt() / e0;
    // (Over the first 500 steps the ratio is 4.00; later the two runs of this chaotic tube
    // differ in their trajectories, not only in their errors.)
    let (r1, r2) = (rms(&e1[..500]), rms(&e2[..1_000]));
    assert!(
        (3.6..4.4).contains(&(r1 / r2)),
        "rms energy errors {r1} and {r2} at dt and dt/2"
    );
    // No drift: over all 10⁵ steps the energy stays inside that O(Δt²) band (checked above),
    // while the first-order printed scheme leaves it within the same run length (its energy
    // grows until the run blows up, at step 27 143 here).
    let printed = undamped_tube_energy_variant(0.1, 100_000, "as_printed");
    let printed_dev = printed.iter().map(|x| (x - e0).abs()).fold(0.0, f64::max) / e0;
    assert!(
        printed_dev > bound,
        "the printed scheme stays within {bound}: {printed_dev}"
    );
    let drift = printed_dev;
    eprintln!(
        "energy: max deviation {max_dev:.3e} (bound {bound:.3e}), rms {r1:.3e} / {r2:.3e}, printed scheme {drift:.3e}"
    );
}

/// Every value of `a` has the bits of the same value in `b`.
fn same_bits(a: &[[f64; 3]], b: &[[f64; 3]]) -> bool {
    // a NaN's sign and payload are not part of the arithmetic's contract (the compiler may swap
    // the operands of a sum of two NaNs), so any NaN matches any NaN; every other value must
    // match bit for bit
    a.len() == b.len()
        && a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .all(|(p, q)| p.to_bits() == q.to_bits() || (p.is_nan() && q.is_nan()))
}

#[test]
fn stretches_of_fused_steps_give_the_same_bits_as_single_steps() {
    // the default network: drag, gravity, floor and anchored beads all in play; single steps
    // run per bead, a long stretch on coordinate arrays (every force has a column form), and a
    // stretch with columns switched off fuses the per-bead passes
    let net = workspace_tests::default_network(&[]);
    let mut single = hydra::run::assemble(&net, Vec::new());
    let mut fused = hydra::run::assemble(&net, Vec::new());
    let mut columns = hydra::run::assemble(&net, Vec::new());
    for _ in 0..257 {
        single.step().expect("single steps");
    }
    fused.integrator.use_columns = false;
    fused.advance_to(257).expect("fused stretch");
    let run = columns.integrator.run_columns(
        &mut columns.state,
        &mut columns.forces,
        257,
        integrate::FINITE_CHECK_EVERY,
        None,
    );
    assert_eq!(run, integrate::verlet::ColumnRun::Done);
    for (name, sim) in [("fused", &fused), ("columns", &columns)] {
        assert_eq!(sim.state.step, 257, "{name}");
        assert_eq!(
            sim.state.time.to_bits(),
            single.state.time.to_bits(),
            "{name}"
        );
        assert!(
            same_bits(&single.state.x, &sim.state.x),
            "{name}: positions differ"
        );
        assert!(
            same_bits(&single.state.v, &sim.state.v),
            "{name}: velocities differ"
        );
        assert!(
            same_bits(single.integrator.forces(), sim.integrator.forces()),
            "{name}: the forces differ"
        );
        assert!(
            same_bits(
                single.integrator.previous_forces(),
                sim.integrator.previous_forces()
            ),
            "{name}: the remembered forces differ"
        );
    }
    // and a later stretch through `advance_to` (columns again) continues with the same bits
    single.advance_to(600).expect("per-bead continuation");
    columns.advance_to(600).expect("columns continuation");
    assert!(same_bits(&single.state.x, &columns.state.x));
}

#[test]
fn a_force_without_a_column_form_keeps_the_run_per_bead() {
    struct Nudge;
    impl Force for Nudge {
        fn name(&self) -> &'static str {
            "nudge"
        }
        fn accumulate(&mut self, _x: &[[f64; 3]], f: &mut [[f64; 3]]) {
            f[3][0] += 1e-3;
        }
        fn energy(&self, x: &[[f64; 3]]) -> f64 {
            -1e-3 * x[3][0]
        }
    }
    let net = workspace_tests::default_network(&[]);
    let mut sim = hydra::run::assemble(&net, vec![Box::new(Nudge)]);
    let before = sim.state.clone();
    let run = sim.integrator.run_columns(
        &mut sim.state,
        &mut sim.forces,
        100,
        integrate::FINITE_CHECK_EVERY,
        None,
    );
    assert_eq!(run, integrate::verlet::ColumnRun::Unavailable);
    assert_eq!(
        sim.state, before,
        "an unavailable column run changed the state"
    );
    sim.advance_to(100).expect("per-bead run");
    assert_eq!(sim.state.step, 100);
}

#[test]
fn a_blow_up_on_columns_is_caught_at_the_step_and_bead_of_the_per_bead_path() {
    // a time step far beyond the stiffest spring's stability limit
    let net = workspace_tests::default_network(&[]);
    let blow = |columns: bool| {
        let mut sim = hydra::run::assemble(&net, Vec::new());
        sim.integrator.dt *= 40.0;
        sim.integrator.use_columns = columns;
        let err = sim.advance_to(100_000).expect_err("blows up");
        (err, sim.state)
    };
    let (on_columns, state_c) = blow(true);
    let (per_bead, state_b) = blow(false);
    assert_eq!(on_columns, per_bead);
    assert_eq!(on_columns.step % integrate::FINITE_CHECK_EVERY, 0);
    assert!(
        same_bits(&state_c.x, &state_b.x),
        "the states at the blow-up differ"
    );
    assert!(
        same_bits(&state_c.v, &state_b.v),
        "the velocities at the blow-up differ"
    );
}

#[test]
fn bounds_checked_inside_a_column_run_stop_it_where_the_per_bead_checks_do() {
    // `advance` checks the bounds on the coordinate arrays without leaving them; it must
    // report the step, bead and state that stepping per bead with the checks outside reports
    let net = workspace_tests::default_network(&[]);
    let run = |columns: bool, bound: f64| {
        let mut sim = hydra::run::assemble(&net, Vec::new());
        sim.integrator.use_columns = columns;
        sim.bound = bound;
        // past the contraction (the extent then grows as the tube rises), with checks counted
        // from a step that is not a multiple of the check interval
        sim.advance_to(1_037).expect("the contraction");
        let result = sim.advance(5_000, 100);
        (result, sim.state)
    };
    // a bound the run stays inside, then one the rising tube leaves within the stretch
    let extent = |x: &[[f64; 3]]| {
        x.iter()
            .map(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt())
            .fold(0.0, f64::max)
    };
    let (ok, state) = run(true, 1e6);
    ok.expect("a generous bound holds");
    assert_eq!(state.step, 6_037);
    let (_, reference) = run(false, 1e6);
    assert!(same_bits(&state.x, &reference.x), "the stretches differ");
    // the bound: between the largest extent of the checks so far and the first check that
    // beats it (after the first check, when the run ever beats its first checks)
    let mut probe = hydra::run::assemble(&net, Vec::new());
    probe.advance_to(1_037).expect("the contraction");
    let extents: Vec<f64> = (1..=50)
        .map(|k| {
            probe.advance_to(1_037 + 100 * k).expect("per-bead run");
            extent(&probe.state.x)
        })
        .collect();
    let record = (1..extents.len())
        .find(|&j| extents[j] > extents[..j].iter().copied().fold(0.0, f64::max))
        .expect("the rising tube reaches further than at its first checks");
    let before = extents[..record].iter().copied().fold(0.0, f64::max);
    let tight = 0.5 * (before + extents[record]);
    let (on_columns, state_c) = run(true, tight);
    let (per_bead, state_b) = run(false, tight);
    let (on_columns, per_bead) = (
        on_columns.expect_err("beyond the bound"),
        per_bead.expect_err("beyond the bound"),
    );
    assert_eq!(on_columns, per_bead);
    assert_eq!(on_columns.step, 1_037 + 100 * (record as u64 + 1));
    assert!(same_bits(&state_c.x, &state_b.x), "the states differ");
    assert!(same_bits(&state_c.v, &state_b.v), "the velocities differ");
}

#[test]
fn column_forces_give_the_bits_of_per_bead_forces() {
    let n = 80u32;
    let x: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let t = f64::from(i);
            [(0.7 * t).sin(), (0.3 * t).cos() + 0.02 * t, 0.2 + 0.05 * t]
        })
        .collect();
    let mut springs = small_tube(n / 4, 4);
    springs.add(2, 33, 1.5, 0.8, 0); // generic
    assert!(
        springs.bead_order(n as usize).is_some(),
        "the tube keeps the natural order"
    );
    let g: Vec<[f64; 3]> = (0..n).map(|i| [0.0, 1e-3 * f64::from(i), -0.2]).collect();
    let floor = WcaFloor {
        height: 0.0,
        sigma: 0.5,
        epsilon: 1.0,
    };
    let sets: [Vec<Box<dyn Force>>; 3] = [
        // gravity folded into the springs' pass
        vec![
            Box::new(springs.clone()),
            Box::new(ConstantForce::new(g.clone())),
            Box::new(floor),
        ],
        // springs assign, the floor adds
        vec![Box::new(springs.clone()), Box::new(floor)],
        // the floor assigns (the default: zero, then add), gravity and springs add
        vec![
            Box::new(floor),
            Box::new(ConstantForce::new(g.clone())),
            Box::new(springs.clone()),
        ],
    ];
    for (q, set) in sets.into_iter().enumerate() {
        let mut set = ForceSet::new(set);
        assert!(set.has_columns());
        let mut per_bead = vec![[7.0; 3]; n as usize];
        set.compute(&x, &mut per_bead);
        let cols: [Vec<f64>; 3] = std::array::from_fn(|c| x.iter().map(|p| p[c]).collect());
        let mut f: [Vec<f64>; 3] = std::array::from_fn(|_| vec![7.0; n as usize]);
        let [fx, fy, fz] = &mut f;
        assert!(set.compute_columns([&cols[0], &cols[1], &cols[2]], [fx, fy, fz]));
        let joined: Vec<[f64; 3]> = (0..n as usize)
            .map(|i| [f[0][i], f[1][i], f[2][i]])
            .collect();
        assert!(
            per_bead.iter().any(|f| f[2] > 1.0),
            "no bead touches the floor"
        );
        assert!(
            same_bits(&per_bead, &joined),
            "set {q}: column forces differ"
        );
        // columns in the springs' own order, as an integrator keeps them for a run
        let (mut order, mut slot_of) = (Vec::new(), Vec::new());
        assert!(
            set.agree_order(n as usize, &mut order, &mut slot_of),
            "set {q}: no order"
        );
        let cols: [Vec<f64>; 3] =
            std::array::from_fn(|c| order.iter().map(|&b| x[b as usize][c]).collect());
        let mut f: [Vec<f64>; 3] = std::array::from_fn(|_| vec![7.0; n as usize]);
        let [fx, fy, fz] = &mut f;
        assert!(set.compute_columns([&cols[0], &cols[1], &cols[2]], [fx, fy, fz]));
        let mut joined = vec![[0.0; 3]; n as usize];
        for (s, &b) in order.iter().enumerate() {
            joined[b as usize] = [f[0][s], f[1][s], f[2][s]];
        }
        assert!(
            same_bits(&per_bead, &joined),
            "set {q}: ordered column forces differ"
        );
        set.natural_order();
    }
}

/// Springs of a tube of `rings` rings of `per_ring` beads numbered ring by ring: ring edges
/// (closing each ring), axial and one diagonal family, with two stiffness regions.
fn small_tube(rings: u32, per_ring: u32) -> HarmonicSprings {
    let mut springs = HarmonicSprings::new();
    let bead = |r: u32, p: u32| r * per_ring + p % per_ring;
    for r in 0..rings {
        let k = if r < rings / 4 { 3.0 } else { 1.0 };
        for p in 0..per_ring {
            springs.add(bead(r, p), bead(r, p + 1), k, 0.4, 0);
            if r + 1 < rings {
                springs.add(bead(r, p), bead(r + 1, p), k, 0.5, 0);
                springs.add(bead(r, p), bead(r + 1, p + 1), k, 0.64, 0);
            }
        }
    }
    springs
}

#[test]
fn a_tube_numbered_ring_by_ring_is_evaluated_position_by_position_in_dense_bands() {
    // rings enough that each family, the ring-closing ones too, fills a band
    let (rings, per_ring) = (20u32, 5u32);
    let n = (rings * per_ring) as usize;
    let mut springs = small_tube(rings, per_ring);
    let order = springs.bead_order(n).expect("a permuted order").to_vec();
    let expected: Vec<u32> = (0..per_ring)
        .flat_map(|p| (0..rings).map(move |r| r * per_ring + p))
        .collect();
    assert_eq!(order, expected);
    let x: Vec<[f64; 3]> = (0..n)
        .map(|i| [i as f64 * 0.1, (i as f64).sin(), 0.0])
        .collect();
    let mut f = vec![[0.0; 3]; n];
    springs.assign(&x, &mut f);
    assert_eq!(
        springs.banded_fraction(),
        Some(1.0),
        "a spring left the bands"
    );
    // the natural order needs generic springs where rings close; the plan has none
    let default = workspace_tests::default_network(&[]);
    let mut tube = hydra::run::springs_of(&default);
    let order = tube
        .bead_order(default.bead_count())
        .expect("the default tube is permuted");
    assert_eq!(
        order[1], 10,
        "slot 1 is the next ring's bead at the same position"
    );
    let mut f = vec![[0.0; 3]; default.bead_count()];
    tube.assign(&default.positions, &mut f);
    assert_eq!(tube.banded_fraction(), Some(1.0));
}

/// A force with a column form that takes only the natural order keeps a run's columns in it:
/// the run still gives the bits of the per-bead path.
#[test]
fn a_force_that_takes_only_the_natural_order_keeps_the_columns_natural() {
    struct Pull;
    impl Force for Pull {
        fn name(&self) -> &'static str {
            "pull"
        }
        fn accumulate(&mut self, _x: &[[f64; 3]], f: &mut [[f64; 3]]) {
            f[7][0] += 1e-3;
        }
        fn columns(&mut self) -> Option<&mut dyn integrate::columns::ColumnForce> {
            Some(self)
        }
        fn energy(&self, x: &[[f64; 3]]) -> f64 {
            -1e-3 * x[7][0]
        }
    }
    impl integrate::columns::ColumnForce for Pull {
        fn accumulate_columns(
            &mut self,
            _x: integrate::columns::Columns<'_>,
            f: integrate::columns::ColumnsMut<'_>,
        ) {
            f[0][7] += 1e-3;
        }
    }
    let net = workspace_tests::default_network(&[]);
    let mut sim = hydra::run::assemble(&net, vec![Box::new(Pull)]);
    let (mut order, mut slot_of) = (Vec::new(), Vec::new());
    assert!(
        !sim.forces
            .agree_order(net.bead_count(), &mut order, &mut slot_of)
    );
    let mut single = hydra::run::assemble(&net, vec![Box::new(Pull)]);
    single.integrator.use_columns = false;
    sim.advance_to(300).expect("columns");
    single.advance_to(300).expect("per bead");
    assert!(same_bits(&sim.state.x, &single.state.x));
    assert!(same_bits(&sim.state.v, &single.state.v));
}

/// The springs' banded evaluation against the direct sum of each spring's force: a 60-bead
/// chain with dense offset families (bands), sparse ones, a repeated pair and a zero-length
/// pair (generic), at irregular positions. Both sum the same terms in different orders, so
/// they agree to rounding: a few ulps of the largest force.
#[test]
fn banded_springs_equal_the_direct_sum_of_spring_forces() {
    let n = 60u32;
    let x: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let t = f64::from(i);
            [
                t.sin() * 1.3,
                (0.7 * t).cos() + 0.05 * t,
                0.1 * t + (1.9 * t).sin(),
            ]
        })
        .collect();
    let mut springs = HarmonicSprings::new();
    let mut added = Vec::new();
    let mut add = |s: &mut HarmonicSprings, i: u32, j: u32| {
        let k = 1.0 + 0.37 * f64::from((i * 7 + j) % 11);
        let rest = 0.2 + 0.05 * f64::from((i + 3 * j) % 13);
        s.add(i, j, k, rest, 0);
        added.push((i, j));
    };
    for d in [1, 4, 9] {
        for i in 0..n - d {
            if (i + d) % 7 != 3 {
                add(&mut springs, i, i + d);
            }
        }
    }
    for i in (0..n - 23).step_by(5) {
        add(&mut springs, i + 23, i); // sparse family, written high → low
    }
    add(&mut springs, 2, 3); // repeats a band pair
    springs.add(5, 5, 100.0, 1.0, 0); // zero length, k l₀ = 100: no force, no NaN
    added.push((5, 5));
    let mut banded = vec![[0.0; 3]; n as usize];
    springs.assign(&x, &mut banded);
    assert!(
        springs
            .banded_fraction()
            .is_some_and(|b| b > 0.8 && b < 1.0)
    );
    let mut direct = vec![[0.0; 3]; n as usize];
    for (s, &(i, j)) in added.iter().enumerate() {
        let f = springs.force_on_first(&x, s);
        for c in 0..3 {
            direct[i as usize][c] += f[c];
            direct[j as usize][c] -= f[c];
        }
    }
    let scale = direct.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = banded
        .iter()
        .flatten()
        .zip(direct.iter().flatten())
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(banded.iter().flatten().all(|v| v.is_finite()));
    assert!(
        worst <= 16.0 * f64::EPSILON * scale,
        "worst {worst:e} of {scale:e}"
    );
    // a clone (its buffer elsewhere in memory) evaluates to the same bits; accumulate adds
    let mut clone = springs.clone();
    let mut again = vec![[1.0; 3]; n as usize];
    clone.accumulate(&x, &mut again);
    for (a, b) in again.iter().flatten().zip(banded.iter().flatten()) {
        assert_eq!(*a, 1.0 + b);
    }
}

#[test]
fn gravity_folded_into_the_springs_pass_gives_the_bits_of_separate_passes() {
    // a set of springs, gravity, floor computes f = springs, then f += g in the springs' final
    // pass (Force::assign_plus); the sums are the same in the same order, so the bits must be
    // those of assigning the springs and then adding gravity and the floor one by one
    let n = 40u32;
    let x: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let t = f64::from(i);
            [(0.9 * t).sin(), (0.4 * t).cos() + 0.02 * t, 0.3 + 0.04 * t]
        })
        .collect();
    let mut springs = HarmonicSprings::new();
    for d in [1, 3] {
        for i in 0..n - d {
            springs.add(i, i + d, 2.0 + f64::from(i % 5), 0.3, 0);
        }
    }
    springs.add(0, 37, 1.5, 0.8, 0); // generic
    let g: Vec<[f64; 3]> = (0..n)
        .map(|i| [1e-3 * f64::from(i), 0.0, -0.1 - 1e-2 * f64::from(i % 3)])
        .collect();
    let floor = WcaFloor {
        height: 0.0,
        sigma: 0.5,
        epsilon: 1.0,
    };
    let mut set = ForceSet::new(vec![
        Box::new(springs.clone()),
        Box::new(ConstantForce::new(g.clone())),
        Box::new(floor),
    ]);
    let mut folded = vec![[7.0; 3]; n as usize];
    set.compute(&x, &mut folded);
    let mut separate = vec![[7.0; 3]; n as usize];
    springs.assign(&x, &mut separate);
    ConstantForce::new(g).accumulate(&x, &mut separate);
    let mut floor = floor;
    floor.accumulate(&x, &mut separate);
    assert!(
        separate.iter().any(|f| f[2] > 1.0),
        "no bead touches the floor"
    );
    for (a, b) in folded.iter().flatten().zip(separate.iter().flatten()) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
}
