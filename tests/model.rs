//! Model tests: the built network (section 2.1), the equal-energy normalisation (chapter 3),
//! the pose, k_eff (fig. 2.3), the τ collapse (fig. 2.6) and the default run's outcome.

use hydra::network::{Family, Region};
use hydra::trajectory::MemorySink;
use workspace_tests::{default_network, default_spec};

#[test]
fn network_has_the_four_families_of_section_2_1() {
    let net = default_network(&[]);
    let count = |f: Family| net.springs.iter().filter(|s| s.family == f).count();
    assert_eq!(net.bead_count(), 500);
    assert_eq!(count(Family::Ring), 500);
    assert_eq!(count(Family::Internal), 250);
    assert_eq!(count(Family::Axial), 490);
    assert_eq!(count(Family::Diagonal), 980);
    assert_eq!(net.springs.len(), 2220);
    // Junction springs: the 30 springs between ring 13 (last shoulder ring) and ring 14; body.
    let junction: Vec<_> = net.springs.iter().filter(|s| s.junction).collect();
    assert_eq!(junction.len(), 30);
    assert!(
        junction
            .iter()
            .all(|s| s.region == Region::Body && net.ring_of(s.i as usize) == 13)
    );
    // Shoulder springs are alpha times stiffer than body springs of the same family.
    let k = |region: Region| {
        net.springs
            .iter()
            .find(|s| s.family == Family::Axial && s.region == region)
            .map(|s| s.stiffness)
    };
    let (ks, kb) = (
        k(Region::Shoulder).expect("shoulder"),
        k(Region::Body).expect("body"),
    );
    assert!((ks / kb - 3.0).abs() < 1e-12);
}

/// Spring energy of the initial pose measured by the engine (not by model-build).
fn engine_pose_energy(sets: &[&str]) -> f64 {
    let mut sets = sets.to_vec();
    sets.push("environment.gravity=false");
    let net = default_network(&sets);
    let sim = hydra::run::assemble(&net, Vec::new());
    sim.forces
        .breakdown(&sim.state.x)
        .filter(|(n, _)| *n == "springs")
        .map(|(_, e)| e)
        .sum()
}

#[test]
fn stored_energy_is_equal_for_every_alpha() {
    let reference = engine_pose_energy(&["elasticity.alpha=3"]);
    for alpha in [1, 2, 3, 4, 5, 6, 10, 15, 20, 25, 30] {
        for split in ["series", "uniform"] {
            let e = engine_pose_energy(&[
                &format!("elasticity.alpha={alpha}"),
                &format!("elasticity.strain_split={split}"),
            ]);
            let target = default_network(&[&format!("elasticity.strain_split={split}")])
                .report
                .target_energy;
            assert!(
                (e - target).abs() <= 1e-12 * target,
                "alpha {alpha} {split}: {e} vs {target}"
            );
            if split == "series" {
                assert!(
                    (e - reference).abs() <= 1e-12 * reference,
                    "alpha {alpha}: {e} vs {reference}"
                );
            }
        }
    }
}

#[test]
fn pose_has_the_specified_angle_strain_and_floor_contacts() {
    let net = default_network(&[]);
    let c = hydra::analyze::geometry::ring_centres(&net, &net.positions);
    let d = [c[1][0] - c[0][0], c[1][2] - c[0][2]];
    let angle = d[1].atan2(d[0]).to_degrees();
    assert!((angle - 45.0).abs() < 1e-9, "shoulder angle {angle}");
    // Centre-line length of the shoulder (rings 0..13) over its rest length = 1 + strain.
    let a = net.report.length / 49.0;
    let seg = |i: usize| ((c[i + 1][0] - c[i][0]).powi(2) + (c[i + 1][2] - c[i][2]).powi(2)).sqrt();
    let shoulder: f64 = (0..13).map(seg).sum();
    assert!((shoulder / (13.0 * a) - 1.0 - net.report.strain_shoulder).abs() < 1e-9);
    // Springs in series: the body strains alpha times the shoulder; the mean is the spec's 0.8.
    let r = &net.report;
    assert!((r.strain_body - 3.0 * r.strain_shoulder).abs() < 1e-12);
    assert!(((13.0 * r.strain_shoulder + 36.0 * r.strain_body) / 49.0 - 0.8).abs() < 1e-12);
    // Head and basal rings touch the floor at the WCA minimum.
    let contact = 2f64.powf(1.0 / 6.0) * 0.2;
    let lowest = |ring: u32| {
        net.ring_beads(ring)
            .map(|b| net.positions[b][2])
            .fold(f64::INFINITY, f64::min)
    };
    assert!((lowest(0) - contact).abs() < 1e-9 && (lowest(49) - contact).abs() < 1e-9);
    // The released pose starts clean.
    assert!(hydra::analyze::geometry::check(&net, &net.positions).is_clean());
}

#[test]
fn time_step_is_chosen_from_the_stiffest_spring() {
    let net = default_network(&[]);
    assert!((net.plan.time_step - 0.25 * net.report.stability_limit).abs() < 1e-15);
    let spec = default_spec(&["integrator.time_step=1.0"]);
    let err = hydra::build::build(&spec).expect_err("dt above the limit");
    assert!(err.to_string().contains("integrator.time_step"), "{err}");
}

