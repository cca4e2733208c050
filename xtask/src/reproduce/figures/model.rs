//! Figures of chapter 2: k_eff (2.3), snapshots (2.5), τ collapse (2.6).

use super::super::context::{Ctx, Fact, FigureDoc, young};
use super::super::plot::{self, Axes, Series};
use super::{cell, show, write_csv};

/// Fig. 2.3 A/B: k_eff/k_ind vs strain, k_eff vs k_ind — stretch experiments on the built network.
pub fn fig2_3(ctx: &mut Ctx) -> Result<FigureDoc, String> {
    let mut doc = FigureDoc {
        id: "fig2_3".into(),
        title: "Fig. 2.3 — effective stiffness of the network".into(),
        ..Default::default()
    };
    if ctx.collecting() {
        return Ok(doc);
    }
    let sets = vec![
        "elasticity.alpha=1".to_string(),
        "environment.gravity=false".to_string(),
    ];
    let spec = hydra::spec::HydraSpec::load(&ctx.base, &sets).map_err(|e| e.to_string())?;
    let net = hydra::build::build(&spec).map_err(|e| e.to_string())?;
    let units = spec.units.derive().map_err(|e| e.to_string())?;
    let geometry = hydra::build::topology::Geometry::from_spec(&spec, &units);
    let straight = hydra::build::pose::straight_tube(&geometry, 5.0);
    let measure = |strain: f64, scale: f64| {
        let springs: Vec<_> = net
            .springs
            .iter()
            .map(|s| hydra::network::Spring {
                stiffness: s.stiffness * scale,
                ..*s
            })
            .collect();
        hydra::run::stretch::effective_stiffness(&net, &springs, &straight, strain, 1e-9, 400_000)
    };
    let k0 = net.report.k0;
    let strains = ctx.manifest.fig2_3.strains.clone();
    let a: Vec<(f64, f64)> = strains
        .iter()
        .map(|&e| (e, measure(e, 1.0).k_eff / k0))
        .collect();
    let scales = ctx.manifest.fig2_3.k_scales.clone();
    let e_b = ctx.manifest.fig2_3.k_scale_strain;
    let b: Vec<(f64, f64)> = scales
        .iter()
        .map(|&c| (c * k0, measure(e_b, c).k_eff))
        .collect();
    let dir = ctx.figures_dir();
    doc.csv.push(write_csv(
        ctx,
        "fig2_3a.csv",
        "strain,k_eff_over_k_ind",
        &a.iter()
            .map(|p| vec![p.0.to_string(), p.1.to_string()])
            .collect::<Vec<_>>(),
    )?);
    doc.csv.push(write_csv(
        ctx,
        "fig2_3b.csv",
        "k_ind,k_eff",
        &b.iter()
            .map(|p| vec![p.0.to_string(), p.1.to_string()])
            .collect::<Vec<_>>(),
    )?);
    plot::line_chart(
        &dir.join("fig2_3a"),
        &Axes {
            title: "k_eff / k_ind vs strain (relaxed stretch)",
            x: "strain",
            y: "k_eff / k_ind",
            log_x: false,
            log_y: false,
        },
        &thesis_keff_band(&a)?,
    )?;
    plot::line_chart(
        &dir.join("fig2_3b"),
        &Axes {
            title: &format!("k_eff vs k_ind at strain {e_b}"),
            x: "k_ind [su]",
            y: "k_eff [su]",
            log_x: false,
            log_y: false,
        },
        &[Series::new("network", b.clone())],
    )?;
    doc.pictures = vec!["fig2_3a".into(), "fig2_3b".into()];
    let (lo, hi) = a.iter().fold((f64::INFINITY, 0.0_f64), |(l, h), p| {
        (l.min(p.1), h.max(p.1))
    });
    let variation = hi / lo - 1.0;
    let slope = b.last().map(|p| p.1 / p.0).unwrap_or(f64::NAN);
    let nonlinearity = b
        .iter()
        .map(|p| (p.1 / p.0 / slope - 1.0).abs())
        .fold(0.0, f64::max);
    ctx.fact("keff_variation", Fact::Num(variation));
    ctx.fact("keff_nonlinearity_in_kind", Fact::Num(nonlinearity));
    doc.text = format!(
        "Each point relaxes the straight α = 1 tube with both end rings clamped at the given strain (overdamped, until the largest force is below 10⁻⁹ su) and reports k_eff = 2E/(εL)². k_eff/k_ind ranges from {} to {} over strains {}–{}: a change of **{:.1} %** (the thesis: about 20 % up to ε = 1). At fixed strain k_eff is proportional to k_ind to within {:.1e} (the thesis: linear).",
        show(Some(lo), 4),
        show(Some(hi), 4),
        strains.first().copied().unwrap_or(0.0),
        strains.last().copied().unwrap_or(0.0),
        100.0 * variation,
        nonlinearity
    );
    Ok(doc)
}

