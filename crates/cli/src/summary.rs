//! The summary `run` and `resume` print: the basal tip over time, the final state, and the
//! verdict, which a truncated run marks as not assessed; or the same as JSON (`--json`).

use crate::console::{self, Verbosity};
use crate::ending::Ending;
use hydra::network::Network;
use hydra::trajectory::Observables;
use std::path::Path;

/// What a finished Hydra run leaves for its summary.
pub struct Run<'a> {
    /// The network that ran.
    pub net: &'a Network,
    /// The spec, network or checkpoint it came from.
    pub source: &'a Path,
    /// The observables recorded by this process.
    pub series: &'a [Observables],
    /// The final positions.
    pub final_x: &'a [[f64; 3]],
    /// Wall time of the stepping.
    pub elapsed_s: f64,
    /// The step it started from (0, or the checkpoint's).
    pub first: u64,
    /// How it ended.
    pub ending: &'a Ending,
    /// The steps the spec plans.
    pub planned: u64,
    /// The trajectory written, if any.
    pub trajectory: Option<&'a Path>,
}

impl Run<'_> {
    /// Steps this process actually took.
    fn steps_run(&self) -> u64 {
        self.ending.step.saturating_sub(self.first)
    }

    /// Steps per second over the steps this process took.
    fn rate(&self) -> f64 {
        self.steps_run() as f64 / self.elapsed_s.max(1e-9)
    }
}

/// Prints the tip height and position at about ten times (every sample with `--verbose`),
/// energies, and the final checks.
pub fn print(run: &Run) {
    let net = run.net;
    let u = &net.units;
    let resumed = if run.first > 0 {
        format!(
            " (resumed at step {}, ending at {})",
            run.first, run.ending.step
        )
    } else {
        String::new()
    };
    console::say(&format!(
        "{} beads, {} springs, dt = {:.5} su, {} steps in {:.2} s ({:.3e} steps/s){resumed}",
        net.bead_count(),
        net.springs.len(),
        net.plan.time_step,
        run.steps_run(),
        run.elapsed_s,
        run.rate()
    ));
    if !run.ending.complete() {
        console::say(&format!(
            "incomplete: {} at step {} of {} planned",
            run.ending.outcome, run.ending.step, run.planned
        ));
    }
    console::say(&format!(
        "{:>9} {:>9} {:>9} {:>9} {:>11} {:>11} {:>11}",
        "t [su]", "t [ms]", "H [su]", "L [su]", "KE [su]", "PE [su]", "PE shoulder"
    ));
    let series = run.series;
    let n = series.len();
    let picks: Vec<usize> = if n <= 12 || console::verbosity() == Verbosity::Verbose {
        (0..n).collect()
    } else {
        (0..=10).map(|k| k * (n - 1) / 10).collect()
    };
    for &k in &picks {
        let s = &series[k];
        console::say(&format!(
            "{:>9.2} {:>9.2} {:>9.3} {:>9.3} {:>11.4e} {:>11.4e} {:>11.4e}",
            s.time,
            u.seconds(s.time) * 1e3,
            s.tip_height,
            s.tip_x,
            s.kinetic,
            s.potential,
            s.potential_shoulder
        ));
    }
    let geometry = hydra::analyze::geometry::check(net, run.final_x);
    console::say(&format!(
        "final shape: {} (inverted rings {:?}, flipped axial springs {}, kinks {:?}, largest bend {:.1} deg)",
        if geometry.is_clean() {
            "clean"
        } else {
            "DEFECTS"
        },
        geometry.inverted_rings,
        geometry.flipped_axial_springs,
        geometry.kinks,
        geometry.max_bend_deg
    ));
    let v = hydra::analyze::stand::verdict(net, series);
    let answer = if run.ending.complete() {
        if v.stands { "yes" } else { "no" }.to_string()
    } else {
        format!(
            "not assessed (run {} at step {} of {} planned; provisional: {})",
            run.ending.outcome,
            run.ending.step,
            run.planned,
            if v.stands { "yes" } else { "no" }
        )
    };
    console::say(&format!(
        "stands inverted: {answer} (tip {:.3} su at the end, lowest {:.3} su in the last {} su; threshold {:.3} = {} x straight-tube height {:.3})",
        v.final_height,
        v.min_height_in_hold,
        net.criteria.stand_hold,
        v.threshold,
        net.criteria.stand_fraction,
        v.straight_height
    ));
    if let Some(p) = run.trajectory {
        console::say(&format!("trajectory: {}", p.display()));
    }
}

/// Prints the summary as one JSON object on stdout (whatever the verbosity: it was asked for).
pub fn json(run: &Run) -> Result<(), String> {
    let geometry = hydra::analyze::geometry::check(run.net, run.final_x);
    let v = hydra::analyze::stand::verdict(run.net, run.series);
    let last = run.series.last();
    let value = serde_json::json!({
        "format_version": 1,
        "kind": "hydra-run-summary",
        "source": run.source.display().to_string(),
        "outcome": run.ending.outcome,
        "message": run.ending.message,
        "truncated": !run.ending.complete(),
        "first_step": run.first,
        "last_step": run.ending.step,
        "planned_steps": run.planned,
        "steps_run": run.steps_run(),
        "elapsed_s": run.elapsed_s,
        "steps_per_s": run.rate(),
        "beads": run.net.bead_count(),
        "time_step_su": run.net.plan.time_step,
        "final": last.map(|s| serde_json::json!({
            "step": s.step,
            "time_su": s.time,
            "time_ms": s.time_ms,
            "tip_height_su": s.tip_height,
            "tip_x_su": s.tip_x,
            "kinetic_su": s.kinetic,
            "potential_su": s.potential,
            "potential_shoulder_su": s.potential_shoulder,
        })),
        "shape_clean": geometry.is_clean(),
        "stands": {
            "assessed": run.ending.complete(),
            "stands": run.ending.complete().then_some(v.stands),
            "provisional": v.stands,
            "final_height_su": v.final_height,
            "threshold_su": v.threshold,
        },
        "trajectory": run.trajectory.map(|p| p.display().to_string()),
    });
    let text = serde_json::to_string_pretty(&value).map_err(|e| e.to_string())?;
    println!("{text}");
    Ok(())
}
