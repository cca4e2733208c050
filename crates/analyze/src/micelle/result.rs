//! The measured result of one micelle run: the averaged layer profiles against the linear
//! shear profile, and the chain statistics of the last recorded state.

use super::{chains, profile};
use network::micelle::MicelleSystem;
use record::reader::Recording;
use serde::{Deserialize, Serialize};

/// Result format version.
pub const MICELLE_RESULT_VERSION: u32 = 1;

/// Why a recording could not be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {detail}")]
pub struct MicelleAnalysisError {
    /// The file.
    pub file: String,
    /// What is missing or wrong.
    pub detail: String,
}

/// Chain statistics of one state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChainSummary {
    /// Step of the state.
    pub step: u64,
    /// Mean monomers per cluster (singletons included).
    pub mean_length: f64,
    /// Mean monomers per cluster of two or more.
    pub mean_length_bonded: f64,
    /// Fraction of monomers with 0, 1, 2, 3 and more bonds.
    pub valence_fractions: Vec<f64>,
    /// Clusters by size: `size_histogram[k]` clusters of k monomers.
    pub size_histogram: Vec<usize>,
}

/// The result of one micelle run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MicelleResult {
    /// Format version (the same envelope as Hydra's result: `format_version`, `source`; the
    /// aliases read results written before the names were shared).
    #[serde(alias = "version")]
    pub format_version: u32,
    /// The recording analysed.
    #[serde(alias = "file")]
    pub source: String,
    /// How the run ended ("completed", "interrupted", ... or "cut off").
    pub outcome: String,
    /// Monomers.
    pub monomers: usize,
    /// Top wall velocity [σ/τ].
    pub top_wall_velocity: f64,
    /// Shear steps discarded before averaging.
    pub discard_steps: u64,
    /// Averaged layer profiles (absent when the run never reached the averaging window).
    pub profile: Option<ProfileSummary>,
    /// Chains in the first and last recorded state.
    pub chains_first: Option<ChainSummary>,
    /// Chains in the last recorded state.
    pub chains_last: Option<ChainSummary>,
}

/// Averaged profiles with the linear expectation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProfileSummary {
    /// Layer centres [σ].
    pub z: Vec<f64>,
    /// Mean v_x [σ/τ].
    pub vx: Vec<f64>,
    /// Linear profile between the walls [σ/τ].
    pub vx_linear: Vec<f64>,
    /// Temperature [k_BT].
    pub temperature: Vec<f64>,
    /// Number density [σ⁻³].
    pub density: Vec<f64>,
    /// Samples averaged.
    pub samples: u64,
    /// Steps spanned (first, last block).
    pub steps: (u64, u64),
    /// RMS deviation from linear / top wall velocity.
    pub deviation_from_linear: f64,
    /// Fastest layer / top wall velocity.
    pub fastest_relative: f64,
    /// RMS difference between the profiles of the first and second half of the averaging
    /// window / top wall velocity: large when the flow is still developing.
    pub drift: f64,
}

impl MicelleResult {
    /// One paragraph for the terminal.
    pub fn summary(&self) -> String {
        let mut s = format!("{} monomers, outcome {}", self.monomers, self.outcome);
        if let Some(c) = &self.chains_last {
            s += &format!(
                "; chains at step {}: mean length {:.2} (bonded clusters {:.2}), valence 0/1/2/3+ = {:?}",
                c.step,
                c.mean_length,
                c.mean_length_bonded,
                c.valence_fractions
                    .iter()
                    .map(|f| (f * 1000.0).round() / 1000.0)
                    .collect::<Vec<_>>()
            );
        }
        match &self.profile {
            Some(p) => {
                s += &format!(
                    "; v_x profile over {} samples (steps {}-{}): RMS deviation from linear {:.3} of the wall speed, fastest layer {:.3} of it",
                    p.samples, p.steps.0, p.steps.1, p.deviation_from_linear, p.fastest_relative
                )
            }
            None => s += "; no profile (the run did not reach the averaging window)",
        }
        s
    }
}

