//! The figures of the thesis, each a function that declares its runs, then (second pass)
//! writes its CSV and pictures and records the facts the claims table uses.

pub mod dynamics;
pub mod energetics;
pub mod model;
pub mod phase;
pub mod robustness;

use super::context::{Ctx, FigureDoc};
use std::fmt::Write;

/// Every figure, in report order.
pub fn all(ctx: &mut Ctx) -> Result<Vec<FigureDoc>, String> {
    let mut docs = Vec::new();
    if !ctx.skip(&["fig2_3"]) {
        docs.push(model::fig2_3(ctx)?);
        ctx.mark("fig2_3");
    }
    if !ctx.skip(&["fig2_5"]) {
        docs.push(model::fig2_5(ctx)?);
        ctx.mark("fig2_5");
    }
    if !ctx.skip(&["fig2_6"]) {
        docs.push(model::fig2_6(ctx)?);
        ctx.mark("fig2_6");
    }
    if !ctx.skip(&["fig3_2"]) {
        docs.push(dynamics::fig3_2(ctx)?);
        ctx.mark("fig3_2");
    }
    if !ctx.skip(&["fig3_3"]) {
        docs.push(dynamics::fig3_3(ctx)?);
        ctx.mark("fig3_3");
    }
    if !ctx.skip(&["fig3_4", "fig3_5", "fig3_7"]) {
        docs.extend(energetics::fig3_4_to_3_7(ctx)?);
        ctx.mark("fig3_4");
    }
    if !ctx.skip(&["fig3_6"]) {
        docs.push(energetics::fig3_6(ctx)?);
        ctx.mark("fig3_6");
    }
    if !ctx.skip(&["appendix_c"]) {
        docs.push(dynamics::appendix_c(ctx)?);
        ctx.mark("appendix_c");
    }
    if !ctx.skip(&["fig3_8", "fig3_9", "extreme"]) {
        docs.extend(phase::all(ctx)?);
    }
    if !ctx.skip(&["fig_a2"]) {
        docs.push(dynamics::fig_a2(ctx)?);
        ctx.mark("fig_a2");
    }
    if !ctx.skip(&["robustness"]) {
        docs.push(robustness::robustness(ctx)?);
        ctx.mark("robustness");
    }
    docs.extend(super::micelle::all(ctx)?);
    ctx.mark("micelle");
    Ok(docs)
}

/// Writes a CSV file under figures/ and returns its name.
pub fn write_csv(
    ctx: &Ctx,
    name: &str,
    header: &str,
    rows: &[Vec<String>],
) -> Result<String, String> {
    let mut text = String::from(header);
    text.push('\n');
    for row in rows {
        let _ = writeln!(text, "{}", row.join(","));
    }
    let path = ctx.figures_dir().join(name);
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(name.to_string())
}

/// Formats a number for CSV (empty when missing).
pub fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| format!("{x}"))
}

/// Formats a number for the report.
pub fn show(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "n/a".to_string(), |x| format!("{x:.digits$}"))
}
