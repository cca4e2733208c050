//! `hanging-chain build | run | resume | analyze`: the hanging chain through the generic
//! stages (spec → system → MCAP trajectory and checkpoints → analysis), one verb each.

use clap::{Parser, Subcommand};
use hanging_chain::{Chain, HangingChain};
use model::Model;
use std::path::{Path, PathBuf};

/// The hanging chain on the generic stages.
#[derive(Parser)]
#[command(version)]
struct Cli {
    #[command(subcommand)]
    verb: Verb,
}

#[derive(Subcommand)]
enum Verb {
    /// Build a spec (TOML) into the system file (JSON) that `run` takes.
    Build {
        /// The spec, e.g. examples/hanging-chain/chain.toml.
        spec: PathBuf,
        /// Where to write the system.
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Run a spec or a built system and record it (MCAP: observables and a 3-D scene).
    Run {
        /// A spec (.toml) or a system (.json).
        input: PathBuf,
        /// The recording.
        #[arg(short, long)]
        out: PathBuf,
        /// Where checkpoints go (on the schedule's checkpoint steps).
        #[arg(long)]
        checkpoint: Option<PathBuf>,
    },
    /// Continue a run from a checkpoint into a new recording (from the checkpoint's step on).
    Resume {
        /// The checkpoint.
        checkpoint: PathBuf,
        /// The recording.
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Measure a recording: the tip's height at rest and its relaxation time, against the
    /// exact values.
    Analyze {
        /// The recording.
        recording: PathBuf,
    },
}

fn system_of(input: &Path) -> Result<Chain, String> {
    let text = std::fs::read_to_string(input).map_err(|e| format!("{}: {e}", input.display()))?;
    let shown = input.display().to_string();
    if input.extension().is_some_and(|e| e == "json") {
        serde_json::from_str::<Chain>(&text)
            .map_err(|e| format!("{shown}: not a chain system: {e}"))
    } else {
        hanging_chain::build(&text, &shown)
    }
}

fn record(
    system: &Chain,
    state: <HangingChain as Model>::State,
    out: &Path,
    checkpoint: Option<PathBuf>,
) -> Result<(), String> {
    let run = [
        ("code_version", system.code_version.clone()),
        ("seed", "none (deterministic)".to_string()),
        ("units", "model units".to_string()),
    ];
    let mut rec =
        record::model::ModelRecorder::<HangingChain>::create(out, system, &run, checkpoint)
            .map_err(|e| e.to_string())?;
    let mut sim = HangingChain::assemble(system, state);
    let schedule = HangingChain::schedule(system);
    // a resume rewrites the checkpoint's step, so that its file holds the run from there on
    let start = model::run::Start::Fire;
    let outcome =
        model::run::run::<HangingChain, _>(system, &mut sim, &schedule, &mut rec, &|| false, start);
    let step = HangingChain::clock(&sim).step;
    match outcome {
        Ok(_) => rec
            .finish("completed", step, "")
            .map(|_| ())
            .map_err(|e| e.to_string()),
        Err(e) => {
            // the file is finished as failed, so it reads back with what was recorded
            let _ = rec.finish("failed", step, &e.to_string());
            Err(e.to_string())
        }
    }
}

fn main() -> std::process::ExitCode {
    let result = match Cli::parse().verb {
        Verb::Build { spec, out } => system_of(&spec).and_then(|s| {
            let json = serde_json::to_string_pretty(&s).map_err(|e| e.to_string())?;
            std::fs::write(&out, json).map_err(|e| format!("{}: {e}", out.display()))
        }),
        Verb::Run {
            input,
            out,
            checkpoint,
        } => system_of(&input)
            .and_then(|s| record(&s, HangingChain::initial_state(&s), &out, checkpoint)),
        Verb::Resume { checkpoint, out } => {
            record::model::read_checkpoint::<HangingChain>(&checkpoint)
                .map_err(|e| e.to_string())
                .and_then(|(s, state)| record(&s, state, &out, Some(checkpoint.clone())))
        }
        Verb::Analyze { recording } => record::model::read::<HangingChain>(&recording)
            .map_err(|e| e.to_string())
            .and_then(|r| hanging_chain::analyse(&r.system, &r.samples))
            .map(|r| println!("{r:#?}")),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
