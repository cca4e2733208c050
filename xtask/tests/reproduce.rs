//! `cargo xtask reproduce --quick`: the report has its structure and every figure file exists
//! and is non-empty; a rerun only redraws; two shards run as separate processes and merged give
//! the same report as one unsharded run.

use std::path::{Path, PathBuf};
use std::process::Command;

fn xtask(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .arg("reproduce")
        .args(args)
        .arg("--quiet")
        .output()
        .expect("spawn xtask");
    assert!(
        out.status.success(),
        "xtask reproduce {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("somersault-repro-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn check_structure(dir: &Path) -> String {
    let report = std::fs::read_to_string(dir.join("report.md")).expect("report.md");
    for needle in [
        "# Reproduction",
        "## Claims",
        "| claim | thesis | measured | verdict | why |",
        "**Calibration:**",
        "## Figures",
        "Phase diagram (fig. 3.8) agreement",
        "## Model variants",
        "| `kelvin-voigt` |",
        "| fig. 3.8 cells agreeing |",
    ] {
        assert!(report.contains(needle), "report.md lacks {needle:?}");
    }
    let html = std::fs::read_to_string(dir.join("report.html")).expect("report.html");
    assert!(
        html.contains("<svg") && html.contains("<table>"),
        "report.html has its pictures and table inline"
    );
    let mut pictures = 0;
    for line in report.lines().filter(|l| l.starts_with("![")) {
        let name = line
            .split("](")
            .nth(1)
            .and_then(|s| s.strip_suffix(')'))
            .expect("picture link");
        let png = dir.join(name);
        let svg = png.with_extension("svg");
        for f in [&png, &svg] {
            let size = std::fs::metadata(f).map(|m| m.len()).unwrap_or(0);
            assert!(size > 1000, "{} is missing or empty", f.display());
        }
        pictures += 1;
    }
    assert!(pictures >= 20, "only {pictures} pictures");
    for line in report.lines().filter(|l| l.starts_with("Data: ")) {
        for link in line.split("](").skip(1) {
            let name = link.split(')').next().expect("csv link");
            let size = std::fs::metadata(dir.join(name))
                .map(|m| m.len())
                .unwrap_or(0);
            assert!(size > 30, "{name} is missing or empty");
        }
    }
    let phase =
        std::fs::read_to_string(dir.join("figures/phase_diagram_fig3_8.csv")).expect("fig 3.8 csv");
    assert!(phase.starts_with("density_difference_percent,alpha,stands\n"));
    // every variant with overrides drew its own phase diagram
    let variant_phase =
        std::fs::read_to_string(dir.join("variants/kelvin-voigt/figures/phase_diagram_fig3_8.csv"))
            .expect("a variant's fig 3.8 csv");
    assert!(variant_phase.lines().count() > 1);
    // where the time went: every Hydra run is in the table, with its CPU seconds
    let timing = std::fs::read_to_string(dir.join("timing.md")).expect("timing.md");
    let total = timing
        .lines()
        .find(|l| l.starts_with("| **all** | |"))
        .expect("timing.md has a total row");
    let runs: usize = total
        .split('|')
        .nth(3)
        .and_then(|c| c.trim().parse().ok())
        .expect("a run count");
    let cached = std::fs::read_dir(dir.join("cache"))
        .expect("cache")
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| !e.file_name().to_string_lossy().starts_with("micelle-"))
        })
        .count();
    assert_eq!(runs, cached, "timing.md counts every Hydra run once");
    assert!(
        timing.contains("otherwise idle cores") && timing.contains("| **all** | | | "),
        "timing.md has the idle-machine estimate and the micelle total"
    );
    report
}

#[test]
fn quick_reproduction_has_every_figure_and_shards_merge_to_the_same_report() {
    let whole = tmp("whole");
    xtask(&["--quick", "--plan", "--out", s(&whole)]);
    assert!(
        !whole.join("cache").exists()
            || std::fs::read_dir(whole.join("cache"))
                .expect("cache")
                .count()
                == 0,
        "--plan runs nothing"
    );
    xtask(&["--quick", "--out", s(&whole)]);
    let report = check_structure(&whole);
    // a rerun with nothing changed only redraws (every run is cached)
    let cached = std::fs::read_dir(whole.join("cache"))
        .expect("cache")
        .count();
    xtask(&["--quick", "--out", s(&whole)]);
    assert_eq!(
        std::fs::read_to_string(whole.join("report.md")).expect("report"),
        report,
        "a cached rerun gives the same report"
    );
    assert_eq!(
        std::fs::read_dir(whole.join("cache"))
            .expect("cache")
            .count(),
        cached
    );

    // sharding on one figure (every variant's runs of it), so that the runs are not all made
    // a second time: its unsharded report comes from the whole reproduction's cache
    let one = ["--quick", "--only", "fig3_4"];
    let (single, a, b, merged) = (tmp("single"), tmp("shard1"), tmp("shard2"), tmp("merged"));
    std::fs::create_dir_all(single.join("cache")).expect("cache");
    for entry in std::fs::read_dir(whole.join("cache")).expect("cache") {
        let path = entry.expect("entry").path();
        let to = single.join("cache").join(path.file_name().expect("name"));
        std::fs::copy(&path, to).expect("copy");
    }
    xtask(&[&one[..], &["--out", s(&single)]].concat());
    let single_report = std::fs::read_to_string(single.join("report.md")).expect("report");
    assert_eq!(
        std::fs::read_dir(single.join("cache"))
            .expect("cache")
            .count(),
        cached,
        "the figure's runs were all cached"
    );
    xtask(&[&one[..], &["--shard", "1/2", "--out", s(&a)]].concat());
    xtask(&[&one[..], &["--shard", "2/2", "--out", s(&b)]].concat());
    let n = |d: &Path| std::fs::read_dir(d.join("cache")).expect("cache").count();
    assert!(
        n(&a) > 0 && n(&b) > 0 && n(&a) + n(&b) < cached,
        "the shards split the figure's runs between them: {} + {} of {cached}",
        n(&a),
        n(&b)
    );
    let mut keys: Vec<_> = [&a, &b]
        .iter()
        .flat_map(|d| std::fs::read_dir(d.join("cache")).expect("cache"))
        .map(|e| e.expect("entry").file_name())
        .collect();
    let total = keys.len();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), total, "no run is in both shards");
    xtask(&[&one[..], &["--out", s(&merged), "--merge", s(&a), s(&b)]].concat());
    assert_eq!(
        std::fs::read_to_string(merged.join("report.md")).expect("merged report"),
        single_report,
        "merged report equals the unsharded one"
    );
    for d in [whole, single, a, b, merged] {
        std::fs::remove_dir_all(d).ok();
    }
}
