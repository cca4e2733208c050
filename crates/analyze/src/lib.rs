//! Measurements on recorded runs, one module per model: [`hydra`] (phases, power, energies,
//! junction force, bending, standing, geometric sanity; the versioned result and its CSV
//! series; the micelles' is `micelle::analyze`); the fits every model uses ([`fit`]: faer least
//! squares for circles and exponentials) and the JSON spelling of infinities ([`serde_inf`]).
//!
//! Architecture invariant: analyze reads recorded data and never calls the integrator.

// Field docs carry units in brackets (`[su]`, `[σ]`); they are text, and they also become the
// JSON Schema descriptions, so they are not escaped for rustdoc.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod fit;
pub mod hydra;
pub mod serde_inf;
