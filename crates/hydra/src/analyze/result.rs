//! The versioned result of `somersault analyze` (JSON; schema in `schemas/analysis-result.schema.json`).

use super::bending::BendingSample;
use super::geometry::GeometryCheck;
use super::stand::StandVerdict;
use super::threshold::Threshold;
use analyze::fit::exponential::ExpFit;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Format version of [`AnalysisResult`].
pub const RESULT_VERSION: u32 = 1;

/// Everything measured on one run. Times in simulation units unless the name ends in `_ms`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct AnalysisResult {
    /// Format version (1).
    pub format_version: u32,
    /// The analysed file.
    pub source: String,
    /// Whether the recording was complete.
    pub recording: RecordingInfo,
    /// The run's main parameters (from the recorded spec).
    pub run: RunInfo,
    /// End of contraction.
    pub contraction: Contraction,
    /// The rising phase and its exponential fit.
    pub rise: Rise,
    /// Energies, power and the threshold energy.
    pub energy: Energy,
    /// The force across the shoulder/body junction.
    pub junction: Junction,
    /// Bending energy of the shoulder from circle fits (appendix A).
    pub bending: Bending,
    /// The stands-inverted verdict.
    pub stands: StandVerdict,
    /// Geometric sanity of the last recorded state.
    pub final_shape: GeometryCheck,
    /// Largest |potential − (shoulder + basal + gravity + floor)| over all samples [su].
    pub energy_bookkeeping_error: f64,
}

/// The recording the numbers come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RecordingInfo {
    /// True when the file was finished.
    pub finished: bool,
    /// The run's recorded outcome ("completed", "blow-up", …), if recorded.
    pub outcome: Option<String>,
    /// Where reading stopped in a damaged file.
    pub damage: Option<String>,
    /// Observable samples read.
    pub observables: usize,
    /// State frames read.
    pub states: usize,
}

/// The run's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunInfo {
    /// Spec name.
    pub name: String,
    /// Shoulder stiffness ratio α.
    pub alpha: f64,
    /// Initial strain ε.
    pub strain: f64,
    /// Density excess over water (fraction).
    pub density_excess: f64,
    /// Whether gravity acts.
    pub gravity: bool,
    /// Inertial bead mass [su].
    pub bead_mass: f64,
    /// Time step [su].
    pub time_step: f64,
    /// One simulation time unit [ms].
    pub ms_per_time_unit: f64,
    /// One simulation energy unit [J].
    pub joule_per_energy_unit: f64,
}

/// End of contraction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Contraction {
    /// t_c [su], if the contraction ended within the run.
    pub t_c: Option<f64>,
    /// t_c [ms].
    pub t_c_ms: Option<f64>,
    /// Peak tip speed along the body [su/su].
    pub peak_speed: f64,
}

/// The rising phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Rise {
    /// False: "did not rise" (and no τ).
    pub rose: bool,
    /// Height gained from t_c to the end [su].
    pub height_gain: f64,
    /// Completion time t_f [su].
    pub t_f: Option<f64>,
    /// t_f [ms].
    pub t_f_ms: Option<f64>,
    /// Start of the rise t_r (lowest tip height at or after t_c) [su].
    pub t_r: Option<f64>,
    /// Fit of H(t) = a(1 − e^{−(t − t_r)/τ}) + b from t_r to the end.
    pub fit: Option<ExpFit>,
    /// Why there is no fit, when there is none.
    pub fit_failure: Option<String>,
    /// τ [ms].
    pub tau_ms: Option<f64>,
}

/// Energies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Energy {
    /// Stored spring energy at t = 0, E_tot [su].
    pub total_initial: f64,
    /// Shoulder spring energy at t = 0 [su].
    pub shoulder_initial: f64,
    /// Power P = E_tot/τ [su].
    pub power: Option<f64>,
    /// Power in watts.
    pub power_w: Option<f64>,
    /// Eq. 3.4 and E_shoulder(t_c), when both t_c and t_f exist.
    pub threshold: Option<Threshold>,
    /// E_shoulder(t_c) > E_threshold.
    pub shoulder_exceeds_threshold: Option<bool>,
}

/// Junction force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Junction {
    /// |F| at t_c [su].
    pub at_contraction_end: Option<f64>,
    /// Mean |F| over t_c ± window [su].
    pub window_mean: Option<f64>,
    /// Mean axial component over the window [su] (positive: tension).
    pub window_mean_axial: Option<f64>,
    /// The window [t_from, t_to] [su].
    pub window: Option<[f64; 2]>,
    /// Largest |F| over the run [su].
    pub max: f64,
}

/// Bending energy summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Bending {
    /// Shoulder bending stiffness B = YI used [su].
    pub stiffness: f64,
    /// Largest bending energy [su].
    pub peak_energy: f64,
    /// Time of the largest bending energy [su].
    pub peak_time: f64,
    /// The per-frame samples.
    pub samples: Vec<BendingSample>,
}

/// The JSON Schema of [`AnalysisResult`] (written to `schemas/analysis-result.schema.json`).
pub fn schema_json() -> String {
    let mut s =
        serde_json::to_string_pretty(&schemars::schema_for!(AnalysisResult)).unwrap_or_default();
    s.push('\n');
    s
}

/// File name of the result schema under `schemas/`.
pub const SCHEMA_FILE: &str = "analysis-result.schema.json";