/// Ring centres projected on x–z.
fn side_view(x: &[[f64; 3]], rings: u32, per_ring: u32) -> Vec<(f64, f64)> {
    (0..rings as usize)
        .map(|r| {
            let beads = &x[r * per_ring as usize..(r + 1) * per_ring as usize];
            let n = beads.len() as f64;
            (
                beads.iter().map(|b| b[0]).sum::<f64>() / n,
                beads.iter().map(|b| b[2]).sum::<f64>() / n,
            )
        })
        .collect()
}

/// Fig. 2.5: side-view snapshots of the default run through contraction and rise.
pub fn fig2_5(ctx: &mut Ctx) -> Result<FigureDoc, String> {
    let mut doc = FigureDoc {
        id: "fig2_5".into(),
        title: "Fig. 2.5 — snapshots of the simulated Hydra".into(),
        ..Default::default()
    };
    let times = ctx.manifest.fig2_5.times.clone();
    let ms = ms_per_su(ctx)?;
    let Some(out) = ctx.run(&[], true, &times).cloned() else {
        return Ok(doc);
    };
    let series: Vec<Series> = out
        .snapshots
        .iter()
        .map(|(t, x)| {
            Series::new(
                format!("t = {:.0} ms", t * ms),
                side_view(x, out.rings, out.beads_per_ring),
            )
        })
        .collect();
    let rows: Vec<Vec<String>> = out
        .snapshots
        .iter()
        .flat_map(|(t, x)| {
            side_view(x, out.rings, out.beads_per_ring)
                .into_iter()
                .enumerate()
                .map(move |(r, p)| {
                    vec![
                        t.to_string(),
                        r.to_string(),
                        p.0.to_string(),
                        p.1.to_string(),
                    ]
                })
        })
        .collect();
    doc.csv
        .push(write_csv(ctx, "fig2_5.csv", "time_su,ring,x,z", &rows)?);
    plot::line_chart(
        &ctx.figures_dir().join("fig2_5"),
        &Axes {
            title: "Side view (ring centres) of the default run",
            x: "x [su]",
            y: "z [su]",
            log_x: false,
            log_y: false,
        },
        &series,
    )?;
    doc.pictures.push("fig2_5".into());
    doc.text = format!(
        "The default spec (α = 3, ε = 0.8, 6 % denser than water); ring centres at {} recorded states, drawn from the trajectory. The first frames show the contraction along the floor, the later ones the rise about the clamped head.",
        out.snapshots.len()
    );
    Ok(doc)
}

/// The time unit in ms, from the base spec.
pub fn ms_per_su(ctx: &Ctx) -> Result<f64, String> {
    let spec = hydra::spec::HydraSpec::load(&ctx.base, &[]).map_err(|e| e.to_string())?;
    Ok(spec.units.derive().map_err(|e| e.to_string())?.time_s * 1e3)
}

