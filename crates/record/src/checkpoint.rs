//! Checkpoint files: a framed postcard [`trajectory::Checkpoint`] (`network::frame`, magic
//! `SMSLTCKP`). Written atomically (temporary name, then rename), so a crash while writing
//! leaves the previous checkpoint intact.

use crate::RecordError;
use network::frame::{self, FrameError};
use std::path::Path;
use trajectory::Checkpoint;
use trajectory::micelle::MicelleCheckpoint;

/// Magic bytes of a checkpoint file.
pub const MAGIC: [u8; 8] = *b"SMSLTCKP";
/// Format version of Hydra checkpoints (2: the network carries its damping).
pub const VERSION: u32 = 2;
/// Format version of micelle checkpoints.
pub const MICELLE_VERSION: u32 = 1;

/// Writes `cp` to `path` atomically.
pub fn write(cp: &Checkpoint, path: &Path) -> Result<(), RecordError> {
    frame::write_atomic(path, &frame::encode(&MAGIC, VERSION, cp)).map_err(|source| {
        RecordError::Io {
            path: path.display().to_string(),
            source,
        }
    })
}

/// Magic bytes of a micelle checkpoint file.
pub const MICELLE_MAGIC: [u8; 8] = *b"SMSLTMCK";

/// Writes a micelle checkpoint to `path` atomically.
pub fn write_micelle(cp: &MicelleCheckpoint, path: &Path) -> Result<(), RecordError> {
    frame::write_atomic(path, &frame::encode(&MICELLE_MAGIC, MICELLE_VERSION, cp)).map_err(
        |source| RecordError::Io {
            path: path.display().to_string(),
            source,
        },
    )
}

/// True when the file at `path` starts like a micelle checkpoint.
pub fn is_micelle(path: &Path) -> bool {
    std::fs::read(path).is_ok_and(|b| frame::has_magic(&b, &MICELLE_MAGIC))
}

/// Reads a micelle checkpoint, refusing other files, other versions and truncated ones.
pub fn read_micelle(path: &Path) -> Result<MicelleCheckpoint, RecordError> {
    let cp: MicelleCheckpoint = read_framed(path, &MICELLE_MAGIC, MICELLE_VERSION)?;
    let n = cp.system.x.len();
    if cp.frame.x.len() != n || cp.frame.v.len() != n || cp.frame.zone.len() != n {
        return Err(RecordError::Checkpoint {
            path: path.display().to_string(),
            detail: "state does not match the system".into(),
        });
    }
    Ok(cp)
}

fn read_framed<T: serde::de::DeserializeOwned>(
    path: &Path,
    magic: &[u8; 8],
    version: u32,
) -> Result<T, RecordError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: shown.clone(),
        source,
    })?;
    frame::decode(&bytes, magic, version).map_err(|e| RecordError::Checkpoint {
        path: shown,
        detail: match e {
            FrameError::Magic(_) => "not a somersault checkpoint of this kind (bad magic)".into(),
            FrameError::Version(v) => {
                format!("checkpoint format version {v} is not supported ({version})")
            }
            FrameError::Body(detail) => format!("truncated or corrupted: {detail}"),
        },
    })
}

/// Reads a checkpoint, refusing other files, other versions and truncated ones.
pub fn read(path: &Path) -> Result<Checkpoint, RecordError> {
    let shown = path.display().to_string();
    let bad = |detail: String| RecordError::Checkpoint {
        path: shown.clone(),
        detail,
    };
    let cp: Checkpoint = read_framed(path, &MAGIC, VERSION)?;
    cp.network
        .check()
        .map_err(|e| bad(format!("network: {e}")))?;
    if cp.x.len() != cp.network.bead_count() || cp.v.len() != cp.x.len() {
        return Err(bad("state does not match the network".into()));
    }
    Ok(cp)
}
