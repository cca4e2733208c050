//! Tests of the command line: every subcommand's `--help` works and documents every option,
//! the values with a fixed set are checked, and every `cargo xtask …` command the README, the
//! docs and the scripts show parses.

use super::Cli;
use clap::CommandFactory;
use clap::Parser;
use clap::error::ErrorKind;

fn parse(line: &str) -> Result<Cli, clap::Error> {
    Cli::try_parse_from(std::iter::once("xtask").chain(line.split_whitespace()))
}

#[test]
fn the_command_line_is_consistent() {
    Cli::command().debug_assert();
}

#[test]
fn every_subcommand_has_a_help_naming_every_option() {
    let mut cli = Cli::command();
    let names: Vec<String> = cli
        .get_subcommands()
        .map(|s| s.get_name().to_string())
        .collect();
    assert_eq!(names, ["reproduce", "schemas", "bench"]);
    for name in &names {
        let err = parse(&format!("{name} --help")).expect_err("--help stops the parse");
        assert_eq!(err.kind(), ErrorKind::DisplayHelp, "{name} --help");
        let help = err.to_string();
        let sub = cli
            .find_subcommand_mut(name)
            .expect("the subcommand exists");
        assert!(sub.get_about().is_some(), "{name} has no description");
        for arg in sub.get_arguments() {
            let Some(long) = arg.get_long() else { continue };
            if long == "help" {
                continue;
            }
            assert!(
                help.contains(&format!("--{long}")),
                "`{name} --help` does not name --{long}:\n{help}"
            );
            let doc = arg
                .get_long_help()
                .or(arg.get_help())
                .map(|h| h.to_string());
            assert!(
                doc.is_some_and(|d| d.len() > 20),
                "{name} --{long} is not documented"
            );
        }
    }
    for top in ["--help", "help"] {
        let err = parse(top).expect_err("help stops the parse");
        assert_eq!(err.kind(), ErrorKind::DisplayHelp, "{top}");
        for name in &names {
            assert!(
                err.to_string().contains(name.as_str()),
                "{top} names {name}"
            );
        }
    }
}

#[test]
fn the_options_of_every_subcommand_are_the_documented_ones() {
    let cli = Cli::command();
    let longs = |name: &str| -> Vec<String> {
        let sub = cli.find_subcommand(name).expect("the subcommand exists");
        let mut v: Vec<String> = sub
            .get_arguments()
            .filter_map(|a| a.get_long())
            .filter(|l| *l != "help")
            .map(String::from)
            .collect();
        v.sort();
        v
    };
    assert_eq!(
        longs("reproduce"),
        [
            "case",
            "fresh-micelle",
            "long",
            "merge",
            "only",
            "out",
            "plan",
            "quick",
            "quiet",
            "shard"
        ]
    );
    assert_eq!(
        longs("bench"),
        [
            "hydra-reps",
            "hydra-steps",
            "micelle-steps",
            "no-lammps",
            "only",
            "reps",
            "sweep-duration"
        ]
    );
    assert!(longs("schemas").is_empty());
    // docs/reproduce.md's table names every reproduce option
    let doc = std::fs::read_to_string(super::root().join("docs/reproduce.md")).unwrap_or_default();
    for long in longs("reproduce") {
        assert!(
            doc.contains(&format!("| `--{long}")),
            "docs/reproduce.md's options table lacks --{long}"
        );
    }
}

#[test]
fn reproduce_only_takes_a_figure_id_or_its_start_and_lists_them_otherwise() {
    for ok in [
        "fig3_8",
        "fig3",
        "fig5",
        "fig3_8_bead_weight",
        "extreme",
        "fig_a2",
    ] {
        assert!(parse(&format!("reproduce --only {ok}")).is_ok(), "{ok}");
    }
    let help = Cli::command()
        .find_subcommand_mut("reproduce")
        .expect("reproduce")
        .render_long_help()
        .to_string();
    for id in super::reproduce::figure_ids() {
        assert!(
            parse(&format!("reproduce --only {id}")).is_ok(),
            "{id} is refused"
        );
        assert!(help.contains(id), "reproduce --help does not list {id}");
    }
    let err = parse("reproduce --only fig9").expect_err("no such figure");
    assert_eq!(err.kind(), ErrorKind::ValueValidation);
    let text = err.to_string();
    assert!(text.contains("fig3_8") && text.contains("fig5_5"), "{text}");
}

#[test]
fn bad_values_and_unknown_options_are_refused() {
    for (line, kind) in [
        ("reproduce --shard 0/4", ErrorKind::ValueValidation),
        ("reproduce --shard 5/4", ErrorKind::ValueValidation),
        ("reproduce --shard 1-4", ErrorKind::ValueValidation),
        (
            "reproduce --shard 1/2 --merge a b",
            ErrorKind::ArgumentConflict,
        ),
        ("reproduce --merge", ErrorKind::InvalidValue),
        ("reproduce --out", ErrorKind::InvalidValue),
        ("reproduce --fast", ErrorKind::UnknownArgument),
        ("reproduce fig3_8", ErrorKind::UnknownArgument),
        ("bench --only lammps", ErrorKind::InvalidValue),
        ("bench --reps 0", ErrorKind::ValueValidation),
        ("bench --reps x", ErrorKind::ValueValidation),
        ("bench --hydra-steps 0", ErrorKind::ValueValidation),
        ("bench --hydra-steps -5", ErrorKind::UnknownArgument),
        ("bench --sweep-duration -1", ErrorKind::UnknownArgument),
        ("bench --sweep-duration 0", ErrorKind::ValueValidation),
        ("bench --lammps", ErrorKind::UnknownArgument),
        ("schemas --quick", ErrorKind::UnknownArgument),
        ("frobnicate", ErrorKind::InvalidSubcommand),
    ] {
        match parse(line) {
            Ok(cli) => panic!("`{line}` parsed: {cli:?}"),
            Err(e) => assert_eq!(e.kind(), kind, "`{line}`: {e}"),
        }
    }
    let err = parse("bench --only lammps").expect_err("no such part");
    let text = err.to_string();
    for part in ["hydra", "sweep", "variants", "micelle"] {
        assert!(text.contains(part), "the error lists {part}: {text}");
    }
}