/// The system attached to a micelle recording.
pub fn system_of(rec: &Recording, file: &str) -> Result<MicelleSystem, MicelleAnalysisError> {
    let err = |detail: String| MicelleAnalysisError {
        file: file.into(),
        detail,
    };
    let bytes = rec
        .attachments
        .get("system.bin")
        .ok_or_else(|| err("no system.bin attachment: not a micelle recording".into()))?;
    let decoded = match network::frame::decode(
        bytes,
        &network::micelle::MAGIC,
        network::micelle::FORMAT_VERSION,
    ) {
        // recordings of older builds: the attachment's CRC covers the unsealed system
        Err(network::frame::FrameError::Version(network::micelle::UNSEALED_VERSION)) => {
            network::frame::decode_unsealed(
                bytes,
                &network::micelle::MAGIC,
                network::micelle::UNSEALED_VERSION,
            )
        }
        other => other,
    };
    let sys: MicelleSystem = decoded.map_err(|e| {
        err(match e {
            network::frame::FrameError::Damaged(d) => format!("system.bin is damaged ({d})"),
            network::frame::FrameError::Version(v) => format!(
                "system.bin has format version {v}; this build reads {} (analyse the recording with the build that wrote it)",
                network::micelle::FORMAT_VERSION
            ),
            other => format!("system.bin: {other:?}"),
        })
    })?;
    sys.check()
        .map_err(|e| err(format!("system.bin: invalid system: {e}")))?;
    Ok(sys)
}

fn chain_summary(
    sys: &MicelleSystem,
    frame: &trajectory::micelle::MicelleFrame,
    cutoff: f64,
) -> ChainSummary {
    let walls = frame.zone.iter().any(|z| *z != 0);
    let c = chains::analyse(
        &frame.x,
        &sys.types,
        sys.box_lengths,
        [true, true, !walls],
        cutoff,
    );
    ChainSummary {
        step: frame.step,
        mean_length: c.mean_length,
        mean_length_bonded: c.mean_length_bonded,
        valence_fractions: vec![
            c.valence_fraction(0),
            c.valence_fraction(1),
            c.valence_fraction(2),
            c.valence_at_least(3),
        ],
        size_histogram: c.sizes,
    }
}

/// Analyses a micelle recording.
pub fn analyse_recording(
    rec: &Recording,
    file: &str,
) -> Result<MicelleResult, MicelleAnalysisError> {
    let sys = system_of(rec, file)?;
    let spec = spec::micelle::MicelleSpec::from_toml(&sys.spec_toml, file, &[]).map_err(|e| {
        MicelleAnalysisError {
            file: file.into(),
            detail: format!("recorded spec: {e}"),
        }
    })?;
    let plan = &sys.plan;
    let discard_until = plan.equilibration_steps + spec.analysis.discard_steps;
    let z_bottom = plan.wall_thickness;
    let z_top = sys.box_lengths[2] - plan.wall_thickness;
    let v_top = plan.top_wall_velocity;
    let profile = profile::average(&rec.micelle_observables, discard_until).map(|p| {
        let drift = drift(&rec.micelle_observables, discard_until, &p, v_top);
        ProfileSummary {
            drift,
            vx_linear: profile::linear(&p.z, z_bottom, z_top, v_top),
            deviation_from_linear: profile::deviation(&p, z_bottom, z_top, v_top),
            fastest_relative: profile::fastest_relative(&p, v_top),
            z: p.z,
            vx: p.vx,
            temperature: p.temperature,
            density: p.density,
            samples: p.samples,
            steps: p.steps,
        }
    });
    let cutoff = spec.analysis.bond_cutoff;
    let outcome = rec
        .status()
        .and_then(|s| s.get("outcome").cloned())
        .unwrap_or_else(|| "cut off".into());
    Ok(MicelleResult {
        format_version: MICELLE_RESULT_VERSION,
        source: file.into(),
        outcome,
        monomers: sys.x.len(),
        top_wall_velocity: v_top,
        discard_steps: spec.analysis.discard_steps,
        profile,
        chains_first: rec
            .micelle_states
            .first()
            .map(|f| chain_summary(&sys, f, cutoff)),
        chains_last: rec
            .micelle_states
            .last()
            .map(|f| chain_summary(&sys, f, cutoff)),
    })
}

/// RMS difference between the v_x profiles of the two halves of the averaging window of `p`,
/// relative to the wall speed (NaN when a half has no sample).
fn drift(
    observables: &[trajectory::micelle::MicelleObservables],
    discard_until: u64,
    p: &profile::Profile,
    v_top: f64,
) -> f64 {
    let half = (p.steps.0 + p.steps.1) / 2;
    let early: Vec<_> = observables
        .iter()
        .filter(|o| o.step <= half)
        .cloned()
        .collect();
    match (
        profile::average(&early, discard_until),
        profile::average(observables, half),
    ) {
        (Some(a), Some(b)) if a.vx.len() == b.vx.len() && !a.vx.is_empty() => {
            let ss: f64 = a.vx.iter().zip(&b.vx).map(|(x, y)| (x - y).powi(2)).sum();
            (ss / a.vx.len() as f64).sqrt() / v_top.abs().max(f64::MIN_POSITIVE)
        }
        _ => f64::NAN,
    }
}
