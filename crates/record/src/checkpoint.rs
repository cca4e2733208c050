//! Checkpoint files: an 8-byte magic, a little-endian u32 version, then the postcard
//! [`trajectory::Checkpoint`]. Written atomically (temporary name, then rename), so a crash
//! while writing leaves the previous checkpoint intact.

use crate::RecordError;
use std::path::Path;
use trajectory::Checkpoint;

/// Magic bytes of a checkpoint file.
pub const MAGIC: [u8; 8] = *b"SMSLTCKP";
/// Format version.
pub const VERSION: u32 = 1;

/// Writes `cp` to `path` atomically.
pub fn write(cp: &Checkpoint, path: &Path) -> Result<(), RecordError> {
    let shown = path.display().to_string();
    let mut bytes = Vec::with_capacity(256 * 1024);
    bytes.extend_from_slice(&MAGIC);
    bytes.extend_from_slice(&VERSION.to_le_bytes());
    let body = postcard::to_stdvec(cp).map_err(|e| RecordError::Checkpoint {
        path: shown.clone(),
        detail: e.to_string(),
    })?;
    bytes.extend_from_slice(&body);
    let tmp = path.with_extension("ckpt.part");
    std::fs::write(&tmp, &bytes)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|source| RecordError::Io {
            path: shown,
            source,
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
    if bytes.len() < 12 || bytes[..8] != MAGIC {
        return Err(bad("not a somersault checkpoint (bad magic)".into()));
    }
    let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
    if version != VERSION {
        return Err(bad(format!(
            "checkpoint format version {version} is not supported ({VERSION})"
        )));
    }
    let (cp, rest): (Checkpoint, &[u8]) = postcard::take_from_bytes(&bytes[12..])
        .map_err(|e| bad(format!("truncated or corrupted: {e}")))?;
    if !rest.is_empty() {
        return Err(bad(format!("{} trailing bytes", rest.len())));
    }
    cp.network
        .check()
        .map_err(|e| bad(format!("network: {e}")))?;
    if cp.x.len() != cp.network.bead_count() || cp.v.len() != cp.x.len() {
        return Err(bad("state does not match the network".into()));
    }
    Ok(cp)
}
