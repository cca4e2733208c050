//! What every model's built system shares: the one framing of their files ([`frame`]: magic,
//! version, payload length and CRC-32, also used by the checkpoints) and the checks a decoded
//! system's validation is made of ([`check`]). Each model's system is its crate's
//! (`hydra::network`, `micelle::system`).
//!
//! Architecture invariant: this crate knows no model, nothing about specs (TOML) or how a
//! system was built, nor about integration algorithms (`tests/tidy.rs`).

pub mod check;
pub mod frame;
