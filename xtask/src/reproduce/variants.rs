//! Model variants (`data/reproduce/variants.toml`): the claim-bearing figures run again under
//! each variant's spec overrides, and the report's claims × variants matrix, the per-variant
//! P(α)/P(1) and junction-force curves and the per-variant fig. 3.8 agreement.
//!
//! A variant is data: a name, what it adds physically, and `--set` overrides put before every
//! run's own. The variant with no overrides is the base spec, i.e. the main report: it runs
//! nothing more.

use super::claims::Row;
use super::context::Ctx;
use super::manifest::Manifest;
use super::plot::{self, Axes, Series};
use serde::Deserialize;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// The variants manifest.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variants {
    pub version: u32,
    /// Figure ids (or prefixes) run under every variant.
    pub figures: Vec<String>,
    /// The figures run under every variant with `--quick` (CI): a subset, so that the quick
    /// reproduction stays a few minutes.
    pub quick_figures: Vec<String>,
    /// The α grid of a variant's figures (full reproduction; `--quick` keeps its own).
    pub alphas: Vec<f64>,
    /// The density grid of a variant's phase diagrams [%] (full reproduction).
    pub densities_percent: Vec<f64>,
    pub variant: Vec<Variant>,
}

/// One model variant.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Short name (a folder name: letters, digits, '-').
    pub name: String,
    /// What it adds physically and why (shown in the report).
    pub about: String,
    /// Overrides on the base spec.
    pub sets: Vec<String>,
    /// The gravity reading its phase diagrams use.
    #[serde(default = "one_over_n")]
    pub gravity_reading: String,
    /// The calibration it declares, if any (a parameter fitted once; shown in the report).
    #[serde(default)]
    pub calibration: Option<String>,
    /// Its own α grid in the full reproduction (default: the manifest's `alphas`).
    #[serde(default)]
    pub alphas: Option<Vec<f64>>,
    /// Its own density grid in the full reproduction [%] (default: the manifest's).
    #[serde(default)]
    pub densities_percent: Option<Vec<f64>>,
}

fn one_over_n() -> String {
    "one_over_n".into()
}

impl Variants {
    /// Loads the manifest; errors name the file and the field.
    pub fn load(path: &Path) -> Result<Self, String> {
        let v: Variants = super::manifest::load_toml(path, |v: &Variants| v.version)?;
        for (k, var) in v.variant.iter().enumerate() {
            let ok = !var.name.is_empty()
                && var
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '-');
            if !ok {
                return Err(format!(
                    "{}: variant[{k}].name = {:?}: letters, digits and '-' only",
                    path.display(),
                    var.name
                ));
            }
        }
        Ok(v)
    }
}

/// The context of one variant: the claim-bearing figures under its overrides, into
/// `out/variants/<name>/`.
pub fn context(
    v: &Variants,
    var: &Variant,
    manifest: &Manifest,
    base: &Path,
    out: &Path,
    quick: bool,
) -> Ctx {
    let mut m = manifest.clone();
    if !quick {
        m.alphas = var.alphas.clone().unwrap_or_else(|| v.alphas.clone());
        m.densities_percent = var
            .densities_percent
            .clone()
            .unwrap_or_else(|| v.densities_percent.clone());
    }
    m.gravity_readings = vec![var.gravity_reading.clone()];
    let mut ctx = Ctx::new(m, base.to_path_buf(), variant_dir(out, &var.name), quick);
    ctx.variant_sets = var.sets.clone();
    ctx.figures = Some(if quick {
        v.quick_figures.clone()
    } else {
        v.figures.clone()
    });
    ctx
}

/// Where a variant's figures go.
pub fn variant_dir(out: &Path, name: &str) -> PathBuf {
    out.join("variants").join(name)
}

/// A variant's results: its claims and the context its figures left.
pub struct Outcome<'a> {
    pub variant: &'a Variant,
    pub claims: Vec<Row>,
    pub ctx: &'a Ctx,
}

fn mark(verdict: &str) -> &'static str {
    match verdict {
        "reproduced" => "✔",
        "partly" => "◐",
        "not run" => "·",
        "not assessed" => "○",
        _ => "✘",
    }
}

/// The thesis's printed ratios for a normalised curve: P(3)/P(1) and P(6)/P(1) (fig. 3.3), or
/// F(3)/F(1) (fig. 3.6), as black squares.
fn thesis_ratios(curve: &str) -> Result<Vec<Series>, String> {
    use super::reference::thesis;
    Ok(if curve.starts_with("power") {
        let (g31, g63) = (
            thesis("power_gain_3_over_1")?,
            thesis("power_gain_6_over_3")?,
        );
        vec![Series::reference(
            format!(
                "thesis: P(3)/P(1) {}-{}, P(6)/P(1) {:.2}-{:.2} (fig. 3.3)",
                g31.lo,
                g31.hi,
                g31.lo * g63.lo,
                g31.hi * g63.hi
            ),
            vec![
                (3.0, g31.lo),
                (3.0, g31.hi),
                (6.0, g31.lo * g63.lo),
                (6.0, g31.hi * g63.hi),
            ],
        )]
    } else {
        let g = thesis("junction_gain_3_over_1")?;
        vec![Series::reference(g.label(), vec![(3.0, g.mid())])]
    })
}

