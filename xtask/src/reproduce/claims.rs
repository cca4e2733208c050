//! The claims table: each quantitative claim of the thesis (`data/reproduce/claims.toml`),
//! the value this reproduction measured, and a verdict.

use super::context::{Ctx, Fact};
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Claims {
    version: u32,
    claim: Vec<Claim>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Claim {
    id: String,
    text: String,
    thesis: String,
    fact: Option<String>,
    lo: Option<f64>,
    hi: Option<f64>,
    partly: Option<[f64; 2]>,
    flag: Option<String>,
    expect: Option<bool>,
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub id: String,
    pub text: String,
    pub thesis: String,
    pub measured: String,
    pub verdict: &'static str,
    pub reason: String,
}

/// Evaluates every claim against the facts.
pub fn evaluate(ctx: &Ctx) -> Result<Vec<Row>, String> {
    let path = crate::root().join("data/reproduce/claims.toml");
    let claims: Claims = super::manifest::load_toml(&path, |c: &Claims| c.version)?;
    Ok(claims.claim.iter().map(|c| row(ctx, c)).collect())
}

fn row(ctx: &Ctx, c: &Claim) -> Row {
    let name = c.fact.as_ref().or(c.flag.as_ref());
    // a figure left out (by --only, or by a variant's list of figures) measured nothing
    let partial = ctx.only.is_some() || ctx.figures.is_some();
    if partial && name.is_some_and(|n| !ctx.facts.contains_key(n)) {
        return Row {
            id: c.id.clone(),
            text: c.text.clone(),
            thesis: c.thesis.clone(),
            measured: "-".into(),
            verdict: "not run",
            reason: "its figure was not run (--only, or not in the variant's figures)".into(),
        };
    }
    let mut r = Row {
        id: c.id.clone(),
        text: c.text.clone(),
        thesis: c.thesis.clone(),
        measured: "n/a".into(),
        verdict: "not reproduced",
        reason: String::new(),
    };
    if let Some(name) = &c.fact {
        match (ctx.facts.get(name), c.lo, c.hi) {
            (Some(Fact::Num(v)), Some(lo), Some(hi)) => {
                r.measured = format!("{v:.3}");
                if *v >= lo && *v <= hi {
                    r.verdict = "reproduced";
                    r.reason = format!("within {lo}-{hi}");
                } else if c.partly.is_some_and(|[a, b]| *v >= a && *v <= b) {
                    r.verdict = "partly";
                    r.reason = format!("outside {lo}-{hi} but in the same direction");
                } else {
                    r.reason = format!("outside {lo}-{hi}");
                }
            }
            (Some(Fact::Text(t)), _, _) => {
                r.measured = t.clone();
                r.reason = "not measurable in this run (see the figure's text)".into();
            }
            _ => r.reason = "not measured (the run or the event did not occur)".into(),
        }
    } else if let (Some(name), Some(expect)) = (&c.flag, c.expect) {
        match ctx.facts.get(name) {
            Some(Fact::Flag(v)) => {
                r.measured = if *v { "yes".into() } else { "no".into() };
                if *v == expect {
                    r.verdict = "reproduced";
                } else {
                    r.reason = "the opposite of the thesis".into();
                }
            }
            _ => r.reason = "not measured".into(),
        }
    }
    r
}