/// k_eff / k_ind of a uniform (alpha = 1) straight tube stretched to `strain`.
fn keff_ratio(strain: f64, k_scale: f64) -> f64 {
    let spec = default_spec(&["elasticity.alpha=1", "environment.gravity=false"]);
    let net = hydra::build::build(&spec).expect("build");
    let units = spec.units.derive().expect("units");
    let geometry = hydra::build::topology::Geometry::from_spec(&spec, &units);
    let straight = hydra::build::pose::straight_tube(&geometry, 5.0);
    let springs: Vec<_> = net
        .springs
        .iter()
        .map(|s| hydra::network::Spring {
            stiffness: s.stiffness * k_scale,
            ..*s
        })
        .collect();
    let r =
        hydra::run::stretch::effective_stiffness(&net, &springs, &straight, strain, 1e-9, 400_000);
    assert!(
        r.residual_force < 1e-9,
        "strain {strain}: not relaxed ({} after {} steps)",
        r.residual_force,
        r.steps
    );
    r.k_eff / (net.report.k0 * k_scale)
}

#[test]
fn effective_stiffness_is_linear_in_k_ind_and_varies_moderately_with_strain() {
    // Fig. 2.3B: at fixed strain k_eff is proportional to k_ind (the relaxed shape does not
    // depend on a common scale of all stiffnesses, so only relaxation error remains).
    let base = keff_ratio(0.5, 1.0);
    for scale in [0.5, 2.0] {
        let r = keff_ratio(0.5, scale);
        assert!(
            (r / base - 1.0).abs() < 1e-6,
            "k scale {scale}: ratio {r} vs {base}"
        );
    }
    // Fig. 2.3A: the thesis sees k_eff change by about 20 % up to strain 1; the network is
    // non-linear (diagonals rotate), so k_eff must change, by a moderate amount.
    let small = keff_ratio(0.05, 1.0);
    let large = keff_ratio(1.0, 1.0);
    let change = (large / small - 1.0).abs();
    eprintln!(
        "k_eff/k_ind = {small:.5} at strain 0.05, {large:.5} at strain 1.0 (change {:.1} %)",
        100.0 * change
    );
    assert!(
        change > 0.01 && change < 0.5,
        "k_eff/k_ind {small} at strain 0.05, {large} at 1.0"
    );
}

/// Basal-tip height series for a (drag, energy) scale: drag × c and Young's modulus × c.
fn tip_heights(c: f64) -> Vec<(f64, f64)> {
    let net = default_network(&[
        "elasticity.strain=0.2",
        "environment.gravity=false",
        "tube.bead_mass=0.001",
        "integrator.duration=40",
        &format!("environment.drag_scale={c}"),
        &format!("elasticity.reference.young_body_pa={}", 500.0 * c),
    ]);
    let sink = workspace_tests::run_in_memory(&net);
    sink.observables
        .iter()
        .map(|s| (s.time, s.tip_height))
        .collect()
}

#[test]
fn tau_collapse_same_drag_to_energy_ratio_gives_the_same_motion() {
    // Fig. 2.6: with Γ/E fixed, τ = ΓL²/E is fixed and the curves overlap. This holds when
    // inertia is negligible (here m/γ ≈ 0.01 su against τ ≈ 5 su): the test also guards the
    // choice of a small inertial mass.
    let curves: Vec<_> = [0.5, 1.0, 2.0].iter().map(|&c| tip_heights(c)).collect();
    let reference = &curves[1];
    let span = reference
        .iter()
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max)
        - reference.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    for curve in [&curves[0], &curves[2]] {
        let mut compared = 0;
        let mut worst: f64 = 0.0;
        for (t, h) in curve
            .iter()
            .filter(|(t, _)| *t <= reference[reference.len() - 1].0)
        {
            // linear interpolation of the reference at t (sample times differ: dt follows k)
            let k = reference.partition_point(|(tr, _)| tr < t).max(1);
            let ((t0, h0), (t1, h1)) = (reference[k - 1], reference[k]);
            let href = if t1 > t0 {
                h0 + (h1 - h0) * (t - t0) / (t1 - t0)
            } else {
                h0
            };
            worst = worst.max((h - href).abs());
            compared += 1;
        }
        assert!(compared > 50, "only {compared} samples compared");
        eprintln!(
            "tau collapse: largest deviation {worst:.3e} of a height span {span:.3} over {compared} samples"
        );
        assert!(
            worst < 0.02 * span,
            "largest deviation {worst} of a height span {span}"
        );
    }
}

#[test]
fn default_run_contracts_then_rises_to_stand_inverted_without_defects() {
    let net = default_network(&[]);
    let mut sink = MemorySink::default();
    let outcome = hydra::run::run(
        &net,
        &mut sink,
        &runner::RunOptions::default(),
        &mut |_, _| {},
    )
    .expect("run");
    let s = &sink.observables;
    // Two-part motion: first the tip moves towards the head (L falls by most of the stretch)...
    let l0 = s[0].tip_x;
    let contracted = s
        .iter()
        .position(|o| o.tip_x < l0 - 0.9 * 0.8 * 30.0)
        .expect("contracts");
    // ... then it rises (H grows well after the contraction has ended).
    let h_at_contraction = s[contracted].tip_height;
    let h_end = s[s.len() - 1].tip_height;
    assert!(
        h_end > h_at_contraction + 5.0,
        "tip height {h_at_contraction} after contraction, {h_end} at the end"
    );
    let shape = hydra::analyze::geometry::check(&net, &outcome.state.x);
    assert!(shape.is_clean(), "final shape: {shape:?}");
    let verdict = hydra::analyze::stand::verdict(&net, s);
    assert!(verdict.stands, "{verdict:?}");
}
