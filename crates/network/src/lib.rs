//! The built systems, as plain data, one module per model: [`hydra`] (the bead network:
//! beads, springs with family and region, drag, anchors, external fields, run plan, its file)
//! (the micelles' system is `micelle::system`, in the micelle crate); the one
//! framing every model's files use ([`frame`]: magic, version, payload length and CRC-32, also used by the
//! checkpoints) and the validation of a decoded system ([`check`]).
//!
//! Architecture invariant: this crate knows nothing about specs (TOML) or how a system was
//! built, nor about integration algorithms.

pub mod check;
pub mod frame;
pub mod hydra;