#[test]
fn the_values_reach_the_subcommands() {
    let Ok(Cli {
        command: super::Command::Reproduce(a),
    }) = parse("reproduce --quick --out o --merge a b --quiet --only fig3 --only fig3_8")
    else {
        panic!("reproduce parses")
    };
    assert_eq!(
        format!("{a:?}"),
        r#"Args { quick: true, only: Some("fig3_8"), out: Some("o"), shard: None, merge: ["a", "b"], quiet: true, plan: false, long: false, case: [], fresh_micelle: false }"#
    );
    let Ok(Cli {
        command: super::Command::Reproduce(a),
    }) = parse("reproduce --long --case A,B --case C")
    else {
        panic!("reproduce --long --case parses")
    };
    assert!(
        format!("{a:?}").ends_with(r#"long: true, case: ["A", "B", "C"], fresh_micelle: false }"#)
    );
    assert!(parse("reproduce --case A").is_err(), "--case needs --long");
    let Ok(Cli {
        command: super::Command::Bench(b),
    }) = parse("bench --only micelle --reps 1 --no-lammps")
    else {
        panic!("bench parses")
    };
    assert_eq!(
        format!("{b:?}"),
        "Args { hydra_steps: 100000, micelle_steps: 10000, reps: 1, hydra_reps: 7, sweep_duration: 300.0, no_lammps: true, only: Some(Micelle) }"
    );
}

/// The `cargo xtask …` and `target/release/xtask …` commands of a text: each up to a closing
/// backtick or a shell comment, shell variables replaced by 1 and quotes dropped; synopses
/// (with `|`, `[`, `<` or `...`) left out.
fn commands(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in text.lines() {
        for start in ["cargo xtask", "target/release/xtask"] {
            let mut rest = line;
            while let Some(i) = rest.find(start) {
                let tail = &rest[i + start.len()..];
                let end = tail.find(['`', '#', ';', ')']).unwrap_or(tail.len());
                let cmd = tail[..end].trim().trim_end_matches(['.', ',', ':']);
                rest = &tail[end..];
                if ["|", "[", "<", "..."].iter().any(|s| cmd.contains(s)) {
                    continue;
                }
                let mut cmd = cmd.replace(['"', '\''], "");
                while let Some(a) = cmd.find("${") {
                    let b = cmd[a..].find('}').map_or(cmd.len(), |b| a + b + 1);
                    cmd.replace_range(a..b, "1");
                }
                out.push(cmd);
            }
        }
    }
    out
}

#[test]
fn every_xtask_command_of_the_readme_docs_and_scripts_parses() {
    let root = super::root();
    let mut files = vec![
        root.join("README.md"),
        root.join("ARCHITECTURE.md"),
        root.join(".ci/run"),
    ];
    for dir in ["docs", "scripts"] {
        let mut stack = vec![root.join(dir)];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
                let p = e.path();
                if p.is_dir() {
                    stack.push(p);
                } else {
                    files.push(p);
                }
            }
        }
    }
    let mut seen = 0;
    let mut readme = 0;
    for path in &files {
        let Ok(text) = std::fs::read_to_string(path) else {
            continue;
        };
        for cmd in commands(&text) {
            if let Err(e) = parse(&cmd)
                && e.kind() != ErrorKind::DisplayHelp
            {
                panic!("{}: `xtask {cmd}` does not parse:\n{e}", path.display());
            }
            seen += 1;
            if path.ends_with("README.md") && path.parent() == Some(root.as_path()) {
                readme += 1;
            }
        }
    }
    // README.md shows reproduce (3 ways besides the plain one) and bench (3 ways)
    assert!(
        readme >= 7,
        "only {readme} xtask commands found in README.md"
    );
    assert!(seen > readme, "no xtask commands found in the docs");
}

#[test]
fn commands_are_cut_out_of_their_line() {
    assert_eq!(
        commands(
            "cargo xtask bench --only micelle --reps 1 # one part\n(`cargo xtask reproduce --only fig5_readings`), and `cargo xtask reproduce | schemas`"
        ),
        [
            "bench --only micelle --reps 1",
            "reproduce --only fig5_readings"
        ]
    );
    assert_eq!(
        commands(
            r#"  target/release/xtask reproduce --quiet --shard "${SLURM_ARRAY_TASK_ID}/16" --out "shards/${SLURM_ARRAY_TASK_ID}""#
        ),
        ["reproduce --quiet --shard 1/16 --out shards/1"]
    );
}
