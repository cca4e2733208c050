//! The checks before the derivation: each input inside its physical window, then every
//! derived quantity finite, blamed on the input that made it fail.

use crate::{Units, UnitsError, UnitsSpec};

/// The physical window of each input: (field, lowest, highest, why). Far outside these the
/// derivation still gives numbers, but they describe no animal and no fluid, and their
/// products (ξ has L² E⁻¹ √(k/M)) leave the range where f64 arithmetic means anything.
const WINDOWS: [(&str, f64, f64, &str); 14] = [
    (
        "length_m",
        1e-5,
        1.0,
        "a body between 10 µm and 1 m (the Hydra: 5 mm)",
    ),
    (
        "diameter_m",
        1e-7,
        1.0,
        "a body diameter between 0.1 µm and 1 m",
    ),
    (
        "outer_radius_m",
        1e-7,
        1.0,
        "a wall radius between 0.1 µm and 1 m",
    ),
    (
        "mass_kg",
        1e-15,
        1e3,
        "an organism between 1 pg and 1 t (the Hydra: 0.1 mg)",
    ),
    (
        "viscosity_pa_s",
        1e-6,
        1e4,
        "between a gas (1e-5 Pa s) and a glass-forming melt (1e4 Pa s); water: 1e-3",
    ),
    (
        "young_modulus_pa",
        1e-2,
        1e10,
        "between a gel (Pa) and bone (1e10 Pa); Hydra tissue: 1e2 to 1e3 Pa",
    ),
    (
        "strain",
        1e-3,
        10.0,
        "a strain between 0.1 % and 10 times the length",
    ),
    (
        "gravity_m_s2",
        1e-3,
        100.0,
        "between 1e-3 and 100 m/s² (the Earth: 9.8)",
    ),
    (
        "printed_energy_j",
        1e-20,
        1.0,
        "an elastic energy between 1e-20 J and 1 J (eq. 2.21: 6e-8 J)",
    ),
    (
        "printed_stiffness_n_per_m",
        1e-10,
        1e6,
        "a spring constant between 1e-10 and 1e6 N/m (eq. 2.24: 5e-3)",
    ),
    (
        "printed_drag_n_s_per_m",
        1e-15,
        1.0,
        "a drag coefficient between 1e-15 and 1 N s/m (eq. 2.22: 1.2e-5)",
    ),
    (
        "sim_length",
        1e-2,
        1e4,
        "a model length between 0.01 and 1e4 su (the thesis: 30)",
    ),
    (
        "sim_stiffness",
        1e-6,
        1e6,
        "a model stiffness between 1e-6 and 1e6 su (the thesis: 20)",
    ),
    (
        "sim_mass",
        1e-6,
        1e6,
        "a model mass between 1e-6 and 1e6 su (the thesis: 500)",
    ),
];

