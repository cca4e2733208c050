//! Times the bare integration loop of the default Hydra network (no output).
//! `cargo run --release -p runner --example step_rate -- [STEPS] [SPEC]`

use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let steps: u64 = args
        .next()
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(100_000);
    let spec_path = args
        .next()
        .unwrap_or_else(|| "data/hydra/default.toml".into());
    let spec = spec::hydra::HydraSpec::load(std::path::Path::new(&spec_path), &[])?;
    let net = model_build::build(&spec)?;
    let mut times = Vec::new();
    for _ in 0..5 {
        let mut sim = runner::assemble(&net, Vec::new());
        let t0 = Instant::now();
        sim.advance(steps, 100)?;
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{} beads, {} springs, {steps} steps: min {:.3} s, median {:.3} s ({:.3e} steps/s, {:.3e} bead-steps/s)",
        net.bead_count(),
        net.springs.len(),
        times[0],
        times[2],
        steps as f64 / times[2],
        steps as f64 * net.bead_count() as f64 / times[2]
    );
    Ok(())
}