/// Fig. 2.6: τ collapse — drag × c with Young's modulus × c.
pub fn fig2_6(ctx: &mut Ctx) -> Result<FigureDoc, String> {
    let mut doc = FigureDoc {
        id: "fig2_6".into(),
        title: "Fig. 2.6 — the τ = ΓL²/E collapse".into(),
        ..Default::default()
    };
    let scales = ctx.manifest.fig2_6.scales.clone();
    let base_sets = ctx.manifest.fig2_6.sets.clone();
    let mut curves = Vec::new();
    for &c in &scales {
        let mut sets = base_sets.clone();
        sets.push(format!("environment.drag_scale={c}"));
        sets.push(young(500.0 * c));
        if let Some(out) = ctx.run(&sets, true, &[]) {
            curves.push((c, out.series.iter().map(|p| (p.t, p.h)).collect::<Vec<_>>()));
        }
    }
    if ctx.collecting() || curves.is_empty() {
        return Ok(doc);
    }
    let reference = curves
        .iter()
        .find(|(c, _)| (*c - 1.0).abs() < 1e-12)
        .map(|(_, v)| v.clone())
        .unwrap_or_else(|| curves[0].1.clone());
    let interp = |t: f64| {
        let k = reference
            .partition_point(|p| p.0 < t)
            .clamp(1, reference.len() - 1);
        let ((t0, h0), (t1, h1)) = (reference[k - 1], reference[k]);
        if t1 > t0 {
            h0 + (h1 - h0) * (t - t0) / (t1 - t0)
        } else {
            h0
        }
    };
    let span = reference
        .iter()
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max)
        - reference.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let end = reference.last().map_or(0.0, |p| p.0);
    let worst = curves
        .iter()
        .flat_map(|(_, v)| {
            v.iter()
                .filter(|p| p.0 <= end)
                .map(|p| (p.1 - interp(p.0)).abs())
        })
        .fold(0.0, f64::max);
    ctx.fact("tau_collapse_deviation", Fact::Num(worst / span));
    let rows: Vec<Vec<String>> = curves
        .iter()
        .flat_map(|(c, v)| {
            v.iter()
                .map(move |p| vec![c.to_string(), p.0.to_string(), p.1.to_string()])
        })
        .collect();
    doc.csv.push(write_csv(
        ctx,
        "fig2_6.csv",
        "scale,time_su,tip_height",
        &rows,
    )?);
    let series: Vec<Series> = curves
        .iter()
        .map(|(c, v)| Series::new(format!("Γ×{c}, E×{c}"), v.clone()))
        .collect();
    plot::line_chart(
        &ctx.figures_dir().join("fig2_6"),
        &Axes {
            title: "Basal-tip height, same Γ/E",
            x: "t [su]",
            y: "H [su]",
            log_x: false,
            log_y: false,
        },
        &series,
    )?;
    doc.pictures.push("fig2_6".into());
    doc.text = format!(
        "Three runs with drag and Young's modulus both scaled by c ∈ {{{}}} (strain 0.2, no gravity, inertial bead mass 0.001 su). Largest deviation from the c = 1 curve: **{} of the height span** {}.",
        super::list(&scales),
        show(Some(worst / span), 4),
        cell(Some(span))
    );
    Ok(doc)
}

/// The measured k_eff/k_ind curve with the thesis's "varies about 20 %" as a dotted band:
/// from the curve's smallest value to 1.2 times it, over the strains run.
fn thesis_keff_band(curve: &[(f64, f64)]) -> Result<Vec<Series>, String> {
    let v = super::super::reference::thesis("keff_variation")?;
    let mut series = vec![Series::new("network", curve.to_vec())];
    let lo = curve.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let (e0, e1) = curve
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    if lo.is_finite() && e0.is_finite() {
        let top = lo * (1.0 + v.mid());
        series.push(Series::reference_line(
            format!(
                "thesis: k_eff varies by about {:.0} % ({}), drawn from the curve's minimum",
                100.0 * v.mid(),
                v.cite
                    .split(" (")
                    .next()
                    .unwrap_or("")
                    .trim_end_matches(" caption")
            ),
            vec![(e0, lo), (e1, lo), (e1, top), (e0, top), (e0, lo)],
        ));
    }
    Ok(series)
}

/// Joules per simulation energy unit (Table 2.2, derived by the units crate).
pub fn j_per_su(ctx: &Ctx) -> Result<f64, String> {
    let spec = hydra::spec::HydraSpec::load(&ctx.base, &[]).map_err(|e| e.to_string())?;
    Ok(spec.units.derive().map_err(|e| e.to_string())?.energy_j)
}

/// Newtons per simulation force unit: energy unit over length unit (Table 2.2).
pub fn n_per_su(ctx: &Ctx) -> Result<f64, String> {
    let spec = hydra::spec::HydraSpec::load(&ctx.base, &[]).map_err(|e| e.to_string())?;
    let u = spec.units.derive().map_err(|e| e.to_string())?;
    Ok(u.energy_j / u.length_m)
}

/// Metres per second per simulation velocity unit: length unit over time unit (Table 2.2).
pub fn m_per_s_per_su(ctx: &Ctx) -> Result<f64, String> {
    let spec = hydra::spec::HydraSpec::load(&ctx.base, &[]).map_err(|e| e.to_string())?;
    let u = spec.units.derive().map_err(|e| e.to_string())?;
    Ok(u.length_m / u.time_s)
}
