//! Physics tests of the split dissipative sub-flows (`integrate::dissipation`): Kelvin–Voigt
//! dashpots against the analytic spring–dashpot oscillator (order, stability at η Δt/m ≫ 1,
//! the dissipated energy), momentum conservation, anisotropic drag against exact exponential
//! decays, and the model variants' spec fields as built.
//! Tolerances come from the method's error, stated next to each assertion.

use integrate::dissipation::{AxialDrag, Dashpot, Dissipation};
use integrate::force::{Force, ForceSet};
use integrate::springs::HarmonicSprings;
use integrate::verlet::{DampedVerlet, ForceIndices};
use integrate::{State, VerletSim};

/// x(t) of m ẍ + c ẋ + k x = 0 with x(0) = u0, ẋ(0) = 0 (under-, critically or overdamped).
fn oscillator(m: f64, c: f64, k: f64, u0: f64, t: f64) -> f64 {
    let beta = c / (2.0 * m);
    let w0 = (k / m).sqrt();
    if beta < w0 {
        let wd = (w0 * w0 - beta * beta).sqrt();
        (-beta * t).exp() * u0 * ((wd * t).cos() + beta / wd * (wd * t).sin())
    } else if beta > w0 {
        let s = (beta * beta - w0 * w0).sqrt();
        let (r1, r2) = (-beta + s, -beta - s);
        // x = A e^{r1 t} + B e^{r2 t}, A + B = u0, r1 A + r2 B = 0
        let a = -r2 * u0 / (r1 - r2);
        let b = r1 * u0 / (r1 - r2);
        a * (r1 * t).exp() + b * (r2 * t).exp()
    } else {
        u0 * (1.0 + beta * t) * (-beta * t).exp()
    }
}

/// A free bead on a spring with a dashpot to an anchored bead, along x.
fn spring_dashpot(dt: f64, m: f64, k: f64, eta: f64) -> VerletSim {
    let (l0, u0) = (1.0, 0.3);
    let mut springs = HarmonicSprings::new();
    springs.add(0, 1, k, l0, 0);
    let forces: Vec<Box<dyn Force>> = vec![Box::new(springs)];
    let mut integrator = DampedVerlet::new(
        dt,
        vec![m, m],
        vec![0.0, 0.0],
        vec![true, false],
        ForceIndices::Corrected,
    );
    integrator.set_dissipation(Dissipation::new(
        vec![Dashpot { i: 0, j: 1, eta }],
        None,
        &[m, m],
        &[true, false],
    ));
    let state = State::at_rest(vec![[0.0; 3], [l0 + u0, 0.0, 0.0]]);
    VerletSim::new(state, integrator, ForceSet::new(forces), 1e6)
}

/// Largest deviation from the analytic solution over 0 ≤ t ≤ `t_end`.
fn dashpot_error(dt: f64, m: f64, k: f64, eta: f64, t_end: f64) -> f64 {
    let mut sim = spring_dashpot(dt, m, k, eta);
    let steps = (t_end / dt).round() as u64;
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        sim.step().expect("stable");
        let exact = oscillator(m, eta, k, 0.3, sim.state.time);
        worst = worst.max((sim.state.x[1][0] - 1.0 - exact).abs());
    }
    worst
}

#[test]
fn a_spring_dashpot_follows_the_analytic_solution_to_second_order() {
    let e: Vec<f64> = [0.02, 0.01, 0.005]
        .iter()
        .map(|&dt| dashpot_error(dt, 1.0, 4.0, 0.4, 10.0))
        .collect();
    // A second-order method: halving dt divides the error by 4 (asymptotically; allow 3.6–4.4).
    workspace_tests::assert_second_order(&e);
    assert!(e[2] < 1e-4, "error at dt = 0.005: {}", e[2]);
}

