//! What a spec will ask of the machine, computed from the spec alone (or, for a run, from the
//! built network or system: the same sizes, counted): the memory of each allocation whose size
//! follows from spec numbers, and the steps it plans.
//!
//! The per-item sizes are upper estimates of what the code holds (measured by reading the
//! structs). Each model's own estimate (`hydra::estimate`, `micelle::estimate`) adds its
//! parts to an [`crate::budget::Estimate`] with these shared pieces.

/// The recorder's chunk buffers and the compressor's window, whatever the spec.
pub const RECORDER_BYTES: f64 = 16.0 * 1024.0 * 1024.0;

/// The wall time a run of `steps` steps of `items` beads or monomers is expected to take at
/// `rate` item-steps per second [s].
pub fn wall_time(steps: f64, items: f64, rate: f64) -> f64 {
    steps * items / rate
}
