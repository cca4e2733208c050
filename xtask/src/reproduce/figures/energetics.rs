//! Figures 3.4–3.7: energies, velocities, momentum and the junction force of α = 1 and 3 in
//! time, and the junction force across α.

use super::super::context::{Ctx, Fact, FigureDoc, alpha};
use super::super::plot::{self, Axes, Series};
use super::super::runs::{Output, Point};
use super::dynamics::curve;
use super::{cell, energy_label, show, time_label, with_thesis_vline, write_csv};

/// First time (ms) after which curve a stays above curve b, if they cross.
fn crossover(a: &[(f64, f64)], b: &[(f64, f64)]) -> Option<f64> {
    let n = a.len().min(b.len());
    let mut last_below = None;
    for i in 0..n {
        if a[i].1 <= b[i].1 {
            last_below = Some(i);
        }
    }
    match last_below {
        Some(i) if i + 1 < n && i > 0 => Some(a[i + 1].0),
        None if n > 0 => Some(a[0].0),
        _ => None,
    }
}

/// Figs. 3.4, 3.5 A–D and 3.7: α = 1 and 3 with gravity (6 %), in time.
pub fn fig3_4_to_3_7(ctx: &mut Ctx) -> Result<Vec<FigureDoc>, String> {
    let alphas = ctx.manifest.fig3_4.alphas.clone();
    let mut runs = Vec::new();
    for &a in &alphas {
        if let Some(out) = ctx.run(&[alpha(a)], true, &[]) {
            runs.push((a, out.clone()));
        }
    }
    let ids = ["fig3_4", "fig3_5", "fig3_7"];
    let titles = [
        "Fig. 3.4 — total potential and kinetic energy",
        "Fig. 3.5 — region energies, velocities, momentum difference",
        "Fig. 3.7 — E_shoulder vs E_threshold (ε = 0.8)",
    ];
    let mut docs: Vec<FigureDoc> = ids
        .iter()
        .zip(titles)
        .map(|(id, t)| FigureDoc {
            id: id.to_string(),
            title: t.to_string(),
            ..Default::default()
        })
        .collect();
    if ctx.collecting() || runs.is_empty() {
        return Ok(docs);
    }
    let mut rows = Vec::new();
    for (a, o) in &runs {
        for p in &o.series {
            rows.push(vec![
                a.to_string(),
                p.t_ms.to_string(),
                p.pe.to_string(),
                p.ke.to_string(),
                p.pe_shoulder.to_string(),
                p.pe_basal.to_string(),
                p.v_shoulder_x.to_string(),
                p.v_basal_x.to_string(),
                p.dp_x.to_string(),
                p.junction.to_string(),
            ]);
        }
    }
    let csv = write_csv(
        ctx,
        "fig3_4_3_5.csv",
        "alpha,time_ms,potential,kinetic,potential_shoulder,potential_basal,v_shoulder_x,v_basal_x,momentum_difference_x,junction_force",
        &rows,
    )?;
    let dir = ctx.figures_dir();
    let by = |f: &dyn Fn(&Point) -> f64, tag: &str| -> Vec<Series> {
        runs.iter()
            .map(|(a, o)| Series::new(format!("{tag} alpha {a}"), curve(o, |p| f(p), true)))
            .collect()
    };
    let early = |v: Vec<Series>, until: f64| -> Vec<Series> {
        v.into_iter()
            .map(|s| Series {
                points: s.points.into_iter().filter(|p| p.0 <= until).collect(),
                ..s
            })
            .collect()
    };
    let window = 150.0;
    let t_axis = time_label(ctx)?;
    let (pe_axis, ke_axis, e_axis) = (
        energy_label(ctx, "PE", true)?,
        energy_label(ctx, "KE", true)?,
        energy_label(ctx, "energy", true)?,
    );
    plot::line_chart(
        &dir.join("fig3_4a"),
        &Axes {
            title: "A. total potential energy (6 % denser)",
            x: &t_axis,
            y: &pe_axis,
            log_x: false,
            log_y: true,
        },
        &with_thesis_vline(
            early(by(&|p| p.pe, "PE"), window),
            "contraction_end_ms",
            true,
        )?,
    )?;
    plot::line_chart(
        &dir.join("fig3_4b"),
        &Axes {
            title: "B. kinetic energy",
            x: &t_axis,
            y: &ke_axis,
            log_x: false,
            log_y: true,
        },
        &with_thesis_vline(
            early(by(&|p| p.ke, "KE"), window),
            "contraction_end_ms",
            true,
        )?,
    )?;
    docs[0].pictures = vec!["fig3_4a".into(), "fig3_4b".into()];
    docs[0].csv.push(csv.clone());
    let mut both = by(&|p| p.pe_shoulder, "shoulder");
    both.extend(by(&|p| p.pe_basal, "basal"));
    plot::line_chart(
        &dir.join("fig3_5a"),
        &Axes {
            title: "A. shoulder and basal spring energy (early)",
            x: &t_axis,
            y: &e_axis,
            log_x: false,
            log_y: true,
        },
        &with_thesis_vline(early(both.clone(), 60.0), "shoulder_crossover_ms", true)?,
    )?;
    plot::line_chart(
        &dir.join("fig3_5b"),
        &Axes {
            title: "B. shoulder and basal spring energy",
            x: &t_axis,
            y: &e_axis,
            log_x: false,
            log_y: true,
        },
        &with_thesis_vline(both, "basal_minimum_ms", true)?,
    )?;
    let mut vel = by(&|p| p.v_shoulder_x, "shoulder v_x");
    vel.extend(by(&|p| p.v_basal_x, "basal v_x"));
    plot::line_chart(
        &dir.join("fig3_5c"),
        &Axes {
            title: "C. centre-of-mass velocity along x",
            x: &t_axis,
            y: &format!(
                "v_x [su; 1 su = {:.3e} m/s]",
                super::model::m_per_s_per_su(ctx)?
            ),
            log_x: false,
            log_y: false,
        },
        &early(vel, 60.0),
    )?;
    plot::line_chart(
        &dir.join("fig3_5d"),
        &Axes {
            title: "D. momentum difference basal - shoulder (x)",
            x: &t_axis,
            y: "dp_x [su]",
            log_x: false,
            log_y: false,
        },
        &with_thesis_vline(
            early(by(&|p| p.dp_x, "dp_x"), 60.0),
            "momentum_crossover_ms",
            false,
        )?,
    )?;
    docs[1].pictures = vec![
        "fig3_5a".into(),
        "fig3_5b".into(),
        "fig3_5c".into(),
        "fig3_5d".into(),
    ];
    docs[1].csv.push(csv);
    let get = |a: f64| runs.iter().find(|r| r.0 == a).map(|r| &r.1);
    if let (Some(o1), Some(o3)) = (get(1.0), get(3.0)) {
        let s1 = curve(o1, |p| p.pe_shoulder, true);
        let s3 = curve(o3, |p| p.pe_shoulder, true);
        let shoulder0 = (s1[0].1, s3[0].1);
        ctx.fact(
            "shoulder_t0_alpha1_gt_alpha3",
            Fact::Flag(shoulder0.0 > shoulder0.1),
        );
        ctx.fact(
            "shoulder_crossover_ms",
            crossover(&s3, &s1).map_or(
                Fact::Absent(
                    "the α = 3 shoulder never stays above the α = 1 shoulder in these runs".into(),
                ),
                Fact::Num,
            ),
        );
        let d1 = curve(o1, |p| p.dp_x, true);
        let d3 = curve(o3, |p| p.dp_x, true);
        let cross = (1..d1.len().min(d3.len()))
            .find(|&i| {
                (d3[i].1 - d1[i].1).signum() != (d3[i - 1].1 - d1[i - 1].1).signum()
                    && d1[i].0 > 1.0
            })
            .map(|i| d1[i].0);
        ctx.fact(
            "momentum_crossover_ms",
            cross.map_or(
                Fact::Absent(
                    "the momentum differences of α = 1 and 3 do not cross after 1 ms".into(),
                ),
                Fact::Num,
            ),
        );
        let tc = |o: &Output| o.result.as_ref().and_then(|r| r.contraction.t_c_ms);
        ctx.fact(
            "contraction_end_ms_alpha3",
            tc(o3).map_or(
                Fact::Text("no end of contraction found in the α = 3 run".into()),
                Fact::Num,
            ),
        );
        docs[0].text = format!(
            "With gravity (6 % denser than water). Contraction ends at t_c = {} ms (α = 1) and {} ms (α = 3). Potential energy left at t_c: {} su (α = 1) and {} su (α = 3).",
            show(tc(o1), 2),
            show(tc(o3), 2),
            show(
                o1.result
                    .as_ref()
                    .and_then(|r| r.energy.threshold.map(|_| s1
                        .iter()
                        .find(|p| Some(p.0) >= tc(o1))
                        .map_or(f64::NAN, |p| p.1))),
                3
            ),
            show(
                o3.result
                    .as_ref()
                    .and_then(|r| r.energy.threshold.map(|_| s3
                        .iter()
                        .find(|p| Some(p.0) >= tc(o3))
                        .map_or(f64::NAN, |p| p.1))),
                3
            )
        );
        // the mechanism: the crossover belongs to the contraction, so it moves with t_c
        let in_tc = match (ctx.num("momentum_crossover_ms"), tc(o3)) {
            (Some(c), Some(t)) if t > 0.0 => Some(c / t),
            _ => None,
        };
        if let Some(r) = in_tc {
            ctx.fact("momentum_crossover_over_tc", Fact::Num(r));
        }
        docs[1].text = format!(
            "Shoulder spring energy at t = 0: {:.3} su (α = 1) vs {:.3} su (α = 3). The α = 3 shoulder holds more energy than the α = 1 shoulder from t = {} ms on. Momentum-difference curves of α = 1 and 3 cross at t = {} ms.\n\n*Mechanism:* in units of the α = 3 contraction time the crossover falls at **{}** t_c (the thesis: about 40 ms of about 100 ms, 0.4 t_c): it happens during the contraction and moves with it, so it misses the thesis's time by the factor t_c does, which the inertia and dissipation set (`docs/model.md` §6 and §10).",
            shoulder0.0,
            shoulder0.1,
            show(ctx.num("shoulder_crossover_ms"), 2),
            show(ctx.num("momentum_crossover_ms"), 2),
            show(in_tc, 2)
        );
    }
    // Fig. 3.7: E_shoulder(t) after t_c with E_threshold as dashed lines.
    let mut series = Vec::new();
    let mut notes = Vec::new();
    let mut balance = Vec::new();
    for (a, o) in &runs {
        let Some(r) = o.result.as_ref() else { continue };
        if r.energy.threshold.is_none() {
            ctx.fact(
                &format!("shoulder_above_threshold_alpha{a}"),
                Fact::Text(format!(
                    "no E_threshold for α = {a}: the motion did not finish in the run (the threshold integrates the drag up to its end, t_f)"
                )),
            );
        }
        let tc = r.contraction.t_c_ms.unwrap_or(0.0);
        series.push(Series::new(
            format!("E_shoulder alpha {a}"),
            curve(o, |p| p.pe_shoulder, true)
                .into_iter()
                .filter(|p| p.0 >= tc)
                .collect(),
        ));
        if let Some(t) = r.energy.threshold {
            let end = o.series.last().map_or(tc, |p| p.t_ms);
            series.push(
                Series::new(
                    format!("E_threshold alpha {a}"),
                    vec![(tc, t.threshold), (end, t.threshold)],
                )
                .dashed(),
            );
            ctx.fact(
                &format!("shoulder_above_threshold_alpha{a}"),
                Fact::Flag(t.shoulder_energy_at_contraction_end > t.threshold),
            );
            let j = super::model::j_per_su(ctx)?;
            notes.push(format!("α = {a}: E_shoulder(t_c) = {:.3} su ({:.3e} J), E_threshold = {:.3} su ({:.3e} J; drag {:.3} + gravity {:.3} su), dashed", t.shoulder_energy_at_contraction_end, t.shoulder_energy_at_contraction_end * j, t.threshold, t.threshold * j, t.drag_work, t.gravity_potential));
            let stored = curve(o, |p| p.pe_shoulder, true)
                .first()
                .map_or(f64::NAN, |p| p.1);
            balance.push((*a, t, stored));
        }
    }
    // the mechanism: what the α = 3 shoulder keeps at t_c against what the rise costs, and how
    // each grows from α = 1 to 3 (the thesis needs the ratio above 1 at α = 3, below at α = 1)
    let at = |a: f64| balance.iter().find(|b| b.0 == a);
    if let (Some((_, t1, _)), Some((_, t3, stored3))) = (at(1.0), at(3.0)) {
        let ratio3 = t3.shoulder_energy_at_contraction_end / t3.threshold;
        ctx.fact("shoulder_over_threshold_alpha3", Fact::Num(ratio3));
        notes.push(format!(
            "\n\n*Mechanism:* at α = 3 the shoulder keeps E_shoulder(t_c)/E_threshold = **{ratio3:.3}** of what the rise costs (the thesis needs more than 1). It keeps {:.1} % of the {:.3} su it stored at t = 0 (above the threshold it would need {:.1} %); the threshold is {:.1} % drag work, which grows {:.2}× from α = 1 to 3 while the shoulder energy left at t_c grows {:.2}×: the stiffer shoulder makes the rise costlier by more than it saves (`docs/model.md` §10).",
            100.0 * t3.shoulder_energy_at_contraction_end / stored3,
            stored3,
            100.0 * t3.threshold / stored3,
            100.0 * t3.drag_work / t3.threshold,
            t3.drag_work / t1.drag_work,
            t3.shoulder_energy_at_contraction_end / t1.shoulder_energy_at_contraction_end,
        ));
    }
    if notes.is_empty() {
        notes.push("No E_threshold: the runs did not reach the end of the motion the threshold integrates to, so there is no dashed level to compare with.".into());
    }
    plot::line_chart(
        &dir.join("fig3_7"),
        &Axes {
            title: if series.iter().any(|s| s.name.starts_with("E_threshold")) {
                "E_shoulder after t_c vs E_threshold (strain 0.8)"
            } else {
                "E_shoulder after t_c (strain 0.8); no E_threshold: motion unfinished"
            },
            x: &t_axis,
            y: &e_axis,
            log_x: false,
            log_y: true,
        },
        &series,
    )?;
    docs[2].pictures.push("fig3_7".into());
    docs[2].text = notes.join("; ").replace("; \n\n", "\n\n");
    Ok(docs)
}

