//! Table 2.2 of the thesis, recomputed from the derived units, and its rendering.

use crate::Units;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

impl Units {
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
