//! `somersault analyze`: a recorded run → versioned JSON result (+ CSV series).

use crate::outputs::{self, Output};
use crate::staged::{self, Staged};
use std::path::Path;

/// The run's recorded status when it did not complete, to explain why there is little to
/// analyse (a run that blew up at step 0 recorded no observables).
fn recorded_status(rec: &record::reader::Recording) -> String {
    match rec.status() {
        Some(s) if s.get("outcome").is_some_and(|o| o != "completed") => format!(
            " (the run's recorded status: {} after {} steps: {})",
            s.get("outcome").map_or("?", String::as_str),
            s.get("steps").map_or("?", String::as_str),
            s.get("message").map_or("", String::as_str)
        ),
        _ => String::new(),
    }
}

fn opt(v: Option<f64>, unit: &str) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.4} {unit}"))
}

/// Refuses a damaged recording unless `readable_prefix` is `Some(true)` (then says what is
/// analysed); `None`: the command has no such opt-in.
pub fn refuse_damaged(
    rec: &record::reader::Recording,
    file: &Path,
    readable_prefix: Option<bool>,
) -> Result<(), String> {
    let Some(d) = &rec.damaged else {
        return Ok(());
    };
    if readable_prefix == Some(true) {
        println!(
            "note: {} is damaged ({}); analysing what was read before the damage (--readable-prefix)",
            file.display(),
            d.detail
        );
        return Ok(());
    }
    Err(format!(
        "{}: the file is damaged: {}; not used{}",
        file.display(),
        d.detail,
        if readable_prefix.is_some() {
            " (pass --readable-prefix to analyse what comes before the damage)"
        } else {
            ""
        }
    ))
}

/// Reads `file` (refusing damage unless `readable_prefix`), analyses it with `analyse` (given
/// the recording and its name) and serialises the result: what both models' `analyze` share.
pub fn read_and_analyse<R: serde::Serialize>(
    file: &Path,
    readable_prefix: bool,
    analyse: impl FnOnce(&record::reader::Recording, &str) -> Result<R, String>,
) -> Result<(record::reader::Recording, R, String), String> {
    let rec = record::reader::read(file).map_err(|e| e.to_string())?;
    refuse_damaged(&rec, file, Some(readable_prefix))?;
    let result = analyse(&rec, &file.display().to_string())?;
    let json = serde_json::to_string_pretty(&result).map_err(|e| e.to_string())?;
    Ok((rec, result, json))
}

/// Analyses `file`, writes the JSON result to `out` and prints the headline numbers. Every
/// output is checked and created (as `NAME.part`) before the file is read. A damaged file is
/// refused unless `readable_prefix`.
pub fn analyze(
    file: &Path,
    out: &Path,
    csv: Option<&Path>,
    readable_prefix: bool,
    force: bool,
) -> Result<(), String> {
    let series = csv.map(|dir| (dir.join("observables.csv"), dir.join("bending.csv")));
    let mut planned = vec![Output::staged(out, "--out")];
    if let Some((a, b)) = &series {
        planned.push(Output::staged(a, "--csv"));
        planned.push(Output::staged(b, "--csv"));
    }
    outputs::check(&[file], &planned, force)?;
    if let Some(dir) = csv {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let json_out = Staged::create(out)?;
    let csv_out = match &series {
        Some((a, b)) => {
            let first = Staged::create(a);
            let second = Staged::create(b);
            match (first, second) {
                (Ok(x), Ok(y)) => Some((x, y)),
                (x, y) => {
                    json_out.discard();
                    let mut why = None;
                    for r in [x, y] {
                        match r {
                            Ok(s) => s.discard(),
                            Err(e) => why = why.or(Some(e)),
                        }
                    }
                    return Err(why.unwrap_or_default());
                }
            }
        }
        None => None,
    };
    let analysed = read_and_analyse(file, readable_prefix, |rec, source| {
        analyze::run::analyze(rec, source).map_err(|e| format!("{e}{}", recorded_status(rec)))
    });
    let (rec, result, json) = match analysed {
        Ok(a) => a,
        Err(e) => {
            json_out.discard();
            if let Some((x, y)) = csv_out {
                x.discard();
                y.discard();
            }
            return Err(e);
        }
    };
    if let Err(e) = staged::write_whole(json_out, &(json + "\n")) {
        // nothing was written to the CSVs yet: leave no empty temporary files behind
        if let Some((x, y)) = csv_out {
            x.discard();
            y.discard();
        }
        return Err(e);
    }
    if let Some((x, y)) = csv_out {
        staged::write_whole(x, &analyze::csv::observables(&rec.observables))?;
        staged::write_whole(y, &analyze::csv::bending(&result.bending.samples))?;
    }
    let r = &result;
    if !r.recording.finished {
        println!(
            "note: the recording was not finished ({}); numbers cover what was recovered",
            r.recording.damage.as_deref().unwrap_or("no summary")
        );
    }
    println!(
        "run: {} (alpha {}, strain {}, density +{:.1} %)",
        r.run.name,
        r.run.alpha,
        r.run.strain,
        100.0 * r.run.density_excess
    );
    println!(
        "end of contraction t_c: {} ({})",
        opt(r.contraction.t_c, "su"),
        opt(r.contraction.t_c_ms, "ms")
    );
    match (&r.rise.fit, &r.rise.fit_failure) {
        (Some(f), _) => println!(
            "rise: tau = {:.4} +- {:.4} su ({:.3} ms), R^2 = {:.5}; completion t_f: {}",
            f.tau,
            f.tau_sigma,
            r.rise.tau_ms.unwrap_or(f64::NAN),
            f.r_squared,
            opt(r.rise.t_f, "su")
        ),
        (None, Some(why)) => println!(
            "rise: no tau ({why}); completion t_f: {}",
            opt(r.rise.t_f, "su")
        ),
        (None, None) => println!("rise: no tau"),
    }
    println!(
        "energy: E_tot = {:.4} su, power P = E_tot/tau = {} ({})",
        r.energy.total_initial,
        opt(r.energy.power, "su"),
        r.energy
            .power_w
            .map_or("-".into(), |w| format!("{w:.4e} W"))
    );
    match &r.energy.threshold {
        Some(t) => println!(
            "threshold (eq. 3.4): drag work {:.4} + gravity {:.4} = {:.4} su; E_shoulder(t_c) = {:.4} su ({})",
            t.drag_work,
            t.gravity_potential,
            t.threshold,
            t.shoulder_energy_at_contraction_end,
            if r.energy.shoulder_exceeds_threshold == Some(true) {
                "above"
            } else {
                "below"
            }
        ),
        None => println!("threshold (eq. 3.4): - (needs t_c and t_f)"),
    }
    println!(
        "junction force: {} at t_c, {} averaged over t_c +- window",
        opt(r.junction.at_contraction_end, "su"),
        opt(r.junction.window_mean, "su")
    );
    println!(
        "bending energy: peak {:.4} su at t = {:.2} su ({} frames)",
        r.bending.peak_energy,
        r.bending.peak_time,
        r.bending.samples.len()
    );
    println!(
        "stands inverted: {} (final tip {:.3} su, threshold {:.3} su)",
        if r.stands.stands { "yes" } else { "no" },
        r.stands.final_height,
        r.stands.threshold
    );
    println!("result: {}", out.display());
    Ok(())
}
