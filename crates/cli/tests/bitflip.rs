//! Flipped files through the verbs that read them: `run` on a network, `resume` on a Hydra
//! checkpoint, `micelle resume` on a micelle checkpoint, `inspect`, `analyze`, `micelle
//! analyze` and `export lammps --state` on recordings. Every flip must end the process with a
//! message that says the file is damaged and a non-zero exit, never with a panic (exit 101)
//! or a signal (an abort). The reader-level campaign with hundreds of flips per format is
//! `tests/bitflip.rs`; this runs a seeded subset through the binary.

use std::path::{Path, PathBuf};
use std::process::Command;

fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_somersault")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tmp() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("somersault-cli-bitflip-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    dir
}

fn somersault(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(exe()).args(args).output().expect("spawn")
}

fn ok(args: &[&std::ffi::OsStr]) {
    let out = somersault(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// splitmix64 positions: a third in the first 64 bytes, the rest anywhere.
fn flips(len: usize, n: usize, seed: u64) -> Vec<(usize, u8)> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            let span = if z.is_multiple_of(3) {
                len.min(64)
            } else {
                len
            };
            (((z >> 8) % span as u64) as usize, ((z >> 2) % 8) as u8)
        })
        .collect()
}

/// Runs `verb` on `n` flipped copies of `file`; each must fail with "damaged" in its message,
/// without a panic or a signal.
fn through(file: &Path, n: usize, seed: u64, verb: &dyn Fn(&Path) -> Vec<std::ffi::OsString>) {
    let bytes = std::fs::read(file).expect("fixture");
    let dir = tmp();
    for (k, (at, bit)) in flips(bytes.len(), n, seed).into_iter().enumerate() {
        let mut b = bytes.clone();
        b[at] ^= 1 << bit;
        let name = format!(
            "flip-{seed}-{k}.{}",
            file.extension().and_then(|e| e.to_str()).unwrap_or("bin")
        );
        let path = dir.join(name);
        std::fs::write(&path, &b).expect("write");
        let args = verb(&path);
        let out = Command::new(exe()).args(&args).output().expect("spawn");
        let err = String::from_utf8_lossy(&out.stderr);
        let what = format!("{args:?} (byte {at} bit {bit}): {:?} {err}", out.status);
        assert!(out.status.code().is_some(), "killed by a signal: {what}");
        assert_ne!(out.status.code(), Some(101), "panicked: {what}");
        assert!(!err.contains("panicked"), "panicked: {what}");
        assert!(!out.status.success(), "accepted: {what}");
        assert!(err.contains("damaged"), "not reported as damage: {what}");
        let _ = std::fs::remove_file(&path);
    }
}

fn os(parts: &[&dyn AsRef<std::ffi::OsStr>]) -> Vec<std::ffi::OsString> {
    parts.iter().map(|p| p.as_ref().to_os_string()).collect()
}

#[test]
fn flipped_files_are_refused_as_damaged_by_every_verb_that_reads_them() {
    let dir = tmp();
    let spec = root().join("data/hydra/default.toml");
    let net = dir.join("small.net");
    let small = [
        "tube.rings=6",
        "tube.shoulder_rings=2",
        "tube.beads_per_ring=6",
        "integrator.duration=3",
        "output.state_interval=0.5",
    ];
    let mut args: Vec<std::ffi::OsString> = os(&[&"build", &spec, &"--out", &net]);
    for s in small {
        args.push("--set".into());
        args.push(s.into());
    }
    ok(&args.iter().map(|a| a.as_os_str()).collect::<Vec<_>>());
    let mcap = dir.join("run.mcap");
    ok(&os(&[
        &"run",
        &net,
        &"--out",
        &mcap,
        &"--checkpoint-every",
        &"20",
        &"--quiet",
    ])
    .iter()
    .map(|a| a.as_os_str())
    .collect::<Vec<_>>());
    let ckpt = mcap.with_extension("ckpt");
    let mspec = root().join("data/micelle/default.toml");
    let mmcap = dir.join("micelle.mcap");
    ok(&os(&[
        &"micelle",
        &"run",
        &mspec,
        &"--set",
        &"system.box_lengths=[16.0, 16.0, 16.0]",
        &"--set",
        &"equilibration.steps=20",
        &"--set",
        &"equilibration.warmup_steps=10",
        &"--set",
        &"shear.steps=20",
        &"--set",
        &"analysis.discard_steps=0",
        &"--out",
        &mmcap,
        &"--checkpoint-every",
        &"10",
        &"--quiet",
        &"--threads",
        &"1",
    ])
    .iter()
    .map(|a| a.as_os_str())
    .collect::<Vec<_>>());
    let mckpt = mmcap.with_extension("ckpt");
    let out = dir.join("out.mcap");
    let json = dir.join("out.json");
    let lammps = dir.join("lammps");
    let n = 12;
    through(&net, n, 1, &|p| {
        os(&[&"run", &p, &"--out", &out, &"--steps", &"5", &"--quiet"])
    });
    through(&ckpt, n, 2, &|p| {
        os(&[&"resume", &p, &"--out", &out, &"--steps", &"25", &"--quiet"])
    });
    through(&mckpt, n, 3, &|p| {
        os(&[
            &"micelle",
            &"resume",
            &p,
            &"--out",
            &out,
            &"--steps",
            &"12",
            &"--quiet",
            &"--threads",
            &"1",
        ])
    });
    through(&mcap, n, 4, &|p| os(&[&"inspect", &p]));
    through(&mcap, n, 5, &|p| os(&[&"analyze", &p, &"--out", &json]));
    through(&mmcap, n, 6, &|p| {
        os(&[&"micelle", &"analyze", &p, &"--out", &json])
    });
    through(&mmcap, n, 7, &|p| {
        os(&[
            &"export",
            &"lammps",
            &mspec,
            &"--out",
            &lammps,
            &"--set",
            &"system.box_lengths=[16.0, 16.0, 16.0]",
            &"--state",
            &p,
        ])
    });
    // the verbs that read recordings to write something else: the xyz export of both models
    let xyz = dir.join("flip.extxyz");
    through(&mcap, n, 8, &|p| {
        os(&[&"export", &"xyz", &p, &"-o", &xyz, &"--force"])
    });
    through(&mmcap, n, 9, &|p| {
        os(&[&"export", &"xyz", &p, &"-o", &xyz, &"--force"])
    });
    let _ = std::fs::remove_dir_all(&dir);
}
