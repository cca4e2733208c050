//! LAMMPS input for the same models: a data file, tables and an input script that LAMMPS
//! (Debian's `lammps`, `lmp`) runs as it is, so results and speed can be compared side by side.
//!
//! What differs from somersault is written into each script as comments, and in
//! `docs/pipelines.md`. Architecture invariant: this crate writes text; it runs nothing.

pub mod hydra;
pub mod micelle;

use std::path::Path;

/// Writes `text` to `dir/name`, naming the file in the error.
pub fn write(dir: &Path, name: &str, text: &str) -> Result<(), String> {
    let path = dir.join(name);
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
}