#[test]
fn a_stiff_dashpot_is_stable_far_beyond_the_explicit_limit() {
    // η w Δt/2 = 50 (w = 1/m): an explicit dashpot force is unstable above η Δt/m = 2. The
    // exact sub-flows are stable at any η: the energy only falls and the bead never overshoots
    // the rest length. What the splitting does not keep there is the overdamped drift speed:
    // the half sweeps remove the velocity a step builds, so the bead creeps at Δt F/2m instead
    // of F/η (docs/model.md §10; the build reports η w Δt/2 and the auto step keeps it small).
    let (m, k, eta, dt) = (1.0, 4.0, 1000.0, 0.05);
    let mut sim = spring_dashpot(dt, m, k, eta);
    let mut energy = sim.kinetic_energy() + sim.potential_energy();
    for _ in 0..4000 {
        sim.step().expect("stable");
        let e = sim.kinetic_energy() + sim.potential_energy();
        assert!(
            e <= energy * (1.0 + 1e-12),
            "energy rose from {energy} to {e}"
        );
        energy = e;
        assert!(
            sim.state.x[1][0] > 1.0,
            "overshoot to {}",
            sim.state.x[1][0]
        );
    }
    // the creep speed of the split scheme: Δt F/2m per unit time, with F = k u
    let u = sim.state.x[1][0] - 1.0;
    let creep = (k * dt / (2.0 * m)) * 200.0; // rate × time
    let expect = 0.3 * (-creep).exp();
    assert!(
        (u - expect).abs() < 0.05 * expect,
        "u {u}, split-scheme creep {expect}"
    );
}

#[test]
fn the_dissipated_energy_closes_the_energy_balance() {
    // E_kin + E_pot + (energy the sweeps removed) stays at E_0 to the Verlet energy error
    // (O((ωΔt)²) of the oscillation energy, ω = 2, Δt = 0.005: ≈ 1e-4 relative), and the
    // removed energy equals ∫ η u² dt of the recorded dashpot power (trapezoid, O(Δt²)).
    let (m, k, eta, dt) = (1.0, 4.0, 0.4, 0.005);
    let mut sim = spring_dashpot(dt, m, k, eta);
    let e0 = sim.potential_energy();
    let power = |sim: &VerletSim| {
        sim.integrator
            .dissipation()
            .expect("dashpots")
            .dashpot_power(&sim.state.x, &sim.state.v)
    };
    let mut integral = 0.0;
    let mut p_prev = power(&sim);
    for _ in 0..2000 {
        sim.step().expect("stable");
        let p = power(&sim);
        integral += 0.5 * dt * (p_prev + p);
        p_prev = p;
    }
    let removed = sim.integrator.dissipation().expect("dashpots").dissipated();
    let balance = sim.kinetic_energy() + sim.potential_energy() + removed;
    assert!(removed > 0.5 * e0, "removed {removed} of {e0}");
    assert!(
        (balance - e0).abs() < 2e-4 * e0,
        "E0 {e0}, balance {balance}"
    );
    assert!(
        (integral - removed).abs() < 2e-4 * e0,
        "∫ηu²dt = {integral}, removed {removed}"
    );
}

/// A straight tube of `rings` rings of `per_ring` beads along x (radius 0.5, spacing 1).
fn tube(rings: usize, per_ring: usize) -> Vec<[f64; 3]> {
    let mut x = Vec::new();
    for r in 0..rings {
        for j in 0..per_ring {
            let phi = std::f64::consts::TAU * j as f64 / per_ring as f64;
            x.push([r as f64, 0.5 * phi.cos(), 0.5 * phi.sin()]);
        }
    }
    x
}

