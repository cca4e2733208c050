//! The time-step check is honest (issue 19): every step validation accepts is stable on the
//! thesis's alphas and strains, and the steps that passed validation before and blew up at step
//! ~200 are refused, naming the field and the bound.
//!
//! The explicit stability estimate 2/ω_max bounds the springs only; the WCA floor contact at
//! the impact speeds a run reaches is stiffer, and no static estimate of that speed admits the
//! default spec (`docs/model.md` §5.1). So the allowed range of `integrator.stability_fraction`
//! and of an explicit step is what a measured sweep shows stable: 0.25 of the springs' limit.
//! The blow-ups of the sweep happened within the first 3 su (the contraction's impact on the
//! floor), so a 15 su run covers them.

use spec::hydra::MAX_STABILITY_FRACTION;
use trajectory::MemorySink;
use workspace_tests::default_spec;

/// The first 15 su of the default spec with `sets`: `Ok` if it did not blow up.
fn short_run(sets: &[&str]) -> Result<(), String> {
    let spec = default_spec(sets);
    let net = model_build::build(&spec).map_err(|e| format!("{sets:?}: {e}"))?;
    let steps = (15.0 / net.plan.time_step).ceil() as u64;
    run_for(&net, steps)
}

fn run_for(net: &network::Network, steps: u64) -> Result<(), String> {
    let options = runner::RunOptions {
        steps: Some(steps),
        ..Default::default()
    };
    runner::run(net, &mut MemorySink::default(), &options, &mut |_, _| {})
        .map(|_| ())
        .map_err(|e| e.to_string())
}

#[test]
fn every_accepted_stability_fraction_is_stable_on_the_thesis_grid() {
    // the thesis's alphas (1-30) and strains (0.2, 0.8) across the accepted fractions, up to
    // the largest; measured first: alpha 1 at strain 0.8 blows up at 0.26 and 0.29 of the limit
    let mut failures = Vec::new();
    for alpha in ["1", "3", "10", "30"] {
        for strain in ["0.2", "0.8"] {
            for fraction in [0.1, 0.2, MAX_STABILITY_FRACTION] {
                let sets = [
                    format!("elasticity.alpha={alpha}"),
                    format!("elasticity.strain={strain}"),
                    format!("integrator.stability_fraction={fraction}"),
                ];
                let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
                if let Err(e) = short_run(&sets) {
                    failures.push(format!("{sets:?}: {e}"));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "accepted but unstable:\n{}",
        failures.join("\n")
    );
}

#[test]
fn the_steps_that_blew_up_are_refused_naming_the_field_and_the_bound() {
    let path = workspace_tests::root().join("data/hydra/default.toml");
    let err = spec::hydra::HydraSpec::load(&path, &["integrator.stability_fraction=0.7".into()])
        .expect_err("0.7 is above the measured bound");
    assert_eq!(err.field(), Some("integrator.stability_fraction"));
    assert!(err.to_string().contains("(0, 0.25]"), "{err}");

    let spec = default_spec(&["integrator.time_step=0.02"]);
    let err = model_build::build(&spec).expect_err("0.02 su is above the measured bound");
    assert_eq!(err.field(), Some("integrator.time_step"));
    let message = err.to_string();
    assert!(
        message.contains("at most 0.25 x the stability limit") && message.contains("0.00504"),
        "{message}"
    );
}

#[test]
fn the_refused_steps_do_blow_up_so_the_bound_is_not_vacuous() {
    // the default network run at the steps the issue found: both blow up within 15 su
    let net = workspace_tests::default_network(&[]);
    let limit = net.report.stability_limit;
    for dt in [0.7 * limit, 0.02] {
        let mut fast = net.clone();
        fast.plan.time_step = dt;
        let steps = (15.0 / dt).ceil() as u64;
        let err = run_for(&fast, steps).expect_err("blows up");
        assert!(err.contains("blow-up"), "dt {dt}: {err}");
    }
}

#[test]
fn drag_does_not_lower_the_linear_limit_of_the_scheme() {
    // One free bead on a spring to an anchored one, at hω = 1.9 (inside 2/ω_max) with drag
    // h·γ/m from 0 to 100: the damped Verlet step of section 5 stays bounded, so the drag
    // needs no term in the step check (docs/model.md §5.1).
    use integrate::force::{Force, ForceSet};
    use integrate::springs::HarmonicSprings;
    use integrate::verlet::{DampedVerlet, Variant};
    let (k, m, rest): (f64, f64, f64) = (1.0, 1.0, 1.0);
    let dt = 1.9 / (k / m).sqrt();
    for hc in [0.0, 0.1, 1.0, 10.0, 100.0] {
        let gamma = hc * m / dt;
        let mut springs = HarmonicSprings::new();
        springs.add(0, 1, k, rest, 0);
        let forces: Vec<Box<dyn Force>> = vec![Box::new(springs)];
        let integrator = DampedVerlet::new(
            dt,
            vec![m, m],
            vec![0.0, gamma],
            vec![true, false],
            Variant::Corrected,
        );
        let start = [[0.0; 3], [rest + 0.1, 0.0, 0.0]];
        let mut sim = integrate::Simulation::new(
            integrate::State::at_rest(start.to_vec()),
            integrator,
            ForceSet::new(forces),
            1e3,
        );
        let mut largest: f64 = 0.0;
        for _ in 0..10_000 {
            sim.step().unwrap_or_else(|e| panic!("h c = {hc}: {e}"));
            largest = largest.max((sim.state.x[1][0] - rest).abs());
        }
        // |λ| < 1: the stretch never grows past a small multiple of the initial 0.1
        assert!(largest < 0.5, "h c = {hc}: stretch reached {largest}");
    }
}
