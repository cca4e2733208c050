//! Measurements on recorded runs.
//!
//! Everything here takes recorded data — a [`record::reader::Recording`] or its
//! [`trajectory::hydra::Observables`] series and [`trajectory::hydra::StateFrame`]s — plus the network
//! recorded with it, and returns numbers. [`run::analyze`] does all of them and returns an
//! [`result::AnalysisResult`], the versioned JSON of `somersault analyze`.
//!
//! Architecture invariant: analyze reads recorded data and never calls the integrator.

// Field docs carry units in brackets (`[su]`, `[σ]`); they are text, and they also become the
// JSON Schema descriptions, so they are not escaped for rustdoc.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod bending;
pub mod csv;
pub mod fit;
pub mod geometry;
pub mod micelle;
pub mod phases;
pub mod result;
pub mod run;
pub mod serde_inf;
pub mod stand;
pub mod threshold;
