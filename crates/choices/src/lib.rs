//! The engine's choices of method, one definition each.
//!
//! A spec names them (their snake-case names are the spec's values), a built system carries
//! them (postcard stores the variant's index, so the order of the variants is part of the
//! network and checkpoint formats: append, never reorder), and `integrate` obeys them. No
//! layer has a copy of its own to convert between.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Which forces enter the damped velocity Verlet's velocity update (eq. 2.17 / B.14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ForceIndices {
    /// F_n + F_{n+1}: what appendix B's derivation gives (the trapezoidal rule, second order).
    Corrected,
    /// F_{n−1} + F_n: as printed (a one-step lag; first order).
    AsPrinted,
}

/// Cut-off treatment of a pair potential.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CutoffShift {
    /// Plain truncation: V and F jump at r_c.
    None,
    /// Energy shifted to zero at the cut-off (V − V(r_c)): V is continuous, F jumps.
    Energy,
    /// Energy and force shifted to zero at the cut-off (V − V(r_c) − (r − r_c)V′(r_c)).
    Force,
}

/// Where the Langevin friction and noise take their reference velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum FrictionReference {
    /// The implicit solvent is at rest (friction −Γv): it drags the imposed flow.
    Rest,
    /// The implicit solvent moves with the layer's mean flow (friction −Γ(v − u_L)).
    LayerFlow,
}

/// What the layer thermostat rescales.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ThermostatMode {
    /// No layer thermostat (Langevin only).
    Off,
    /// Eq. 5.6–5.8 as printed: whole velocities rescaled (damps the flow).
    AsPrinted,
    /// Velocities relative to the layer's mean flow rescaled (the flow is kept).
    Relative,
}
