//! Embeds the last git commit that changed the code under `crates/` (and whether `crates/` has
//! uncommitted changes) into the code version recorded with every network and run, and used in
//! the reproduction's cache keys: a change to the engine or the analysis invalidates cached runs,
//! a change to docs or figures does not.

use std::process::Command;

fn git(root: &std::path::Path, args: &[&str]) -> Option<std::process::Output> {
    Command::new("git")
        .args(args)
        .current_dir(root)
        .output()
        .ok()
}

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for f in [".git/HEAD", ".git/index"] {
        println!("cargo:rerun-if-changed={}", root.join(f).display());
    }
    let commit = git(
        &root,
        &["log", "-1", "--format=%h", "--abbrev=12", "--", "crates"],
    )
    .filter(|o| o.status.success() && !o.stdout.is_empty())
    .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    let dirty = git(&root, &["diff", "--quiet", "HEAD", "--", "crates"])
        .is_some_and(|o| o.status.code() == Some(1));
    let version = match commit {
        Some(c) if dirty => format!("{c}-dirty"),
        Some(c) => c,
        None => "unknown".to_string(),
    };
    println!("cargo:rustc-env=SOMERSAULT_GIT={version}");
}
