//! What a run produces, as plain data, one module per model: [`hydra`] (state frames,
//! observables, checkpoints of the bead network; the micelles' are `micelle::trajectory`), and
//! the one [`Sink`] trait that every model's writers implement and its
//! runner feeds, with [`Memory`], the sink that keeps everything (`sink.rs`).
//!
//! Architecture invariant: data types only. No integration, no file formats.

// Field docs carry units in brackets (`[su]`, `[σ]`); they are text, and they also become the
// JSON Schema descriptions, so they are not escaped for rustdoc.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod hydra;
mod sink;

pub use sink::{Memory, Sink};
