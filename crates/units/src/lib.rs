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

mod checks;
mod derive;
mod error;
mod inputs;
mod table;
#[cfg(test)]
mod tests;

pub use derive::Units;
pub use error::UnitsError;
pub use inputs::{Estimates, UnitsSpec};
pub use table::TableRow;
