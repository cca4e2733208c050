//! The same verbs for every model: `validate`, `build`, `run`, `resume`, `inspect`,
//! `analyze`, `export lammps` and `export xyz` on a small Hydra and a small micelle system,
//! each dispatching on the model its input declares; the errors for a file of the wrong kind
//! (naming the model, the verb and what to use instead); the `micelle` alias; outputs of
//! earlier builds (a recording without `run.kind`, a recording's `system.bin`) still read.
//! Every run here is a few hundred steps of a small system (well under a second each).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_somersault")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("somersault-models-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("tmp dir");
    dir
}

fn somersault(dir: &Path, args: &[&dyn AsRef<std::ffi::OsStr>]) -> Output {
    Command::new(exe())
        .current_dir(dir)
        .args(args)
        .output()
        .expect("spawn")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Succeeds; returns stdout.
fn ok(dir: &Path, args: &[&dyn AsRef<std::ffi::OsStr>]) -> String {
    let o = somersault(dir, args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    text(&o.stdout)
}

/// Fails as invalid input (exit 3) with every needle in the message, and no serde or panic
/// message.
fn refused(dir: &Path, args: &[&dyn AsRef<std::ffi::OsStr>], needles: &[&str]) {
    let o = somersault(dir, args);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} not in: {err}");
    }
    for bad in [
        "unknown field",
        "panicked",
        "missing field",
        "does not decode",
    ] {
        assert!(!err.contains(bad), "{bad:?} in: {err}");
    }
}

fn micelle_spec() -> PathBuf {
    root().join("data/micelle/default.toml")
}

fn hydra_spec() -> PathBuf {
    root().join("data/hydra/default.toml")
}

/// A micelle system of 654 monomers, 60 + 60 steps.
const SMALL_MICELLE: [&str; 14] = [
    "--set",
    "system.box_lengths=[16.0, 16.0, 16.0]",
    "--set",
    "equilibration.steps=60",
    "--set",
    "equilibration.warmup_steps=30",
    "--set",
    "shear.steps=60",
    "--set",
    "analysis.discard_steps=20",
    "--set",
    "output.observables_every=20",
    "--set",
    "analysis.profile_every=5",
];

/// A Hydra of 6 rings of 6 beads for 3 su.
const SMALL_HYDRA: [&str; 10] = [
    "--set",
    "tube.rings=6",
    "--set",
    "tube.shoulder_rings=2",
    "--set",
    "tube.beads_per_ring=6",
    "--set",
    "integrator.duration=3",
    "--set",
    "output.state_interval=0.5",
];

fn with<'a>(
    head: &[&'a dyn AsRef<std::ffi::OsStr>],
    sets: &'a [&'a str],
) -> Vec<&'a dyn AsRef<std::ffi::OsStr>> {
    let mut v = head.to_vec();
    v.extend(sets.iter().map(|s| s as &dyn AsRef<std::ffi::OsStr>));
    v
}

/// Builds the small Hydra into `h.net` and runs it into `h.mcap`, with `h.ckpt`.
fn hydra_run(dir: &Path) {
    ok(
        dir,
        &with(&[&"build", &hydra_spec(), &"-o", &"h.net"], &SMALL_HYDRA),
    );
    ok(
        dir,
        &[
            &"run",
            &"h.net",
            &"-o",
            &"h.mcap",
            &"--checkpoint-every",
            &"20",
            &"--quiet",
        ],
    );
}

/// Builds the small micelle system into `m.sys` and runs it into `m.mcap`, with `m.ckpt`.
fn micelle_run(dir: &Path) {
    ok(
        dir,
        &with(
            &[&"build", &micelle_spec(), &"-o", &"m.sys"],
            &SMALL_MICELLE,
        ),
    );
    ok(
        dir,
        &[
            &"run",
            &"m.sys",
            &"-o",
            &"m.mcap",
            &"--checkpoint-every",
            &"60",
            &"--quiet",
        ],
    );
}

