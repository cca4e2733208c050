//! Runs: requests, the cache keyed by the resolved spec and code version, parallel execution.

use hydra::analyze::result::AnalysisResult;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One run the reproduction needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// Overrides on the base spec.
    pub sets: Vec<String>,
    /// Keep the observable series (for time-series figures).
    pub series: bool,
    /// Keep the states nearest these times (for snapshots).
    pub snapshots: Vec<f64>,
}

/// A point of a kept series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub t: f64,
    pub t_ms: f64,
    pub h: f64,
    pub l: f64,
    pub ke: f64,
    pub pe: f64,
    pub pe_shoulder: f64,
    pub pe_basal: f64,
    pub junction: f64,
    pub v_shoulder_x: f64,
    pub v_basal_x: f64,
    pub dp_x: f64,
}

/// What is kept of a run (the cache entry).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Output {
    pub key: String,
    pub sets: Vec<String>,
    pub result: Option<AnalysisResult>,
    pub error: Option<String>,
    pub series: Vec<Point>,
    pub snapshots: Vec<(f64, Vec<[f64; 3]>)>,
    pub rings: u32,
    pub beads_per_ring: u32,
    pub shoulder_rings: u32,
    /// Wall seconds the run took on one core (build, run, analysis); absent in older caches.
    #[serde(default)]
    pub seconds: Option<f64>,
    /// CPU seconds of the run's thread (the same work, whatever else the machine ran).
    #[serde(default)]
    pub cpu_seconds: Option<f64>,
    /// The stability fraction of a rerun after a blow-up at the automatic step, and the first
    /// run's error (`RunOptions`: `retry_stability_fraction`).
    #[serde(default)]
    pub retried: Option<(f64, String)>,
}

/// The cache key of a request: FNV-1a of what is run (the built network, without the spec
/// text it was built from, so that specs differing only in fields with no effect, such as the
/// gravity reading of a run without gravity, share one run), the code version and what is kept.
/// A spec that does not build is keyed by its text (its run records the build error).
pub fn key_of(spec: &hydra::spec::HydraSpec, request: &Request) -> String {
    match hydra::build::build(spec) {
        Ok(mut net) => {
            net.spec_toml.clear();
            let bytes = hydra::network::file::to_bytes(&net);
            key(&fnv_hex(&bytes), request)
        }
        Err(_) => key(&spec.to_toml(), request),
    }
}

