//! `somersault`: the command line. Each verb is one pipeline stage:
//! spec → `build` → network → `run` → trajectory (MCAP) → `inspect`.

mod cmd_analyze;
mod cmd_build;
mod cmd_export;
mod cmd_inspect;
mod cmd_micelle;
mod cmd_plot;
mod cmd_run;
mod cmd_units;
mod limits;
mod outputs;
mod source;
mod staged;
mod summary;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Simulations of the Hydra somersault and of wormlike micelles under shear, from data-first specs.
#[derive(Parser)]
#[command(name = "somersault", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    #[command(flatten)]
    limits: limits::Limits,
}

#[derive(Subcommand)]
enum Command {
    /// Build a network file from a spec.
    Build {
        /// The spec (TOML).
        spec: PathBuf,
        /// Where to write the network (postcard with a versioned header).
        #[arg(long)]
        out: PathBuf,
        /// Override a spec field: --set elasticity.alpha=1 (repeatable).
        #[arg(long = "set", value_name = "FIELD=VALUE")]
        sets: Vec<String>,
        /// Replace existing outputs, and delete a leftover NAME.part that no run holds (by
        /// default both are refused: nothing already on disk is overwritten).
        #[arg(long)]
        force: bool,
    },
    /// Run a spec or a built network and record the trajectory (MCAP).
    Run {
        /// A spec (TOML) or a network file from `build`.
        input: PathBuf,
        /// Override a spec field (specs only; repeatable).
        #[arg(long = "set", value_name = "FIELD=VALUE")]
        sets: Vec<String>,
        #[command(flatten)]
        output: RunOutput,
    },
    /// Continue a run from a checkpoint written by `run --checkpoint-every`; the trajectory it
    /// writes (from the checkpoint's step on) is bit-identical to the uninterrupted run's.
    Resume {
        /// The checkpoint file (.ckpt).
        checkpoint: PathBuf,
        #[command(flatten)]
        output: RunOutput,
    },
    /// Check a spec and print the resolved form, or the first error.
    Validate {
        /// The spec (TOML).
        spec: PathBuf,
        /// Override a spec field (repeatable).
        #[arg(long = "set", value_name = "FIELD=VALUE")]
        sets: Vec<String>,
    },
    /// Print the simulation-unit table (Table 2.2) derived from a spec's units (default: the built-in inputs).
    Units {
        /// A spec whose `units` table to use.
        spec: Option<PathBuf>,
        /// Override a spec field (repeatable).
        #[arg(long = "set", value_name = "FIELD=VALUE")]
        sets: Vec<String>,
    },
    /// Measure a recorded run: phases, rise fit, power, threshold energy, junction force, bending.
    Analyze {
        /// The .mcap trajectory (a recovered .mcap.part works too).
        file: PathBuf,
        /// Where to write the result (versioned JSON, schemas/analysis-result.schema.json).
        #[arg(long)]
        out: PathBuf,
        /// Also write observables.csv and bending.csv into this folder.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Analyse a damaged file (a CRC or length that does not match) up to its first
        /// damage instead of refusing it; the result records the damage.
        #[arg(long)]
        readable_prefix: bool,
        /// Replace existing outputs, and delete a leftover NAME.part that no run holds (by
        /// default both are refused: nothing already on disk is overwritten).
        #[arg(long)]
        force: bool,
    },
    /// Write the same model as input files for another engine.
    Export {
        #[command(subcommand)]
        command: ExportCommand,
    },
    /// The wormlike-micelle model of chapter 5: run, resume, analyze.
    Micelle {
        #[command(subcommand)]
        command: MicelleCommand,
    },
    /// Draw a quick look at a run or a result as one SVG or PNG picture: Hydra, H/L and the
    /// energy by region (recording) or the bending energy (result); micelles, the velocity
    /// profile against the linear one and the temperature profile.
    Plot {
        /// A .mcap recording (Hydra or micelle) or a .json result of `analyze` / `micelle analyze`.
        input: PathBuf,
        /// The picture: NAME.svg or NAME.png (written as NAME.part until complete), or - for
        /// standard output.
        #[arg(short = 'o', long)]
        out: PathBuf,
        /// The format when it is not the extension's: svg or png (standard output: svg).
        #[arg(long, value_parser = ["svg", "png"])]
        format: Option<String>,
        /// Plot a damaged recording up to its first damage instead of refusing it.
        #[arg(long)]
        readable_prefix: bool,
        /// Replace an existing picture, and delete a leftover NAME.part that no run holds.
        #[arg(long)]
        force: bool,
    },
    /// Summarise an MCAP trajectory: channels, counts, time span, metadata, finished or recovered.
    Inspect {
        /// The .mcap file (or a .mcap.part left by an interrupted run).
        file: PathBuf,
    },
}

