//! Analysis tests: fits recover known parameters from synthetic data with the accuracy the
//! noise allows, degenerate input gets a defined answer, energy bookkeeping closes, the
//! threshold integral matches a hand computation, and the default run's analysis is complete.

use analyze::fit::circle::fit_circle;
use analyze::fit::exponential::{Acceptance, FitFailure, fit_rise};
use hydra::trajectory::Observables;

/// Deterministic standard normal deviates (xorshift + Box–Muller), so tests are reproducible.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[test]
fn circle_fit_recovers_a_noisy_arc_and_calls_collinear_points_straight() {
    let (cx, cz, r0, sigma, n) = (3.0, -2.0, 5.0, 0.01, 14);
    let mut noise = Noise(0x9e37_79b9_7f4a_7c15);
    let points: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let phi = std::f64::consts::PI * i as f64 / (n - 1) as f64; // a half circle
            [
                cx + r0 * phi.cos() + sigma * noise.normal(),
                cz + r0 * phi.sin() + sigma * noise.normal(),
            ]
        })
        .collect();
    let fit = fit_circle(&points);
    // Radial noise σ on N points of a half circle: the radius is known to about σ·√(2/N);
    // allow 5 standard errors.
    let tol = 5.0 * sigma * (2.0 / n as f64).sqrt();
    assert!(
        (fit.radius - r0).abs() < tol,
        "radius {} vs {r0} (tol {tol})",
        fit.radius
    );
    let centre = fit.centre.expect("a centre");
    assert!(
        (centre[0] - cx).abs() < 2.0 * tol && (centre[1] - cz).abs() < 2.0 * tol,
        "centre {centre:?}"
    );
    // exact points: exact circle
    let exact: Vec<[f64; 2]> = (0..5)
        .map(|i| [r0 * (0.3 * i as f64).cos(), r0 * (0.3 * i as f64).sin()])
        .collect();
    assert!((fit_circle(&exact).radius - r0).abs() < 1e-9);
    // collinear: infinite radius, zero curvature (a straight shoulder stores no bending energy)
    let line: Vec<[f64; 2]> = (0..14).map(|i| [i as f64, 2.0 * i as f64 + 1.0]).collect();
    let straight = fit_circle(&line);
    assert!(
        straight.radius.is_infinite() && straight.curvature == 0.0 && straight.centre.is_none()
    );
    assert!(
        fit_circle(&line[..2]).radius.is_infinite(),
        "two points define no circle"
    );
}

#[test]
fn exponential_fit_recovers_parameters_within_their_reported_errors() {
    let (a, b, tau, sigma) = (5.0, 1.0, 20.0, 0.01);
    let mut noise = Noise(12345);
    let s: Vec<f64> = (0..300).map(|i| i as f64 * 0.5).collect();
    let z: Vec<f64> = s
        .iter()
        .map(|&t| a * (1.0 - (-t / tau).exp()) + b + sigma * noise.normal())
        .collect();
    let fit = fit_rise(&s, &z, Acceptance::default()).expect("fit");
    for (name, got, want, err) in [
        ("a", fit.a, a, fit.a_sigma),
        ("b", fit.b, b, fit.b_sigma),
        ("tau", fit.tau, tau, fit.tau_sigma),
    ] {
        assert!(
            err > 0.0 && (got - want).abs() < 4.0 * err,
            "{name} = {got} +- {err}, true {want}"
        );
    }
    // the reported scatter matches the noise that was put in
    assert!(
        (fit.rms_residual / sigma - 1.0).abs() < 0.15,
        "rms residual {}",
        fit.rms_residual
    );
}

#[test]
fn exponential_fit_reports_failure_on_data_that_is_not_exponential() {
    let s: Vec<f64> = (0..200).map(|i| i as f64 * 0.1).collect();
    let line: Vec<f64> = s.iter().map(|t| 2.0 * t + 1.0).collect();
    let r = fit_rise(&s, &line, Acceptance::default());
    assert!(
        matches!(r, Err(FitFailure::NotExponential(_))),
        "a straight line has no time constant: {r:?}"
    );
    let wave: Vec<f64> = s.iter().map(|t| (1.3 * t).sin()).collect();
    assert!(
        fit_rise(&s, &wave, Acceptance::default()).is_err(),
        "a sine is not a saturating exponential"
    );
    assert!(matches!(
        fit_rise(&s[..3], &line[..3], Acceptance::default()),
        Err(FitFailure::TooFewPoints(3))
    ));
}

