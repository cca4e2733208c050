//! The inputs of the derivation: Table 2.1 as a spec table (`[units]`), with the thesis's values
//! as defaults.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Where the intermediate estimates of section 2.6 (stored energy, equivalent spring, drag) come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Estimates {
    /// The rounded values the thesis prints (E ≈ 6·10⁻⁸ J, k ≈ 0.5·10⁻² N/m, Γ ≈ 1.2·10⁻⁵ N s/m),
    /// which reproduce its ξ ≈ 1.1, Γ_bead ≈ 0.11 and 1 s ≈ 1.1·10³ su.
    Printed,
    /// The same formulas (eq. 2.20–2.24) evaluated exactly from the inputs.
    Computed,
}

/// Inputs of the unit derivation: Table 2.1 plus the anchors of the model (section 2.6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UnitsSpec {
    /// Body length L of the real Hydra [m]. Table 2.1 prints 5·10⁻⁴ m; eq. 2.21, 2.25 and
    /// chapter 1 use 5 mm, which is what we use.
    pub length_m: f64,
    /// Body diameter D in the drag formula Γ = 3πηL/ln(L/D) [m]. Table 2.1 prints "10⁴ m".
    pub diameter_m: f64,
    /// Outer radius of the body wall used for the cross-section A (eq. 2.21) [m].
    pub outer_radius_m: f64,
    /// Inner radius of the body wall used for the cross-section A (eq. 2.21) [m].
    pub inner_radius_m: f64,
    /// Mass of the real Hydra M [kg] (Table 2.1).
    pub mass_kg: f64,
    /// Viscosity of water η [Pa s] (Table 2.1 prints the unit as Pa).
    pub viscosity_pa_s: f64,
    /// Reference Young's modulus of the unit derivation [Pa] (section 2.6 uses 1000 Pa).
    pub young_modulus_pa: f64,
    /// Strain of the unit derivation (section 2.6 assumes a doubling, ε = 1).
    pub strain: f64,
    /// Gravitational acceleration g [m/s²].
    pub gravity_m_s2: f64,
    /// Which intermediate estimates to use.
    pub estimates: Estimates,
    /// Printed stored energy E [J] (eq. 2.21), used when `estimates = "printed"`.
    pub printed_energy_j: f64,
    /// Printed equivalent spring constant k [N/m] (eq. 2.24), used when `estimates = "printed"`.
    pub printed_stiffness_n_per_m: f64,
    /// Printed drag coefficient Γ [N s/m] (eq. 2.22), used when `estimates = "printed"`.
    pub printed_drag_n_s_per_m: f64,
    /// Model anchor: unstretched length of the model [su] (30 in the thesis).
    pub sim_length: f64,
    /// Model anchor: effective stiffness of the whole tube at `young_modulus_pa` [su] (20).
    pub sim_stiffness: f64,
    /// Model anchor: total mass of the model [su] (500 beads of unit mass).
    pub sim_mass: f64,
}

impl Default for UnitsSpec {
    fn default() -> Self {
        Self {
            length_m: 5.0e-3,
            diameter_m: 1.0e-4,
            outer_radius_m: 1.0e-4,
            inner_radius_m: 0.05e-4,
            mass_kg: 1.0e-7,
            viscosity_pa_s: 1.0e-3,
            young_modulus_pa: 1000.0,
            strain: 1.0,
            gravity_m_s2: 9.8,
            estimates: Estimates::Printed,
            printed_energy_j: 6.0e-8,
            printed_stiffness_n_per_m: 0.5e-2,
            printed_drag_n_s_per_m: 1.2e-5,
            sim_length: 30.0,
            sim_stiffness: 20.0,
            sim_mass: 500.0,
        }
    }
}
