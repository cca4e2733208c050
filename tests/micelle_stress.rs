//! The layer stress of the micelle engine (thesis section 5.6's future work): the virial of
//! known configurations, its Irving–Kirkwood layer shares, the ideal-gas pressure, and a
//! sheared run that records the stress and the bond measurements.

use integrate::Vec3;
use integrate::langevin::{LangevinParams, LangevinSim, LangevinState, zone};
use integrate::noise::NoiseSource;
use integrate::pair::forces::PairForces;
use integrate::pair::potential::{CutoffShift, PairParams, PairPotential};
use integrate::simbox::SimBox;
use workspace_tests::micelles::{
    cross, default_spec, like, no_interactions, periodic_cube, run_small, small_spec,
    uniform_positions,
};

/// A screened Coulomb pair term with no cut-off shift, analytic (no table): −V′(r) is known
/// in closed form, F = ε e^{−r/R}(1/r + 1/R)/r along r̂.
fn yukawa(eps: f64, range: f64, cutoff: f64) -> PairParams {
    PairParams {
        lj: 0.0,
        sigma: 1.0,
        yukawa: eps,
        range,
        cutoff,
        shift: CutoffShift::None,
    }
}

fn yukawa_force_over_r(eps: f64, range: f64, r: f64) -> f64 {
    eps * (-r / range).exp() * (1.0 / r + 1.0 / range) / (r * r)
}

#[test]
fn the_virial_of_three_monomers_is_the_sum_of_r_outer_f_over_their_pairs() {
    use integrate::layers::Layers;
    let (eps, range, cutoff) = (50.0, 0.8, 3.0);
    let x: Vec<Vec3> = vec![[5.0, 5.0, 5.2], [6.1, 5.3, 6.3], [5.4, 6.4, 4.1]];
    let bx = SimBox {
        lengths: [10.0; 3],
        periodic: [false; 3],
    };
    let mut pf = PairForces::new(
        vec![0; 3],
        1,
        vec![PairPotential::new(yukawa(eps, range, cutoff))],
        0.3,
    );
    pf.rebuild(&x, &bx);
    // one layer holding everything: the total virial
    let all = Layers {
        z0: 0.0,
        thickness: 10.0,
        count: 1,
    };
    let mut w = Vec::new();
    pf.layer_virial(&x, &bx, &all, &mut w);
    let mut exact = [0.0; 6];
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        let d = [0, 1, 2].map(|a| x[i][a] - x[j][a]);
        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let f = yukawa_force_over_r(eps, range, r);
        let t = integrate::stress::outer(&d, &d, f);
        for c in 0..6 {
            exact[c] += t[c];
        }
    }
    for c in 0..6 {
        assert!(
            (w[0][c] - exact[c]).abs() <= 1e-12 * exact[0].abs().max(1.0),
            "component {}: {} vs {}",
            integrate::stress::COMPONENTS[c],
            w[0][c],
            exact[c]
        );
    }
    // layers of 1 σ: the pair (0, 1) spans z 5.2…6.3 (layers 5 and 6), (0, 2) 4.1…5.2 (4, 5),
    // (1, 2) 4.1…6.3 (4, 5, 6); each pair's r ⊗ F goes to the layers in proportion to the
    // length of its z-extent in each
    let thin = Layers {
        z0: 0.0,
        thickness: 1.0,
        count: 10,
    };
    pf.layer_virial(&x, &bx, &thin, &mut w);
    let mut expected = vec![[0.0; 6]; 10];
    // (pair, [(layer, share)])
    type Shares = ((usize, usize), Vec<(usize, f64)>);
    let pairs: [Shares; 3] = [
        ((0, 1), vec![(5, 0.8 / 1.1), (6, 0.3 / 1.1)]),
        ((0, 2), vec![(4, 0.9 / 1.1), (5, 0.2 / 1.1)]),
        ((1, 2), vec![(4, 0.9 / 2.2), (5, 1.0 / 2.2), (6, 0.3 / 2.2)]),
    ];
    for ((i, j), parts) in pairs {
        let d = [0, 1, 2].map(|a| x[i][a] - x[j][a]);
        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let t = integrate::stress::outer(&d, &d, yukawa_force_over_r(eps, range, r));
        for (k, share) in parts {
            for c in 0..6 {
                expected[k][c] += share * t[c];
            }
        }
    }
    for k in 0..10 {
        for c in 0..6 {
            assert!(
                (w[k][c] - expected[k][c]).abs() <= 1e-12 * exact[0].abs().max(1.0),
                "layer {k} component {c}: {} vs {}",
                w[k][c],
                expected[k][c]
            );
        }
    }
}