/// Observables of a synthetic two-bead trajectory: bead 1 moves with constant speed u, bead 2
/// with speed w·t, both with drag γ, weights `weight` each, heights z1(t) = u t, z2(t) = w t²/2.
fn two_beads(gamma: f64, u: f64, w: f64, weight: f64, h: f64, t_end: f64) -> Vec<Observables> {
    let steps = (t_end / h).round() as usize;
    (0..=steps)
        .map(|k| {
            let t = k as f64 * h;
            let (v1, v2) = (u, w * t);
            let (z1, z2) = (u * t, 0.5 * w * t * t);
            Observables {
                step: k as u64,
                time: t,
                time_ms: t,
                kinetic: 0.0,
                potential: weight * (z1 + z2),
                potential_shoulder: 0.0,
                potential_basal: 0.0,
                potential_gravity: weight * (z1 + z2),
                potential_floor: 0.0,
                tip_height: z2,
                tip_x: 0.0,
                tip_y: 0.0,
                junction_force: 0.0,
                junction_force_axial: 0.0,
                shoulder_velocity: [0.0; 3],
                basal_velocity: [0.0; 3],
                momentum_difference_x: 0.0,
                drag_power: gamma * (v1 * v1 + v2 * v2),
                dashpot_power: 0.0,
            }
        })
        .collect()
}

#[test]
fn threshold_energy_matches_a_hand_computed_two_bead_trajectory() {
    let (gamma, u, w, weight, h) = (0.11, 0.7, 0.3, 0.05, 0.01);
    let series = two_beads(gamma, u, w, weight, h, 10.0);
    let (c, f) = (200, 800); // t_c = 2, t_f = 8
    let (tc, tf) = (series[c].time, series[f].time);
    let t = hydra::analyze::threshold::threshold(&series, c, f);
    // ∫ γ(u² + w²t²) dt = γ[u²(tf − tc) + w²(tf³ − tc³)/3]; the trapezoid rule's error is at most
    // (tf − tc) h² max|f''| / 12 with f'' = 2γw².
    let drag = gamma * (u * u * (tf - tc) + w * w * (tf.powi(3) - tc.powi(3)) / 3.0);
    let bound = (tf - tc) * h * h * 2.0 * gamma * w * w / 12.0;
    assert!(
        (t.drag_work - drag).abs() <= bound * 1.0001 + 1e-12,
        "drag {} vs {drag} (bound {bound})",
        t.drag_work
    );
    let gravity = weight * (u * tf + 0.5 * w * tf * tf);
    assert!((t.gravity_potential - gravity).abs() < 1e-12);
    assert!((t.threshold - (t.drag_work + t.gravity_potential)).abs() < 1e-12);
}

#[test]
fn region_energies_sum_to_the_total_at_every_frame() {
    let net = workspace_tests::default_network(&[
        "integrator.duration=30",
        "environment.gravity_reading=bead_weight",
    ]);
    let sink = workspace_tests::run_in_memory(&net);
    for o in &sink.observables {
        let parts =
            o.potential_shoulder + o.potential_basal + o.potential_gravity + o.potential_floor;
        assert!(
            (o.potential - parts).abs() <= 1e-9 * o.potential.abs().max(1.0),
            "t = {}: {} vs {parts}",
            o.time,
            o.potential
        );
    }
    assert!(
        sink.observables.iter().any(|o| o.potential_floor > 0.0),
        "the floor is touched, so its energy is in the sum"
    );
}

#[test]
fn default_run_analysis_reports_every_measurement() {
    let dir = std::env::temp_dir().join(format!("somersault-analysis-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let path = dir.join("run.mcap");
    workspace_tests::record_run(&workspace_tests::default_network(&[]), &path);
    let rec = hydra::record::read(&path).expect("read");
    let r = hydra::analyze::run::analyze(&rec, "run.mcap").expect("analyze");
    let tc = r.contraction.t_c.expect("t_c");
    assert!(tc > 0.0 && tc < 20.0, "t_c = {tc}");
    let fit = r.rise.fit.expect("tau");
    assert!(
        fit.tau > 0.0 && fit.tau_sigma < 0.05 * fit.tau && fit.r_squared > 0.99,
        "{fit:?}"
    );
    assert!((r.energy.power.expect("P") - r.energy.total_initial / fit.tau).abs() < 1e-9);
    let thr = r.energy.threshold.expect("threshold");
    assert!(
        thr.drag_work > 0.0
            && thr.threshold >= thr.drag_work
            && thr.shoulder_energy_at_contraction_end > 0.0
    );
    assert!(
        r.junction.at_contraction_end.is_some() && r.junction.window_mean.expect("window") > 0.0
    );
    assert!(r.stands.stands && r.final_shape.is_clean());
    assert!(r.bending.peak_energy > 0.0 && r.bending.samples.len() == rec.states.len());
    assert!(r.energy_bookkeeping_error < 1e-9 * r.energy.total_initial);
    // a run cut before it rises has a defined answer: "did not rise", no tau
    let short = hydra::analyze::run::analyze(
        &hydra::record::HydraRecording {
            observables: rec.observables[..400].to_vec(),
            ..rec.clone()
        },
        "cut",
    )
    .expect("short");
    assert!(!short.rise.rose && short.rise.fit.is_none() && short.rise.fit_failure.is_some());
    std::fs::remove_dir_all(&dir).ok();
}