/// The report section: what each variant is, the matrix, the agreement and the curves.
pub fn section(out: &Path, outcomes: &[Outcome]) -> Result<String, String> {
    let mut md = String::from("## Model variants: which physics do the claims need?\n\n");
    md.push_str("Each variant is the base spec plus the overrides below (`data/reproduce/variants.toml`), applied to every run of the claim-bearing figures; `docs/model.md` §10 explains each. Cells: ✔ reproduced, ◐ partly (right direction), ✘ not reproduced (measured and different), ○ not assessed (these runs could not measure it), · not run; the measured value follows.\n\n");
    md.push_str("| variant | overrides | calibration | what it adds |\n|---|---|---|---|\n");
    for o in outcomes {
        let v = o.variant;
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} |",
            v.name,
            if v.sets.is_empty() {
                "(base spec)".to_string()
            } else {
                v.sets
                    .iter()
                    .map(|s| format!("`{s}`"))
                    .collect::<Vec<_>>()
                    .join(" ")
            },
            v.calibration.as_deref().unwrap_or("none"),
            v.about
        );
    }
    md.push_str("\n| claim | thesis |");
    for o in outcomes {
        let _ = write!(md, " `{}` |", o.variant.name);
    }
    md.push_str("\n|---|---|");
    for _ in outcomes {
        md.push_str("---|");
    }
    md.push('\n');
    let Some(first) = outcomes.first() else {
        return Ok(md);
    };
    for (k, row) in first.claims.iter().enumerate() {
        let _ = write!(md, "| {} | {} |", row.text, row.thesis);
        for o in outcomes {
            match o.claims.get(k) {
                Some(r) => {
                    let _ = write!(md, " {} {} |", mark(r.verdict), r.measured);
                }
                None => md.push_str(" · |"),
            }
        }
        md.push('\n');
    }
    md.push_str("| **reproduced / partly / not / not assessed (not run)** | |");
    for o in outcomes {
        let n = |v: &str| o.claims.iter().filter(|r| r.verdict == v).count();
        let _ = write!(
            md,
            " **{} / {} / {} / {}** ({}) |",
            n("reproduced"),
            n("partly"),
            n("not reproduced"),
            n("not assessed"),
            n("not run")
        );
    }
    md.push_str("\n| fig. 3.8 cells agreeing | |");
    for o in outcomes {
        let r = &o.variant.gravity_reading;
        let agree = o
            .ctx
            .num(&format!("phase_agreement_{r}"))
            .map_or("n/a".to_string(), |p| format!("{p:.1} % (`{r}`)"));
        let _ = write!(md, " {agree} |");
    }
    // numbers that show a mechanism where a claim fails
    for (label, fact) in [
        (
            "mechanism: junction tension at release T₀(3)/T₀(1) (fig. 3.6's text)",
            "junction_t0_f3_over_f1",
        ),
        (
            "mechanism: momentum crossover / t_c, α = 3 (thesis ≈ 0.4; fig. 3.5's text)",
            "momentum_crossover_over_tc",
        ),
        (
            "mechanism: E_shoulder(t_c) / E_threshold, α = 3 (needs > 1; fig. 3.7's text)",
            "shoulder_over_threshold_alpha3",
        ),
        (
            "mechanism: late / early decay time of the bending energy, α = 3 (1 for one exponential; fig. A.2's text)",
            "bending_late_over_early_alpha3",
        ),
    ] {
        let _ = write!(md, "\n| {label} | |");
        for o in outcomes {
            let _ = write!(
                md,
                " {} |",
                o.ctx.num(fact).map_or("n/a".into(), |v| format!("{v:.3}"))
            );
        }
    }
    md.push_str("\n\n");
    // curves normalised by their α = 1 value, one per variant
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| format!("{}: {e}", figures.display()))?;
    let mut pictures = Vec::new();
    for (curve, title, y, name) in [
        (
            "power_strain0.8",
            "P(alpha)/P(1), strain 0.8, no gravity",
            "P / P(1)",
            "variants_power",
        ),
        (
            "junction",
            "Junction force F(alpha)/F(1), with gravity",
            "F / F(1)",
            "variants_junction",
        ),
    ] {
        let series: Vec<Series> = outcomes
            .iter()
            .filter_map(|o| {
                let pts = o.ctx.curves.get(curve)?;
                let one = pts.iter().find(|p| p.0 == 1.0)?.1;
                (one != 0.0).then(|| {
                    Series::new(
                        o.variant.name.clone(),
                        pts.iter().map(|p| (p.0, p.1 / one)).collect(),
                    )
                })
            })
            .collect();
        if series.is_empty() {
            continue;
        }
        let mut series = series;
        series.extend(thesis_ratios(curve)?);
        plot::line_chart(
            &figures.join(name),
            &Axes {
                title,
                x: "alpha",
                y,
                log_x: false,
                log_y: false,
            },
            &series,
        )?;
        pictures.push(name);
    }
    for p in pictures {
        let _ = writeln!(md, "![{p}](figures/{p}.png)\n");
    }
    md.push_str("Each variant's own figures (its phase diagram with the thesis's boundary, its time series) are in `variants/<name>/figures/`.\n\n");
    Ok(md)
}
