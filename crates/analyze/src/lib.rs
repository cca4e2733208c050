//! Measurements on recorded runs.
//!
//! Everything here takes recorded data — a [`record::reader::Recording`] or its
//! [`trajectory::Observables`] series and [`trajectory::StateFrame`]s — plus the network
//! recorded with it, and returns numbers. [`run::analyze`] does all of them and returns an
//! [`result::AnalysisResult`], the versioned JSON of `somersault analyze`.
//!
//! Architecture invariant: analyze reads recorded data and never calls the integrator.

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
