//! Simulation units of the Hydra model, derived in code from the thesis's Table 2.1.
//!
//! Section 2.6 of the thesis fixes the simulation units by two conditions:
//!
//! 1. the dimensionless number ξ = Γ L² √(k/M) / E (eq. 2.19) is the same for the real Hydra
//!    and the model (eq. 2.25–2.28), which fixes the model's total drag Γ_sim;
//! 2. the time scale τ = Γ L² / E (eq. 2.29) is the same physical time in both (eq. 2.30–2.32).
//!
//! The model's anchors are its unstretched length (30 su), the effective stiffness of the whole
//! tube at the reference Young's modulus (20 su) and its mass (500 beads of mass 1). From these
//! the length, energy and time units follow; the mass unit is then *derived* as energy·time²/length²
//! (the thesis prints 2·10⁻⁷ kg in Table 2.2, which is the derived value in grams, not kilograms:
//! see `docs/model.md`).

// Field docs carry units in brackets (`[su]`, `[σ]`); they are text, and they also become the
// JSON Schema descriptions, so they are not escaped for rustdoc.
#![allow(rustdoc::broken_intra_doc_links)]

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

/// An input of the derivation that is out of its physical range, or whose derived quantities
/// are not finite: `field` is always an input (the one to change), never a derived name.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitsError {
    /// Field name inside the `units` table.
    pub field: &'static str,
    /// The offending value.
    pub value: f64,
    /// What is allowed.
    pub allowed: String,
}

impl std::fmt::Display for UnitsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "units.{} = {} is not allowed: {}",
            self.field, self.value, self.allowed
        )
    }
}

impl std::error::Error for UnitsError {}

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

    /// Derives the units (eq. 2.18–2.32) after checking every input.
    pub fn derive(&self) -> Result<Units, UnitsError> {
        self.validate()?;
        Ok(self.derive_unchecked())
    }

    /// The derivation itself, on inputs that are finite and positive.
    fn derive_unchecked(&self) -> Units {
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

    /// Table 2.2 of the thesis, recomputed, as rows of (dimension, derived SI value, unit, printed).
    pub fn table(&self) -> Vec<TableRow> {
        vec![
            TableRow::new("Length [L]", self.length_m, "m", 0.17e-3),
            TableRow::new("Mass [M]", self.mass_kg, "kg", 2.0e-7),
            TableRow::new("Time [T]", self.time_s, "s", 0.91e-3),
            TableRow::new("Energy [E]", self.energy_j, "J", f64::NAN),
            TableRow::new("Force [F]", self.energy_j / self.length_m, "N", f64::NAN),
        ]
    }

    /// A human-readable rendering of the derivation and Table 2.2.
    pub fn render(&self) -> String {
        let mut s = String::new();
        let push = |s: &mut String, line: String| {
            s.push_str(&line);
            s.push('\n');
        };
        push(
            &mut s,
            format!("estimates: {:?}", self.spec.estimates).to_lowercase(),
        );
        push(
            &mut s,
            format!("cross-section A        = {:.4e} m^2", self.area_m2),
        );
        push(
            &mut s,
            format!(
                "stored energy E        = {:.4e} J   (thesis eq. 2.21: ~6e-8 J)",
                self.energy_real_j
            ),
        );
        push(
            &mut s,
            format!(
                "equivalent spring k    = {:.4e} N/m (thesis eq. 2.24: ~0.5e-2 N/m)",
                self.stiffness_real_n_per_m
            ),
        );
        push(
            &mut s,
            format!(
                "drag Gamma             = {:.4e} N s/m (thesis eq. 2.22: ~1.2e-5)",
                self.drag_real_n_s_per_m
            ),
        );
        push(
            &mut s,
            format!(
                "xi                     = {:.4}       (thesis eq. 2.25: ~1.1)",
                self.xi
            ),
        );
        push(
            &mut s,
            format!(
                "E_sim                  = {:.1} su    (thesis: 9000)",
                self.energy_sim
            ),
        );
        push(
            &mut s,
            format!(
                "Gamma_sim              = {:.3} su    (thesis eq. 2.28: ~55)",
                self.drag_sim
            ),
        );
        push(
            &mut s,
            format!(
                "Gamma_sim per bead     = {:.5} su  (thesis: ~0.11; 500 beads)",
                self.drag_sim / self.spec.sim_mass
            ),
        );
        push(
            &mut s,
            format!(
                "tau_sim                = {:.4} su    (thesis eq. 2.30: 5.5)",
                self.tau_sim
            ),
        );
        push(
            &mut s,
            format!(
                "tau_real               = {:.4e} s   (thesis eq. 2.31: 5e-3)",
                self.tau_real_s
            ),
        );
        push(
            &mut s,
            format!(
                "1 s                    = {:.4e} su  (thesis eq. 2.32: 1.1e3)",
                1.0 / self.time_s
            ),
        );
        push(
            &mut s,
            format!("g                      = {:.5} su", self.gravity_sim),
        );
        push(
            &mut s,
            format!(
                "Hydra mass M           = {:.2} mass units (model uses {})",
                self.hydra_mass_in_mass_units, self.spec.sim_mass
            ),
        );
        push(&mut s, String::new());
        push(&mut s, "Table 2.2 (recomputed)".to_string());
        push(
            &mut s,
            format!(
                "{:<12} {:>10} {:>14} {:>14}",
                "dimension", "sim units", "SI (derived)", "SI (printed)"
            ),
        );
        for row in self.table() {
            let printed = if row.printed.is_nan() {
                "-".to_string()
            } else {
                format!("{:.3e} {}", row.printed, row.unit)
            };
            push(
                &mut s,
                format!(
                    "{:<12} {:>10} {:>10.3e} {:<3} {:>14}",
                    row.dimension, 1, row.si, row.unit, printed
                ),
            );
        }
        s
    }
}

