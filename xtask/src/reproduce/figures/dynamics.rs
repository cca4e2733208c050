//! Figures of chapter 3 that follow runs in time or across α: 3.2, 3.3, appendix C, A.2
//! (the energetics of 3.4–3.7 are in `energetics`).

use super::super::context::{Ctx, Fact, FigureDoc, alpha, strain, young};
use super::super::plot::{self, Axes, Series};
use super::super::runs::{Output, Point};
use super::{cell, show, write_csv};

pub(super) fn no_gravity(ctx: &Ctx) -> Vec<String> {
    ctx.manifest.no_gravity.clone()
}

pub(super) fn curve(out: &Output, f: impl Fn(&Point) -> f64, ms: bool) -> Vec<(f64, f64)> {
    out.series
        .iter()
        .map(|p| (if ms { p.t_ms } else { p.t }, f(p)))
        .collect()
}

/// Fig. 3.2: H and L vs t, α = 1 and 3, ε = 0.2 and 0.8, no gravity (semi-log).
pub fn fig3_2(ctx: &mut Ctx) -> Result<FigureDoc, String> {
    let mut doc = FigureDoc {
        id: "fig3_2".into(),
        title: "Fig. 3.2 — basal-tip height H and position L vs time".into(),
        ..Default::default()
    };
    let (alphas, strains) = (
        ctx.manifest.fig3_2.alphas.clone(),
        ctx.manifest.fig3_2.strains.clone(),
    );
    let mut runs = Vec::new();
    for &e in &strains {
        for &a in &alphas {
            let mut sets = no_gravity(ctx);
            sets.extend([alpha(a), strain(e)]);
            if let Some(out) = ctx.run(&sets, true, &[]) {
                runs.push((a, e, out.clone()));
            }
        }
    }
    if ctx.collecting() {
        return Ok(doc);
    }
    let mut rows = Vec::new();
    for (a, e, out) in &runs {
        for p in &out.series {
            rows.push(vec![
                a.to_string(),
                e.to_string(),
                p.t.to_string(),
                p.t_ms.to_string(),
                p.h.to_string(),
                p.l.to_string(),
            ]);
        }
    }
    doc.csv.push(write_csv(
        ctx,
        "fig3_2.csv",
        "alpha,strain,time_su,time_ms,H,L",
        &rows,
    )?);
    let label = |a: &f64, e: &f64| format!("alpha {a}, strain {e}");
    let h: Vec<Series> = runs
        .iter()
        .map(|(a, e, o)| Series::new(label(a, e), curve(o, |p| p.h, true)))
        .collect();
    let l: Vec<Series> = runs
        .iter()
        .map(|(a, e, o)| Series::new(label(a, e), curve(o, |p| p.l, true)))
        .collect();
    let dir = ctx.figures_dir();
    let t_axis = super::time_label(ctx)?;
    plot::line_chart(
        &dir.join("fig3_2a"),
        &Axes {
            title: "A. basal-tip height H (no gravity)",
            x: &t_axis,
            y: "H [su] (log)",
            log_x: false,
            log_y: true,
        },
        &h,
    )?;
    plot::line_chart(
        &dir.join("fig3_2b"),
        &Axes {
            title: "B. basal-tip position L (no gravity)",
            x: &t_axis,
            y: "L [su] (log)",
            log_x: false,
            log_y: true,
        },
        &l,
    )?;
    doc.pictures = vec!["fig3_2a".into(), "fig3_2b".into()];
    let taus: Vec<String> = runs
        .iter()
        .map(|(a, e, o)| {
            format!(
                "α {a}, ε {e}: τ = {} ms",
                show(o.result.as_ref().and_then(|r| r.rise.tau_ms), 1)
            )
        })
        .collect();
    doc.text = format!(
        "No gravity. Rise time constants of the exponential fits: {}.",
        taus.join("; ")
    );
    Ok(doc)
}

