//! `cargo xtask reproduce`: at this stage, the default Hydra run with its summary.
//! The full reproduction of every figure (issue "cargo xtask reproduce") builds on this.

use trajectory::MemorySink;

/// Runs the default Hydra case (or, with `--quick`, its first 20 % in time) and prints a summary.
pub fn run(args: &[String]) -> Result<(), String> {
    let quick = args.iter().any(|a| a == "--quick");
    let path = crate::root().join("data/hydra/default.toml");
    let spec = spec::hydra::HydraSpec::load(&path, &[]).map_err(|e| e.to_string())?;
    let net = model_build::build(&spec).map_err(|e| e.to_string())?;
    let steps = if quick {
        net.plan.steps / 5
    } else {
        net.plan.steps
    };
    let mut sink = MemorySink::default();
    let started = std::time::Instant::now();
    let outcome = runner::run(
        &net,
        &mut sink,
        &runner::RunOptions { steps: Some(steps) },
        &mut |_, _| {},
    )
    .map_err(|e| e.to_string())?;
    let elapsed = started.elapsed().as_secs_f64();
    println!(
        "default Hydra ({}), {steps} steps in {elapsed:.2} s",
        spec.name
    );
    println!(
        "{:>9} {:>9} {:>9} {:>9}",
        "t [su]", "t [ms]", "H [su]", "L [su]"
    );
    let n = sink.observables.len();
    for k in (0..=10).map(|k| k * (n - 1) / 10) {
        let s = &sink.observables[k];
        println!(
            "{:>9.1} {:>9.1} {:>9.3} {:>9.3}",
            s.time, s.time_ms, s.tip_height, s.tip_x
        );
    }
    let shape = analyze::geometry::check(&net, &outcome.state.x);
    let verdict = analyze::stand::verdict(&net, &sink.observables);
    println!(
        "final shape clean: {}; stands inverted: {}",
        shape.is_clean(),
        verdict.stands
    );
    Ok(())
}
