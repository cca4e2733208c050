//! The thesis's printed values (`data/reference/thesis_values.toml`), loaded once, so that a
//! figure draws the number the thesis gives next to the one measured, and says where it is
//! printed.

use serde::Deserialize;

/// Where the values are transcribed.
pub const FILE: &str = "data/reference/thesis_values.toml";

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    version: u32,
    value: Vec<Value>,
}

/// One printed value: a range `lo`..`hi` (equal for a single number), with its citation.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Value {
    pub id: String,
    /// What it is, as the legend names it ("t_c", "P(3)/P(1) =").
    pub what: String,
    /// Figure or section of the thesis.
    pub cite: String,
    /// The sentence it comes from.
    pub quote: String,
    pub unit: String,
    pub lo: f64,
    pub hi: f64,
}

impl Value {
    /// The middle of the printed range.
    pub fn mid(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }

    /// A legend label: "thesis: t_c 100 ms (fig. 3.4 A)".
    pub fn label(&self) -> String {
        let number = if self.lo == self.hi {
            format!("{}", self.lo)
        } else {
            format!("{}-{}", self.lo, self.hi)
        };
        let cite = self.cite.split(" (").next().unwrap_or(&self.cite);
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let cite = cite.trim_end_matches(" caption");
        format!("thesis: {} {number}{unit} ({cite})", self.what)
    }
}

/// Every transcribed value as a Markdown table for the report: what the figures draw and
/// where the thesis prints it.
pub fn table_md() -> Result<String, String> {
    let mut md = String::from("| value | thesis | where | printed as |\n|---|---|---|---|\n");
    for v in all()? {
        let number = if v.lo == v.hi {
            format!("{}", v.lo)
        } else {
            format!("{}-{}", v.lo, v.hi)
        };
        md.push_str(&format!(
            "| {} | {number} {} | {} | \"{}\" |\n",
            v.what.trim_end_matches(" =").trim_end_matches(" at"),
            v.unit,
            v.cite,
            v.quote
        ));
    }
    Ok(md)
}

fn all() -> Result<&'static [Value], String> {
    static VALUES: std::sync::OnceLock<Result<Vec<Value>, String>> = std::sync::OnceLock::new();
    VALUES
        .get_or_init(|| {
            let path = crate::root().join(FILE);
            super::manifest::load_toml(&path, |f: &File| f.version).map(|f: File| f.value)
        })
        .as_ref()
        .map(|v| v.as_slice())
        .map_err(|e| e.clone())
}

/// The printed value `id`. A missing id or a malformed file is an error naming the file.
pub fn thesis(id: &str) -> Result<Value, String> {
    all()?
        .iter()
        .find(|v| v.id == id)
        .cloned()
        .ok_or_else(|| format!("{FILE}: no value with id = {id:?}"))
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_value_loads_with_a_citation_and_an_ordered_range() {
        let t = super::thesis("contraction_end_ms").expect("t_c");
        assert_eq!((t.lo, t.hi), (100.0, 100.0));
        assert_eq!(t.label(), "thesis: t_c 100 ms (fig. 3.4 A)");
        assert!(super::thesis("no_such_value").is_err());
        for id in [
            "power_gain_3_over_1",
            "junction_peak_alpha",
            "momentum_crossover_ms",
        ] {
            let v = super::thesis(id).expect(id);
            assert!(
                v.lo <= v.hi && !v.quote.is_empty() && !v.cite.is_empty(),
                "{id}"
            );
        }
    }
}