fn fnv_hex(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// FNV-1a of `resolved`, the code version and what is kept.
pub fn key(resolved: &str, request: &Request) -> String {
    let keep = format!(
        "{}|{:?}|{}",
        request.series,
        request.snapshots,
        model_build::CODE_VERSION
    );
    let mut text = String::with_capacity(resolved.len() + keep.len());
    text.push_str(resolved);
    text.push_str(&keep);
    fnv_hex(text.as_bytes())
}

/// A resolved request: its key and spec.
pub struct Resolved {
    pub key: String,
    pub request: Request,
    pub spec: hydra::spec::HydraSpec,
}

/// Runs by key (identical runs merged) and the key of every request.
pub type ResolvedRuns = (BTreeMap<String, Resolved>, Vec<String>);

/// Resolves requests against the base spec; identical runs are merged. The second list holds
/// each request's key, in the order of `requests`.
pub fn resolve(base: &Path, requests: &[Request]) -> Result<ResolvedRuns, String> {
    let mut out = BTreeMap::new();
    let mut keys = Vec::with_capacity(requests.len());
    for r in requests {
        let spec = hydra::spec::HydraSpec::load(base, &r.sets).map_err(|e| e.to_string())?;
        let key = key_of(&spec, r);
        keys.push(key.clone());
        out.entry(key.clone()).or_insert(Resolved {
            key,
            request: r.clone(),
            spec,
        });
    }
    Ok((out, keys))
}

/// Runs one resolved request (a failure is kept as an error, not propagated).
fn execute(r: &Resolved, retry: f64) -> Output {
    let started = std::time::Instant::now();
    let cpu = super::cpu::thread_seconds();
    let mut out = run_one(r);
    let auto_step = r.spec.integrator.time_step == 0.0;
    if auto_step && retry > 0.0 && retry < r.spec.integrator.stability_fraction && blew_up(&out) {
        let mut smaller = r.spec.clone();
        smaller.integrator.stability_fraction = retry;
        let again = Resolved {
            key: r.key.clone(),
            request: r.request.clone(),
            spec: smaller,
        };
        let first = out.error.clone().unwrap_or_default();
        out = run_one(&again);
        out.retried = Some((retry, first));
    }
    out.seconds = Some(started.elapsed().as_secs_f64());
    out.cpu_seconds = cpu.zip(super::cpu::thread_seconds()).map(|(a, b)| b - a);
    out
}

fn run_one(r: &Resolved) -> Output {
    let mut out = Output {
        key: r.key.clone(),
        sets: r.request.sets.clone(),
        result: None,
        error: None,
        series: Vec::new(),
        snapshots: Vec::new(),
        rings: r.spec.tube.rings,
        beads_per_ring: r.spec.tube.beads_per_ring,
        shoulder_rings: r.spec.tube.shoulder_rings,
        seconds: None,
        cpu_seconds: None,
        retried: None,
    };
    let net = match hydra::build::build(&r.spec) {
        Ok(n) => n,
        Err(e) => {
            out.error = Some(format!("build: {e}"));
            return out;
        }
    };
    let mut sink = hydra::trajectory::MemorySink::default();
    if let Err(e) = hydra::run::run(
        &net,
        &mut sink,
        &runner::RunOptions::default(),
        &mut |_, _| {},
    ) {
        out.error = Some(e.to_string());
    }
    let mut rec = hydra::record::HydraRecording {
        observables: sink.observables,
        states: sink.states,
        ..Default::default()
    };
    rec.attachments.insert(
        hydra::record::NETWORK_ATTACHMENT.to_string(),
        hydra::network::file::to_bytes(&net),
    );
    rec.finished = out.error.is_none();
    match hydra::analyze::run::analyze(&rec, &r.key) {
        Ok(mut result) => {
            if !r.request.series {
                result.bending.samples.clear();
            }
            out.result = Some(result);
        }
        Err(e) => {
            out.error.get_or_insert_with(|| e.to_string());
        }
    }
    if r.request.series {
        let stride = (rec.observables.len() / 1500).max(1);
        out.series = rec
            .observables
            .iter()
            .enumerate()
            .filter(|(i, _)| i % stride == 0 || *i + 1 == rec.observables.len())
            .map(|(_, o)| Point {
                t: o.time,
                t_ms: o.time_ms,
                h: o.tip_height,
                l: o.tip_x,
                ke: o.kinetic,
                pe: o.potential,
                pe_shoulder: o.potential_shoulder,
                pe_basal: o.potential_basal,
                junction: o.junction_force,
                v_shoulder_x: o.shoulder_velocity[0],
                v_basal_x: o.basal_velocity[0],
                dp_x: o.momentum_difference_x,
            })
            .collect();
    }
    for &t in &r.request.snapshots {
        if let Some(s) = rec
            .states
            .iter()
            .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
        {
            out.snapshots.push((s.time, s.x.clone()));
        }
    }
    out
}

fn cache_path(dir: &Path, key: &str) -> PathBuf {
    dir.join(format!("{key}.json"))
}

/// Loads a cached output, if present and readable.
pub fn cached(dir: &Path, key: &str) -> Option<Output> {
    let text = std::fs::read_to_string(cache_path(dir, key)).ok()?;
    serde_json::from_str(&text).ok()
}

fn blew_up(out: &Output) -> bool {
    out.error
        .as_deref()
        .is_some_and(|e| e.starts_with("blow-up"))
}

/// Runs what is not cached yet (in parallel, with a progress bar) and writes each result to
/// the cache as soon as it is done, so an interrupted reproduction resumes where it stopped.
/// A cached blow-up that was not rerun at `retry` (> 0) counts as not cached.
pub fn run_missing(
    cache: &Path,
    todo: &[&Resolved],
    quiet: bool,
    retry: f64,
) -> Result<usize, String> {
    std::fs::create_dir_all(cache).map_err(|e| format!("{}: {e}", cache.display()))?;
    let missing: Vec<&&Resolved> = todo
        .iter()
        .filter(|r| match cached(cache, &r.key) {
            None => true,
            Some(o) => {
                retry > 0.0
                    && o.retried.is_none()
                    && blew_up(&o)
                    && r.spec.integrator.time_step == 0.0
                    && retry < r.spec.integrator.stability_fraction
            }
        })
        .collect();
    if missing.is_empty() {
        return Ok(0);
    }
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(missing.len() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let written: Result<Vec<()>, String> = missing
        .par_iter()
        .map(|r| {
            let out = execute(r, retry);
            let text = serde_json::to_string(&out).map_err(|e| e.to_string())?;
            let path = cache_path(cache, &r.key);
            let tmp = path.with_extension("part");
            std::fs::write(&tmp, text)
                .and_then(|()| std::fs::rename(&tmp, &path))
                .map_err(|e| format!("{}: {e}", path.display()))?;
            bar.inc(1);
            Ok(())
        })
        .collect();
    bar.finish_and_clear();
    written.map(|v| v.len())
}
