//! The wormlike-micelle model of chapter 5, whole: A/B monomers with the two-body potentials
//! of eq. 5.1–5.2 that self-assemble into chains, Langevin dynamics, frozen walls, a moving top
//! wall and the layer thermostat. Every stage of the pipeline is one module here, on top of the
//! model-agnostic stage crates (`spec`, `network`'s framing, `integrate`, `trajectory`,
//! `record`, `runner`, `analyze`), which know no model:
//!
//! - [`spec`]: the micelle spec (TOML, `kind = "micelle"`) and its validation;
//! - [`build`]: spec → [`system::MicelleSystem`] (seeded placement, Maxwell velocities);
//! - [`system`]: the built system as plain data and its file (magic `SMSLTMIC`), which carries
//!   everything its run and analysis need;
//! - [`run`]: the model as a `model::Model` driven by the generic runner (equilibration, then
//!   shear; profile and stress samples);
//! - [`trajectory`]: its state frame, observables and checkpoint;
//! - [`record`]: its MCAP channels and checkpoint files;
//! - [`analyze`]: profiles, stress, chains, bonds and persistence over a recording;
//! - the measurements of one configuration, shared by the run, the analysis and the LAMMPS
//!   exporter: [`potential`] (a system's pair terms as the engine's pair potentials),
//!   [`chains`], [`orientation`], [`persistence`].
//!
//! Architecture invariant: the measurements of one configuration ([`chains`], [`orientation`],
//! [`persistence`], [`potential`]) do no I/O and run nothing (`tests/tidy.rs`).

// Field docs carry units in brackets (`[σ]`, `[τ]`); they are text, and they also become the
// JSON Schema descriptions, so they are not escaped for rustdoc.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod analyze;
pub mod build;
pub mod chains;
pub mod estimate;
pub mod orientation;
pub mod persistence;
pub mod potential;
pub mod record;
pub mod run;
pub mod spec;
pub mod system;
pub mod trajectory;

/// The JSON Schemas of the model's input files, as (file name under `schemas/`, text).
pub fn schemas() -> Vec<(&'static str, String)> {
    vec![(
        "micelle-spec.schema.json",
        ::spec::schema::pretty::<crate::spec::MicelleSpec>(),
    )]
}
