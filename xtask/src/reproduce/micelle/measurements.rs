//! The measurements the thesis lists as future work (section 5.6), drawn per case of fig. 5.5
//! for the short run and, when it is stored, the thesis-length one: the flow curve (shear
//! stress σ_xz against the local shear rate, layer by layer), the bond order per layer (P₂
//! alignment with the flow and the branched fraction), and the bond-angle correlation whose
//! decay gives the persistence length.

use super::super::context::{Ctx, write_csv};
use super::super::plot::{self, Axes, Series};
use micelle::analyze::result::MicelleResult;
use std::fmt::Write;

/// A run to draw: its label in legends and text, and its analysis.
pub(super) struct Labelled<'a> {
    pub label: &'a str,
    pub result: &'a MicelleResult,
}

/// Draws the case's three measurement figures and writes their CSVs, one per run; appends what
/// they show to `text`, and the figure ids and CSV names to `pictures` and `csvs`.
pub(super) fn draw(
    ctx: &Ctx,
    case: &str,
    runs: &[Labelled<'_>],
    text: &mut String,
    pictures: &mut Vec<String>,
    csvs: &mut Vec<String>,
) -> Result<(), String> {
    let id = format!("fig5_6{}", case.to_lowercase());
    let mut flow = Vec::new();
    let mut order = Vec::new();
    let mut correlation = Vec::new();
    for run in runs {
        let r = run.result;
        if let Some(s) = &r.stress {
            let mut points: Vec<(f64, f64)> = s
                .shear_rate
                .iter()
                .copied()
                .zip(s.shear_stress.iter().copied())
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            if !points.is_empty() {
                flow.push(Series::new(run.label, points));
            }
            let (s_lo, s_hi) = extent(&s.shear_stress);
            let spread = s_hi - s_lo;
            let (lo, hi) = extent(&s.shear_rate);
            let _ = writeln!(
                text,
                "{} ({} stress samples, steps {}–{}): σ_xz = {:.4} k_BT/σ³ averaged over the layers, spread across layers {:.4}; local shear rates {:.4}–{:.4} τ⁻¹.",
                run.label, s.samples, s.steps.0, s.steps.1, s.mean_shear_stress, spread, lo, hi
            );
        }
        if let Some(b) = &r.bonds {
            let p2: Vec<(f64, f64)> =
                b.z.iter()
                    .copied()
                    .zip(b.layer_p2_x.iter().copied())
                    .collect();
            let branched: Vec<(f64, f64)> =
                b.z.iter()
                    .copied()
                    .zip(b.layer_branched_fraction.iter().copied())
                    .collect();
            if !p2.is_empty() {
                order.push(Series::new(
                    format!("P2 alignment with x, {}", run.label),
                    p2,
                ));
                order.push(
                    Series::new(format!("branched fraction, {}", run.label), branched).dashed(),
                );
            }
            let _ = writeln!(
                text,
                "{} ({} observables samples): mean bond length {:.4} σ, ⟨P₂(cos θ_x)⟩ = {:.4}, branched (valence ≥ 3) fraction {:.4}.",
                run.label, b.samples, b.mean_length, b.p2_x, b.branched_fraction
            );
        }
        if let Some(p) = &r.persistence {
            let points: Vec<(f64, f64)> = p
                .correlation
                .iter()
                .enumerate()
                .map(|(s, &c)| ((s + 1) as f64, c))
                .filter(|&(_, c)| c > 0.0)
                .collect();
            if !points.is_empty() {
                correlation.push(Series::new(run.label, points));
            }
            let length = match (p.length, p.length_in_bonds) {
                (Some(l), Some(b)) => format!("{l:.3} σ ({b:.2} bonds)"),
                _ => "not determined (the correlation does not decay over the chains' lengths)"
                    .into(),
            };
            let _ = writeln!(
                text,
                "{} ({} samples): persistence length of the linear chains {length}.",
                run.label, p.samples
            );
        }
        write_run_csv(ctx, &id, run, csvs)?;
    }
    text.push('\n');
    let charts = [
        (
            format!("{id}_flow"),
            Axes {
                title: &format!("Section 5.6, case {case}: flow curve, layer by layer"),
                x: "local shear rate dv_x/dz [1/tau]",
                y: "shear stress sigma_xz [kT/sigma^3]",
                log_x: false,
                log_y: false,
            },
            flow,
        ),
        (
            format!("{id}_bonds"),
            Axes {
                title: &format!("Section 5.6, case {case}: bond order per layer"),
                x: "z [sigma]",
                y: "P2 alignment with x; branched fraction",
                log_x: false,
                log_y: false,
            },
            order,
        ),
        (
            format!("{id}_persistence"),
            Axes {
                title: &format!("Section 5.6, case {case}: bond-angle correlation"),
                x: "bond separation s",
                y: "C(s) = <b_i . b_(i+s)>",
                log_x: false,
                log_y: true,
            },
            correlation,
        ),
    ];
    for (name, axes, series) in charts {
        if series.is_empty() {
            continue;
        }
        plot::line_chart(&ctx.figures_dir().join(&name), &axes, &series)?;
        pictures.push(name);
    }
    Ok(())
}

/// (smallest, largest) of the finite `values` ((∞, −∞) when there is none).
pub(super) fn extent(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        })
}

/// `<id>_<label>.csv`: the run's per-layer measurements.
fn write_run_csv(
    ctx: &Ctx,
    id: &str,
    run: &Labelled<'_>,
    csvs: &mut Vec<String>,
) -> Result<(), String> {
    let r = run.result;
    let layers = r
        .stress
        .as_ref()
        .map(|s| s.z.len())
        .or(r.bonds.as_ref().map(|b| b.z.len()))
        .unwrap_or(0);
    if layers == 0 {
        return Ok(());
    }
    let at = |v: Option<&Vec<f64>>, k: usize| {
        v.and_then(|v| v.get(k))
            .map_or(String::new(), |x| format!("{x}"))
    };
    let (s, b) = (r.stress.as_ref(), r.bonds.as_ref());
    let rows: Vec<Vec<String>> = (0..layers)
        .map(|k| {
            vec![
                at(s.map(|s| &s.z).or(b.map(|b| &b.z)), k),
                at(s.map(|s| &s.shear_rate), k),
                at(s.map(|s| &s.shear_stress), k),
                at(s.map(|s| &s.normal_stress_1), k),
                at(s.map(|s| &s.normal_stress_2), k),
                at(s.map(|s| &s.pressure_trace), k),
                at(b.map(|b| &b.layer_length), k),
                at(b.map(|b| &b.layer_p2_x), k),
                at(b.map(|b| &b.layer_angle_deg), k),
                at(b.map(|b| &b.layer_branched_fraction), k),
            ]
        })
        .collect();
    let slug: String = run
        .label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    csvs.push(write_csv(
        ctx,
        &format!("{id}_{slug}.csv"),
        "z,shear_rate,shear_stress,n1,n2,pressure_trace,bond_length,p2_x,alignment_angle_deg,branched_fraction",
        &rows,
    )?);
    Ok(())
}