#[test]
fn dashpots_conserve_momentum_and_only_remove_kinetic_energy() {
    let (rings, per_ring, m) = (4, 6, 0.7);
    let x = tube(rings, per_ring);
    let n = x.len();
    let mut springs = HarmonicSprings::new();
    let mut pots = Vec::new();
    for a in 0..n {
        for b in a + 1..n {
            let d = (0..3)
                .map(|k| (x[a][k] - x[b][k]).powi(2))
                .sum::<f64>()
                .sqrt();
            if d < 1.2 {
                springs.add(a as u32, b as u32, 3.0, d, 0);
                pots.push(Dashpot {
                    i: a as u32,
                    j: b as u32,
                    eta: 2.5,
                });
            }
        }
    }
    let mass = vec![m; n];
    let free = vec![false; n];
    let mut integrator = DampedVerlet::new(
        0.01,
        mass.clone(),
        vec![0.0; n],
        free.clone(),
        ForceIndices::Corrected,
    );
    integrator.set_dissipation(Dissipation::new(pots, None, &mass, &free));
    let mut state = State::at_rest(x);
    // deterministic "random" velocities
    for (b, v) in state.v.iter_mut().enumerate() {
        for k in 0..3 {
            *v.get_mut(k).expect("3") = ((b * 7 + k * 13) as f64 * 0.618).sin();
        }
    }
    let forces: Vec<Box<dyn Force>> = vec![Box::new(springs)];
    let mut sim = VerletSim::new(state, integrator, ForceSet::new(forces), 1e6);
    let momentum = |s: &VerletSim| -> [f64; 3] {
        let mut p = [0.0; 3];
        for v in &s.state.v {
            for k in 0..3 {
                p[k] += m * v[k];
            }
        }
        p
    };
    let p0 = momentum(&sim);
    let e0 = sim.kinetic_energy() + sim.potential_energy();
    sim.advance(500, 0).expect("stable");
    let p1 = momentum(&sim);
    // impulses are equal and opposite and springs are central: momentum to rounding
    // (500 steps × ~100 updates × 1e-16)
    for k in 0..3 {
        assert!((p1[k] - p0[k]).abs() < 1e-11, "momentum {p0:?} -> {p1:?}");
    }
    let e1 = sim.kinetic_energy() + sim.potential_energy();
    let removed = sim.integrator.dissipation().expect("dashpots").dissipated();
    assert!(
        e1 < e0 && removed > 0.0,
        "E {e0} -> {e1}, removed {removed}"
    );
    // the centre-of-mass kinetic energy is never dissipated
    let ecm = 0.5 * (p0[0].powi(2) + p0[1].powi(2) + p0[2].powi(2)) / (m * n as f64);
    assert!(sim.kinetic_energy() >= ecm * (1.0 - 1e-9));
}

#[test]
fn anisotropic_drag_decays_the_axial_and_normal_velocity_at_their_own_rates() {
    // A straight tube moving rigidly feels no spring force, so the drag sub-flows are the
    // whole motion: exact exponentials (to rounding, 1e-12), v_t e^{−γ_t t/m}, v_n e^{−γ_n t/m}.
    let (rings, per_ring, m, gt, gn, dt) = (5, 4, 0.5, 0.1, 0.2, 0.01);
    let n = rings * per_ring;
    let mass = vec![m; n];
    let free = vec![false; n];
    let axial = AxialDrag {
        ring_size: per_ring,
        tangential: vec![gt; n],
        normal: vec![gn; n],
    };
    for (v0, rate) in [([1.0, 0.0, 0.0], gt / m), ([0.0, 0.0, 1.0], gn / m)] {
        let mut integrator = DampedVerlet::new(
            dt,
            mass.clone(),
            vec![0.0; n],
            free.clone(),
            ForceIndices::Corrected,
        );
        integrator.set_dissipation(Dissipation::new(
            Vec::new(),
            Some(axial.clone()),
            &mass,
            &free,
        ));
        let mut state = State::at_rest(tube(rings, per_ring));
        state.v.iter_mut().for_each(|v| *v = v0);
        let mut sim = VerletSim::new(state, integrator, ForceSet::new(Vec::new()), 1e6);
        sim.advance(1000, 0).expect("stable");
        let expect = (-rate * sim.state.time).exp();
        for v in &sim.state.v {
            let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            assert!(
                (speed - expect).abs() < 1e-12,
                "speed {speed}, exact {expect}"
            );
        }
        let power = sim
            .integrator
            .dissipation()
            .and_then(|d| d.drag_power(&sim.state.x, &sim.state.v))
            .expect("axial drag");
        let exact_power = n as f64 * rate * m * expect * expect;
        assert!((power - exact_power).abs() < 1e-12 * exact_power.max(1.0));
    }
}

