//! README's "Using it" block runs as written: every line in order, in a temporary folder that
//! holds links to the repository's `data/` and to the built binary's `target/`, shortened by
//! the step cap `SOMERSAULT_MAX_STEPS` that the command line honours (each capped run is
//! recorded and summarised as truncated) instead of edited commands.
//!
//! Skipped: `cargo build` (this test runs the binary cargo built for it) and `cargo xtask …`
//! (the reproduction and the benchmarks have their own tests in `xtask/tests/`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_somersault")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The lines of the block after `<!-- tested: using-it -->`.
fn using_it() -> Vec<String> {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let block = readme
        .split("<!-- tested: using-it -->")
        .nth(1)
        .and_then(|rest| rest.split("```sh\n").nth(1))
        .and_then(|rest| rest.split("```").next())
        .expect("README.md: a ```sh block after <!-- tested: using-it -->");
    block.lines().map(str::to_string).collect()
}

/// Whether a line is run here (see the module doc for the two that are not).
fn runs_here(line: &str) -> bool {
    let line = line.trim();
    !(line.is_empty() || line.starts_with("cargo build") || line.starts_with("cargo xtask"))
}

/// Steps each run may take here: enough for every verb to have something to read (the Hydra
/// contraction starts, the micelle warm-up begins), few enough for a test.
const CAP: &str = "1000";

#[test]
fn the_using_it_block_of_the_readme_runs_as_written() {
    let dir = std::env::temp_dir().join(format!("somersault-readme-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("tmp dir");
    std::os::unix::fs::symlink(root().join("data"), dir.join("data")).expect("link data/");
    // `S=target/release/somersault` finds the binary cargo built for this test
    let bin = Path::new(exe());
    let target = bin
        .parent()
        .and_then(Path::parent)
        .expect("the binary sits in target/<profile>/");
    let profile = bin
        .parent()
        .and_then(Path::file_name)
        .expect("profile folder");
    std::fs::create_dir_all(dir.join("target")).expect("target/");
    let linked = dir.join("target").join(profile);
    std::os::unix::fs::symlink(target.join(profile), &linked).expect("link target/<profile>");
    let lines: Vec<String> = using_it()
        .into_iter()
        .filter(|l| runs_here(l))
        .map(|l| {
            l.replace(
                "target/release/",
                &format!("target/{}/", profile.to_string_lossy()),
            )
        })
        .collect();
    assert!(
        lines.iter().any(|l| l.contains("run mic.sys")) && lines.len() >= 15,
        "the block lost its commands: {lines:?}"
    );
    let mut script = String::from("set -eu\n");
    for line in &lines {
        // each command is echoed first, so that a failure names it
        script.push_str(&format!(
            "echo '+ {}' >&2\n{line}\n",
            line.replace('\'', "")
        ));
    }
    let out = Command::new("bash")
        .arg("-c")
        .arg(&script)
        .current_dir(&dir)
        .env("SOMERSAULT_MAX_STEPS", CAP)
        .output()
        .expect("bash");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "README's commands failed:\n{}\n{stderr}",
        String::from_utf8_lossy(&out.stdout)
    );
    // every output the block names is there, and the capped runs say they were truncated
    for f in [
        "hydra.net",
        "run.mcap",
        "a1.mcap",
        "run.csv",
        "long.mcap",
        "long.log",
        "long.ckpt",
        "rest.mcap",
        "result.json",
        "result-copy.json",
        "series/observables.csv",
        "mic.sys",
        "mic.mcap",
        "mic.ckpt",
        "mic-rest.mcap",
        "mic.json",
        "mic/profile.csv",
        "mic-alias.json",
        "kv.mcap",
        "lmp/in.hydra",
    ] {
        assert!(dir.join(f).exists(), "{f} was not written\n{stderr}");
    }
    assert!(
        stderr.contains("SOMERSAULT_MAX_STEPS=1000 caps this run"),
        "{stderr}"
    );
    let log = std::fs::read_to_string(dir.join("long.log")).expect("log");
    assert!(
        log.contains("Step") && log.contains("# status: truncated after 1000 steps"),
        "{log}"
    );
    let rest = hydra::record::read(&dir.join("rest.mcap")).expect("rest.mcap");
    let status = rest.status().expect("status");
    assert_eq!(status.get("outcome").map(String::as_str), Some("truncated"));
    assert!(
        rest.metadata
            .get("resumed_from")
            .is_some_and(|m| m.get("from_step").map(String::as_str) == Some("1000")),
        "{:?}",
        rest.metadata
    );
    let copy: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("result-copy.json")).expect("result-copy.json"),
    )
    .expect("`analyze -o -` wrote JSON only");
    assert_eq!(copy["format_version"], 1);
    let _ = std::fs::remove_dir_all(&dir);
}
