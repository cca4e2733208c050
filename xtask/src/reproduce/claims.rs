//! The claims table: each quantitative claim of the thesis (`data/reproduce/claims.toml`),
//! the value this reproduction measured, and a verdict: reproduced, partly, not reproduced, or
//! not assessed (the runs could not measure it, e.g. too short), so that "not measured" never
//! reads as a failure. Each claim names where the mechanism behind a miss is explained
//! (`why`, a section of `docs/model.md` or a figure of the report), checked when loaded.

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
    /// Where the mechanism behind a miss is explained: `docs/model.md#<anchor>` (a heading's
    /// GitHub-style anchor) or `#<figure id>` (the report's own text about that figure).
    why: String,
    /// The simulated time \[su\] the claim's runs must cover before the claim can be judged
    /// (e.g. a rise that takes ≈ 1 000 su); a shorter run (`--quick`) leaves it not assessed.
    needs_su: Option<f64>,
}

/// The verdicts, in the order the summary counts them.
pub const VERDICTS: [&str; 5] = [
    "reproduced",
    "partly",
    "not reproduced",
    "not assessed",
    "not run",
];

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub id: String,
    pub text: String,
    pub thesis: String,
    pub measured: String,
    pub verdict: &'static str,
    pub reason: String,
    /// Where the mechanism is explained (`docs/model.md#…` or `#figure`).
    pub why: String,
}

/// Evaluates every claim against the facts.
pub fn evaluate(ctx: &Ctx) -> Result<Vec<Row>, String> {
    let path = crate::root().join("data/reproduce/claims.toml");
    let claims: Claims = super::manifest::load_toml(&path, |c: &Claims| c.version)?;
    check_links(&claims)?;
    let run_su = run_length(ctx);
    Ok(claims.claim.iter().map(|c| row(ctx, c, run_su)).collect())
}

/// The simulated time of the context's runs \[su\]: the base spec's duration under the context's
/// overrides (`--quick` shortens it).
pub fn run_length(ctx: &Ctx) -> Option<f64> {
    hydra::spec::HydraSpec::load(&ctx.base, &ctx.all_sets(&[]))
        .ok()
        .map(|s| s.integrator.duration)
}

/// GitHub's anchor of a Markdown heading: lower case, punctuation dropped (letters, digits,
/// `-` and `_` kept), each space a `-`.
pub fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | ' '))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// Every `why` must be a `docs/model.md` anchor that exists or a report figure (`#id`).
fn check_links(claims: &Claims) -> Result<(), String> {
    let model = crate::root().join("docs/model.md");
    let text = std::fs::read_to_string(&model).map_err(|e| format!("docs/model.md: {e}"))?;
    let anchors: Vec<String> = text
        .lines()
        .filter_map(|l| l.strip_prefix('#'))
        .map(|h| anchor(h.trim_start_matches('#')))
        .collect();
    for (k, c) in claims.claim.iter().enumerate() {
        let ok = match c.why.split_once('#') {
            Some(("docs/model.md", a)) => anchors.iter().any(|x| x == a),
            Some(("", id)) => !id.is_empty() && !id.contains(char::is_whitespace),
            _ => false,
        };
        if !ok {
            return Err(format!(
                "data/reproduce/claims.toml: claim[{k}] ({}).why = {:?}: expected docs/model.md#<anchor of one of its headings> or #<figure id>",
                c.id, c.why
            ));
        }
    }
    Ok(())
}

fn row(ctx: &Ctx, c: &Claim, run_su: Option<f64>) -> Row {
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
            why: c.why.clone(),
        };
    }
    let mut r = Row {
        id: c.id.clone(),
        text: c.text.clone(),
        thesis: c.thesis.clone(),
        measured: "n/a".into(),
        verdict: "not reproduced",
        reason: String::new(),
        why: c.why.clone(),
    };
    if let (Some(needs), Some(ran)) = (c.needs_su, run_su)
        && ran < needs
    {
        r.verdict = "not assessed";
        r.reason = format!("run too short: {ran} su, the claim needs {needs} su");
        match name.and_then(|n| ctx.facts.get(n)) {
            Some(Fact::Num(v)) => r.measured = format!("({v:.3})"),
            Some(Fact::Flag(v)) => r.measured = format!("({})", if *v { "yes" } else { "no" }),
            _ => r.measured = "-".into(),
        }
        return r;
    }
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
            (Some(Fact::Absent(what)), _, _) => {
                r.measured = "none".into();
                r.reason = format!("measured, but {what}");
            }
            (Some(Fact::Text(t)), _, _) => {
                r.verdict = "not assessed";
                r.reason = format!("not measurable in these runs: {t}");
            }
            _ => {
                r.verdict = "not assessed";
                r.reason = "not measured: its figure found no value in these runs".into();
            }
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
            Some(Fact::Text(t)) => {
                r.verdict = "not assessed";
                r.reason = format!("not measurable in these runs: {t}");
            }
            Some(Fact::Absent(what)) => r.reason = format!("measured, but {what}"),
            _ => {
                r.verdict = "not assessed";
                r.reason = "not measured: its figure found no value in these runs".into();
            }
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn anchors_follow_github() {
        assert_eq!(
            anchor(" 6. Inertia: the one choice that decides the motion — `tube.bead_mass`"),
            "6-inertia-the-one-choice-that-decides-the-motion--tubebead_mass"
        );
        assert_eq!(
            anchor("5.1 What the step check bounds"),
            "51-what-the-step-check-bounds"
        );
    }

    #[test]
    fn every_claim_links_to_a_heading_of_docs_model_md_that_exists() {
        let path = crate::root().join("data/reproduce/claims.toml");
        let claims: Claims =
            super::super::manifest::load_toml(&path, |c: &Claims| c.version).expect("claims");
        check_links(&claims).expect("every why resolves");
        let mut broken = claims.clone();
        broken.claim[0].why = "docs/model.md#no-such-section".into();
        let e = check_links(&broken).expect_err("a missing anchor is refused");
        assert!(e.contains("claims.toml") && e.contains("why"), "{e}");
    }
}