impl UnitsSpec {
    /// Every input as (field, value), in the order of [`WINDOWS`].
    fn inputs(&self) -> [(&'static str, f64); 14] {
        [
            ("length_m", self.length_m),
            ("diameter_m", self.diameter_m),
            ("outer_radius_m", self.outer_radius_m),
            ("mass_kg", self.mass_kg),
            ("viscosity_pa_s", self.viscosity_pa_s),
            ("young_modulus_pa", self.young_modulus_pa),
            ("strain", self.strain),
            ("gravity_m_s2", self.gravity_m_s2),
            ("printed_energy_j", self.printed_energy_j),
            ("printed_stiffness_n_per_m", self.printed_stiffness_n_per_m),
            ("printed_drag_n_s_per_m", self.printed_drag_n_s_per_m),
            ("sim_length", self.sim_length),
            ("sim_stiffness", self.sim_stiffness),
            ("sim_mass", self.sim_mass),
        ]
    }

    /// A copy with one input set to `value`.
    fn with(&self, field: &str, value: f64) -> Self {
        let mut s = self.clone();
        let slot = match field {
            "length_m" => &mut s.length_m,
            "diameter_m" => &mut s.diameter_m,
            "outer_radius_m" => &mut s.outer_radius_m,
            "inner_radius_m" => &mut s.inner_radius_m,
            "mass_kg" => &mut s.mass_kg,
            "viscosity_pa_s" => &mut s.viscosity_pa_s,
            "young_modulus_pa" => &mut s.young_modulus_pa,
            "strain" => &mut s.strain,
            "gravity_m_s2" => &mut s.gravity_m_s2,
            "printed_energy_j" => &mut s.printed_energy_j,
            "printed_stiffness_n_per_m" => &mut s.printed_stiffness_n_per_m,
            "printed_drag_n_s_per_m" => &mut s.printed_drag_n_s_per_m,
            "sim_length" => &mut s.sim_length,
            "sim_stiffness" => &mut s.sim_stiffness,
            _ => &mut s.sim_mass,
        };
        *slot = value;
        s
    }

    /// Checks every input: finite and positive, the geometry consistent, every derived quantity
    /// finite and positive (an error names the input that made it fail), then each input inside
    /// its physical window.
    pub fn validate(&self) -> Result<(), UnitsError> {
        for (field, value) in self.inputs() {
            if !(value.is_finite() && value > 0.0) {
                return Err(UnitsError {
                    field,
                    value,
                    allowed: "a finite number > 0".into(),
                });
            }
        }
        if !(self.inner_radius_m.is_finite()
            && self.inner_radius_m >= 0.0
            && self.inner_radius_m < self.outer_radius_m)
        {
            return Err(UnitsError {
                field: "inner_radius_m",
                value: self.inner_radius_m,
                allowed: "0 <= inner_radius_m < outer_radius_m".into(),
            });
        }
        if self.length_m <= self.diameter_m {
            return Err(UnitsError {
                field: "diameter_m",
                value: self.diameter_m,
                allowed: "smaller than length_m (slender-body drag needs L > D)".into(),
            });
        }
        self.check_derived()?;
        for ((field, value), (_, lo, hi, why)) in self.inputs().into_iter().zip(WINDOWS) {
            if !(lo..=hi).contains(&value) {
                return Err(UnitsError {
                    field,
                    value,
                    allowed: format!("a number in [{lo:e}, {hi:e}]: {why}"),
                });
            }
        }
        Ok(())
    }

    /// The derived quantities, each with the inputs it is computed from: checked right after
    /// the derivation so that an error can name an input instead of a derived name.
    fn derived_with_inputs(u: &Units) -> [(&'static str, f64, &'static [&'static str]); 9] {
        const ESTIMATES: &[&str] = &[
            "length_m",
            "diameter_m",
            "outer_radius_m",
            "inner_radius_m",
            "viscosity_pa_s",
            "young_modulus_pa",
            "strain",
            "printed_energy_j",
            "printed_stiffness_n_per_m",
            "printed_drag_n_s_per_m",
        ];
        const XI: &[&str] = &[
            "length_m",
            "mass_kg",
            "diameter_m",
            "outer_radius_m",
            "inner_radius_m",
            "viscosity_pa_s",
            "young_modulus_pa",
            "strain",
            "printed_energy_j",
            "printed_stiffness_n_per_m",
            "printed_drag_n_s_per_m",
        ];
        const SIM: &[&str] = &["sim_length", "sim_stiffness", "sim_mass", "strain"];
        const ALL: &[&str] = &[
            "length_m",
            "mass_kg",
            "diameter_m",
            "outer_radius_m",
            "inner_radius_m",
            "viscosity_pa_s",
            "young_modulus_pa",
            "strain",
            "printed_energy_j",
            "printed_stiffness_n_per_m",
            "printed_drag_n_s_per_m",
            "sim_length",
            "sim_stiffness",
            "sim_mass",
            "gravity_m_s2",
        ];
        [
            ("the stored energy E", u.energy_real_j, ESTIMATES),
            ("the drag coefficient Γ", u.drag_real_n_s_per_m, ESTIMATES),
            ("ξ (eq. 2.19)", u.xi, XI),
            ("the model's stored energy", u.energy_sim, SIM),
            ("the model's total drag Γ_sim", u.drag_sim, ALL),
            ("the time unit", u.time_s, ALL),
            ("the energy unit", u.energy_j, ALL),
            ("the mass unit", u.mass_kg, ALL),
            ("g in simulation units", u.gravity_sim, ALL),
        ]
    }

    /// Every derived quantity finite and > 0; a failure is blamed on the inputs that, each put
    /// back alone to the thesis's value ([`UnitsSpec::default`]), make that quantity good again
    /// (all its inputs when no single one does).
    fn check_derived(&self) -> Result<(), UnitsError> {
        let good = |v: f64| v.is_finite() && v > 0.0;
        let u = self.derive_unchecked();
        for (name, derived_value, inputs) in Self::derived_with_inputs(&u) {
            if good(derived_value) {
                continue;
            }
            let reference = UnitsSpec::default();
            let of = |s: &UnitsSpec| {
                let u = s.derive_unchecked();
                Self::derived_with_inputs(&u)
                    .into_iter()
                    .find(|(n, _, _)| *n == name)
                    .map_or(f64::NAN, |(_, v, _)| v)
            };
            let culprits: Vec<&'static str> = inputs
                .iter()
                .copied()
                .filter(|f| {
                    let thesis = reference.inputs_with_inner();
                    let put_back = thesis.iter().find(|(n, _)| n == f).map(|(_, v)| *v);
                    put_back.is_some_and(|v| good(of(&self.with(f, v))))
                })
                .collect();
            let blamed = if culprits.is_empty() {
                inputs.to_vec()
            } else {
                culprits
            };
            let field = blamed[0];
            let value = self
                .inputs_with_inner()
                .iter()
                .find(|(n, _)| *n == field)
                .map_or(f64::NAN, |(_, v)| *v);
            return Err(UnitsError {
                field,
                value,
                allowed: format!(
                    "a value for which {name}, derived from {}, is a finite number > 0 (it is {value_derived:e}); change {}",
                    inputs
                        .iter()
                        .map(|f| format!("units.{f}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    blamed
                        .iter()
                        .map(|f| format!("units.{f}"))
                        .collect::<Vec<_>>()
                        .join(" or "),
                    value_derived = derived_value,
                ),
            });
        }
        Ok(())
    }

    /// The inputs plus the inner radius, for blaming.
    fn inputs_with_inner(&self) -> Vec<(&'static str, f64)> {
        let mut v = self.inputs().to_vec();
        v.push(("inner_radius_m", self.inner_radius_m));
        v
    }
}
