//! Where a reproduction's time goes: runs per (variant, figure), their planned work (bead-steps,
//! from the built network's run plan) and, once run, their measured seconds. `--plan` prints
//! the first before anything runs; the report's "Where the time went" gives both.

use super::runs::{Output, Resolved};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;

/// One (variant, figure) group; a run two groups share counts for the first that declared it.
#[derive(Debug, Clone, Default)]
pub struct Group {
    pub variant: String,
    pub figure: String,
    pub runs: usize,
    /// Planned steps × beads, summed.
    pub bead_steps: f64,
    /// Runs with dashpots or anisotropic drag (the costlier per-bead path).
    pub dissipative: usize,
    /// Measured wall seconds of the runs (one core each), when every run has them.
    pub seconds: Option<f64>,
    /// Measured CPU seconds of the runs, when every run has them.
    pub cpu_seconds: Option<f64>,
}

/// A context's name, its requests' groups and keys.
pub struct Declared<'a> {
    pub variant: &'a str,
    pub groups: Vec<&'a str>,
    pub keys: &'a [String],
}

/// Planned work of one run: (steps × beads, dissipative?); `None` if it does not build.
fn work(r: &Resolved) -> Option<(f64, bool)> {
    let net = hydra::build::build(&r.spec).ok()?;
    let steps = (net.plan.steps + net.plan.relax_steps) as f64;
    let dissipative = !net.damping.dashpots.is_empty() || !net.damping.axial_drag.is_empty();
    Some((steps * net.positions.len() as f64, dissipative))
}

/// The groups, in declaration order, with measured seconds where `outputs` has them all.
pub fn groups(
    declared: &[Declared<'_>],
    resolved: &BTreeMap<String, Resolved>,
    outputs: Option<&BTreeMap<String, Output>>,
) -> Vec<Group> {
    let mut seen = BTreeSet::new();
    let mut out: Vec<Group> = Vec::new();
    for d in declared {
        for (figure, key) in d.groups.iter().zip(d.keys) {
            if !seen.insert(key.clone()) {
                continue;
            }
            let Some(r) = resolved.get(key) else { continue };
            let at = match out
                .iter()
                .position(|g| g.variant == d.variant && g.figure == *figure)
            {
                Some(i) => i,
                None => {
                    out.push(Group {
                        variant: d.variant.to_string(),
                        figure: figure.to_string(),
                        seconds: outputs.map(|_| 0.0),
                        cpu_seconds: outputs.map(|_| 0.0),
                        ..Default::default()
                    });
                    out.len() - 1
                }
            };
            let g = &mut out[at];
            g.runs += 1;
            if let Some((w, dissipative)) = work(r) {
                g.bead_steps += w;
                g.dissipative += usize::from(dissipative);
            }
            let out = outputs.and_then(|o| o.get(key));
            g.seconds = g
                .seconds
                .zip(out.and_then(|o| o.seconds))
                .map(|(a, b)| a + b);
            g.cpu_seconds = g
                .cpu_seconds
                .zip(out.and_then(|o| o.cpu_seconds))
                .map(|(a, b)| a + b);
        }
    }
    out
}

/// A Markdown table of the groups with totals.
pub fn table(groups: &[Group], cores: usize) -> String {
    let mut md = String::from(
        "| variant | figure | runs | of them dissipative | planned 10⁹ bead-steps | CPU seconds | wall seconds (one core each) |\n|---|---|---|---|---|---|---|\n",
    );
    let shown = |s: Option<f64>| s.map_or("n/a".into(), |s| format!("{s:.0}"));
    let (mut runs, mut work, mut secs, mut cpu) = (0, 0.0, Some(0.0), Some(0.0));
    for g in groups {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.2} | {} | {} |",
            g.variant,
            g.figure,
            g.runs,
            g.dissipative,
            g.bead_steps / 1e9,
            shown(g.cpu_seconds),
            shown(g.seconds)
        );
        runs += g.runs;
        work += g.bead_steps;
        secs = secs.zip(g.seconds).map(|(a, b)| a + b);
        cpu = cpu.zip(g.cpu_seconds).map(|(a, b)| a + b);
    }
    let _ = writeln!(
        md,
        "| **all** | | {runs} | | {:.2} | {} | {} |",
        work / 1e9,
        shown(cpu),
        shown(secs)
    );
    if let Some(c) = cpu {
        let _ = writeln!(
            md,
            "\nOn {cores} otherwise idle cores these runs take ΣCPU / {cores} ≈ **{:.1} min** (one run per core; the machine's other load does not enter the CPU seconds).",
            c / 60.0 / cores as f64
        );
    }
    md
}

/// A Markdown table of the micelle runs (run one after the other, each on every core).
pub fn micelle_table(runs: &[(String, usize, u64, f64, Option<f64>)]) -> String {
    if runs.is_empty() {
        return String::new();
    }
    let mut md = String::from(
        "| micelle run | monomers | steps | CPU seconds | wall seconds |\n|---|---|---|---|---|\n",
    );
    let (mut wall, mut cpu) = (0.0, Some(0.0));
    for (name, monomers, steps, seconds, cpu_seconds) in runs {
        let _ = writeln!(
            md,
            "| {name} | {monomers} | {steps} | {} | {seconds:.0} |",
            cpu_seconds.map_or("n/a".into(), |c| format!("{c:.0}"))
        );
        wall += seconds;
        cpu = cpu.zip(*cpu_seconds).map(|(a, b)| a + b);
    }
    let _ = writeln!(
        md,
        "| **all** | | | {} | {wall:.0} |",
        cpu.map_or("n/a".into(), |c| format!("{c:.0}"))
    );
    md
}
