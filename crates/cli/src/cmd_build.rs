//! `somersault build` and `somersault validate`.

use crate::console::say;
use crate::exit::{Exit, Failure};
use crate::outputs::{self, Output};
use crate::source;
use std::path::Path;

/// Builds a spec into a network file and prints what was built.
pub fn build(spec: &Path, out: &Path, sets: &[String], force: bool) -> Result<(), Failure> {
    crate::text_out::refuse_dash(Some(out), "--out", "the network is a binary file")?;
    outputs::check(&[spec], &[Output::staged(out, "--out")], force)?;
    let (_, net) = source::build_spec(spec, sets)?;
    network::file::write(&net, out).map_err(|e| Failure::new(Exit::Io, e.to_string()))?;
    let r = &net.report;
    say(&format!(
        "built {}: {} beads, {} springs, k0 = {:.6} su, alpha = {}, stored energy {:.3} su (shoulder {:.3}), dt = {:.5} su, {} steps, elastogravity M g L^2/B = {:.3}",
        out.display(),
        net.bead_count(),
        net.springs.len(),
        r.k0,
        r.alpha,
        r.pose_energy,
        r.pose_energy_shoulder,
        net.plan.time_step,
        net.plan.steps,
        r.elastogravity_body
    ));
    if !net.damping.dashpots.is_empty() {
        say(&format!(
            "  Kelvin-Voigt dashpots on {} springs: largest eta w dt/2 = {:.3} (the split scheme is accurate while it is small)",
            net.damping.dashpots.len(),
            r.dashpot_decay
        ));
    }
    if let Some([gt, gn]) = net.damping.axial_drag.first() {
        say(&format!(
            "  anisotropic drag: gamma_t = {gt:.5} su, gamma_n = {gn:.5} su per bead"
        ));
    }
    Ok(())
}

/// Validates a spec of either model (and that it builds), printing the resolved spec on
/// stdout and what its run would need (the `estimate:` line a run starts with) on stderr.
pub fn validate(spec: &Path, sets: &[String]) -> Result<(), String> {
    let (resolved, estimate) = if source::is_micelle_spec(spec)? {
        let resolved = spec::micelle::MicelleSpec::load(spec, sets).map_err(|e| e.to_string())?;
        model_build::micelle::build(&resolved).map_err(|e| format!("{}: {e}", spec.display()))?;
        let estimate = crate::limits::start_micelle(&resolved, None, 0)?;
        (resolved.to_toml(), estimate)
    } else {
        let (resolved, net) = source::build_spec(spec, sets)?;
        let estimate = crate::limits::start_hydra(&net, None, 0)?;
        (resolved.to_toml(), estimate)
    };
    println!("# {}: valid", spec.display());
    print!("{resolved}");
    crate::console::note(&estimate);
    Ok(())
}
