//! The two passes of a reproduction: figures first *declare* the runs they need (collect), then,
//! once every run is done or cached, *render* from the same code with the outputs at hand.

use super::manifest::Manifest;
use super::runs::{Output, Request};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A number or verdict a figure found, used by the claims table.
#[derive(Debug, Clone, PartialEq)]
pub enum Fact {
    Num(f64),
    Flag(bool),
    /// Not measurable in these runs, and why (the claim is then not assessed).
    Text(String),
    /// Measured, and the event the claim is about did not happen (e.g. two curves never cross):
    /// the claim is then not reproduced, with this as the reason.
    Absent(String),
}

/// What a figure contributes to the report.
#[derive(Debug, Clone, Default)]
pub struct FigureDoc {
    pub id: String,
    pub title: String,
    /// Markdown: what was run and what was measured.
    pub text: String,
    /// Picture base names (without extension) under `figures/`.
    pub pictures: Vec<String>,
    /// CSV files under `figures/`.
    pub csv: Vec<String>,
}

/// Shared state of both passes.
pub struct Ctx {
    pub manifest: Manifest,
    pub base: PathBuf,
    pub out: PathBuf,
    pub quick: bool,
    /// `--fresh-micelle`: run the micelle cases a full reproduction otherwise draws from
    /// stored results (fig. 5.5's `in_full = false` in data/reproduce/micelle.toml).
    pub fresh_micelle: bool,
    collecting: bool,
    pub requests: Vec<Request>,
    outputs: BTreeMap<String, Output>,
    keys: BTreeMap<String, String>,
    pub facts: BTreeMap<String, Fact>,
    /// `--only`: a figure id prefix; other figures declare and draw nothing.
    pub only: Option<String>,
    /// A model variant's overrides, put before every run's own (`data/reproduce/variants.toml`).
    pub variant_sets: Vec<String>,
    /// The figures a variant runs (ids or prefixes); `None`: every figure.
    pub figures: Option<Vec<String>>,
    /// Curves a figure found, by name (P(α), junction force), for the variants' comparison.
    pub curves: BTreeMap<String, Vec<(f64, f64)>>,
    /// Which figure declared which runs: (figure id, `requests.len()` after it), in order, for
    /// the plan and the time table (`--plan`, "Where the time went").
    pub groups: Vec<(String, usize)>,
    /// Micelle runs as they are run or loaded (name, monomers, steps, wall s, CPU s), for the
    /// time table; a cell because the micelle figures read the context without changing it.
    pub micelle_times: std::cell::RefCell<Vec<MicelleTime>>,
}

/// A micelle run's line of the time table: name, monomers, steps, wall seconds, CPU seconds.
pub type MicelleTime = (String, usize, u64, f64, Option<f64>);

impl Ctx {
    pub fn new(manifest: Manifest, base: PathBuf, out: PathBuf, quick: bool) -> Self {
        Self {
            manifest,
            base,
            out,
            quick,
            fresh_micelle: false,
            collecting: true,
            requests: Vec::new(),
            outputs: BTreeMap::new(),
            keys: BTreeMap::new(),
            facts: BTreeMap::new(),
            only: None,
            variant_sets: Vec::new(),
            figures: None,
            curves: BTreeMap::new(),
            groups: Vec::new(),
            micelle_times: Default::default(),
        }
    }

    /// Marks the runs declared so far (and not yet marked) as `figure`'s.
    pub fn mark(&mut self, figure: &str) {
        if self.collecting {
            self.groups.push((figure.to_string(), self.requests.len()));
        }
    }

    /// The figure that declared each request, in the order of `requests`.
    pub fn request_groups(&self) -> Vec<&str> {
        let mut out = Vec::with_capacity(self.requests.len());
        for (figure, end) in &self.groups {
            while out.len() < *end {
                out.push(figure.as_str());
            }
        }
        out.resize(self.requests.len(), "other");
        out
    }

    /// True when `--only` excludes every figure id starting with one of `ids`.
    pub fn skip(&self, ids: &[&str]) -> bool {
        let excluded = |o: &str| !ids.iter().any(|id| selected(o, id));
        self.only.as_deref().is_some_and(excluded)
            || self
                .figures
                .as_ref()
                .is_some_and(|f| f.iter().all(|o| excluded(o)))
    }

    pub fn collecting(&self) -> bool {
        self.collecting
    }

    /// Switches to rendering with these outputs (by key).
    /// `keys[i]` is the run key of `self.requests[i]` (from `runs::resolve`).
    pub fn render_with(&mut self, outputs: BTreeMap<String, Output>, keys: &[String]) {
        for (r, key) in self.requests.iter().zip(keys) {
            self.keys.insert(format!("{r:?}"), key.clone());
        }
        self.outputs = outputs;
        self.collecting = false;
    }

    /// Every override a run with these `sets` gets: the variant's, the run's own, the --quick ones.
    pub fn all_sets(&self, sets: &[String]) -> Vec<String> {
        let mut all = self.variant_sets.clone();
        all.extend_from_slice(sets);
        if self.quick {
            all.extend(self.manifest.quick.sets.iter().cloned());
        }
        all
    }

    /// The network a run with these overrides starts from (built, not run), for numbers a
    /// figure derives from the model itself.
    pub fn network(&self, sets: &[String]) -> Result<hydra::network::Network, String> {
        let spec = hydra::spec::HydraSpec::load(&self.base, &self.all_sets(sets))
            .map_err(|e| e.to_string())?;
        hydra::build::build(&spec).map_err(|e| e.to_string())
    }

    /// The output of a run with these overrides (plus the --quick ones); None while collecting.
    pub fn run(&mut self, sets: &[String], series: bool, snapshots: &[f64]) -> Option<&Output> {
        let all = self.all_sets(sets);
        let request = Request {
            sets: all,
            series,
            snapshots: snapshots.to_vec(),
        };
        if self.collecting {
            if !self.requests.contains(&request) {
                self.requests.push(request);
            }
            return None;
        }
        let key = self.keys.get(&format!("{:?}", request))?;
        self.outputs.get(key)
    }

    pub fn fact(&mut self, name: &str, value: Fact) {
        self.facts.insert(name.to_string(), value);
    }

    pub fn num(&self, name: &str) -> Option<f64> {
        match self.facts.get(name) {
            Some(Fact::Num(v)) if v.is_finite() => Some(*v),
            _ => None,
        }
    }

    pub fn figures_dir(&self) -> PathBuf {
        self.out.join("figures")
    }
}

/// `--set` helpers.
pub fn alpha(a: f64) -> String {
    format!("elasticity.alpha={a}")
}
pub fn density(percent: f64) -> String {
    format!("environment.density_excess={}", percent / 100.0)
}
pub fn strain(e: f64) -> String {
    format!("elasticity.strain={e}")
}
pub fn reading(r: &str) -> String {
    format!("environment.gravity_reading={r}")
}
pub fn young(pa: f64) -> String {
    format!("elasticity.reference.young_body_pa={pa}")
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
        text.push_str(&row.join(","));
        text.push('\n');
    }
    let path = ctx.figures_dir().join(name);
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(name.to_string())
}

/// True when `--only only` (or a variant's figure list entry) selects figure `id`: one starts
/// with the other, so `fig3` selects fig3_8 and `fig3_8_bead_weight` selects fig3_8.
pub fn selected(only: &str, id: &str) -> bool {
    id.starts_with(only) || only.starts_with(id)
}