#[derive(Subcommand)]
enum ExportCommand {
    /// LAMMPS data file and input script: Hydra (bonds, drag, gravity, floor, anchors) or
    /// micelles (pair tables, Langevin; the shear phase with its walls in `in.shear`).
    Lammps {
        /// The spec (TOML).
        spec: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Override a spec field (repeatable).
        #[arg(long = "set", value_name = "FIELD=VALUE")]
        sets: Vec<String>,
        /// Start from the last state recorded in this run instead of the built start.
        #[arg(long)]
        state: Option<PathBuf>,
        /// Steps of the LAMMPS run script (0: the Hydra spec's whole run; micelles: 10000).
        #[arg(long, default_value_t = 0)]
        steps: u64,
        /// Replace existing outputs, and delete a leftover NAME.part that no run holds (by
        /// default both are refused: nothing already on disk is overwritten).
        #[arg(long)]
        force: bool,
    },
}

#[derive(Subcommand)]
enum MicelleCommand {
    /// Build the system of a micelle spec and run it (equilibration, then shear), recording MCAP.
    Run {
        /// The micelle spec (TOML, `kind = "micelle"`).
        spec: PathBuf,
        /// Override a spec field: --set shear.shear_rate=0.005 (repeatable).
        #[arg(long = "set", value_name = "FIELD=VALUE")]
        sets: Vec<String>,
        #[command(flatten)]
        output: MicelleOutput,
    },
    /// Continue a micelle run from its checkpoint, bit-identically.
    Resume {
        /// The checkpoint (.ckpt) written by `micelle run --checkpoint-every`.
        checkpoint: PathBuf,
        #[command(flatten)]
        output: MicelleOutput,
    },
    /// Average the layer profiles and count chains in a recorded micelle run.
    Analyze {
        /// The .mcap recording.
        file: PathBuf,
        /// Where to write the result (JSON).
        #[arg(long)]
        out: PathBuf,
        /// Analyse a damaged file up to its first damage instead of refusing it.
        #[arg(long)]
        readable_prefix: bool,
        /// Replace existing outputs, and delete a leftover NAME.part that no run holds (by
        /// default both are refused: nothing already on disk is overwritten).
        #[arg(long)]
        force: bool,
    },
}

/// What `micelle run` and `micelle resume` write.
#[derive(clap::Args)]
struct MicelleOutput {
    /// Where to write the trajectory (.mcap).
    #[arg(long)]
    out: PathBuf,
    /// Stop at this step (default: equilibration + shear steps of the spec).
    #[arg(long)]
    steps: Option<u64>,
    /// Write a checkpoint (OUT.ckpt, replaced each time) every N steps.
    #[arg(long, value_name = "N")]
    checkpoint_every: Option<u64>,
    /// Worker threads for the forces (default: all cores); results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Replace existing outputs, and delete a leftover NAME.part that no run holds (by
    /// default both are refused: nothing already on disk is overwritten).
    #[arg(long)]
    force: bool,
}