/// One row of Table 2.2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TableRow {
    /// The dimension, e.g. "Length [L]".
    pub dimension: String,
    /// One simulation unit of this dimension in SI.
    pub si: f64,
    /// The SI unit symbol.
    pub unit: String,
    /// The value Table 2.2 prints (NaN where it prints none).
    pub printed: f64,
}

impl TableRow {
    fn new(dimension: &str, si: f64, unit: &str, printed: f64) -> Self {
        Self {
            dimension: dimension.into(),
            si,
            unit: unit.into(),
            printed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_estimates_reproduce_the_thesis_numbers() {
        let u = UnitsSpec::default().derive().expect("default units derive");
        // eq. 2.25: xi ≈ 1.1; eq. 2.28: Γ_sim ≈ 55; eq. 2.32: 1 s ≈ 1.1e3 su; Table 2.2 length.
        assert!((u.xi - 1.12).abs() < 0.01, "xi = {}", u.xi);
        assert!((u.drag_sim - 55.9).abs() < 0.5, "drag_sim = {}", u.drag_sim);
        assert!(
            (1.0 / u.time_s - 1.1e3).abs() < 0.05e3,
            "1 s = {} su",
            1.0 / u.time_s
        );
        assert!((u.length_m - 0.1667e-3).abs() < 1e-7);
        // the derived mass unit is 2e-10 kg: Table 2.2's "2e-7 kg" is grams.
        assert!(
            (u.mass_kg - 2.0e-10).abs() < 0.2e-10,
            "mass unit {}",
            u.mass_kg
        );
    }

    #[test]
    fn computed_estimates_are_self_consistent() {
        let spec = UnitsSpec {
            estimates: Estimates::Computed,
            ..UnitsSpec::default()
        };
        let u = spec.derive().expect("derive");
        // With exact estimates, k = 2E/(εL)², so the derived mass of the real Hydra equals the
        // model's mass anchor exactly: the unit system closes.
        assert!((u.hydra_mass_in_mass_units - spec.sim_mass).abs() < 1e-9 * spec.sim_mass);
        let k_units = u.stiffness_real_n_per_m * u.length_m.powi(2) / u.energy_j;
        assert!((k_units - spec.sim_stiffness).abs() < 1e-9);
    }

    #[test]
    fn a_derived_quantity_that_fails_names_the_input_that_made_it_fail() {
        // 1e300 m passes the finite-and-positive check; ξ = Γ L² … overflows. The error names
        // units.length_m, the one input whose thesis value makes ξ finite again.
        let spec = UnitsSpec {
            length_m: 1e300,
            ..UnitsSpec::default()
        };
        let err = spec.derive().expect_err("xi overflows");
        assert_eq!(err.field, "length_m", "{err}");
        assert!(
            err.allowed.contains("ξ") && err.allowed.contains("change units.length_m"),
            "{err}"
        );
        // the same overflow from the energy side names the printed energy instead
        let spec = UnitsSpec {
            printed_energy_j: 1e-320,
            ..UnitsSpec::default()
        };
        let err = spec.derive().expect_err("xi overflows");
        assert_eq!(err.field, "printed_energy_j", "{err}");
    }

    #[test]
    fn inputs_far_outside_any_physical_range_are_refused() {
        for (spec, field) in [
            (
                UnitsSpec {
                    length_m: 2.0,
                    ..UnitsSpec::default()
                },
                "length_m",
            ),
            (
                UnitsSpec {
                    sim_stiffness: 1e200,
                    ..UnitsSpec::default()
                },
                "sim_stiffness",
            ),
            (
                UnitsSpec {
                    viscosity_pa_s: 1e9,
                    ..UnitsSpec::default()
                },
                "viscosity_pa_s",
            ),
        ] {
            assert_eq!(spec.derive().expect_err("out of its window").field, field);
        }
    }

    #[test]
    fn bad_inputs_name_the_field() {
        let spec = UnitsSpec {
            viscosity_pa_s: -1.0,
            ..UnitsSpec::default()
        };
        let err = spec.derive().expect_err("negative viscosity");
        assert_eq!(err.field, "viscosity_pa_s");
        let spec = UnitsSpec {
            inner_radius_m: 2.0e-4,
            ..UnitsSpec::default()
        };
        assert_eq!(
            spec.derive().expect_err("inner > outer").field,
            "inner_radius_m"
        );
    }
}
