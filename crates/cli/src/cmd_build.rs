//! `somersault build` and `somersault validate`, for specs of either model (and, for
//! `validate`, the built files).

use crate::console::say;
use crate::exit::{Exit, Failure};
use crate::kind::{Input, Model, Stage};
use crate::outputs::{self, Output};
use crate::source;
use std::path::Path;

/// What `build` and `validate` take.
const SPEC: &str = "a spec (TOML, either model)";

/// Builds a spec of either model into the file `run` takes (a Hydra network or a micelle
/// system) and prints what was built.
pub fn build(spec: &Path, out: &Path, sets: &[String], force: bool) -> Result<(), Failure> {
    let input = Input::detect(spec)?;
    let model = match input.stage {
        Stage::Spec | Stage::Unknown => input.model,
        _ => return Err(input.refuse(spec, "build", SPEC).into()),
    };
    crate::text_out::refuse_dash(
        Some(out),
        "--out",
        &format!("the built {} is a binary file", built_name(model)),
    )?;
    outputs::check(&[spec], &[Output::staged(out, "--out")], force)?;
    if model == Model::Micelle {
        return build_micelle(spec, out, sets);
    }
    let (_, net) = source::build_spec(spec, sets)?;
    hydra::network::file::write(&net, out).map_err(|e| Failure::new(Exit::Io, e.to_string()))?;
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

/// The built file of a model, in a phrase.
fn built_name(model: Model) -> &'static str {
    match model {
        Model::Hydra => "network",
        Model::Micelle => "micelle system",
    }
}

/// The micelle half of `build`: spec → micelle system file.
fn build_micelle(spec: &Path, out: &Path, sets: &[String]) -> Result<(), Failure> {
    let (_, sys) = crate::cmd_micelle::build_spec(spec, sets)?;
    micelle::system::write(&sys, out).map_err(|e| Failure::new(Exit::Io, e.to_string()))?;
    let b = sys
        .types
        .iter()
        .filter(|t| **t == micelle::system::TYPE_B)
        .count();
    let [lx, ly, lz] = sys.box_lengths;
    let p = &sys.plan;
    say(&format!(
        "built {}: {} monomers ({} A, {b} B) in a {lx} x {ly} x {lz} box, dt = {} tau, {} equilibration + {} shear steps, top wall at {:.4} sigma/tau, {} layers, seed {}",
        out.display(),
        sys.x.len(),
        sys.x.len() - b,
        p.dt,
        p.equilibration_steps,
        p.shear_steps,
        p.top_wall_velocity,
        p.layers,
        sys.seed
    ));
    Ok(())
}

/// Validates a spec of either model (and that it builds), or a built network or micelle
/// system (decoded and checked as `run` would), printing the resolved spec on stdout and what
/// its run would need (the `estimate:` line a run starts with) on stderr.
pub fn validate(spec: &Path, sets: &[String]) -> Result<(), String> {
    let input = Input::detect(spec)?;
    let (resolved, estimate) = match (input.stage, input.model) {
        (Stage::Spec, Model::Micelle) => {
            let (resolved, sys) = crate::cmd_micelle::build_spec(spec, sets)?;
            let estimate = crate::limits::start_micelle(&sys, None, 0)?;
            (resolved.to_toml(), estimate)
        }
        (Stage::Built, Model::Micelle) => {
            source::refuse_sets(spec, sets, "micelle system")?;
            let sys = micelle::system::read(spec).map_err(|e| e.to_string())?;
            let estimate = crate::limits::start_micelle(&sys, None, 0)?;
            // the resolved spec it was built from, as built (provenance; nothing reads it)
            (sys.spec_toml, estimate)
        }
        (Stage::Built, Model::Hydra) => {
            let (net, _) = source::network_from(spec, sets, source::Trial::Check)?;
            let estimate = crate::limits::start_hydra(&net, None, 0)?;
            (net.spec_toml.clone(), estimate)
        }
        (Stage::Spec | Stage::Unknown, _) => {
            let (resolved, net) = source::build_spec(spec, sets)?;
            let estimate = crate::limits::start_hydra(&net, None, 0)?;
            (resolved.to_toml(), estimate)
        }
        _ => {
            return Err(input.refuse(
                spec,
                "validate",
                &format!("{SPEC} or a file from `somersault build`"),
            ));
        }
    };
    match input.stage {
        Stage::Built => println!(
            "# {}: valid: {}; the spec it was built from:",
            spec.display(),
            input.describe()
        ),
        _ => println!("# {}: valid", spec.display()),
    }
    print!("{resolved}");
    crate::console::note(&estimate);
    Ok(())
}
