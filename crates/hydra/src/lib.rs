//! The Hydra model of chapters 2–3 and appendices A–C, whole: a hollow tube of rings of beads
//! joined by springs, whose shoulder is α times stiffer, released from a stretched, bent pose
//! and moved by damped velocity Verlet with Stokes drag, effective gravity and a floor. Every
//! stage of the pipeline is one module here, on top of the model-agnostic stage crates
//! (`spec`, `network`'s framing, `model-build`, `integrate`, `trajectory`, `record`,
//! `runner`, `analyze`), which know no model:
//!
//! - [`spec`]: the Hydra spec (TOML, `kind = "hydra"`) and its validation; [`estimate`]: what
//!   it asks of the machine;
//! - [`build`]: spec → [`network::Network`] (topology, pose, equal-energy normalisation, the
//!   time step and its trial);
//! - [`network`]: the built network as plain data and its file (magic `SMSLTNET`), which
//!   carries everything its run and analysis need;
//! - [`run`]: the model as a `model::Model` driven by the generic runner (the relaxation, the
//!   release, the stretch experiment);
//! - [`trajectory`]: its state frame, observables and checkpoint;
//! - [`record`]: its MCAP channels, recorder and checkpoint files;
//! - [`analyze`]: phases, power, energy transfer, junction force, bending, standing.

// Field docs carry units in brackets (`[su]`, `[Pa]`); they are text, and they also become the
// JSON Schema descriptions, so they are not escaped for rustdoc.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod analyze;
pub mod build;
pub mod estimate;
pub mod network;
pub mod record;
pub mod run;
pub mod spec;
pub mod trajectory;

/// The JSON Schemas of the model's files, as (file name under `schemas/`, text): its spec and
/// its analysis result.
pub fn schemas() -> Vec<(&'static str, String)> {
    vec![
        (
            "hydra-spec.schema.json",
            ::spec::schema::pretty::<crate::spec::HydraSpec>(),
        ),
        (analyze::result::SCHEMA_FILE, analyze::result::schema_json()),
    ]
}
