//! The recordings any tool can read, checked with the release binary: a short Hydra run and a
//! short micelle run, loaded by `examples/python/somersault_run.py` (PyPI's `mcap`,
//! `mcap-protobuf-support` and numpy only) and exported with `somersault export xyz` for ASE;
//! both must give the Rust reader's frames, times and final positions and velocities bit for
//! bit. The Python packages are the ones `scripts/test` installs in `.venv`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_somersault")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("somersault-py-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    dir
}

fn python() -> PathBuf {
    if let Ok(p) = std::env::var("SOMERSAULT_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = root().join(".venv/bin/python");
    assert!(
        venv.exists(),
        "no Python with mcap, numpy and ase: run `scripts/test` (it creates .venv) or set SOMERSAULT_PYTHON"
    );
    venv
}

fn somersault(args: &[&dyn AsRef<std::ffi::OsStr>]) -> std::process::Output {
    let out = Command::new(exe()).args(args).output().expect("somersault");
    assert!(
        out.status.success(),
        "somersault failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs the Python check on a recording and its xyz export; returns its JSON report.
fn python_report(run: &Path, xyz: &Path) -> serde_json::Value {
    let out = Command::new(python())
        .arg(root().join("tests/independent/check_python_example.py"))
        .arg(run)
        .arg(xyz)
        .output()
        .expect("python");
    assert!(
        out.status.success(),
        "python check failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("json report")
}

/// The bits of a JSON array of [x, y, z] rows.
fn bits_of_json(rows: &serde_json::Value) -> Vec<u64> {
    rows.as_array()
        .expect("rows")
        .iter()
        .flat_map(|r| r.as_array().expect("row").iter())
        .map(|v| v.as_f64().expect("number").to_bits())
        .collect()
}

fn bits(rows: &[[f64; 3]]) -> Vec<u64> {
    rows.iter().flatten().map(|f| f.to_bits()).collect()
}

/// What every recording's report must agree on with the Rust reader.
fn assert_agrees(
    r: &serde_json::Value,
    times: &[f64],
    steps: &[u64],
    last: (&[[f64; 3]], &[[f64; 3]]),
) {
    let frames = times.len();
    let n = last.0.len();
    assert_eq!(
        r["positions_shape"],
        serde_json::json!([frames, n, 3]),
        "{r}"
    );
    assert_eq!(r["velocities_shape"], serde_json::json!([frames, n, 3]));
    assert_eq!(r["steps"], serde_json::json!(steps));
    let py_times: Vec<u64> = r["times"]
        .as_array()
        .expect("times")
        .iter()
        .map(|t| t.as_f64().expect("time").to_bits())
        .collect();
    assert_eq!(
        py_times,
        times.iter().map(|t| t.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(bits_of_json(&r["final_positions"]), bits(last.0));
    assert_eq!(bits_of_json(&r["final_velocities"]), bits(last.1));
    assert_eq!(r["ase_frames"], serde_json::json!(frames));
    assert_eq!(r["ase_positions_equal"], serde_json::json!(true), "{r}");
    assert_eq!(r["ase_velocities_equal"], serde_json::json!(true), "{r}");
    let ase_times: Vec<f64> = r["ase_times"]
        .as_array()
        .expect("ase times")
        .iter()
        .map(|t| t.as_f64().expect("time"))
        .collect();
    assert_eq!(ase_times, times);
    assert_eq!(r["finished"], serde_json::json!(true));
}

#[test]
fn a_hydra_run_loads_in_python_and_ase_as_the_rust_reader_reads_it() {
    let dir = tmp("hydra");
    let run = dir.join("run.mcap");
    let xyz = dir.join("run.extxyz");
    somersault(&[
        &"run",
        &root().join("data/hydra/default.toml"),
        &"--steps",
        &"4000",
        &"--out",
        &run,
    ]);
    somersault(&[&"export", &"xyz", &run, &"-o", &xyz]);
    // `-o -` writes the same text to standard output, and the summary to stderr
    let piped = somersault(&[&"export", &"xyz", &run, &"-o", &"-"]);
    assert_eq!(piped.stdout, std::fs::read(&xyz).expect("xyz"));
    let rec = hydra::record::read(&run).expect("read");
    assert!(rec.states.len() > 5, "{} states", rec.states.len());
    let r = python_report(&run, &xyz);
    let last = rec.states.last().expect("a state");
    let times: Vec<f64> = rec.states.iter().map(|s| s.time).collect();
    let steps: Vec<u64> = rec.states.iter().map(|s| s.step).collect();
    assert_agrees(&r, &times, &steps, (&last.x, &last.v));
    assert_eq!(r["kind"], "hydra");
    assert_eq!(r["observables"]["tip_height"], rec.observables.len());
    assert_eq!(r["ase_symbols"], serde_json::json!(["C", "O"]));
    assert_eq!(r["ase_pbc"], serde_json::json!([false, false, false]));
    assert_eq!(
        r["code_version"].as_str(),
        rec.metadata["run"].get("code_version").map(String::as_str)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_micelle_run_loads_in_python_and_ase_as_the_rust_reader_reads_it() {
    let dir = tmp("micelle");
    let run = dir.join("mic.mcap");
    let xyz = dir.join("mic.extxyz");
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = Vec::new();
    let spec = root().join("data/micelle/default.toml");
    args.extend([&"micelle" as &dyn AsRef<_>, &"run", &spec]);
    let sets = [
        "system.box_lengths=[16.0, 16.0, 16.0]",
        "equilibration.steps=200",
        "equilibration.warmup_steps=150",
        "shear.steps=200",
        "analysis.discard_steps=0",
        "output.observables_every=50",
        "output.state_every=100",
        "output.scene_every=100",
    ];
    for s in &sets {
        args.push(&"--set");
        args.push(s);
    }
    args.extend([&"--quiet" as &dyn AsRef<_>, &"--out", &run]);
    somersault(&args);
    somersault(&[&"export", &"xyz", &run, &"--out", &xyz]);
    let rec = micelle::record::read(&run).expect("read");
    let r = python_report(&run, &xyz);
    let last = rec.states.last().expect("a state");
    let times: Vec<f64> = rec.states.iter().map(|s| s.time).collect();
    let steps: Vec<u64> = rec.states.iter().map(|s| s.step).collect();
    assert_agrees(&r, &times, &steps, (&last.x, &last.v));
    assert_eq!(r["kind"], "micelle");
    assert_eq!(r["ase_symbols"], serde_json::json!(["C", "N"]));
    // the last state is under shear: walls in z
    assert_eq!(r["ase_pbc"], serde_json::json!([true, true, false]));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn export_xyz_refuses_a_damaged_recording_and_writes_nothing() {
    let dir = tmp("damaged");
    let run = dir.join("run.mcap");
    somersault(&[
        &"run",
        &root().join("data/hydra/default.toml"),
        &"--steps",
        &"2000",
        &"--out",
        &run,
    ]);
    let mut bytes = std::fs::read(&run).expect("bytes");
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x10;
    let bad = dir.join("bad.mcap");
    std::fs::write(&bad, &bytes).expect("write");
    let xyz = dir.join("bad.extxyz");
    let out = Command::new(exe())
        .args(["export", "xyz"])
        .arg(&bad)
        .arg("-o")
        .arg(&xyz)
        .output()
        .expect("export");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("damaged") && !err.contains("panicked"),
        "{err}"
    );
    assert!(!xyz.exists());
    assert!(!record::file::McapFile::partial_path(&xyz).exists());
    std::fs::remove_dir_all(&dir).ok();
}
