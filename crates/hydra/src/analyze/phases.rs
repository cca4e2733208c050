//! The two phases of the motion: end of contraction t_c and completion t_f (section 3.5).
//!
//! Rules (their thresholds are spec fields, `[analysis]`):
//! - **t_c**: with v_L the tip's velocity along the body's initial direction (central
//!   differences of L(t) = tip x), t_c is the first sample after the peak of |v_L| at which
//!   |v_L| < `contraction_speed_fraction` · peak. The body has stopped shortening.
//! - **t_f**: with H_c = H(t_c) and H_end the final tip height, the rise is H_end − H_c; when it
//!   is smaller than `min_rise_fraction` of the straight-tube height the Hydra *did not rise*.
//!   Otherwise t_f is the first time after t_c with H ≥ H_c + `completion_fraction` · rise.
//! - **rise start t_r**: the lowest tip height at or after t_c (the body may sag a little after
//!   the contraction before the shoulder lifts it); the exponential fit starts there.

use crate::trajectory::Observables;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The phases found in a series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Phases {
    /// Index of the t_c sample, if the contraction ended within the run.
    pub contraction_end_index: Option<usize>,
    /// End of contraction t_c [su].
    pub contraction_end: Option<f64>,
    /// Peak tip speed along the body during contraction [su/su].
    pub peak_contraction_speed: f64,
    /// Height gained from t_c to the end of the run [su].
    pub rise: f64,
    /// True when the rise exceeds the `min_rise_fraction` threshold.
    pub rose: bool,
    /// Index of the t_f sample.
    pub completion_index: Option<usize>,
    /// Completion time t_f [su].
    pub completion: Option<f64>,
    /// Index of the rise start t_r (lowest tip height at or after t_c).
    pub rise_start_index: Option<usize>,
}

/// Finds t_c and t_f in `series` with the given thresholds and straight-tube height.
pub fn find(
    series: &[Observables],
    speed_fraction: f64,
    completion_fraction: f64,
    min_rise: f64,
) -> Phases {
    let n = series.len();
    let mut out = Phases {
        contraction_end_index: None,
        contraction_end: None,
        peak_contraction_speed: 0.0,
        rise: 0.0,
        rose: false,
        completion_index: None,
        completion: None,
        rise_start_index: None,
    };
    if n < 3 {
        return out;
    }
    let speed: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dt = series[b].time - series[a].time;
            if dt > 0.0 {
                ((series[b].tip_x - series[a].tip_x) / dt).abs()
            } else {
                0.0
            }
        })
        .collect();
    let (peak_i, peak) = speed
        .iter()
        .copied()
        .enumerate()
        .fold((0, 0.0), |acc, (i, v)| if v > acc.1 { (i, v) } else { acc });
    out.peak_contraction_speed = peak;
    let Some(c) = (peak_i..n).find(|&i| speed[i] < speed_fraction * peak) else {
        return out;
    };
    out.contraction_end_index = Some(c);
    out.contraction_end = Some(series[c].time);
    let h_c = series[c].tip_height;
    let h_end = series[n - 1].tip_height;
    out.rise = h_end - h_c;
    out.rose = out.rise > min_rise;
    out.rise_start_index =
        (c..n).min_by(|&a, &b| series[a].tip_height.total_cmp(&series[b].tip_height));
    if out.rose {
        let target = h_c + completion_fraction * out.rise;
        if let Some(f) = (c..n).find(|&i| series[i].tip_height >= target) {
            out.completion_index = Some(f);
            out.completion = Some(series[f].time);
        }
    }
    out
}
