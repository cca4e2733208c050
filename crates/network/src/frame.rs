//! Framed postcard files: an 8-byte magic, a little-endian u32 format version, then the
//! postcard body. Shared by network files and checkpoints. The header is read before the body
//! so that a file of another kind or version is refused with a clear message instead of a
//! decoding error deep inside postcard.

use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// Why framed bytes could not be decoded.
#[derive(Debug, Clone, PartialEq)]
pub enum FrameError {
    /// The bytes do not start with the expected magic (what was found instead).
    Magic(String),
    /// Another format version.
    Version(u32),
    /// The body is truncated, corrupted, or followed by trailing bytes.
    Body(String),
}

/// Header + postcard body.
pub fn encode<T: Serialize>(magic: &[u8; 8], version: u32, value: &T) -> Vec<u8> {
    let mut out = Vec::with_capacity(64 * 1024);
    out.extend_from_slice(magic);
    out.extend_from_slice(&version.to_le_bytes());
    // postcard serialisation of plain data into a Vec cannot fail
    out.extend_from_slice(&postcard::to_stdvec(value).unwrap_or_default());
    out
}

/// Checks the header and decodes the body, refusing trailing bytes.
pub fn decode<T: DeserializeOwned>(
    bytes: &[u8],
    magic: &[u8; 8],
    version: u32,
) -> Result<T, FrameError> {
    if bytes.len() < 12 || bytes[..8] != magic[..] {
        return Err(FrameError::Magic(
            String::from_utf8_lossy(&bytes[..bytes.len().min(8)]).into_owned(),
        ));
    }
    let found = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
    if found != version {
        return Err(FrameError::Version(found));
    }
    let (value, rest): (T, &[u8]) =
        postcard::take_from_bytes(&bytes[12..]).map_err(|e| FrameError::Body(e.to_string()))?;
    if !rest.is_empty() {
        return Err(FrameError::Body(format!("{} trailing bytes", rest.len())));
    }
    Ok(value)
}

/// True when the bytes start with `magic`.
pub fn has_magic(bytes: &[u8], magic: &[u8; 8]) -> bool {
    bytes.len() >= 8 && bytes[..8] == magic[..]
}

/// Writes `bytes` to `PATH.part`, then renames it to `path`, so a crash while writing never
/// leaves a half-written file under the real name (nor destroys the previous one).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".part");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}
