//! `cargo xtask`: the project's automation (the xtask pattern: an alias in `.cargo/config.toml`).
//!
//! - `cargo xtask reproduce [--quick] [--only FIG] [--out DIR] [--shard K/N] [--merge DIR...]
//!   [--quiet] [--plan]`: the thesis reproduction, figures and report (docs/reproduce.md);
//! - `cargo xtask schemas`: regenerates `schemas/*.schema.json` from the spec types;
//! - `cargo xtask bench [--hydra-steps N] [--micelle-steps N] [--reps N] [--hydra-reps N]
//!   [--sweep-duration SU] [--no-lammps] [--only PART]`: Hydra and micelle speed, somersault
//!   and LAMMPS side by side (docs/performance.md).
//!
//! The arguments are parsed by clap (derive); `cargo xtask help`, `cargo xtask --help` and
//! `cargo xtask <command> --help` describe every option with its default and allowed values.

mod bench;
mod profile;
mod reproduce;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// The project's automation: the thesis reproduction, the JSON schemas and the benchmarks.
#[derive(Parser, Debug)]
#[command(
    name = "xtask",
    bin_name = "cargo xtask",
    arg_required_else_help = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// What `cargo xtask` can do.
#[derive(Subcommand, Debug)]
enum Command {
    /// Reproduces every figure of the thesis from the run specs in data/reproduce/ and writes
    /// the figures, report.md and report.html (docs/reproduce.md).
    ///
    /// Runs are cached by a hash of their resolved spec and the code version, so an
    /// interrupted reproduction resumes and a rerun with nothing changed only redraws.
    Reproduce(reproduce::Args),
    /// Regenerates schemas/*.schema.json from the spec types (a tidy test checks they are
    /// current).
    Schemas,
    /// Times somersault and LAMMPS side by side on this machine and writes
    /// docs/performance.md (with --only: one part, printed only).
    ///
    /// Hydra (bare loop, one thread), a sweep on 1 and 2 threads, the model variants and the
    /// micelle system (somersault on 1 and 2 threads, LAMMPS serial and on 2 MPI ranks); min
    /// and median of repetitions taken in turn. LAMMPS is `lmp` on PATH (and `mpirun`).
    Bench(bench::Args),
}

fn main() -> ExitCode {
    // clap prints --help (exit 0) and bad arguments with the usage (exit 2) itself
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Reproduce(args) => reproduce::run(args),
        Command::Schemas => write_schemas(),
        Command::Bench(args) => bench::run(args),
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
    let mut all = hydra::schemas();
    all.extend(micelle::schemas());
    for (name, text) in all {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests;
