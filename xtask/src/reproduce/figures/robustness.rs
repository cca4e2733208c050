//! Robustness of the α-dependence (the thesis's question: is there something special about
//! α = 3?): the headline ratios P(3)/P(1) (no gravity, ε = 0.8) and F(3)/F(1) (junction force,
//! with gravity), and whether α = 1 and α = 3 stand at the default density, as the ring count,
//! the beads per ring, the shoulder angle of the pose and the drag model change, one at a time
//! from the base spec (plus the variant named in `reproduce.toml`'s `[robustness]`).

use super::dynamics::no_gravity;
use super::{cell, show, write_csv};
use crate::reproduce::context::{Ctx, FigureDoc, alpha};
use crate::reproduce::plot::{self, Axes, Series};
use std::fmt::Write;

/// One changed setting: its dimension, value and overrides.
struct Setting {
    dimension: &'static str,
    value: f64,
    sets: Vec<String>,
}

fn settings(ctx: &Ctx) -> Vec<Setting> {
    let r = &ctx.manifest.robustness;
    let mut out = Vec::new();
    for &rings in &r.rings {
        // the shoulder keeps its share of the rings (14 of 50 in the thesis)
        let shoulder = ((rings as f64) * r.shoulder_share).round().max(2.0) as u32;
        out.push(Setting {
            dimension: "rings",
            value: rings as f64,
            sets: vec![
                format!("tube.rings={rings}"),
                format!("tube.shoulder_rings={shoulder}"),
            ],
        });
    }
    for &b in &r.beads_per_ring {
        out.push(Setting {
            dimension: "beads per ring",
            value: b as f64,
            sets: vec![format!("tube.beads_per_ring={b}")],
        });
    }
    for &a in &r.shoulder_angles_deg {
        out.push(Setting {
            dimension: "shoulder angle [deg]",
            value: a,
            sets: vec![format!("pose.shoulder_angle_deg={a}")],
        });
    }
    for &d in &r.drag_anisotropy {
        out.push(Setting {
            dimension: "drag anisotropy gamma_n/gamma_t",
            value: d,
            sets: vec![format!("environment.drag_anisotropy={d}")],
        });
    }
    out
}

/// What one setting measured.
struct Measured {
    p31: Option<f64>,
    f31: Option<f64>,
    stands1: Option<bool>,
    stands3: Option<bool>,
}

pub fn robustness(ctx: &mut Ctx) -> Result<FigureDoc, String> {
    let mut doc = FigureDoc {
        id: "robustness".into(),
        title: "Robustness of the α-dependence: rings, beads per ring, shoulder angle, drag".into(),
        ..Default::default()
    };
    let variant = ctx.manifest.robustness.sets.clone();
    let mut rows = Vec::new();
    for s in settings(ctx) {
        let mut power = [None; 2];
        let mut force = [None; 2];
        let mut stands = [None; 2];
        for (k, a) in [1.0, 3.0].into_iter().enumerate() {
            let mut free = no_gravity(ctx);
            free.extend(variant.iter().cloned());
            free.extend(s.sets.iter().cloned());
            free.push(alpha(a));
            if let Some(out) = ctx.run(&free, false, &[]) {
                power[k] = out.result.as_ref().and_then(|r| r.energy.power);
            }
            let mut heavy = variant.clone();
            heavy.extend(s.sets.iter().cloned());
            heavy.push(alpha(a));
            if let Some(out) = ctx.run(&heavy, false, &[]) {
                let r = out.result.as_ref();
                force[k] = r.and_then(|r| r.junction.window_mean);
                stands[k] = r.map(|r| r.stands.stands);
            }
        }
        let ratio = |v: [Option<f64>; 2]| v[1].zip(v[0]).map(|(b, a)| b / a);
        rows.push((
            s,
            Measured {
                p31: ratio(power),
                f31: ratio(force),
                stands1: stands[0],
                stands3: stands[1],
            },
        ));
    }
    if ctx.collecting() {
        return Ok(doc);
    }
    let yes = |b: Option<bool>| b.map_or("n/a", |b| if b { "yes" } else { "no" });
    doc.csv.push(write_csv(
        ctx,
        "robustness.csv",
        "dimension,value,p3_over_p1,f3_over_f1,alpha1_stands,alpha3_stands",
        &rows
            .iter()
            .map(|(s, m)| {
                vec![
                    s.dimension.to_string(),
                    s.value.to_string(),
                    cell(m.p31),
                    cell(m.f31),
                    yes(m.stands1).into(),
                    yes(m.stands3).into(),
                ]
            })
            .collect::<Vec<_>>(),
    )?);
    let mut text = format!(
        "One setting changed at a time from the base spec{}; ε = 0.8; P without gravity, the junction force and standing with gravity at the spec's density. The thesis: P(3)/P(1) ≈ 1.45–1.50, F(3)/F(1) ≈ 1.5, α = 1 fails and α = 3 stands at 6 %.\n\n| setting | value | P(3)/P(1) | F(3)/F(1) | α = 1 stands | α = 3 stands |\n|---|---|---|---|---|---|\n",
        if variant.is_empty() {
            String::new()
        } else {
            format!(" plus `{}`", variant.join(" "))
        }
    );
    let mut dims: Vec<&str> = Vec::new();
    for (s, m) in &rows {
        let _ = writeln!(
            text,
            "| {} | {} | {} | {} | {} | {} |",
            s.dimension,
            s.value,
            show(m.p31, 3),
            show(m.f31, 3),
            yes(m.stands1),
            yes(m.stands3)
        );
        if !dims.contains(&s.dimension) {
            dims.push(s.dimension);
        }
    }
    for (k, dim) in dims.iter().enumerate() {
        let of = |f: &dyn Fn(&Measured) -> Option<f64>| -> Vec<(f64, f64)> {
            rows.iter()
                .filter(|(s, _)| s.dimension == *dim)
                .filter_map(|(s, m)| f(m).map(|v| (s.value, v)))
                .collect()
        };
        let name = format!("robustness_{k}");
        plot::line_chart(
            &ctx.figures_dir().join(&name),
            &Axes {
                title: &format!("alpha 3 over alpha 1 against {dim}"),
                x: dim,
                y: "ratio",
                log_x: false,
                log_y: false,
            },
            &[
                Series::new("P(3)/P(1)", of(&|m| m.p31)),
                Series::new("F(3)/F(1)", of(&|m| m.f31)),
                Series::reference_line(
                    "thesis: P(3)/P(1) 1.45-1.5 and F(3)/F(1) 1.5 (figs. 3.3, 3.6)",
                    of(&|_| Some(1.5)),
                ),
            ],
        )?;
        doc.pictures.push(name);
    }
    doc.text = text;
    Ok(doc)
}