fn build(sets: &[&str]) -> hydra::network::Network {
    workspace_tests::default_network(sets)
}

#[test]
fn the_variant_fields_build_the_damping_they_name() {
    let plain = build(&[]);
    assert!(plain.damping.dashpots.is_empty() && plain.damping.axial_drag.is_empty());
    let kv = build(&["elasticity.retardation_time=2.5"]);
    for (s, eta) in kv.springs.iter().zip(&kv.damping.dashpots) {
        assert_eq!(*eta, 2.5 * s.stiffness);
    }
    let rft = build(&["environment.drag_anisotropy=2"]);
    for ([gt, gn], g) in rft.damping.axial_drag.iter().zip(&rft.drag) {
        assert!((gn / gt - 2.0).abs() < 1e-15 && (0.5 * (gt + gn) - g).abs() < 1e-15);
    }
    let heavy = build(&["environment.gravity_scale=500"]);
    let bead_weight = build(&["environment.gravity_reading=bead_weight"]);
    for (a, b) in heavy.external_force.iter().zip(&bead_weight.external_force) {
        assert!(
            (a[2] - b[2]).abs() < 1e-15 * b[2].abs().max(1e-300),
            "{a:?} vs {b:?}"
        );
    }
}

#[test]
fn the_interpolated_strain_split_spans_series_and_uniform() {
    for (p, named) in [("1", "series"), ("0", "uniform")] {
        let a = build(&[
            "elasticity.strain_split=interpolated",
            &format!("elasticity.split_exponent={p}"),
        ]);
        let b = build(&[&format!("elasticity.strain_split={named}")]);
        let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
        assert!(rel(a.report.strain_body, b.report.strain_body) < 1e-12);
        assert!(rel(a.report.strain_shoulder, b.report.strain_shoulder) < 1e-12);
        assert!(rel(a.report.target_energy, b.report.target_energy) < 1e-12);
        assert!(rel(a.report.k0, b.report.k0) < 1e-12);
    }
    // in between, every alpha stores the same energy (the equal-energy normalisation)
    let energies: Vec<f64> = ["1", "3", "10"]
        .iter()
        .map(|alpha| {
            build(&[
                "elasticity.strain_split=interpolated",
                "elasticity.split_exponent=0.5",
                &format!("elasticity.alpha={alpha}"),
            ])
            .report
            .pose_energy
        })
        .collect();
    for e in &energies {
        assert!(
            (e - energies[0]).abs() < 1e-10 * energies[0],
            "{energies:?}"
        );
    }
}

#[test]
fn beads_frozen_later_get_no_velocity_from_a_dashpot() {
    // two free beads joined by a stretched spring and a dashpot; freezing one of them (as the
    // relaxation before release freezes the basal ring) must keep it at rest
    let mut springs = HarmonicSprings::new();
    springs.add(0, 1, 4.0, 1.0, 0);
    let forces: Vec<Box<dyn Force>> = vec![Box::new(springs)];
    let mass = [1.0, 1.0];
    let mut integrator = DampedVerlet::new(
        0.01,
        mass.to_vec(),
        vec![0.0; 2],
        vec![false; 2],
        ForceIndices::Corrected,
    );
    integrator.set_dissipation(Dissipation::new(
        vec![Dashpot {
            i: 0,
            j: 1,
            eta: 3.0,
        }],
        None,
        &mass,
        &[false, false],
    ));
    let mut state = State::at_rest(vec![[0.0; 3], [1.5, 0.0, 0.0]]);
    integrator.set_frozen(vec![true, false], &mut state);
    let mut sim = VerletSim::new(state, integrator, ForceSet::new(forces), 1e6);
    sim.advance(200, 0).expect("stable");
    assert_eq!(sim.state.v[0], [0.0; 3]);
    assert_eq!(sim.state.x[0], [0.0; 3]);
    assert!(sim.state.x[1][0] < 1.5);
}
