//! The micelle model (chapter 5) on top of the generic stages: what the runner, the analysis
//! and the LAMMPS exporter share about it, so that none of them reaches into another for it.
//!
//! - [`potential`]: a built system's pair terms as the engine's pair potentials.
//! - [`chains`]: clusters of A–B-bonded monomers (chain lengths, valence).
//! - [`orientation`]: bond extension, alignment with the flow and branching per layer.
//! - [`persistence`]: the bond-angle correlation and the persistence length.
//!
//! Architecture invariant: it computes on positions and a built system; it does no I/O, runs
//! nothing and knows no file format (the runner samples it during a run, `analyze` on recorded
//! states).

pub mod chains;
pub mod orientation;
pub mod persistence;
pub mod potential;