/// Fig. 3.3: P(α) = E_tot/τ(α) at both strains, no gravity.
pub fn fig3_3(ctx: &mut Ctx) -> Result<FigureDoc, String> {
    let mut doc = FigureDoc {
        id: "fig3_3".into(),
        title: "Fig. 3.3 — power P(α) = E_tot/τ(α)".into(),
        ..Default::default()
    };
    let (alphas, strains) = (
        ctx.manifest.alphas.clone(),
        ctx.manifest.fig3_3.strains.clone(),
    );
    let mut table = Vec::new();
    for &e in &strains {
        for &a in &alphas {
            let mut sets = no_gravity(ctx);
            sets.extend([alpha(a), strain(e)]);
            if let Some(out) = ctx.run(&sets, false, &[]) {
                let r = out.result.as_ref();
                table.push((
                    e,
                    a,
                    r.and_then(|r| r.energy.power),
                    r.and_then(|r| r.rise.tau_ms),
                    r.and_then(|r| r.rise.fit_failure.clone()),
                ));
            }
        }
    }
    if ctx.collecting() {
        return Ok(doc);
    }
    let rows: Vec<Vec<String>> = table
        .iter()
        .map(|(e, a, p, t, f)| {
            vec![
                e.to_string(),
                a.to_string(),
                cell(*p),
                cell(*t),
                f.clone().unwrap_or_default(),
            ]
        })
        .collect();
    doc.csv.push(write_csv(
        ctx,
        "fig3_3.csv",
        "strain,alpha,power_su,tau_ms,fit_failure",
        &rows,
    )?);
    let mut series = Vec::new();
    let mut ratios = Vec::new();
    let mut notes = Vec::new();
    for &e in &strains {
        let pts: Vec<(f64, f64)> = table
            .iter()
            .filter(|r| r.0 == e)
            .filter_map(|r| r.2.map(|p| (r.1, p)))
            .collect();
        // why P is missing where it is: the rise fit's own reason, per α
        let missing: Vec<String> = table
            .iter()
            .filter(|r| r.0 == e && r.2.is_none())
            .map(|r| {
                format!(
                    "α {}: {}",
                    r.1,
                    r.4.clone().unwrap_or_else(|| "no rise time".into())
                )
            })
            .collect();
        let why_missing = |which: &str| {
            Fact::Text(format!(
                "{which} needs P at both α, not measured at ε = {e} ({})",
                missing.join("; ")
            ))
        };
        let at = |a: f64| pts.iter().find(|p| p.0 == a).map(|p| p.1);
        let ratio31 = at(3.0).zip(at(1.0)).map(|(p3, p1)| p3 / p1);
        let ratio63 = at(6.0).zip(at(3.0)).map(|(p6, p3)| p6 / p3);
        let peak = pts
            .iter()
            .copied()
            .fold(None::<(f64, f64)>, |acc, p| match acc {
                Some(b) if b.1 >= p.1 => Some(b),
                _ => Some(p),
            });
        ctx.fact(
            &format!("p3_over_p1_strain{e}"),
            ratio31.map_or_else(|| why_missing("P(3)/P(1)"), Fact::Num),
        );
        ctx.fact(
            &format!("p6_over_p3_strain{e}"),
            ratio63.map_or_else(|| why_missing("P(6)/P(3)"), Fact::Num),
        );
        // a peak needs a neighbour on each side to be one
        ctx.fact(
            &format!("p_peak_alpha_strain{e}"),
            match peak {
                Some(p) if pts.len() >= 3 => Fact::Num(p.0),
                _ => Fact::Text(format!(
                    "P measured at {} α only, a peak needs at least 3 ({})",
                    pts.len(),
                    missing.join("; ")
                )),
            },
        );
        ctx.curves.insert(format!("power_strain{e}"), pts.clone());
        notes.push(format!(
            "ε = {e}: P(3)/P(1) = **{}**, P(6)/P(3) = **{}**, largest P at α = {}{}",
            show(ratio31, 3),
            show(ratio63, 3),
            show(peak.map(|p| p.0), 0),
            if missing.is_empty() {
                String::new()
            } else {
                format!(" (no P at {})", missing.join("; "))
            }
        ));
        if let Some(p1) = at(1.0) {
            ratios.push(Series::new(
                format!("strain {e}"),
                pts.iter().map(|p| (p.0, p.1 / p1)).collect(),
            ));
        }
        series.push(Series::new(format!("strain {e}"), pts));
    }
    let watt = super::model::j_per_su(ctx)? / (super::model::ms_per_su(ctx)? * 1e-3);
    plot::line_chart(
        &ctx.figures_dir().join("fig3_3"),
        &Axes {
            title: &power_title(&series),
            x: "alpha",
            y: &format!("P [su; 1 su = {watt:.3e} W]"),
            log_x: false,
            log_y: false,
        },
        &series,
    )?;
    // the thesis prints ratios: P(3)/P(1) = 1.45-1.50, P(6)/P(3) = 1.08-1.10 on top of it
    let g31 = crate::reproduce::reference::thesis("power_gain_3_over_1")?;
    let g63 = crate::reproduce::reference::thesis("power_gain_6_over_3")?;
    ratios.push(Series::reference(
        format!("thesis P(3)/P(1) = {}-{} ({})", g31.lo, g31.hi, "fig. 3.3"),
        vec![(3.0, g31.lo), (3.0, g31.hi)],
    ));
    ratios.push(Series::reference(
        format!(
            "thesis P(6)/P(1) = {:.3}-{:.3} (fig. 3.3)",
            g31.lo * g63.lo,
            g31.hi * g63.hi
        ),
        vec![(6.0, g31.lo * g63.lo), (6.0, g31.hi * g63.hi)],
    ));
    plot::line_chart(
        &ctx.figures_dir().join("fig3_3_ratio"),
        &Axes {
            title: "Power gain P(alpha) / P(1) against the thesis",
            x: "alpha",
            y: "P / P(1)",
            log_x: false,
            log_y: false,
        },
        &ratios,
    )?;
    doc.pictures.push("fig3_3".into());
    doc.pictures.push("fig3_3_ratio".into());
    doc.text = format!(
        "No gravity, equal stored energy for every α. {}.",
        notes.join("; ")
    );
    Ok(doc)
}