#[test]
fn the_layer_virial_of_a_random_fluid_sums_to_the_brute_force_virial() {
    use integrate::layers::Layers;
    // two types with the chapter's like and cross potentials (analytic, force-shifted) in a
    // periodic box: every pair within its cut-off counted once, shares summing to one
    let n = 400;
    let l = 14.0;
    let bx = periodic_cube(l);
    let x = uniform_positions(n, l, 21);
    let types: Vec<u8> = (0..n).map(|i| (i % 2) as u8).collect();
    let (pl, pc) = (PairPotential::new(like()), PairPotential::new(cross()));
    let table = vec![pl.clone(), pc.clone(), pc.clone(), pl.clone()];
    let mut pf = PairForces::new(types.clone(), 2, table.clone(), 0.3);
    pf.rebuild(&x, &bx);
    let layers = Layers {
        z0: 0.0,
        thickness: l / 7.0,
        count: 7,
    };
    let mut w = Vec::new();
    pf.layer_virial(&x, &bx, &layers, &mut w);
    let mut brute = [0.0; 6];
    for i in 0..n {
        for j in i + 1..n {
            let d = [0, 1, 2].map(|a| {
                let d = x[i][a] - x[j][a];
                d - l * (d / l).round()
            });
            let pot = &table[types[i] as usize * 2 + types[j] as usize];
            let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let t = integrate::stress::outer(&d, &d, pot.force_over_r(r2));
            for c in 0..6 {
                brute[c] += t[c];
            }
        }
    }
    let scale = brute[0].abs() + brute[1].abs() + brute[2].abs();
    for c in 0..6 {
        let sum: f64 = w.iter().map(|p| p[c]).sum();
        assert!(
            (sum - brute[c]).abs() <= 1e-10 * scale,
            "component {c}: layers {sum} vs brute force {}",
            brute[c]
        );
    }
    // and with two threads: the same bits (chunks summed in a fixed order)
    let again = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool")
        .install(|| {
            let mut w2 = Vec::new();
            pf.layer_virial(&x, &bx, &layers, &mut w2);
            w2
        });
    assert_eq!(w, again);
}

#[test]
fn the_pressure_of_an_ideal_gas_is_rho_kt() {
    use integrate::layers::Layers;
    use integrate::stress::LayerStress;
    let n = 2000;
    let l = 20.0;
    let bx = periodic_cube(l);
    let x = uniform_positions(n, l, 9);
    let forces = no_interactions(n);
    let (kt, mass) = (1.7, 2.0);
    // BAOAB samples free particles exactly at any Δt: a long step and a strong friction
    // (velocity relaxation time m/Γ = 0.1 = 2 steps) make the test cheap
    let params = LangevinParams {
        dt: 0.05,
        friction: 20.0,
        kt,
        mass,
    };
    let state = LangevinState {
        x,
        v: vec![[0.0; 3]; n],
        zone: vec![zone::FREE; n],
        step: 0,
        time: 0.0,
    };
    let mut sim = LangevinSim::new(state, forces, bx, params, NoiseSource::new(4, 1), None);
    let layers = Layers {
        z0: 0.0,
        thickness: l / 4.0,
        count: 4,
    };
    // from rest: 25 velocity relaxation times of burn-in
    sim.advance(50).expect("burn-in");
    let mut stress = LayerStress::default();
    let (mut trace, mut off, mut samples) = (0.0, [0.0; 3], 0);
    let volume = l * l * layers.thickness;
    for _ in 0..100 {
        // three relaxation times between samples: v² correlates as e^{-6}, independent
        sim.advance(6).expect("steps");
        sim.layer_stress(&layers, &mut stress);
        for k in 0..layers.count {
            let p: Vec<f64> = (0..6)
                .map(|c| (stress.kinetic[k][c] + stress.virial[k][c]) / volume)
                .collect();
            assert!(stress.virial[k].iter().all(|c| *c == 0.0));
            trace += (p[0] + p[1] + p[2]) / 3.0 / layers.count as f64;
            for c in 0..3 {
                off[c] += p[3 + c] / layers.count as f64;
            }
        }
        samples += 1;
    }
    let p = trace / samples as f64;
    let expected = n as f64 / (l * l * l) * kt;
    // tr P/3 of one sample is Σ m v²/(3V) over n particles: relative standard deviation
    // sqrt(2/(3n)), over `samples` independent samples (the Bessel factor N_L/(N_L - 1)
    // makes the mean exact, where the 4 layer means would otherwise take 12 of the 3n degrees
    // of freedom, a bias of 0.2 %, about one standard error here)
    let se = expected * (2.0 / (3.0 * n as f64) / samples as f64).sqrt();
    assert!(
        (p - expected).abs() < 4.0 * se,
        "tr P/3 = {p}, rho kT = {expected} ± {se}"
    );
    // off-diagonal parts vanish: m v_a v_b has standard deviation m (kT/m) per particle
    let se_off = expected * (1.0 / n as f64 / samples as f64).sqrt();
    for (c, o) in off.iter().enumerate() {
        let mean = o / samples as f64;
        assert!(
            mean.abs() < 4.0 * se_off,
            "P_{} = {mean} ± {se_off}",
            ["xy", "xz", "yz"][c]
        );
    }
}

