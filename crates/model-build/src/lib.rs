//! The build stage, spec → built system: what every model's build shares, the
//! [`CODE_VERSION`] every built file and run records. Each model builds in its own crate
//! (`hydra::build`: a bead network from a Hydra spec; `micelle::build`: a micelle system).
//!
//! Architecture invariant: model-build knows no model, produces data and does no file I/O.

/// The code version recorded in built networks and runs.
pub const CODE_VERSION: &str = concat!(
    "somersault ",
    env!("CARGO_PKG_VERSION"),
    " (",
    env!("SOMERSAULT_GIT"),
    ")"
);