#[test]
fn every_verb_takes_a_micelle_file() {
    let dir = tmp("micelle");
    let spec = micelle_spec();
    // validate: the default spec and a small one
    let resolved = ok(&dir, &[&"validate", &spec]);
    assert!(resolved.contains("kind = \"micelle\""), "{resolved}");
    // build writes a micelle system that validate and run take
    let built = ok(
        &dir,
        &with(&[&"build", &spec, &"-o", &"m.sys"], &SMALL_MICELLE),
    );
    assert!(built.contains("654 monomers"), "{built}");
    assert!(
        std::fs::read(dir.join("m.sys"))
            .expect("system file")
            .starts_with(b"SMSLTMIC")
    );
    let checked = ok(&dir, &[&"validate", &"m.sys"]);
    assert!(
        checked.contains("valid: a micelle system file") && checked.contains("equilibration"),
        "{checked}"
    );
    // nothing is overwritten without --force
    refused(
        &dir,
        &with(&[&"build", &spec, &"-o", &"m.sys"], &SMALL_MICELLE),
        &["m.sys", "--force"],
    );
    ok(
        &dir,
        &[
            &"run",
            &"m.sys",
            &"-o",
            &"sys.mcap",
            &"--checkpoint-every",
            &"60",
            &"--quiet",
            &"--threads",
            &"1",
        ],
    );
    // the spec run directly, and through the alias, records the same bytes
    ok(
        &dir,
        &with(
            &[&"run", &spec, &"-o", &"spec.mcap", &"--quiet"],
            &SMALL_MICELLE,
        ),
    );
    ok(
        &dir,
        &with(
            &[&"micelle", &"run", &spec, &"-o", &"alias.mcap", &"--quiet"],
            &SMALL_MICELLE,
        ),
    );
    let sys = std::fs::read(dir.join("sys.mcap")).expect("sys.mcap");
    assert!(sys == std::fs::read(dir.join("spec.mcap")).expect("spec.mcap"));
    assert!(sys == std::fs::read(dir.join("alias.mcap")).expect("alias.mcap"));
    // resume (common verb and alias) ends with the uninterrupted run's last state
    ok(
        &dir,
        &[&"resume", &"sys.ckpt", &"-o", &"rest.mcap", &"--quiet"],
    );
    ok(
        &dir,
        &[
            &"micelle",
            &"resume",
            &"sys.ckpt",
            &"-o",
            &"rest2.mcap",
            &"--quiet",
        ],
    );
    let a = micelle::record::read(&dir.join("sys.mcap")).expect("whole");
    let b = micelle::record::read(&dir.join("rest.mcap")).expect("rest");
    assert!(b.finished && a.states.last() == b.states.last());
    let listing = ok(&dir, &[&"inspect", &"sys.mcap"]);
    assert!(
        listing.contains("kind = micelle") && listing.contains("tau"),
        "{listing}"
    );
    ok(
        &dir,
        &[
            &"analyze",
            &"sys.mcap",
            &"-o",
            &"r.json",
            &"--csv",
            &"series",
            &"--quiet",
        ],
    );
    assert!(dir.join("series/profile.csv").exists() && dir.join("series/observables.csv").exists());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("r.json")).expect("r.json"))
            .expect("json");
    assert_eq!(json["monomers"], 654);
    ok(
        &dir,
        &[
            &"micelle",
            &"analyze",
            &"sys.mcap",
            &"-o",
            &"r2.json",
            &"--quiet",
        ],
    );
    // export lammps from the system file and from the spec: the same data file
    ok(
        &dir,
        &[
            &"export", &"lammps", &"m.sys", &"-o", &"lmp-sys", &"--quiet",
        ],
    );
    ok(
        &dir,
        &with(
            &[&"export", &"lammps", &spec, &"-o", &"lmp-spec", &"--quiet"],
            &SMALL_MICELLE,
        ),
    );
    assert_eq!(
        std::fs::read(dir.join("lmp-sys/micelle.data")).expect("data"),
        std::fs::read(dir.join("lmp-spec/micelle.data")).expect("data")
    );
    ok(
        &dir,
        &[
            &"export",
            &"xyz",
            &"sys.mcap",
            &"-o",
            &"m.extxyz",
            &"--quiet",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_verb_takes_a_hydra_file() {
    let dir = tmp("hydra");
    let spec = hydra_spec();
    ok(&dir, &[&"validate", &spec]);
    ok(&dir, &[&"units", &spec]);
    hydra_run(&dir);
    let checked = ok(&dir, &[&"validate", &"h.net"]);
    assert!(checked.contains("valid: a Hydra network file"), "{checked}");
    ok(
        &dir,
        &[&"resume", &"h.ckpt", &"-o", &"rest.mcap", &"--quiet"],
    );
    assert!(ok(&dir, &[&"inspect", &"h.mcap"]).contains("kind = hydra"));
    ok(&dir, &[&"analyze", &"h.mcap", &"-o", &"h.json", &"--quiet"]);
    ok(
        &dir,
        &[&"export", &"lammps", &"h.net", &"-o", &"lmp", &"--quiet"],
    );
    ok(
        &dir,
        &[&"export", &"xyz", &"h.mcap", &"-o", &"h.extxyz", &"--quiet"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_file_of_the_wrong_kind_is_refused_naming_the_verb_that_takes_it() {
    let dir = tmp("wrong");
    let (m, h) = (micelle_spec(), hydra_spec());
    hydra_run(&dir);
    micelle_run(&dir);
    // a verb that does not apply to the model
    refused(
        &dir,
        &[&"units", &m],
        &[
            "micelle spec",
            "`somersault units`",
            "Hydra",
            "reduced units",
            "somersault validate",
        ],
    );
    // the alias given the other model's file names the common verb
    refused(
        &dir,
        &[&"micelle", &"run", &h, &"-o", &"x.mcap"],
        &[
            "Hydra spec",
            "`somersault micelle run`",
            "use `somersault run",
        ],
    );
    refused(
        &dir,
        &[&"micelle", &"run", &"h.net", &"-o", &"x.mcap"],
        &["Hydra network file", "use `somersault run h.net`"],
    );
    refused(
        &dir,
        &[&"micelle", &"resume", &"h.ckpt", &"-o", &"x.mcap"],
        &["Hydra checkpoint", "use `somersault resume h.ckpt`"],
    );
    refused(
        &dir,
        &[&"micelle", &"analyze", &"h.mcap", &"-o", &"x.json"],
        &["Hydra recording", "use `somersault analyze h.mcap`"],
    );
    // a file of another stage names the verb that takes it
    refused(
        &dir,
        &[&"run", &"m.mcap", &"-o", &"x.mcap"],
        &[
            "micelle recording",
            "`somersault run` takes",
            "somersault analyze m.mcap",
        ],
    );
    refused(
        &dir,
        &[&"run", &"m.ckpt", &"-o", &"x.mcap"],
        &["micelle checkpoint", "somersault resume m.ckpt"],
    );
    refused(
        &dir,
        &[&"resume", &"m.sys", &"-o", &"x.mcap"],
        &[
            "micelle system file",
            "`somersault resume` takes a checkpoint",
            "somersault run m.sys",
        ],
    );
    refused(
        &dir,
        &[&"analyze", &m, &"-o", &"x.json"],
        &[
            "micelle spec",
            "`somersault analyze` takes a recording",
            "somersault run",
        ],
    );
    refused(
        &dir,
        &[&"inspect", &"h.ckpt"],
        &["Hydra checkpoint", "`somersault inspect`"],
    );
    refused(
        &dir,
        &[&"build", &"m.sys", &"-o", &"y.sys"],
        &["micelle system file", "`somersault build` takes a spec"],
    );
    refused(
        &dir,
        &[&"validate", &"h.mcap"],
        &["Hydra recording", "`somersault validate`"],
    );
    refused(
        &dir,
        &[&"export", &"xyz", &"h.net", &"-o", &"x.xyz"],
        &[
            "Hydra network file",
            "`somersault export xyz` takes a recording",
        ],
    );
    refused(
        &dir,
        &[&"export", &"lammps", &"m.mcap", &"-o", &"lmp"],
        &["micelle recording", "`somersault export lammps`"],
    );
    // options of the other model are named
    refused(
        &dir,
        &[&"run", &"m.sys", &"--csv", &"x.csv", &"-o", &"x.mcap"],
        &["--csv", "micelle run", "analyze"],
    );
    refused(
        &dir,
        &[&"run", &"m.sys", &"--no-trial", &"-o", &"x.mcap"],
        &["--no-trial", "micelle run", "dynamics.dt"],
    );
    refused(&dir, &[&"run", &"m.sys"], &["--out", "micelle"]);
    refused(
        &dir,
        &[&"run", &"h.net", &"--threads", &"2"],
        &["--threads", "Hydra run"],
    );
    refused(
        &dir,
        &[&"run", &"m.sys", &"--set", &"seed=2", &"-o", &"x.mcap"],
        &["--set applies to specs", "micelle system"],
    );
    std::fs::write(dir.join("foo.toml"), "kind = \"foo\"\n").expect("write");
    refused(
        &dir,
        &[&"validate", &"foo.toml"],
        &["foo.toml", "kind", "\"hydra\"", "\"micelle\""],
    );
    // nothing was written by a refused verb
    assert!(
        !dir.join("x.mcap").exists() && !dir.join("x.json").exists() && !dir.join("y.sys").exists()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn outputs_of_earlier_builds_still_read() {
    let dir = tmp("old");
    hydra_run(&dir);
    // a Hydra recording of the first builds had no run.kind: analysed as Hydra
    let net = hydra::network::file::read(&dir.join("h.net")).expect("network");
    let rec = hydra::record::read(&dir.join("h.mcap")).expect("recording");
    let mut header = hydra::record::header(&net, None);
    for (name, map) in &mut header.metadata {
        if name == "run" {
            assert!(map.remove("kind").is_some());
        }
    }
    let old = dir.join("old.mcap");
    let mut writer = hydra::record::writer::Recorder::create(&old, &header).expect("create");
    use trajectory::Sink;
    for o in &rec.observables {
        writer.observables(o).expect("observables");
    }
    for s in &rec.states {
        writer.state(s).expect("state");
    }
    let status = rec.status().expect("status");
    writer
        .finish(&hydra::record::writer::RunStatus {
            outcome: status["outcome"].clone(),
            steps: status["steps"].parse().expect("steps"),
            message: status["message"].clone(),
        })
        .expect("finish");
    ok(
        &dir,
        &[&"analyze", &"h.mcap", &"-o", &"new.json", &"--quiet"],
    );
    ok(
        &dir,
        &[&"analyze", &"old.mcap", &"-o", &"old.json", &"--quiet"],
    );
    let read = |p: &str| -> serde_json::Value {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(p)).expect("json"))
                .expect("parse");
        v["recording"]["source"] = serde_json::Value::Null;
        v
    };
    assert_eq!(read("new.json")["rise"], read("old.json")["rise"]);
    assert_eq!(read("new.json")["stands"], read("old.json")["stands"]);
    // the system attached to a micelle recording is a micelle system file `run` takes
    ok(
        &dir,
        &with(
            &[&"run", &micelle_spec(), &"-o", &"m.mcap", &"--quiet"],
            &SMALL_MICELLE,
        ),
    );
    let rec = micelle::record::read(&dir.join("m.mcap")).expect("micelle recording");
    std::fs::write(dir.join("attached.sys"), &rec.attachments["system.bin"]).expect("write");
    ok(
        &dir,
        &[&"run", &"attached.sys", &"-o", &"again.mcap", &"--quiet"],
    );
    assert!(
        std::fs::read(dir.join("m.mcap")).expect("m")
            == std::fs::read(dir.join("again.mcap")).expect("again")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_damaged_or_foreign_system_file_is_refused_with_what_is_wrong() {
    let dir = tmp("badsys");
    ok(
        &dir,
        &with(
            &[&"build", &micelle_spec(), &"-o", &"m.sys"],
            &SMALL_MICELLE,
        ),
    );
    let bytes = std::fs::read(dir.join("m.sys")).expect("sys");
    // a flipped bit in the payload: damaged
    let mut flipped = bytes.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 4;
    std::fs::write(dir.join("flip.sys"), &flipped).expect("write");
    refused(
        &dir,
        &[&"run", &"flip.sys", &"-o", &"x.mcap"],
        &["flip.sys", "damaged"],
    );
    // another version
    let mut newer = bytes.clone();
    newer[8] = 9;
    std::fs::write(dir.join("newer.sys"), &newer).expect("write");
    refused(
        &dir,
        &[&"validate", &"newer.sys"],
        &["newer.sys", "damaged", "format version 9"],
    );
    // an intact payload whose contents are wrong: the field is named
    let mut sys = micelle::system::read(&dir.join("m.sys")).expect("system");
    sys.types[3] = 7;
    std::fs::write(dir.join("bad.sys"), sys.to_bytes()).expect("write");
    refused(
        &dir,
        &[&"run", &"bad.sys", &"-o", &"x.mcap"],
        &["bad.sys", "types[3]", "allowed"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_recording_of_another_model_is_named_by_every_verb_that_measures_or_draws() {
    // a model on the generic stages (e.g. examples/hanging-chain) records `run.kind` = its own
    let dir = tmp("other-model");
    let meta = std::collections::BTreeMap::from([("kind".to_string(), "chain".to_string())]);
    record::file::McapFile::create(&dir.join("c.mcap"), &[("run".into(), meta)], &[], 1.0)
        .expect("create")
        .finish("completed", 0, "")
        .expect("finish");
    for args in [
        vec!["analyze", "c.mcap", "-o", "r.json"],
        vec!["plot", "c.mcap", "-o", "p.svg"],
        vec!["export", "xyz", "c.mcap", "-o", "c.extxyz"],
    ] {
        let args: Vec<&dyn AsRef<std::ffi::OsStr>> = args
            .iter()
            .map(|a| a as &dyn AsRef<std::ffi::OsStr>)
            .collect();
        refused(
            &dir,
            &args,
            &["c.mcap", "model `chain`", "somersault inspect"],
        );
    }
    // and inspect lists it
    assert!(ok(&dir, &[&"inspect", &"c.mcap"]).contains("kind = chain"));
}
