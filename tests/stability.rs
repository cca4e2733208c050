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

use hydra::spec::MAX_STABILITY_FRACTION;
use hydra::trajectory::MemorySink;
use workspace_tests::default_spec;

/// The first 15 su of the default spec with `sets`: `Ok` if it did not blow up.
fn short_run(sets: &[&str]) -> Result<(), String> {
    let spec = default_spec(sets);
    let net = hydra::build::build(&spec).map_err(|e| format!("{sets:?}: {e}"))?;
    let steps = (15.0 / net.plan.time_step).ceil() as u64;
    run_for(&net, steps)
}

fn run_for(net: &hydra::network::Network, steps: u64) -> Result<(), String> {
    let options = runner::RunOptions {
        steps: Some(steps),
        ..Default::default()
    };
    hydra::run::run(net, &mut MemorySink::default(), &options, &mut |_, _| {})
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
    let err = hydra::spec::HydraSpec::load(&path, &["integrator.stability_fraction=0.7".into()])
        .expect_err("0.7 is above the measured bound");
    assert_eq!(err.field(), Some("integrator.stability_fraction"));
    assert!(err.to_string().contains("(0, 0.25]"), "{err}");

    let spec = default_spec(&["integrator.time_step=0.02"]);
    let err = hydra::build::build(&spec).expect_err("0.02 su is above the measured bound");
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
    use integrate::verlet::{DampedVerlet, ForceIndices};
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
            ForceIndices::Corrected,
        );
        let start = [[0.0; 3], [rest + 0.1, 0.0, 0.0]];
        let mut sim = integrate::VerletSim::new(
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

/// Specs outside the measured sweep that the range check accepts and that blew up at the
/// auto step 0.25 (`docs/model.md` §5.1, "what the trial adds"): one per class of cause —
/// strain beyond the thesis's at low α, the thesis's inertia without dashpots, weak drag, a
/// stiffer floor, a stiffer body, the uniform strain split.
const BEYOND_THE_SWEEP: [&[&str]; 7] = [
    &["elasticity.alpha=1", "elasticity.strain=1.1"],
    &["elasticity.alpha=1", "elasticity.strain=2.0"],
    &["tube.bead_mass=1"],
    &["environment.drag_scale=0.1"],
    &["elasticity.alpha=1", "environment.floor.epsilon=10"],
    &["elasticity.reference.young_body_pa=20000"],
    &["elasticity.alpha=1", "elasticity.strain_split=\"uniform\""],
];

fn checked(sets: &[&str]) -> Result<hydra::build::trial::Checked, hydra::build::BuildError> {
    hydra::build::trial::build_checked(&default_spec(sets), &mut hydra::run::trial::trial)
}

#[test]
fn the_trial_lowers_every_auto_step_that_blows_up_and_the_lowered_one_runs() {
    let mut failures = Vec::new();
    for sets in BEYOND_THE_SWEEP {
        // the class is real: the plain build's step blows up within the trial's 20 su
        let plain = hydra::build::build(&default_spec(sets)).expect("builds");
        let steps = hydra::build::trial::trial_steps(20.0, &plain);
        if run_for(&plain, steps).is_ok() {
            failures.push(format!(
                "{sets:?}: no longer blows up at 0.25 (update the list)"
            ));
            continue;
        }
        let c = match checked(sets) {
            Ok(c) => c,
            Err(e) => {
                failures.push(format!("{sets:?}: refused: {e}"));
                continue;
            }
        };
        assert!(!c.retries.is_empty(), "{sets:?}");
        assert!(c.net.plan.time_step < plain.plan.time_step, "{sets:?}");
        assert_eq!(
            c.spec.integrator.stability_fraction,
            0.25 * 0.6f64.powi(c.retries.len() as i32),
            "{sets:?}: the lowered fraction is recorded in the spec"
        );
        // twice the trial's length: past it the run goes on from a calmer state
        let steps = (40.0 / c.net.plan.time_step).ceil() as u64;
        if let Err(e) = run_for(&c.net, steps) {
            failures.push(format!("{sets:?}: lowered step still blew up: {e}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn an_explicit_step_is_refused_exactly_when_its_run_blows_up_in_the_trial() {
    // explicit steps just under the auto one (the largest the range check allows): the trial is
    // the run's own first 20 su, so build refuses, naming the step, exactly the steps whose run
    // blows up there, and accepts the others
    let mut refused = 0;
    for sets in BEYOND_THE_SWEEP {
        let auto = hydra::build::build(&default_spec(sets)).expect("builds");
        let dt = format!("integrator.time_step={}", auto.plan.time_step * 0.999);
        let sets: Vec<&str> = sets.iter().copied().chain([dt.as_str()]).collect();
        let plain = hydra::build::build(&default_spec(&sets)).expect("builds");
        let blows = run_for(&plain, hydra::build::trial::trial_steps(20.0, &plain)).is_err();
        match checked(&sets) {
            Err(err) => {
                assert!(
                    blows,
                    "{sets:?}: refused but its run does not blow up: {err}"
                );
                assert_eq!(err.field(), Some("integrator.time_step"), "{sets:?}: {err}");
                assert!(err.to_string().contains("blow-up at step"), "{err}");
                refused += 1;
            }
            Ok(_) => assert!(!blows, "{sets:?}: accepted but its run blows up"),
        }
    }
    // the class is real: most of these steps blow up
    assert!(refused >= 4, "only {refused} refused");
}

#[test]
fn the_trial_leaves_the_default_and_the_thesis_grid_untouched() {
    // no retry, and the same network bytes as the plain build: results do not change
    for sets in [
        &[][..],
        &["elasticity.alpha=1"],
        &["elasticity.alpha=30", "elasticity.strain=0.2"],
    ] {
        let c = checked(sets).expect("passes");
        assert!(c.retries.is_empty(), "{sets:?}: {:?}", c.retries);
        let plain = hydra::build::build(&default_spec(sets)).expect("builds");
        assert_eq!(
            hydra::network::file::to_bytes(&c.net),
            hydra::network::file::to_bytes(&plain),
            "{sets:?}"
        );
    }
}

#[test]
fn the_trial_settings_are_range_checked() {
    let path = workspace_tests::root().join("data/hydra/default.toml");
    for (set, field) in [
        (
            "integrator.trial_retry_factor=0.95",
            "integrator.trial_retry_factor",
        ),
        ("integrator.trial_duration=-1", "integrator.trial_duration"),
        ("integrator.trial_retries=100", "integrator.trial_retries"),
    ] {
        let err = hydra::spec::HydraSpec::load(&path, &[set.into()]).expect_err(set);
        assert_eq!(err.field(), Some(field), "{err}");
    }
}

/// 6 000 steps of a 16³ micelle box (2 000 of warm-up, then the steep cores at full strength):
/// `Ok` if it did not blow up.
fn micelle_run(sets: &[&str]) -> Result<(), String> {
    let mut all = vec!["analysis.discard_steps=0"];
    all.extend_from_slice(sets);
    let spec = workspace_tests::small_micelle_spec(&all);
    let sys = micelle::build::build(&spec).map_err(|e| e.to_string())?;
    let options = micelle::run::MicelleRunOptions {
        steps: Some(6_000),
        ..Default::default()
    };
    let mut sink = micelle::trajectory::MicelleMemory::default();
    micelle::run::run(&sys, &mut sink, &options, &mut |_, _| {})
        .map(|_| ())
        .map_err(|e| format!("{sets:?}: {e}"))
}

#[test]
fn the_largest_micelle_step_validation_accepts_is_stable_and_a_larger_one_blows_up() {
    let dt = format!("dynamics.dt={}", micelle::spec::MAX_DT);
    // a part of the measured sweep (docs/model.md, micelles): the softest and stiffest like
    // repulsion of the thesis, and the default, on different seeds
    for sets in [
        [dt.as_str(), "potentials.like.epsilon=1.25e5", "seed=3"],
        [dt.as_str(), "potentials.like.epsilon=5e5", "seed=1"],
        [dt.as_str(), "potentials.like.epsilon=2.5e5", "seed=2"],
    ] {
        micelle_run(&sets).unwrap_or_else(|e| panic!("accepted but unstable: {e}"));
    }
    // the bound is not vacuous: 0.01 (which validation once accepted) is refused, and blows up
    let path = workspace_tests::root().join("data/micelle/default.toml");
    let err = micelle::spec::MicelleSpec::load(&path, &["dynamics.dt=0.01".into()])
        .expect_err("above the measured bound");
    assert_eq!(err.field(), Some("dynamics.dt"));
    assert!(err.to_string().contains("measured sweep"), "{err}");
    let mut spec = workspace_tests::small_micelle_spec(&["analysis.discard_steps=0"]);
    spec.dynamics.dt = 0.01;
    let sys = micelle::build::build(&spec).expect("builds");
    let options = micelle::run::MicelleRunOptions {
        steps: Some(6_000),
        ..Default::default()
    };
    let mut sink = micelle::trajectory::MicelleMemory::default();
    let err =
        micelle::run::run(&sys, &mut sink, &options, &mut |_, _| {}).expect_err("0.01 blows up");
    assert!(err.to_string().contains("blow-up"), "{err}");
}