#[test]
fn a_sheared_run_records_the_layer_stress_and_the_bond_measurements() {
    let spec = small_spec();
    let mem = run_small(&spec);
    let shear: Vec<_> = mem
        .observables
        .iter()
        .filter(|o| o.phase == "shear" && o.profile_samples > 0)
        .collect();
    assert!(!shear.is_empty());
    for o in &shear {
        let layers = o.layer_z.len();
        assert!(o.stress_samples > 0, "step {}", o.step);
        assert_eq!(o.layer_pressure.len(), layers);
        assert_eq!(o.layer_pressure_kinetic.len(), layers);
        assert_eq!(o.layer_bond_p2_x.len(), layers);
        assert_eq!(o.layer_branched_fraction.len(), layers);
        assert!(o.first_non_finite().is_none());
        // the kinetic part near the set temperature: tr/3 ≈ ρ_L kT per layer on average
        let kin: f64 = o
            .layer_pressure_kinetic
            .iter()
            .map(|p| (p[0] + p[1] + p[2]) / 3.0)
            .sum::<f64>()
            / layers as f64;
        let rho: f64 = o.layer_density.iter().sum::<f64>() / layers as f64;
        assert!((kin / rho - 1.0).abs() < 0.2, "kinetic {kin} vs rho {rho}");
        assert!(o.bonds > 0 && o.mean_bond_length > 0.9 && o.mean_bond_length < 1.3);
    }
}

/// The cost of one stress sample against one step on the default system (12 960 monomers),
/// interleaved so that the load of the machine affects both alike: `cargo test --release -p
/// workspace-tests --test micelle -- --ignored stress_sample_cost --nocapture`. The numbers
/// behind the default `analysis.stress_every` (docs/model.md).
#[test]
#[ignore = "a measurement, not a check"]
fn stress_sample_cost() {
    let spec = default_spec(&[]);
    let sys = micelle::build::build(&spec).expect("build");
    let mut sim = micelle::run::assemble(&sys, micelle::run::initial_state(&sys), None);
    sim.advance(500).expect("warm-up");
    sim.start_walls(integrate::langevin::Walls {
        thickness: sys.plan.wall_thickness,
        top_velocity: sys.plan.top_wall_velocity,
    });
    let layers = micelle::run::layers(&sys);
    let mut stress = integrate::stress::LayerStress::default();
    let (mut t_step, mut t_stress, mut steps, mut samples) = (0.0, 0.0, 0, 0);
    for _ in 0..5 {
        let t = std::time::Instant::now();
        sim.advance(100).expect("steps");
        t_step += t.elapsed().as_secs_f64();
        steps += 100;
        let t = std::time::Instant::now();
        for _ in 0..5 {
            sim.layer_stress(&layers, &mut stress);
        }
        t_stress += t.elapsed().as_secs_f64();
        samples += 5;
    }
    let (per_step, per_sample) = (t_step / steps as f64, t_stress / samples as f64);
    println!(
        "step {:.3} ms, stress sample {:.3} ms = {:.2} steps; every 200 steps: {:.2} % of a run",
        1e3 * per_step,
        1e3 * per_sample,
        per_sample / per_step,
        100.0 * per_sample / (200.0 * per_step)
    );
}
