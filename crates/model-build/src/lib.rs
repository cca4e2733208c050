//! Spec → built system, one module per model: [`hydra`] (a [`network::hydra::Network`] from a
//! [`spec::hydra::HydraSpec`]: topology, pose, equal-energy normalisation, environment, the
//! step trial; the micelles build in `micelle::build`), and the [`CODE_VERSION`] every built
//! file and run records.
//!
//! Architecture invariant: model-build produces data. It does not integrate (the optional
//! pre-release relaxation is done by the runner) and does no file I/O.

pub mod hydra;

/// The code version recorded in built networks and runs.
pub const CODE_VERSION: &str = concat!(
    "somersault ",
    env!("CARGO_PKG_VERSION"),
    " (",
    env!("SOMERSAULT_GIT"),
    ")"
);