impl MicelleOutput {
    fn args(&self) -> cmd_micelle::MicelleArgs<'_> {
        cmd_micelle::MicelleArgs {
            out: &self.out,
            steps: self.steps,
            checkpoint_every: self.checkpoint_every,
            threads: self.threads,
            quiet: self.quiet,
            force: self.force,
        }
    }
}

/// What `run` and `resume` write and for how long.
#[derive(clap::Args)]
struct RunOutput {
    /// Where to write the trajectory (.mcap); written as OUT.part until the run ends. An
    /// existing OUT or OUT.part is refused (see --force).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Stop at this step (default: the spec's duration / time step).
    #[arg(long)]
    steps: Option<u64>,
    /// Also write the observables as CSV to this file (as CSV.part until the run ends; the
    /// last line, `# status: ...`, says how the run ended).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Write a checkpoint (OUT.ckpt, replaced each time) every N steps; needs --out.
    #[arg(long, value_name = "N")]
    checkpoint_every: Option<u64>,
    /// Print only the final summary.
    #[arg(long)]
    quiet: bool,
    /// Replace existing outputs, and delete a leftover NAME.part that no run holds (by
    /// default both are refused: nothing already on disk is overwritten).
    #[arg(long)]
    force: bool,
}

impl RunOutput {
    fn args(&self) -> cmd_run::RunArgs<'_> {
        cmd_run::RunArgs {
            out: self.out.as_deref(),
            steps: self.steps,
            csv: self.csv.as_deref(),
            checkpoint_every: self.checkpoint_every,
            quiet: self.quiet,
            force: self.force,
        }
    }
}

/// A closed stdout (`somersault inspect f | head -1`) ends the program quietly with the
/// shell's SIGPIPE status instead of a panic message.
fn quiet_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let text = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if text.contains("Broken pipe") {
            std::process::exit(141);
        }
        default(info);
    }));
}

fn main() -> ExitCode {
    quiet_on_broken_pipe();
    let cli = Cli::parse();
    if let Err(message) = cli.limits.install() {
        eprintln!("error: {message}");
        return ExitCode::FAILURE;
    }
    let result = match cli.command {
        Command::Build {
            spec,
            out,
            sets,
            force,
        } => cmd_build::build(&spec, &out, &sets, force),
        Command::Run {
            input,
            sets,
            output,
        } => cmd_run::run(cmd_run::Source::Input(&input, &sets), &output.args()),
        Command::Resume { checkpoint, output } => {
            cmd_run::run(cmd_run::Source::Checkpoint(&checkpoint), &output.args())
        }
        Command::Validate { spec, sets } => cmd_build::validate(&spec, &sets),
        Command::Units { spec, sets } => cmd_units::units(spec.as_deref(), &sets),
        Command::Export { command } => match command {
            ExportCommand::Lammps {
                spec,
                out,
                sets,
                state,
                steps,
                force,
            } => cmd_export::lammps(&spec, &sets, &out, state.as_deref(), steps, force),
        },
        Command::Micelle { command } => match command {
            MicelleCommand::Run { spec, sets, output } => {
                cmd_micelle::run(Some((&spec, &sets)), None, &output.args())
            }
            MicelleCommand::Resume { checkpoint, output } => {
                cmd_micelle::run(None, Some(&checkpoint), &output.args())
            }
            MicelleCommand::Analyze {
                file,
                out,
                readable_prefix,
                force,
            } => cmd_micelle::analyze(&file, &out, readable_prefix, force),
        },
        Command::Inspect { file } => cmd_inspect::inspect(&file),
        Command::Plot {
            input,
            out,
            format,
            readable_prefix,
            force,
        } => cmd_plot::plot(&input, &out, format.as_deref(), readable_prefix, force),
        Command::Analyze {
            file,
            out,
            csv,
            readable_prefix,
            force,
        } => cmd_analyze::analyze(&file, &out, csv.as_deref(), readable_prefix, force),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}
