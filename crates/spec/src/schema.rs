//! JSON Schemas of every spec kind, generated from the Rust types.
//!
//! `schemas/*.schema.json` are written by `cargo xtask schemas` and a test in `tests/`
//! fails when they are out of date.

/// (file name, schema JSON) for every spec kind.
pub fn all() -> Vec<(&'static str, String)> {
    let hydra = schemars::schema_for!(crate::hydra::HydraSpec);
    let micelle = schemars::schema_for!(crate::micelle::MicelleSpec);
    vec![
        ("hydra-spec.schema.json", pretty(&hydra)),
        ("micelle-spec.schema.json", pretty(&micelle)),
    ]
}

fn pretty(schema: &schemars::Schema) -> String {
    let mut s = serde_json::to_string_pretty(schema).unwrap_or_default();
    s.push('\n');
    s
}
