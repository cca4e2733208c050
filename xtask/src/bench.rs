//! `cargo xtask bench`: steps per second of the default Hydra network, bare loop (no output),
//! 5 repetitions in one run, min and median.

use std::time::Instant;

/// Runs the benchmark and prints min/median.
pub fn run(args: &[String]) -> Result<(), String> {
    let steps: u64 = match args.first() {
        Some(s) => s
            .parse()
            .map_err(|_| format!("STEPS must be a number, got {s}"))?,
        None => 100_000,
    };
    let path = crate::root().join("data/hydra/default.toml");
    let spec = spec::hydra::HydraSpec::load(&path, &[]).map_err(|e| e.to_string())?;
    let net = model_build::build(&spec).map_err(|e| e.to_string())?;
    let mut times = Vec::new();
    for _ in 0..5 {
        let mut sim = runner::assemble(&net, Vec::new());
        let t0 = Instant::now();
        sim.advance(steps, 100).map_err(|e| e.to_string())?;
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    println!(
        "default Hydra: {} beads, {} springs, {steps} steps, 1 thread: min {:.3} s, median {:.3} s, {:.3e} steps/s, {:.3e} bead-steps/s",
        net.bead_count(),
        net.springs.len(),
        times[0],
        times[2],
        steps as f64 / times[2],
        steps as f64 * net.bead_count() as f64 / times[2]
    );
    Ok(())
}