/// Fig. 3.6: junction force averaged around t_c vs α; inset: instantaneous force for α 1 and 3.
pub fn fig3_6(ctx: &mut Ctx) -> Result<FigureDoc, String> {
    let mut doc = FigureDoc {
        id: "fig3_6".into(),
        title: "Fig. 3.6 — force at the shoulder/body junction".into(),
        ..Default::default()
    };
    let alphas = ctx.manifest.alphas.clone();
    let mut pts = Vec::new();
    for &a in &alphas {
        if let Some(out) = ctx.run(&[alpha(a)], false, &[]) {
            pts.push((a, out.result.as_ref().and_then(|r| r.junction.window_mean)));
        }
    }
    let inset: Vec<(f64, Output)> = ctx
        .manifest
        .fig3_4
        .alphas
        .clone()
        .into_iter()
        .filter_map(|a| ctx.run(&[alpha(a)], true, &[]).cloned().map(|o| (a, o)))
        .collect();
    if ctx.collecting() {
        return Ok(doc);
    }
    doc.csv.push(write_csv(
        ctx,
        "fig3_6.csv",
        "alpha,junction_force_window_mean",
        &pts.iter()
            .map(|p| vec![p.0.to_string(), cell(p.1)])
            .collect::<Vec<_>>(),
    )?);
    let good: Vec<(f64, f64)> = pts.iter().filter_map(|p| p.1.map(|f| (p.0, f))).collect();
    let dir = ctx.figures_dir();
    let newton = super::model::n_per_su(ctx)?;
    let f_axis = format!("|F| [su; 1 su = {newton:.3e} N]");
    let mut main = vec![Series::new("window mean (this run)", good.clone())];
    // the thesis prints a ratio: drawn at α = 3 as 1.5 times this run's F(1)
    if let Some(f1) = good.iter().find(|p| p.0 == 1.0).map(|p| p.1) {
        let gain = crate::reproduce::reference::thesis("junction_gain_3_over_1")?;
        main.push(Series::reference(
            format!(
                "thesis: F(3) = {} F(1), drawn on this run's F(1) ({})",
                gain.mid(),
                gain.cite
                    .split(" (")
                    .next()
                    .unwrap_or("")
                    .trim_end_matches(" caption")
            ),
            vec![(3.0, gain.mid() * f1)],
        ));
    }
    let main = with_thesis_vline(main, "junction_peak_alpha", false)?;
    plot::line_chart(
        &dir.join("fig3_6"),
        &Axes {
            title: "Junction force averaged over t_c +- 50 ms",
            x: "alpha",
            y: &f_axis,
            log_x: false,
            log_y: false,
        },
        &main,
    )?;
    let series: Vec<Series> = inset
        .iter()
        .map(|(a, o)| {
            Series::new(
                format!("alpha {a}"),
                curve(o, |p| p.junction, true)
                    .into_iter()
                    .filter(|p| p.0 <= 100.0)
                    .collect(),
            )
        })
        .collect();
    plot::line_chart(
        &dir.join("fig3_6_inset"),
        &Axes {
            title: "Inset: instantaneous junction force",
            x: &time_label(ctx)?,
            y: &format!("{f_axis} (log)"),
            log_x: false,
            log_y: true,
        },
        &series,
    )?;
    doc.pictures = vec!["fig3_6".into(), "fig3_6_inset".into()];
    let at = |a: f64| good.iter().find(|p| p.0 == a).map(|p| p.1);
    let ratio = at(3.0).zip(at(1.0)).map(|(f3, f1)| f3 / f1);
    let peak = good
        .iter()
        .copied()
        .fold(None::<(f64, f64)>, |acc, p| match acc {
            Some(b) if b.1 >= p.1 => Some(b),
            _ => Some(p),
        });
    ctx.curves.insert("junction".into(), good.clone());
    if let Some(r) = ratio {
        ctx.fact("junction_f3_over_f1", Fact::Num(r));
    }
    if let Some(p) = peak {
        ctx.fact("junction_peak_alpha", Fact::Num(p.0));
    }
    // the mechanism: the junction tension of the released pose, from the built networks
    let t0 = |a: f64| ctx.network(&[alpha(a)]).ok().map(|n| junction_tension(&n));
    let t0_ratio = t0(3.0).zip(t0(1.0)).map(|(t3, t1)| t3 / t1);
    // the uniform-strain prediction (L_b + L_s)/(L_b + 3 L_s), in ring gaps of the network
    let uniform = ctx.network(&[alpha(1.0)]).ok().map(|n| {
        let ls = f64::from(n.shoulder_rings - 1);
        let lb = f64::from(n.rings - n.shoulder_rings);
        (lb + ls) / (lb + 3.0 * ls)
    });
    if let Some(r) = t0_ratio {
        ctx.fact("junction_t0_f3_over_f1", Fact::Num(r));
    }
    doc.text = format!(
        "With gravity (6 %), ε = 0.8. F(3)/F(1) = **{}**; the largest averaged force is at α = **{}**.\n\n*Mechanism:* at t = 0 the junction springs of the built pose carry T₀(3)/T₀(1) = **{}**. Equal stored energy at equal total elongation fixes the series compliance L_b/EA_b + L_s/EA_s, hence the tension εL/(L_b/EA_b + L_s/EA_s): with springs in series it is the same for every α (ratio 1), with uniform strain it falls as 1/(L_b + αL_s) (ratio (L_b + L_s)/(L_b + 3L_s) = {} for this tube). No strain split makes the force the thesis finds 50 % larger start larger (`docs/model.md` §10).",
        show(ratio, 3),
        show(peak.map(|p| p.0), 0),
        show(t0_ratio, 3),
        show(uniform, 3)
    );
    Ok(doc)
}

/// Total axial tension of the junction springs at the network's initial pose \[su\]: Σ k (d − l₀)
/// over the springs that cross from the shoulder to the body.
fn junction_tension(net: &hydra::network::Network) -> f64 {
    net.springs
        .iter()
        .filter(|s| s.junction)
        .map(|s| {
            let (p, q) = (net.positions[s.i as usize], net.positions[s.j as usize]);
            let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
            s.stiffness * (d - s.rest_length)
        })
        .sum()
}
