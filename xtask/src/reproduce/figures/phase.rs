//! Phase diagrams Δρ × α (figs. 3.8, 3.9 A/B) and the Y extremes of section 3.7.

use super::super::context::{Ctx, Fact, FigureDoc, alpha, density, reading, young};
use super::super::plot::{self, Phase, PhasePoint};
use super::write_csv;
use std::collections::BTreeMap;

type Grid = Vec<Vec<Option<bool>>>;

/// Where the thesis's fig. 3.8 is transcribed (`data/reference/README.md` cites it).
pub const REFERENCE: &str = "data/reference/phase_diagram_fig3_8.csv";

/// The thesis's fig. 3.8 as (Δρ %, α) → stands. It ships with the repository, so a missing or
/// malformed file is an error that names the file and the line, not a silently absent
/// comparison.
fn reference() -> Result<BTreeMap<(i64, i64), bool>, String> {
    let path = crate::root().join(REFERENCE);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{REFERENCE}: {e}"))?;
    let mut out = BTreeMap::new();
    for (n, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.starts_with("density") || line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let parsed = match f[..] {
            [d, a, s @ ("0" | "1")] => d.parse().ok().zip(a.parse().ok()).map(|k| (k, s == "1")),
            _ => None,
        };
        let (key, stands) = parsed.ok_or_else(|| {
            format!(
                "{REFERENCE}:{}: {line:?}: expected density_difference_percent,alpha,stands with integers and stands 0 or 1",
                n + 1
            )
        })?;
        out.insert(key, stands);
    }
    Ok(out)
}

/// A grid as the cells the plot draws.
fn points(alphas: &[f64], densities: &[f64], g: &Grid) -> Vec<PhasePoint> {
    let mut out = Vec::new();
    for (r, &density) in densities.iter().enumerate() {
        for (c, &alpha) in alphas.iter().enumerate() {
            if let Some(stands) = g[r][c] {
                out.push(PhasePoint {
                    alpha,
                    density,
                    stands,
                });
            }
        }
    }
    out
}

/// Runs a Δρ × α grid with extra overrides; returns the grid of "stands" (None: run failed).
fn grid(ctx: &mut Ctx, alphas: &[f64], densities: &[f64], extra: &[String]) -> Grid {
    let mut g = vec![vec![None; alphas.len()]; densities.len()];
    for (r, &d) in densities.iter().enumerate() {
        for (c, &a) in alphas.iter().enumerate() {
            let mut sets = extra.to_vec();
            sets.extend([alpha(a), density(d)]);
            if let Some(out) = ctx.run(&sets, false, &[]) {
                g[r][c] = out
                    .result
                    .as_ref()
                    .filter(|_| out.error.is_none())
                    .map(|res| res.stands.stands);
            }
        }
    }
    g
}

fn write_grid(
    ctx: &Ctx,
    name: &str,
    alphas: &[f64],
    densities: &[f64],
    g: &Grid,
) -> Result<String, String> {
    let mut rows = Vec::new();
    for (r, &d) in densities.iter().enumerate() {
        for (c, &a) in alphas.iter().enumerate() {
            let v = match g[r][c] {
                Some(true) => "1",
                Some(false) => "0",
                None => "",
            };
            rows.push(vec![format!("{d}"), format!("{a}"), v.to_string()]);
        }
    }
    write_csv(ctx, name, "density_difference_percent,alpha,stands", &rows)
}

fn count(g: &Grid) -> (usize, usize) {
    let cells: Vec<bool> = g.iter().flatten().flatten().copied().collect();
    (cells.iter().filter(|s| **s).count(), cells.len())
}

