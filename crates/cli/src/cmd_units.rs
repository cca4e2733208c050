//! `somersault units`: Table 2.2 recomputed from Table 2.1 (Hydra only: the micelle model is
//! in reduced units).

use crate::kind::{Input, Model, Stage};
use crate::source;
use std::path::Path;

/// Prints the derivation and the unit table of a Hydra spec.
pub fn units(spec: Option<&Path>, sets: &[String]) -> Result<(), String> {
    if let Some(path) = spec {
        let input = Input::detect(path)?;
        match (input.stage, input.model) {
            (Stage::Spec | Stage::Unknown, Model::Hydra) => {}
            (Stage::Spec, Model::Micelle) => {
                return Err(format!(
                    "{p}: this is {}; `somersault units` prints Hydra's Table 2.2 (the simulation units derived from a Hydra spec's [units], Table 2.1), and the micelle model has none: its specs are in reduced units (sigma = m = kT = 1); `somersault validate {p}` prints the micelle spec resolved",
                    input.describe(),
                    p = path.display()
                ));
            }
            _ => return Err(input.refuse(path, "units", "a Hydra spec (TOML)")),
        }
    }
    let inputs = match spec {
        Some(path) => source::load_spec(path, sets)?.units,
        None if sets.is_empty() => units::UnitsSpec::default(),
        None => return Err("--set needs a spec to apply to".into()),
    };
    let derived = inputs.derive().map_err(|e| e.to_string())?;
    print!("{}", derived.render());
    Ok(())
}
