//! Loading what a command is given: a spec (TOML) or a built network file.

use network::Network;
use spec::hydra::HydraSpec;
use std::path::Path;

/// Whether the spec at `path` declares `kind = "micelle"` (anything else is read as Hydra,
/// whose errors then name the fields).
pub fn is_micelle_spec(path: &Path) -> Result<bool, String> {
    let text = spec::read_text(path).map_err(|e| e.to_string())?;
    Ok(text
        .parse::<toml::Table>()
        .ok()
        .and_then(|t| t.get("kind").and_then(|k| k.as_str().map(String::from)))
        .as_deref()
        == Some("micelle"))
}

/// Loads and validates a spec with overrides.
pub fn load_spec(path: &Path, sets: &[String]) -> Result<HydraSpec, String> {
    HydraSpec::load(path, sets).map_err(|e| e.to_string())
}

/// Builds the network of a spec.
pub fn build_spec(path: &Path, sets: &[String]) -> Result<(HydraSpec, Network), String> {
    let spec = load_spec(path, sets)?;
    let net = model_build::build(&spec).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((spec, net))
}

/// A network from a spec or a network file (recognised by its magic bytes).
pub fn network_from(path: &Path, sets: &[String]) -> Result<(Network, Option<String>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    if network::file::looks_like_network(&bytes) {
        if !sets.is_empty() {
            return Err(format!(
                "{}: --set applies to specs; this is a built network (rebuild it from its spec with the overrides)",
                path.display()
            ));
        }
        let net = network::file::from_bytes(&bytes, &path.display().to_string())
            .map_err(|e| e.to_string())?;
        return Ok((net, None));
    }
    let text = String::from_utf8(bytes)
        .map_err(|_| format!("{}: neither a network file nor UTF-8 TOML", path.display()))?;
    let (_, net) = build_spec(path, sets)?;
    Ok((net, Some(text)))
}
