//! Non-linear least squares for the rising phase, z(s) = a(1 − e^{−s/τ}) + b with s = t − t₀
//! (section 3.1; the thesis prints e^{t/τ}, a sign slip: the solution of eq. 3.1 decays).
//!
//! Levenberg–Marquardt on the parameters (a, b, k = 1/τ), analytic Jacobian
//! ∂z/∂a = 1 − e^{−ks}, ∂z/∂b = 1, ∂z/∂k = a s e^{−ks}; each step solves
//! (JᵀJ + λ diag JᵀJ) δ = Jᵀr with faer's Cholesky factorisation. The uncertainty of the
//! parameters is the usual σ² (JᵀJ)⁻¹ with σ² = RSS/(n − 3); σ_τ = σ_k/k².

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{Mat, Side};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A successful fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ExpFit {
    /// Amplitude a.
    pub a: f64,
    /// Offset b (the value at s = 0).
    pub b: f64,
    /// Time constant τ [same unit as t].
    pub tau: f64,
    /// Standard error of a.
    pub a_sigma: f64,
    /// Standard error of b.
    pub b_sigma: f64,
    /// Standard error of τ.
    pub tau_sigma: f64,
    /// Coefficient of determination R².
    pub r_squared: f64,
    /// Root-mean-square residual.
    pub rms_residual: f64,
    /// Number of points fitted.
    pub points: usize,
    /// Levenberg–Marquardt iterations used.
    pub iterations: usize,
}

/// Why data could not be fitted by a rising exponential.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize, JsonSchema)]
pub enum FitFailure {
    /// Fewer than five points.
    #[error("too few points ({0}) for a three-parameter fit")]
    TooFewPoints(usize),
    /// The iteration did not settle.
    #[error("Levenberg-Marquardt did not converge in {0} iterations")]
    NoConvergence(usize),
    /// The data are not described by a saturating exponential.
    #[error("not exponential: {0}")]
    NotExponential(String),
}

/// Acceptance thresholds of a fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Acceptance {
    /// Smallest R² accepted.
    pub min_r_squared: f64,
    /// τ larger than this multiple of the data span means no curvature was seen.
    pub max_tau_over_span: f64,
    /// Largest relative uncertainty σ_τ/τ accepted.
    pub max_relative_sigma: f64,
}

impl Default for Acceptance {
    fn default() -> Self {
        Self {
            min_r_squared: 0.95,
            max_tau_over_span: 3.0,
            max_relative_sigma: 0.25,
        }
    }
}

fn model(p: [f64; 3], s: f64) -> f64 {
    p[0] * (1.0 - (-p[2] * s).exp()) + p[1]
}

fn rss(p: [f64; 3], s: &[f64], z: &[f64]) -> f64 {
    s.iter()
        .zip(z)
        .map(|(&si, &zi)| (zi - model(p, si)).powi(2))
        .sum()
}

/// Normal matrix JᵀJ and gradient Jᵀr at p.
fn normal(p: [f64; 3], s: &[f64], z: &[f64]) -> (Mat<f64>, Mat<f64>) {
    let mut jtj = Mat::<f64>::zeros(3, 3);
    let mut jtr = Mat::<f64>::zeros(3, 1);
    for (&si, &zi) in s.iter().zip(z) {
        let e = (-p[2] * si).exp();
        let j = [1.0 - e, 1.0, p[0] * si * e];
        let r = zi - model(p, si);
        for a in 0..3 {
            jtr[(a, 0)] += j[a] * r;
            for b in 0..3 {
                jtj[(a, b)] += j[a] * j[b];
            }
        }
    }
    (jtj, jtr)
}

