//! The derived units (eq. 2.18–2.32): the correspondence between simulation units and SI,
//! with the intermediate numbers, and the conversions it gives.

use crate::{Estimates, UnitsError, UnitsSpec};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The derived correspondence between simulation units and SI, with the intermediate numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Units {
    /// One simulation length unit in metres.
    pub length_m: f64,
    /// One simulation time unit in seconds.
    pub time_s: f64,
    /// One simulation energy unit in joules.
    pub energy_j: f64,
    /// One simulation mass unit in kilograms (derived: energy·time²/length²).
    pub mass_kg: f64,
    /// Cross-section A of the body wall [m²].
    pub area_m2: f64,
    /// Stored elastic energy E of the real Hydra at the derivation strain [J].
    pub energy_real_j: f64,
    /// Equivalent spring constant k = YA/L of the real Hydra [N/m].
    pub stiffness_real_n_per_m: f64,
    /// Drag coefficient Γ of the real Hydra [N s/m].
    pub drag_real_n_s_per_m: f64,
    /// The dimensionless number ξ (eq. 2.19).
    pub xi: f64,
    /// Stored energy of the model at the derivation strain, ½ k_sim (ε L_sim)² [su].
    pub energy_sim: f64,
    /// Total drag of the model Γ_sim that keeps ξ (eq. 2.28) [su].
    pub drag_sim: f64,
    /// τ = ΓL²/E of the real Hydra [s].
    pub tau_real_s: f64,
    /// τ = ΓL²/E of the model [su].
    pub tau_sim: f64,
    /// Gravitational acceleration in simulation units.
    pub gravity_sim: f64,
    /// Mass of the real Hydra expressed in derived mass units (compare with `sim_mass`).
    pub hydra_mass_in_mass_units: f64,
    /// The inputs, kept for conversions that need them.
    pub spec: UnitsSpec,
}

impl UnitsSpec {
    /// Derives the units (eq. 2.18–2.32) after checking every input.
    pub fn derive(&self) -> Result<Units, UnitsError> {
        self.validate()?;
        Ok(self.derive_unchecked())
    }

    /// The derivation itself, on inputs that are finite and positive.
    pub(crate) fn derive_unchecked(&self) -> Units {
        let l = self.length_m;
        let area =
            std::f64::consts::PI * (self.outer_radius_m.powi(2) - self.inner_radius_m.powi(2));
        let (energy, stiffness, drag) = match self.estimates {
            Estimates::Computed => (
                // eq. 2.20: E = Y V ε²/2 with V = A L
                0.5 * self.young_modulus_pa * area * l * self.strain.powi(2),
                // eq. 2.24: k = Y A / L
                self.young_modulus_pa * area / l,
                // eq. 2.22: Γ = (Γ∥ + Γ⊥)/2 = 3πηL / ln(L/D)
                3.0 * std::f64::consts::PI * self.viscosity_pa_s * l / (l / self.diameter_m).ln(),
            ),
            Estimates::Printed => (
                self.printed_energy_j,
                self.printed_stiffness_n_per_m,
                self.printed_drag_n_s_per_m,
            ),
        };
        let xi = drag * l * l / energy * (stiffness / self.mass_kg).sqrt();
        let energy_sim = 0.5 * self.sim_stiffness * (self.strain * self.sim_length).powi(2);
        let drag_sim = xi * energy_sim
            / (self.sim_length.powi(2) * (self.sim_stiffness / self.sim_mass).sqrt());
        let tau_real = drag * l * l / energy;
        let tau_sim = drag_sim * self.sim_length.powi(2) / energy_sim;
        let time_s = tau_real / tau_sim;
        let length_m = l / self.sim_length;
        let energy_j = energy / energy_sim;
        let mass_kg = energy_j * time_s * time_s / (length_m * length_m);
        Units {
            length_m,
            time_s,
            energy_j,
            mass_kg,
            area_m2: area,
            energy_real_j: energy,
            stiffness_real_n_per_m: stiffness,
            drag_real_n_s_per_m: drag,
            xi,
            energy_sim,
            drag_sim,
            tau_real_s: tau_real,
            tau_sim,
            gravity_sim: self.gravity_m_s2 * time_s * time_s / length_m,
            hydra_mass_in_mass_units: self.mass_kg / mass_kg,
            spec: self.clone(),
        }
    }
}

impl Units {
    /// Effective stiffness of a whole tube [su] for a Young's modulus [Pa]: k = Y A / L is linear
    /// in Y, and the model maps the reference modulus onto the anchor `sim_stiffness`.
    pub fn stiffness_for_young(&self, young_pa: f64) -> f64 {
        self.spec.sim_stiffness * young_pa / self.spec.young_modulus_pa
    }

    /// Converts a simulation time to seconds.
    pub fn seconds(&self, t_sim: f64) -> f64 {
        t_sim * self.time_s
    }

    /// A radius or length in metres expressed in simulation length units.
    pub fn length_to_sim(&self, metres: f64) -> f64 {
        metres / self.length_m
    }
}
