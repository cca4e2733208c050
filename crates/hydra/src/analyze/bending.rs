//! Bending energy of the shoulder (appendix A): U = YIL/2R², with R from the least-squares circle
//! through the shoulder's ring centres (eq. A.3–A.5), per recorded state.
//!
//! The ring centres are projected on the x–z plane (the plane of the pose and of the motion).
//! YI is the shoulder's bending stiffness B, taken from the network itself: for a thin-walled
//! tube B = EA r²/2 with EA = a Σ k (a/l₀)² over the axial and diagonal springs of one shoulder
//! segment (a the ring spacing, r the radius). (Eq. 1.2's I = π(r₁² − r₂²)/64 is not an area
//! moment; the network's own B avoids it.) L is the shoulder's unstretched length.

use crate::network::{Family, Network};
use crate::trajectory::StateFrame;
use analyze::fit::circle::{CircleFit, fit_circle};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// One frame's bending measurement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BendingSample {
    /// Time [su].
    pub time: f64,
    /// The fitted circle.
    pub circle: CircleFit,
    /// U = B L / 2R² [su].
    pub energy: f64,
}

/// Bending stiffness B of the shoulder (affine thin-wall estimate from its springs).
pub fn shoulder_bending_stiffness(net: &Network) -> f64 {
    let a = net.report.length / f64::from(net.rings - 1);
    let ea: f64 = net
        .springs
        .iter()
        .filter(|s| {
            matches!(s.family, Family::Axial | Family::Diagonal) && net.ring_of(s.i as usize) == 0
        })
        .map(|s| s.stiffness * (a / s.rest_length).powi(2))
        .sum::<f64>()
        * a;
    ea * net.report.radius.powi(2) / 2.0
}

/// Bending energy of every state frame.
pub fn series(net: &Network, states: &[StateFrame]) -> Vec<BendingSample> {
    let b = shoulder_bending_stiffness(net);
    let length = net.report.length * f64::from(net.shoulder_rings - 1) / f64::from(net.rings - 1);
    states
        .iter()
        .map(|frame| {
            let centres: Vec<[f64; 2]> = (0..net.shoulder_rings)
                .map(|r| {
                    let beads = net.ring_beads(r);
                    let n = beads.len() as f64;
                    let (x, z) = beads.fold((0.0, 0.0), |(x, z), i| {
                        (x + frame.x[i][0] / n, z + frame.x[i][2] / n)
                    });
                    [x, z]
                })
                .collect();
            let circle = fit_circle(&centres);
            BendingSample {
                time: frame.time,
                circle,
                energy: 0.5 * b * length * circle.curvature.powi(2),
            }
        })
        .collect()
}
