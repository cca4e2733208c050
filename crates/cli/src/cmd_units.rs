//! `somersault units`: Table 2.2 recomputed from Table 2.1.

use crate::source;
use std::path::Path;

/// Prints the derivation and the unit table.
pub fn units(spec: Option<&Path>, sets: &[String]) -> Result<(), String> {
    let inputs = match spec {
        Some(path) => source::load_spec(path, sets)?.units,
        None if sets.is_empty() => units::UnitsSpec::default(),
        None => return Err("--set needs a spec to apply to".into()),
    };
    let derived = inputs.derive().map_err(|e| e.to_string())?;
    print!("{}", derived.render());
    Ok(())
}
