//! The files we write, read by an independent reader: Python's `mcap`, `mcap-protobuf-support`
//! and `jsonschema` (installed in `.venv` by `scripts/test`). Every JSON message must validate
//! against its schema, every protobuf message (scenes, point clouds, states) must decode with the
//! descriptor stored in the file, every spec must validate against its JSON Schema.

use std::path::PathBuf;
use std::process::Command;

fn python() -> PathBuf {
    if let Ok(p) = std::env::var("SOMERSAULT_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = workspace_tests::root().join(".venv/bin/python");
    assert!(
        venv.exists(),
        "no independent reader: run `scripts/test` (it creates .venv with mcap, mcap-protobuf-support, jsonschema) or set SOMERSAULT_PYTHON"
    );
    venv
}

fn check(files: &[PathBuf], extra: &[&str]) -> Vec<String> {
    let script = workspace_tests::root().join("tests/independent/check_files.py");
    let out = Command::new(python())
        .arg(&script)
        .args(extra)
        .args(files)
        .output()
        .expect("run python");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "independent reader failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout.lines().map(String::from).collect()
}

#[test]
fn independent_reader_validates_every_file_kind() {
    let dir = std::env::temp_dir().join(format!("somersault-indep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let run = dir.join("run.mcap");
    workspace_tests::record_run(&workspace_tests::default_network(&[]), &run);
    let lines = check(std::slice::from_ref(&run), &[]);
    assert!(
        lines[0].contains("\"invalid\": 0")
            && lines[0].contains("/hydra/scene")
            && lines[0].contains("/hydra/state"),
        "{lines:?}"
    );

    // A file cut in the middle (as after a crash): every complete chunk still reads and validates.
    let bytes = std::fs::read(&run).expect("bytes");
    let cut = dir.join("cut.mcap.part");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).expect("write cut");
    let lines = check(std::slice::from_ref(&cut), &["--allow-truncated"]);
    assert!(
        lines[0].contains("\"invalid\": 0") && lines[0].contains("\"finished\": false"),
        "{lines:?}"
    );

    // The analysis of the default run validates against its JSON Schema.
    let rec = hydra::record::read(&run).expect("read");
    let result = hydra::analyze::run::analyze(&rec, "run.mcap").expect("analyze");
    let json = dir.join("result.json");
    std::fs::write(&json, serde_json::to_string_pretty(&result).expect("json")).expect("write");
    let lines = check(std::slice::from_ref(&json), &[]);
    assert!(lines[0].contains("\"invalid\": 0"), "{lines:?}");

    // Every spec we ship validates against the generated JSON Schema.
    let mut specs = vec![workspace_tests::root().join("data/hydra/default.toml")];
    let good = workspace_tests::root().join("tests/fixtures/specs/good");
    specs.extend(
        std::fs::read_dir(good)
            .expect("fixtures")
            .flatten()
            .map(|e| e.path()),
    );
    let lines = check(&specs, &[]);
    assert_eq!(lines.len(), specs.len());
    assert!(
        lines.iter().all(|l| l.contains("\"invalid\": 0")),
        "{lines:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn independent_reader_validates_a_micelle_recording() {
    let dir = std::env::temp_dir().join(format!("somersault-indep-mic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let spec = workspace_tests::small_micelle_spec(&[
        "equilibration.steps=200",
        "equilibration.warmup_steps=150",
        "shear.steps=100",
        "analysis.discard_steps=0",
        "output.observables_every=50",
        "output.state_every=100",
        "output.scene_every=100",
    ]);
    let sys = micelle::build::build(&spec).expect("build");
    let path = dir.join("micelle.mcap");
    let mut rec = micelle::record::MicelleRecorder::create(&path, &sys, "test").expect("create");
    let out = micelle::run::run(&sys, &mut rec, &Default::default(), &mut |_, _| {}).expect("run");
    rec.finish("completed", out.state.step, "").expect("finish");
    let lines = check(std::slice::from_ref(&path), &[]);
    assert!(
        lines[0].contains("\"invalid\": 0")
            && lines[0].contains("/micelle/monomers")
            && lines[0].contains("/micelle/state")
            && lines[0].contains("/micelle/observables"),
        "{lines:?}"
    );
    // the micelle spec validates against its JSON Schema too
    let lines = check(
        &[workspace_tests::root().join("data/micelle/default.toml")],
        &[],
    );
    assert!(lines[0].contains("\"invalid\": 0"), "{lines:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
