//! "Stands inverted": the one criterion used everywhere (CLI summary, sweeps, phase diagrams).
//!
//! The head ring is clamped at the shoulder angle θ, so a perfectly straight tube would put the
//! basal tip at H_straight = z_head + L₀ sin θ (about 0.73 L₀ for θ = 45°, counting the head
//! ring's height). The Hydra *stands inverted* when the basal tip's height stays at or above
//! `stand_fraction · H_straight` during the last `stand_hold` of the run. A run shorter than
//! the hold cannot qualify.

use crate::network::Network;
use crate::trajectory::Observables;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The verdict and the numbers behind it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StandVerdict {
    /// True when the Hydra stands inverted by the criterion.
    pub stands: bool,
    /// Height of the straight tube's tip, H_straight [su].
    pub straight_height: f64,
    /// Threshold height stand_fraction · H_straight [su].
    pub threshold: f64,
    /// Lowest tip height during the hold window [su].
    pub min_height_in_hold: f64,
    /// Final tip height [su].
    pub final_height: f64,
}

/// Height the basal tip would have if the tube were straight along the clamped head's axis.
pub fn straight_height(net: &Network) -> f64 {
    let c0 = super::geometry::ring_centres(net, &net.positions);
    let axis = [
        c0[1][0] - c0[0][0],
        c0[1][1] - c0[0][1],
        c0[1][2] - c0[0][2],
    ];
    let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    c0[0][2] + net.report.length * axis[2] / norm
}

/// Applies the criterion to a run's observables.
pub fn verdict(net: &Network, series: &[Observables]) -> StandVerdict {
    let h = straight_height(net);
    let threshold = net.criteria.stand_fraction * h;
    let end = series.last().map_or(0.0, |s| s.time);
    let start = series.first().map_or(0.0, |s| s.time);
    let long_enough = end - start >= net.criteria.stand_hold;
    let window = series
        .iter()
        .filter(|s| s.time >= end - net.criteria.stand_hold);
    let min_h = window.map(|s| s.tip_height).fold(f64::INFINITY, f64::min);
    let final_h = series.last().map_or(f64::NAN, |s| s.tip_height);
    StandVerdict {
        stands: long_enough && min_h.is_finite() && min_h >= threshold,
        straight_height: h,
        threshold,
        min_height_in_hold: min_h,
        final_height: final_h,
    }
}