/// Fits z(s) = a(1 − e^{−s/τ}) + b to samples (s_i, z_i), s measured from the fit's start.
pub fn fit_rise(s: &[f64], z: &[f64], accept: Acceptance) -> Result<ExpFit, FitFailure> {
    let n = s.len().min(z.len());
    if n < 5 {
        return Err(FitFailure::TooFewPoints(n));
    }
    let (s, z) = (&s[..n], &z[..n]);
    let span = s[n - 1] - s[0];
    let (z0, z1) = (z[0], z[n - 1]);
    // start: b = first value, a = last − first, τ = time to 63 % of the change
    let target = z0 + 0.632 * (z1 - z0);
    let t63 = s
        .iter()
        .zip(z)
        .find(|(_, zi)| {
            if z1 >= z0 {
                **zi >= target
            } else {
                **zi <= target
            }
        })
        .map(|(si, _)| *si);
    let tau0 = t63
        .filter(|t| *t > 0.0)
        .unwrap_or(span / 3.0)
        .max(span * 1e-3);
    let mut p = [z1 - z0, z0, 1.0 / tau0];
    let mut cost = rss(p, s, z);
    let mut lambda = 1e-3;
    let max_iter = 500;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < max_iter {
        iterations += 1;
        let (jtj, jtr) = normal(p, s, z);
        let mut a = jtj.clone();
        for d in 0..3 {
            a[(d, d)] += lambda * jtj[(d, d)].max(1e-300);
        }
        let Ok(llt) = a.llt(Side::Lower) else {
            lambda *= 10.0;
            continue;
        };
        let delta = llt.solve(&jtr);
        let trial = [
            p[0] + delta[(0, 0)],
            p[1] + delta[(1, 0)],
            p[2] + delta[(2, 0)],
        ];
        let trial_cost = rss(trial, s, z);
        if trial_cost.is_finite() && trial_cost <= cost {
            let improvement = (cost - trial_cost) / cost.max(f64::MIN_POSITIVE);
            p = trial;
            cost = trial_cost;
            lambda = (lambda / 10.0).max(1e-12);
            let step = (0..3)
                .map(|k| (delta[(k, 0)] / p[k].abs().max(1e-12)).abs())
                .fold(0.0, f64::max);
            if improvement < 1e-14 || step < 1e-12 {
                converged = true;
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e12 {
                converged = true; // no further decrease is possible: at a minimum
                break;
            }
        }
    }
    if !converged {
        // a drift towards k → 0 (a → ∞) is the signature of data without saturation
        if p[2].is_nan() || p[2] <= 0.0 || 1.0 / p[2] > accept.max_tau_over_span * span {
            return Err(FitFailure::NotExponential(format!(
                "the fit drifts towards tau = {:.3e} (no saturation within the data span {span:.4e})",
                1.0 / p[2]
            )));
        }
        return Err(FitFailure::NoConvergence(iterations));
    }
    let mean = z.iter().sum::<f64>() / n as f64;
    let tss: f64 = z.iter().map(|zi| (zi - mean).powi(2)).sum();
    let r_squared = if tss > 0.0 { 1.0 - cost / tss } else { 0.0 };
    let k = p[2];
    if k.is_nan() || k <= 0.0 {
        return Err(FitFailure::NotExponential(format!(
            "the fitted rate 1/tau = {k} is not positive"
        )));
    }
    let tau = 1.0 / k;
    if tau > accept.max_tau_over_span * span {
        return Err(FitFailure::NotExponential(format!(
            "tau = {tau:.4e} is longer than {} x the data span {span:.4e}: no saturation was seen",
            accept.max_tau_over_span
        )));
    }
    if r_squared < accept.min_r_squared {
        return Err(FitFailure::NotExponential(format!(
            "R^2 = {r_squared:.4} below {}",
            accept.min_r_squared
        )));
    }
    let sigma2 = cost / (n as f64 - 3.0);
    let (jtj, _) = normal(p, s, z);
    let cov = match jtj.llt(Side::Lower) {
        Ok(l) => l.inverse(),
        Err(_) => {
            return Err(FitFailure::NotExponential(
                "the parameters are not determined (singular normal matrix)".into(),
            ));
        }
    };
    let sd = |i: usize| (sigma2 * cov[(i, i)]).max(0.0).sqrt();
    let tau_sigma = sd(2) / (k * k);
    if tau_sigma > accept.max_relative_sigma * tau {
        return Err(FitFailure::NotExponential(format!(
            "tau = {tau:.4e} +- {tau_sigma:.2e} is not determined"
        )));
    }
    Ok(ExpFit {
        a: p[0],
        b: p[1],
        tau,
        a_sigma: sd(0),
        b_sigma: sd(1),
        tau_sigma,
        r_squared,
        rms_residual: (cost / n as f64).sqrt(),
        points: n,
        iterations,
    })
}
