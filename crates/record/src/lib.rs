//! MCAP trajectories and checkpoint files, for every model.
//!
//! A run writes one MCAP file through [`file::McapFile`]: chunked and zstd-compressed, written
//! as the run goes, to `NAME.part` until it finishes and is renamed, so a half-written file is
//! never passed off as complete. A run killed at any moment leaves every finished chunk
//! readable; [`reader::read`] recovers them and says so, decoding the state and observables
//! topics a model names ([`reader::Topics`]); [`guard`] checks every length and CRC first.
//! Shared by every model: the full-precision state messages ([`state`], protobuf with their
//! descriptor in the file), the scene ([`scene`], `foxglove.SceneUpdate`), the checkpoint
//! framing ([`checkpoint`]), and the generic recorder and checkpoints of a `model::Model`
//! ([`model`]). Each model's channels and metadata are its crate's (`hydra::record`,
//! `micelle::record`).
//!
//! Metadata records: `run` (resolved spec, seed, code version, the model's `kind`), `units`,
//! `build`, and `status` (written last; absent in a file that was cut off).
//!
//! Architecture invariant: record knows no model, data types and file layout, not physics; it
//! never runs the integrator (`tests/tidy.rs`).

pub mod checkpoint;
pub mod file;
pub mod guard;
pub mod model;
pub mod reader;
pub mod scene;
pub mod state;

/// Message encoding of state frames.
pub const STATE_ENCODING: &str = state::ENCODING;
/// Message encoding of the state frames of format 1 recordings (before protobuf states),
/// still read.
pub const LEGACY_STATE_ENCODING: &str = "postcard";
/// Version of the recording layout, written as `recording_format_version` in the `run`
/// metadata: 2 since the state channels are protobuf. Files without the key are format 1
/// (postcard states) and still read; files of a newer format are refused.
pub const RECORDING_FORMAT_VERSION: u32 = 2;
/// The `run` metadata key that holds [`RECORDING_FORMAT_VERSION`].
pub const RECORDING_FORMAT_KEY: &str = "recording_format_version";
/// Metadata record written last by a finished run.
pub const STATUS_METADATA: &str = "status";

/// Errors of recording or reading.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// File system error.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// MCAP library error.
    #[error("{path}: MCAP: {source}")]
    Mcap {
        /// The file.
        path: String,
        /// The error.
        source: mcap::McapError,
    },
    /// A checkpoint file that cannot be used.
    #[error("{path}: {detail}")]
    Checkpoint {
        /// The file.
        path: String,
        /// What is wrong.
        detail: String,
    },
    /// The file is damaged: a checksum or length in it does not match what it holds.
    #[error("{path}: the file is damaged: {detail}")]
    Damaged {
        /// The file.
        path: String,
        /// Which check failed, and where.
        detail: String,
    },
    /// The file is not an MCAP file at all.
    #[error("{path}: not an MCAP file (it does not start with the MCAP magic bytes)")]
    NotMcap {
        /// The file.
        path: String,
    },
    /// The file was written in a recording format newer than this build reads.
    #[error(
        "{path}: recording format {found} (metadata `run.recording_format_version`); this build reads formats 1 to {supported}: read it with the somersault that wrote it (its `run.code_version`)"
    )]
    Version {
        /// The file.
        path: String,
        /// The format the file declares.
        found: String,
        /// The newest format this build reads.
        supported: u32,
    },
    /// A message could not be decoded.
    #[error("{path}: message {index} on {topic}: {detail}")]
    Decode {
        /// The file.
        path: String,
        /// Topic.
        topic: String,
        /// Index of the message on that topic.
        index: usize,
        /// Decoder message.
        detail: String,
    },
}

/// Refuses an observables message that `serde_json` wrote with a `null` where a number was
/// (it writes NaN and ±∞ that way), naming the field: our reader, the JSON Schema and the
/// analysis expect numbers, so such a message would make the file unreadable by ourselves.
/// The runners stop a run as a blow-up before a non-finite observable gets here; this is the
/// recorder's own guarantee. Observables hold numbers and fixed phase names only, so the
/// token `null` cannot occur inside a string.
pub fn finite_json(json: &[u8]) -> Result<(), String> {
    let Some(at) = json.windows(4).position(|w| w == b"null") else {
        return Ok(());
    };
    let before = &json[..at];
    let key = before
        .iter()
        .rposition(|&c| c == b'"')
        .and_then(|end| {
            let start = before[..end].iter().rposition(|&c| c == b'"')?;
            std::str::from_utf8(&before[start + 1..end]).ok()
        })
        .unwrap_or("?");
    Err(format!(
        "observable `{key}` is not a finite number (NaN or infinite); not written, since it would make the file unreadable"
    ))
}

/// Physical log time in nanoseconds for a simulation time and time unit \[s\].
pub fn log_time_ns(time_su: f64, time_unit_s: f64) -> u64 {
    let ns = time_su * time_unit_s * 1e9;
    if ns.is_finite() && ns > 0.0 {
        ns.round() as u64
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_null_in_an_observables_message_is_refused_naming_the_field() {
        let sample =
            serde_json::json!({"step": 3, "kinetic": 1.5, "junction_force": f64::INFINITY});
        let json = serde_json::to_vec(&sample).expect("json");
        let err = super::finite_json(&json).expect_err("null refused");
        assert!(err.contains("`junction_force`"), "{err}");
        assert!(super::finite_json(br#"{"step":3,"kinetic":1.5}"#).is_ok());
    }
}
