//! Measurements on recorded runs.
//!
//! Everything here takes recorded data — [`trajectory::Observables`] series and
//! [`trajectory::StateFrame`]s — plus the network's topology, and returns numbers.
//!
//! Architecture invariant: analyze reads recorded data and never calls the integrator.

pub mod geometry;
pub mod stand;
