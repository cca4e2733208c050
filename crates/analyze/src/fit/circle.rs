//! Least-squares circle through points in a plane (appendix A, eq. A.3–A.5).
//!
//! With u_i = x_i − x̄, v_i = y_i − ȳ and S_uu = Σu², S_uvv = Σuv² etc., the centre
//! (u_c, v_c) solves
//!   [S_uu S_uv; S_uv S_vv] [u_c; v_c] = ½ [S_uuu + S_uvv; S_vvv + S_vuu]
//! and R² = u_c² + v_c² + (S_uu + S_vv)/N. This is the algebraic (Kåsa) fit. Collinear points
//! make the matrix singular: they get an infinite radius, i.e. zero curvature.

use faer::Mat;
use faer::linalg::solvers::Solve;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A fitted circle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CircleFit {
    /// Centre (none when the points are collinear).
    pub centre: Option<[f64; 2]>,
    /// Radius; +∞ when the points are collinear (a straight line).
    #[serde(with = "crate::serde_inf")]
    #[schemars(with = "Option<f64>")]
    pub radius: f64,
    /// Curvature 1/R (0 for collinear points).
    pub curvature: f64,
}

/// Relative size of det(S) below which the points count as collinear.
const COLLINEAR: f64 = 1e-12;

/// Fits a circle to `points` (at least three).
pub fn fit_circle(points: &[[f64; 2]]) -> CircleFit {
    let straight = CircleFit {
        centre: None,
        radius: f64::INFINITY,
        curvature: 0.0,
    };
    let n = points.len();
    if n < 3 {
        return straight;
    }
    let nf = n as f64;
    let xm = points.iter().map(|p| p[0]).sum::<f64>() / nf;
    let ym = points.iter().map(|p| p[1]).sum::<f64>() / nf;
    let (mut suu, mut suv, mut svv, mut suuu, mut suvv, mut svvv, mut svuu) =
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for p in points {
        let (u, v) = (p[0] - xm, p[1] - ym);
        suu += u * u;
        suv += u * v;
        svv += v * v;
        suuu += u * u * u;
        suvv += u * v * v;
        svvv += v * v * v;
        svuu += v * u * u;
    }
    let scale = (suu + svv).powi(2);
    if scale == 0.0 || (suu * svv - suv * suv) <= COLLINEAR * scale {
        return straight;
    }
    let a = Mat::from_fn(2, 2, |i, j| [[suu, suv], [suv, svv]][i][j]);
    let rhs = Mat::from_fn(2, 1, |i, _| 0.5 * [suuu + suvv, svvv + svuu][i]);
    let c = a.partial_piv_lu().solve(&rhs);
    let (uc, vc) = (c[(0, 0)], c[(1, 0)]);
    let r2 = uc * uc + vc * vc + (suu + svv) / nf;
    let radius = r2.sqrt();
    if !radius.is_finite() {
        return straight;
    }
    CircleFit {
        centre: Some([xm + uc, ym + vc]),
        radius,
        curvature: 1.0 / radius,
    }
}
