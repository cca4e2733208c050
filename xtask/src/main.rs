//! `cargo xtask`: the project's automation (the xtask pattern: an alias in `.cargo/config.toml`).
//!
//! - `cargo xtask reproduce [--quick] [--only FIG] [--out DIR] [--shard K/N] [--merge DIR...]`:
//!   the thesis reproduction, figures and report;
//! - `cargo xtask schemas`: regenerates `schemas/*.schema.json` from the spec types;
//! - `cargo xtask bench`: Hydra and micelle speed, somersault and LAMMPS side by side (docs/performance.md).

mod bench;
mod profile;
mod reproduce;

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("reproduce") => reproduce::run(&args[1..]),
        Some("schemas") => write_schemas(),
        Some("bench") => bench::run(&args[1..]),
        _ => Err(
            "usage: cargo xtask <reproduce [--quick] [--out DIR] | schemas | bench [--hydra-steps N] [--micelle-steps N] [--reps N] [--no-lammps]>"
                .to_string(),
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The workspace root (xtask lives one level below it).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(PathBuf::from)
        .unwrap_or_default()
}

fn write_schemas() -> Result<(), String> {
    let dir = root().join("schemas");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut all = spec::schema::all();
    all.push((analyze::result::SCHEMA_FILE, analyze::result::schema_json()));
    for (name, text) in all {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
