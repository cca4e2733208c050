//! The threshold energy of eq. 3.4 and the energies it is compared with (sections 3.5–3.6).
//!
//! E_threshold = Σ_i [∫_{t_c}^{t_f} Γ v_i ds_i + m_i g′ h_i(t_f)]. With ds_i = v_i dt the drag
//! term is ∫ Σ_i γ_i |v_i|² dt, the time integral of the recorded drag power (trapezoid rule
//! over the observable samples); the gravity term is the effective-gravity potential of all
//! beads at t_f (heights above the floor plane z = 0).

use crate::trajectory::Observables;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The energies of fig. 3.7.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Threshold {
    /// Drag work from t_c to t_f [su].
    pub drag_work: f64,
    /// Effective-gravity potential at t_f [su].
    pub gravity_potential: f64,
    /// E_threshold = drag work + gravity potential [su].
    pub threshold: f64,
    /// Spring energy stored in the shoulder at t_c [su].
    pub shoulder_energy_at_contraction_end: f64,
}

/// Trapezoid integral of the drag power over samples `from..=to`.
pub fn drag_work(series: &[Observables], from: usize, to: usize) -> f64 {
    if to <= from || to >= series.len() {
        return 0.0;
    }
    series[from..=to]
        .windows(2)
        .map(|w| 0.5 * (w[0].drag_power + w[1].drag_power) * (w[1].time - w[0].time))
        .sum()
}

/// Eq. 3.4 between sample indices `c` (t_c) and `f` (t_f).
pub fn threshold(series: &[Observables], c: usize, f: usize) -> Threshold {
    let drag = drag_work(series, c, f);
    let gravity = series[f].potential_gravity;
    Threshold {
        drag_work: drag,
        gravity_potential: gravity,
        threshold: drag + gravity,
        shoulder_energy_at_contraction_end: series[c].potential_shoulder,
    }
}
