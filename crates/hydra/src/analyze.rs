//! The Hydra measurements: everything here takes recorded data — a
//! [`record::reader::Recording`] or its [`crate::trajectory::Observables`] series and
//! [`crate::trajectory::StateFrame`]s — plus the network recorded with it, and returns numbers.
//! [`run::analyze`] does all of them and returns an [`result::AnalysisResult`], the versioned
//! JSON of `somersault analyze`.

pub mod bending;
pub mod csv;
pub mod geometry;
pub mod phases;
pub mod result;
pub mod run;
pub mod stand;
pub mod threshold;
