//! What a run produces, for every model: the one [`Sink`] trait that every model's writers
//! implement and its runner feeds, generic over the model's state frame and observables, with
//! [`Memory`], the sink that keeps everything (`sink.rs`). Each model's frames, observables and
//! checkpoints are its crate's (`hydra::trajectory`, `micelle::trajectory`).
//!
//! Architecture invariant: data types only; no model, no integration, no file formats.

// Field docs carry units in brackets (`[su]`, `[σ]`); they are text, and they also become the
// JSON Schema descriptions, so they are not escaped for rustdoc.
#![allow(rustdoc::broken_intra_doc_links)]

mod sink;

pub use sink::{Memory, Sink};