/// Fig. 3.3's caption, saying so when the rise fits left too few α to compare.
fn power_title(series: &[Series]) -> String {
    let most = series.iter().map(|s| s.points.len()).max().unwrap_or(0);
    if most < 2 {
        format!("Power P = E_tot / tau (no gravity): P at {most} alpha only, not assessed")
    } else {
        "Power P = E_tot / tau (no gravity)".to_string()
    }
}

/// Appendix C: E_shoulder vs E_threshold at strains 0.2 and 1.1 (α = 1 and 3).
pub fn appendix_c(ctx: &mut Ctx) -> Result<FigureDoc, String> {
    let mut doc = FigureDoc {
        id: "appendix_c".into(),
        title: "Appendix C — E_shoulder vs E_threshold at other strains".into(),
        ..Default::default()
    };
    let (strains, alphas) = (
        ctx.manifest.appendix_c.strains.clone(),
        ctx.manifest.fig3_4.alphas.clone(),
    );
    let mut rows = Vec::new();
    for &e in &strains {
        for &a in &alphas {
            if let Some(out) = ctx.run(&[alpha(a), strain(e)], false, &[]) {
                let t = out.result.as_ref().and_then(|r| r.energy.threshold);
                rows.push((
                    e,
                    a,
                    t.map(|t| t.shoulder_energy_at_contraction_end),
                    t.map(|t| t.threshold),
                ));
            }
        }
    }
    if ctx.collecting() {
        return Ok(doc);
    }
    doc.csv.push(write_csv(
        ctx,
        "appendix_c.csv",
        "strain,alpha,e_shoulder_tc,e_threshold",
        &rows
            .iter()
            .map(|r| vec![r.0.to_string(), r.1.to_string(), cell(r.2), cell(r.3)])
            .collect::<Vec<_>>(),
    )?);
    let series: Vec<Series> = strains
        .iter()
        .flat_map(|&e| {
            let sh: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.0 == e)
                .filter_map(|r| r.2.map(|v| (r.1, v)))
                .collect();
            let th: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.0 == e)
                .filter_map(|r| r.3.map(|v| (r.1, v)))
                .collect();
            [
                Series::new(format!("E_shoulder(t_c), strain {e}"), sh),
                Series::new(format!("E_threshold, strain {e}"), th).dashed(),
            ]
        })
        .collect();
    plot::line_chart(
        &ctx.figures_dir().join("appendix_c"),
        &Axes {
            title: "E_shoulder(t_c) and E_threshold",
            x: "alpha",
            y: &super::energy_label(ctx, "energy", true)?,
            log_x: false,
            log_y: true,
        },
        &series,
    )?;
    doc.pictures.push("appendix_c".into());
    doc.text = rows
        .iter()
        .map(|r| {
            format!(
                "ε {} α {}: E_shoulder(t_c) = {} su, E_threshold = {} su",
                r.0,
                r.1,
                show(r.2, 3),
                show(r.3, 3)
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    Ok(doc)
}

/// Fig. A.2: bending energy of the shoulder vs time, α = 1, 3, and α = 1 at lower energy.
pub fn fig_a2(ctx: &mut Ctx) -> Result<FigureDoc, String> {
    let mut doc = FigureDoc {
        id: "fig_a2".into(),
        title: "Fig. A.2 — bending energy of the shoulder".into(),
        ..Default::default()
    };
    let low = ctx.manifest.fig_a2.low_energy_young_body_pa;
    let cases = [
        ("alpha 1".to_string(), vec![alpha(1.0)]),
        ("alpha 3".to_string(), vec![alpha(3.0)]),
        (
            format!("alpha 1, Y body {low} Pa"),
            vec![alpha(1.0), young(low)],
        ),
    ];
    let mut curves = Vec::new();
    for (name, sets) in &cases {
        if let Some(out) = ctx.run(sets, true, &[]) {
            let samples = out
                .result
                .as_ref()
                .map(|r| r.bending.samples.clone())
                .unwrap_or_default();
            curves.push((name.clone(), samples));
        }
    }
    if ctx.collecting() {
        return Ok(doc);
    }
    let ms = super::model::ms_per_su(ctx)?;
    let rows: Vec<Vec<String>> = curves
        .iter()
        .flat_map(|(n, s)| {
            s.iter()
                .map(move |b| vec![n.clone(), (b.time * ms).to_string(), b.energy.to_string()])
        })
        .collect();
    doc.csv.push(write_csv(
        ctx,
        "fig_a2.csv",
        "case,time_ms,bending_energy",
        &rows,
    )?);
    let mut notes = Vec::new();
    for (name, s) in &curves {
        let Some((ip, peak)) = s
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.energy.total_cmp(&b.1.energy))
        else {
            continue;
        };
        let tail: Vec<_> = s[ip..].iter().collect();
        let fit = analyze::fit::exponential::fit_rise(
            &tail.iter().map(|b| b.time - peak.time).collect::<Vec<_>>(),
            &tail.iter().map(|b| b.energy).collect::<Vec<_>>(),
            analyze::fit::exponential::Acceptance::default(),
        );
        let r2 = fit.as_ref().ok().map(|f| f.r_squared);
        let scales = decay_time_scales(&tail);
        if name == "alpha 3" {
            // a refused fit is a measurement too: the best single exponential's R² (below the
            // acceptance) is what the claim is judged on; text only when none converged
            let best = r2.or(scales.as_ref().and_then(|d| d.r_squared_one));
            ctx.fact(
                "bending_decay_r2_alpha3",
                match (&fit, best) {
                    (_, Some(v)) => Fact::Num(v),
                    (Err(e), None) => Fact::Text(format!("no exponential fit of the decay: {e}")),
                    _ => Fact::Text("no exponential fit of the decay".into()),
                },
            );
            if let Some(d) = &scales {
                ctx.fact(
                    "bending_late_over_early_alpha3",
                    Fact::Num(d.late / d.early),
                );
            }
        }
        let why = match (&fit, &scales) {
            (Err(e), Some(d)) => format!(
                " (refused: {e}; the best single exponential has R² = {}). Two time scales: it falls to 1/e of its peak in {:.1} ms, then decays with τ = {:.0} ms over the last quarter of the record, {:.0}× slower",
                show(d.r_squared_one, 3),
                d.early * ms,
                d.late * ms,
                d.late / d.early
            ),
            _ => String::new(),
        };
        notes.push(format!(
            "{name}: peak {:.3} su at {:.1} ms, exponential decay after the peak R² = {}{why}",
            peak.energy,
            peak.time * ms,
            show(r2, 4)
        ));
    }
    if let (Some(a1), Some(a3)) = (
        curves.iter().find(|c| c.0 == "alpha 1"),
        curves.iter().find(|c| c.0 == "alpha 3"),
    ) {
        let peak = |s: &[hydra::analyze::bending::BendingSample]| {
            s.iter().map(|b| b.energy).fold(0.0, f64::max)
        };
        ctx.fact(
            "bending_peak_alpha3_gt_alpha1",
            Fact::Flag(peak(&a3.1) > peak(&a1.1)),
        );
    }
    let series: Vec<Series> = curves
        .iter()
        .map(|(n, s)| {
            Series::new(
                n.clone(),
                s.iter().map(|b| (b.time * ms, b.energy)).collect(),
            )
        })
        .collect();
    plot::line_chart(
        &ctx.figures_dir().join("fig_a2"),
        &Axes {
            title: "Bending energy U = B L / 2R^2 of the shoulder",
            x: &super::time_label(ctx)?,
            y: &super::energy_label(ctx, "U", false)?,
            log_x: false,
            log_y: false,
        },
        &series,
    )?;
    doc.pictures.push("fig_a2".into());
    doc.text = notes.join("; ");
    Ok(doc)
}

/// The two time scales of a decay after its peak (times in su).
struct DecayScales {
    /// Time from the peak to 1/e of it.
    early: f64,
    /// −1/slope of ln E over the last quarter of the record.
    late: f64,
    /// R² of the best single exponential over the whole decay, with no acceptance test.
    r_squared_one: Option<f64>,
}

/// Why one exponential may not fit a decay: how fast it falls first, and how slowly at the end.
fn decay_time_scales(tail: &[&hydra::analyze::bending::BendingSample]) -> Option<DecayScales> {
    let (first, last) = (tail.first()?, tail.last()?);
    let early = tail
        .iter()
        .find(|b| b.energy <= first.energy / std::f64::consts::E)?
        .time
        - first.time;
    let quarter = &tail[tail.len() * 3 / 4..];
    let (a, b) = (quarter.first()?, last);
    let late = if b.energy > 0.0 && a.energy > b.energy && b.time > a.time {
        (b.time - a.time) / (a.energy / b.energy).ln()
    } else {
        return None;
    };
    let anything = analyze::fit::exponential::Acceptance {
        min_r_squared: f64::NEG_INFINITY,
        max_tau_over_span: f64::INFINITY,
        max_relative_sigma: f64::INFINITY,
    };
    let r_squared_one = analyze::fit::exponential::fit_rise(
        &tail.iter().map(|b| b.time - first.time).collect::<Vec<_>>(),
        &tail.iter().map(|b| b.energy).collect::<Vec<_>>(),
        anything,
    )
    .ok()
    .map(|f| f.r_squared);
    Some(DecayScales {
        early,
        late,
        r_squared_one,
    })
}
