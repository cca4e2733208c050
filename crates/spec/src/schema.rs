//! JSON Schemas of spec kinds, generated from the Rust types of each model's spec.
//!
//! `schemas/*.schema.json` are written by `cargo xtask schemas` from every model's list, and a
//! test in `tests/` fails when they are out of date.

/// The schema of a spec type as the pretty JSON `schemas/` holds (newline-terminated).
pub fn pretty<T: schemars::JsonSchema>() -> String {
    let schema = schemars::schema_for!(T);
    let mut s = serde_json::to_string_pretty(&schema).unwrap_or_default();
    s.push('\n');
    s
}
