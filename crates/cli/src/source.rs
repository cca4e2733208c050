//! Loading what a Hydra command is given: a spec (TOML) or a built network file (which model a
//! file is, `kind.rs` says).

use hydra::network::Network;
use hydra::spec::HydraSpec;
use std::path::Path;

/// Refuses `--set` for a built file (`what`: "network", "micelle system"): overrides apply
/// to specs.
pub fn refuse_sets(path: &Path, sets: &[String], what: &str) -> Result<(), String> {
    if sets.is_empty() {
        return Ok(());
    }
    Err(format!(
        "{}: --set applies to specs; this is a built {what} (rebuild it from its spec with the overrides)",
        path.display()
    ))
}

/// Loads and validates a spec with overrides.
pub fn load_spec(path: &Path, sets: &[String]) -> Result<HydraSpec, String> {
    HydraSpec::load(path, sets).map_err(|e| e.to_string())
}

/// Whether a built network's step is checked by the trial of `hydra::build::trial`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trial {
    /// Check it (the default of every verb).
    Check,
    /// Skip it (`run --no-trial`): the spec's `trial_duration` is set to 0.
    Skip,
}

impl Trial {
    /// `Skip` when `skip` is set.
    pub fn from_skip(skip: bool) -> Self {
        if skip { Trial::Skip } else { Trial::Check }
    }
}

/// Builds the network of a spec, its step checked by the trial of `hydra::build::trial`; an auto
/// step the trial lowered is said on stderr.
pub fn build_spec(path: &Path, sets: &[String]) -> Result<(HydraSpec, Network), String> {
    build_spec_with(path, sets, Trial::Check)
}

fn build_spec_with(
    path: &Path,
    sets: &[String],
    trial: Trial,
) -> Result<(HydraSpec, Network), String> {
    let mut spec = load_spec(path, sets)?;
    if trial == Trial::Skip {
        spec.integrator.trial_duration = 0.0;
    }
    let checked = hydra::build::trial::build_checked(&spec, &mut hydra::run::trial::trial)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    for r in &checked.retries {
        eprintln!(
            "note: {}: the trial of the first {} su blew up at integrator.stability_fraction = {} (step {:.5} su): {}; lowered by integrator.trial_retry_factor = {}",
            path.display(),
            spec.integrator.trial_duration,
            r.stability_fraction,
            r.time_step,
            r.failure,
            spec.integrator.trial_retry_factor
        );
    }
    Ok((checked.spec, checked.net))
}

/// Checks a built network's step by the same trial (a network file does not carry its spec's
/// `trial_duration`: the default is used).
fn trial_network(net: &Network, path: &Path) -> Result<(), String> {
    let steps = hydra::build::trial::trial_steps(hydra::spec::DEFAULT_TRIAL_DURATION, net);
    hydra::run::trial::trial(net, steps).map_err(|failure| {
        format!(
            "{}: the network's time step {} su blows up in the trial of its first {} su: {failure}; rebuild it from its spec with a smaller integrator.stability_fraction or time_step = 0 (auto)",
            path.display(),
            net.plan.time_step,
            hydra::spec::DEFAULT_TRIAL_DURATION
        )
    })
}

/// A network from a spec or a network file (recognised by its magic bytes).
pub fn network_from(
    path: &Path,
    sets: &[String],
    trial: Trial,
) -> Result<(Network, Option<String>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    if hydra::network::file::looks_like_network(&bytes) {
        refuse_sets(path, sets, "network")?;
        let net = hydra::network::file::from_bytes(&bytes, &path.display().to_string())
            .map_err(|e| e.to_string())?;
        if trial == Trial::Check {
            trial_network(&net, path)?;
        }
        return Ok((net, None));
    }
    let text = String::from_utf8(bytes)
        .map_err(|_| format!("{}: neither a network file nor UTF-8 TOML", path.display()))?;
    let (_, net) = build_spec_with(path, sets, trial)?;
    Ok((net, Some(text)))
}
