//! Checkpoint files: a framed postcard [`trajectory::Checkpoint`] (`network::frame`, magic
//! `SMSLTCKP`). Written atomically (temporary name, then rename), so a crash while writing
//! leaves the previous checkpoint intact.

use crate::RecordError;
use network::frame::{self, FrameError};
use std::path::Path;
use trajectory::Checkpoint;

/// Magic bytes of a checkpoint file.
pub const MAGIC: [u8; 8] = *b"SMSLTCKP";
/// Format version.
pub const VERSION: u32 = 1;

/// Writes `cp` to `path` atomically.
pub fn write(cp: &Checkpoint, path: &Path) -> Result<(), RecordError> {
    frame::write_atomic(path, &frame::encode(&MAGIC, VERSION, cp)).map_err(|source| {
        RecordError::Io {
            path: path.display().to_string(),
            source,
        }
    })
}

/// Reads a checkpoint, refusing other files, other versions and truncated ones.
pub fn read(path: &Path) -> Result<Checkpoint, RecordError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: shown.clone(),
        source,
    })?;
    let bad = |detail: String| RecordError::Checkpoint {
        path: shown.clone(),
        detail,
    };
    let cp: Checkpoint = frame::decode(&bytes, &MAGIC, VERSION).map_err(|e| {
        bad(match e {
            FrameError::Magic(_) => "not a somersault checkpoint (bad magic)".into(),
            FrameError::Version(v) => {
                format!("checkpoint format version {v} is not supported ({VERSION})")
            }
            FrameError::Body(detail) => format!("truncated or corrupted: {detail}"),
        })
    })?;
    cp.network
        .check()
        .map_err(|e| bad(format!("network: {e}")))?;
    if cp.x.len() != cp.network.bead_count() || cp.v.len() != cp.x.len() {
        return Err(bad("state does not match the network".into()));
    }
    Ok(cp)
}
