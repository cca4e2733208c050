//! The `hanging-chain` verbs as docs/pipelines.md shows them: build, run, analyze, resume, and
//! a bad spec refused with the file and field named.

use std::process::Command;

fn verb(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hanging-chain"))
        .args(args)
        .output()
        .expect("run hanging-chain")
}

#[test]
fn the_verbs_chain_as_documented() {
    let dir = std::env::temp_dir().join(format!("hanging-chain-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let p = |name: &str| dir.join(name).display().to_string();
    let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/chain.toml");
    for args in [
        vec!["build", spec, "-o", &p("chain.json")],
        vec![
            "run",
            &p("chain.json"),
            "-o",
            &p("chain.mcap"),
            "--checkpoint",
            &p("c.ckpt"),
        ],
        vec!["resume", &p("c.ckpt"), "-o", &p("rest.mcap")],
    ] {
        let o = verb(&args);
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = verb(&["analyze", &p("chain.mcap")]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && text.contains("tau_fit"), "{text}");
    // a bad spec: the file and the field, and a failing exit
    let bad = p("bad.toml");
    let text = std::fs::read_to_string(spec)
        .expect("spec")
        .replace("mass = 1.0", "mass = 0.0");
    std::fs::write(&bad, text).expect("write");
    let o = verb(&["run", &bad, "-o", &p("bad.mcap")]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("bad.toml") && err.contains("chain.mass"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
