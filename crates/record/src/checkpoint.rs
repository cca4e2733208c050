//! What every model's checkpoint files share: reading a file's bytes ([`read_bytes`]),
//! decoding its frame with errors worded for a user who tries to resume it
//! ([`decode_framed`]: a wrong magic, an older or newer version, damage) and the error of a
//! checkpoint whose contents do not make a state ([`invalid`]). A model's checkpoint is a
//! framed postcard (`network::frame`) with its own magic, written atomically, so a crash
//! while writing leaves the previous checkpoint intact (e.g. `hydra::record::checkpoint`).

use crate::RecordError;
use network::frame::{self, FrameError};
use std::path::Path;

/// A checkpoint whose decoded contents do not make a state of its system.
pub fn invalid(shown: &str, detail: String) -> RecordError {
    RecordError::Checkpoint {
        path: shown.to_string(),
        detail: format!("invalid checkpoint: {detail}"),
    }
}

/// A checkpoint file's bytes, and its path as errors show it.
pub fn read_bytes(path: &Path) -> Result<(Vec<u8>, String), RecordError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: shown.clone(),
        source,
    })?;
    Ok((bytes, shown))
}

/// Decodes a framed checkpoint of `magic` and `version`, wording a wrong magic, an older or
/// newer version and damage for a user who tries to resume it.
pub fn decode_framed<T: serde::de::DeserializeOwned>(
    bytes: &[u8],
    shown: &str,
    magic: &[u8; 8],
    version: u32,
) -> Result<T, RecordError> {
    let shown = shown.to_string();
    frame::decode(bytes, magic, version).map_err(|e| match e {
        FrameError::Damaged(detail) => RecordError::Damaged {
            path: shown,
            detail: format!("checkpoint: {detail}"),
        },
        e => RecordError::Checkpoint {
            path: shown,
            detail: match e {
                FrameError::Magic(_) => {
                    "not a somersault checkpoint of this kind (bad magic)".into()
                }
                FrameError::Version(v) if v < version => format!(
                    "checkpoint format version {v} was written by an older build; this build reads version {version} and cannot resume it (rerun from the spec, or resume with the build that wrote it)"
                ),
                FrameError::Version(v) => format!(
                    "checkpoint format version {v} was written by a newer build (this build reads {version}); resume it with that build"
                ),
                FrameError::Body(detail) | FrameError::Damaged(detail) => {
                    format!("the checkpoint does not decode: {detail}")
                }
            },
        },
    })
}