/// All phase diagrams.
pub fn all(ctx: &mut Ctx) -> Result<Vec<FigureDoc>, String> {
    let alphas = ctx.manifest.alphas.clone();
    let densities = ctx.manifest.densities_percent.clone();
    let readings = ctx.manifest.gravity_readings.clone();
    let mut docs = Vec::new();
    let reference_map = reference()?;
    let reference_on = |alphas: &[f64], densities: &[f64]| -> Grid {
        densities
            .iter()
            .map(|&d| {
                alphas
                    .iter()
                    .map(|&a| reference_map.get(&(d as i64, a as i64)).copied())
                    .collect()
            })
            .collect()
    };
    let thesis_cells: Vec<PhasePoint> = reference_map
        .iter()
        .map(|(&(d, a), &stands)| PhasePoint {
            alpha: a as f64,
            density: d as f64,
            stands,
        })
        .collect();
    for (i, rd) in readings.iter().enumerate() {
        if ctx.skip(&["fig3_8"]) {
            break;
        }
        // the first reading on the thesis's grid, the others (for comparison) on their own
        let (alphas, densities) = if i == 0 {
            (alphas.clone(), densities.clone())
        } else {
            let o = &ctx.manifest.other_readings;
            (o.alphas.clone(), o.densities_percent.clone())
        };
        let reference_grid = reference_on(&alphas, &densities);
        let g = grid(ctx, &alphas, &densities, &[reading(rd)]);
        let id = if i == 0 {
            "fig3_8".to_string()
        } else {
            format!("fig3_8_{rd}")
        };
        ctx.mark(&id);
        let mut doc = FigureDoc {
            id: id.clone(),
            title: format!("Fig. 3.8 — phase diagram, ε = 0.8, measured Y, gravity reading `{rd}`"),
            ..Default::default()
        };
        if ctx.collecting() {
            docs.push(doc);
            continue;
        }
        let csv_name = if i == 0 {
            "phase_diagram_fig3_8.csv".to_string()
        } else {
            format!("phase_diagram_fig3_8_{rd}.csv")
        };
        doc.csv
            .push(write_grid(ctx, &csv_name, &alphas, &densities, &g)?);
        plot::phase(
            &ctx.figures_dir().join(&id),
            &Phase {
                title: &format!("Stands inverted or not, gravity reading {rd}"),
                ours: &points(&alphas, &densities, &g),
                reference: Some((&thesis_cells, "thesis boundary (fig. 3.8)")),
            },
        )?;
        doc.pictures.push(id.clone());
        let (stand, total) = count(&g);
        let mut text =
            format!("Gravity reading `{rd}`: the Hydra stands in {stand} of {total} cells.");
        let reference = &reference_grid;
        let (mut agree, mut compared) = (0, 0);
        for (r, row) in g.iter().enumerate() {
            for (c, cell) in row.iter().enumerate() {
                if let (Some(ours), Some(theirs)) = (cell, reference[r][c]) {
                    compared += 1;
                    agree += usize::from(*ours == theirs);
                }
            }
        }
        let pct = 100.0 * agree as f64 / compared.max(1) as f64;
        ctx.fact(&format!("phase_agreement_{rd}"), Fact::Num(pct));
        ctx.fact(
            &format!("phase_agreement_cells_{rd}"),
            Fact::Text(format!("{agree}/{compared}")),
        );
        text.push_str(&format!(" Agreement with the thesis (`{REFERENCE}`) cell by cell: **{agree} of {compared} ({pct:.1} %)**; the black line is the thesis's boundary, drawn from its whole grid, on a log α axis."));
        // the headline cells of the thesis
        let cell_at = |a: f64, d: f64| {
            alphas
                .iter()
                .position(|x| *x == a)
                .zip(densities.iter().position(|x| *x == d))
                .and_then(|(c, r)| g[r][c])
        };
        if i == 0 {
            if let Some(v) = cell_at(1.0, 6.0) {
                ctx.fact("alpha1_stands_at_6", Fact::Flag(v));
            }
            let others: Vec<bool> = alphas
                .iter()
                .filter(|a| **a > 1.0)
                .filter_map(|&a| cell_at(a, 6.0))
                .collect();
            if !others.is_empty() {
                ctx.fact(
                    "alpha_gt1_all_stand_at_6",
                    Fact::Flag(others.iter().all(|s| *s)),
                );
            }
        }
        doc.text = text;
        docs.push(doc);
    }
    let first = readings
        .first()
        .cloned()
        .unwrap_or_else(|| "one_over_n".into());
    for (id, title, extra) in [
        (
            "fig3_9a",
            "Fig. 3.9 A — Y halved",
            ctx.manifest.fig3_9a.clone(),
        ),
        (
            "fig3_9b",
            "Fig. 3.9 B — strain 0.2",
            ctx.manifest.fig3_9b.clone(),
        ),
    ] {
        if ctx.skip(&[id]) {
            continue;
        }
        let densities = extra.densities_percent.unwrap_or_else(|| densities.clone());
        let (extra, alphas) = (extra.sets, extra.alphas);
        let mut sets = extra.clone();
        sets.push(reading(&first));
        let g = grid(ctx, &alphas, &densities, &sets);
        ctx.mark(id);
        let mut doc = FigureDoc {
            id: id.into(),
            title: title.into(),
            ..Default::default()
        };
        if !ctx.collecting() {
            doc.csv.push(write_grid(
                ctx,
                &format!("phase_diagram_{id}.csv"),
                &alphas,
                &densities,
                &g,
            )?);
            plot::phase(
                &ctx.figures_dir().join(id),
                &Phase {
                    title,
                    ours: &points(&alphas, &densities, &g),
                    reference: None,
                },
            )?;
            doc.pictures.push(id.into());
            let (stand, total) = count(&g);
            doc.text = format!(
                "Overrides {}, reading `{first}`: stands in {stand} of {total} cells.",
                super::sets_md(&extra)
            );
            if id == "fig3_9a" {
                let col: Vec<bool> = g.iter().filter_map(|row| row[0]).collect();
                ctx.fact(
                    "halved_alpha1_never_stands",
                    Fact::Flag(!col.is_empty() && col.iter().all(|s| !*s)),
                );
            }
        }
        docs.push(doc);
    }
    let ex = ctx.manifest.extremes.clone();
    for (id, title, pa, more) in [
        (
            "extreme_low_y",
            "Section 3.7 — Y < 10 Pa",
            ex.low_young_body_pa,
            Vec::new(),
        ),
        (
            "extreme_high_y",
            "Section 3.7 — Y > 10 kPa",
            ex.high_young_body_pa,
            ex.high_sets.clone(),
        ),
    ] {
        if ctx.skip(&[id, "extreme"]) {
            continue;
        }
        let mut sets = vec![young(pa), reading(&first)];
        sets.extend(more);
        let g = grid(ctx, &ex.alphas, &ex.densities_percent, &sets);
        ctx.mark(id);
        let mut doc = FigureDoc {
            id: id.into(),
            title: format!("{title} (body Y = {pa} Pa)"),
            ..Default::default()
        };
        if !ctx.collecting() {
            doc.csv.push(write_grid(
                ctx,
                &format!("phase_diagram_{id}.csv"),
                &ex.alphas,
                &ex.densities_percent,
                &g,
            )?);
            plot::phase(
                &ctx.figures_dir().join(id),
                &Phase {
                    title: &doc.title.clone(),
                    ours: &points(&ex.alphas, &ex.densities_percent, &g),
                    reference: None,
                },
            )?;
            doc.pictures.push(id.into());
            let (stand, total) = count(&g);
            ctx.fact(
                &format!("{id}_stands_fraction"),
                Fact::Num(stand as f64 / total.max(1) as f64),
            );
            doc.text = format!("Stands in {stand} of {total} cells.");
        }
        docs.push(doc);
    }
    Ok(docs)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_shipped_fig3_8_has_the_thesis_grid() {
        let grid = super::reference().expect("data/reference/phase_diagram_fig3_8.csv");
        // 16 densities × 11 alphas, printed in fig. 3.8
        assert_eq!(grid.len(), 16 * 11);
        // the thesis's headline cells: α = 1 fails at 6 %, α = 3 stands there
        assert_eq!(grid.get(&(6, 1)), Some(&false));
        assert_eq!(grid.get(&(6, 3)), Some(&true));
        assert_eq!(grid.get(&(16, 30)), Some(&false));
    }
}
