//! The network file: an 8-byte magic, a little-endian u32 format version, then postcard.
//!
//! The header is read before the body so that a file of another kind or version is refused
//! with a clear message instead of a decoding error deep inside postcard.

use crate::Network;
use std::path::Path;

/// Magic bytes at the start of every network file.
pub const MAGIC: [u8; 8] = *b"SMSLTNET";
/// The format version this code writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// Why a network file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum NetworkFileError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file does not start with the network magic.
    #[error("{path}: not a somersault network file (expected magic {expected:?}, found {found:?})")]
    NotANetwork {
        /// The file.
        path: String,
        /// Expected magic.
        expected: String,
        /// Found bytes.
        found: String,
    },
    /// The file has a format version this code does not read.
    #[error(
        "{path}: network format version {found} is not supported (this build reads version {supported})"
    )]
    Version {
        /// The file.
        path: String,
        /// Version in the file.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },
    /// The body is truncated or corrupted.
    #[error("{path}: network body is truncated or corrupted ({detail})")]
    Corrupt {
        /// The file.
        path: String,
        /// Decoder message.
        detail: String,
    },
}

/// Encodes a network to bytes (header + postcard body).
pub fn to_bytes(network: &Network) -> Vec<u8> {
    let mut out = Vec::with_capacity(64 * 1024);
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    // postcard serialisation of plain data into a Vec cannot fail
    let body = postcard::to_stdvec(network).unwrap_or_default();
    out.extend_from_slice(&body);
    out
}

/// Decodes a network from bytes; `path` names the source in errors.
pub fn from_bytes(bytes: &[u8], path: &str) -> Result<Network, NetworkFileError> {
    if bytes.len() < 12 || bytes[..8] != MAGIC {
        let found = String::from_utf8_lossy(&bytes[..bytes.len().min(8)]).into_owned();
        return Err(NetworkFileError::NotANetwork {
            path: path.into(),
            expected: String::from_utf8_lossy(&MAGIC).into_owned(),
            found,
        });
    }
    let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
    if version != FORMAT_VERSION {
        return Err(NetworkFileError::Version {
            path: path.into(),
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let (network, rest): (Network, &[u8]) =
        postcard::take_from_bytes(&bytes[12..]).map_err(|e| NetworkFileError::Corrupt {
            path: path.into(),
            detail: e.to_string(),
        })?;
    if !rest.is_empty() {
        return Err(NetworkFileError::Corrupt {
            path: path.into(),
            detail: format!("{} trailing bytes after the network", rest.len()),
        });
    }
    network
        .check()
        .map_err(|detail| NetworkFileError::Corrupt {
            path: path.into(),
            detail,
        })?;
    Ok(network)
}

/// Writes a network file atomically (to a temporary name, then renamed).
pub fn write(network: &Network, path: &Path) -> Result<(), NetworkFileError> {
    let shown = path.display().to_string();
    let tmp = path.with_extension("part");
    std::fs::write(&tmp, to_bytes(network))
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|source| NetworkFileError::Io {
            path: shown,
            source,
        })
}

/// Reads a network file.
pub fn read(path: &Path) -> Result<Network, NetworkFileError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| NetworkFileError::Io {
        path: shown.clone(),
        source,
    })?;
    from_bytes(&bytes, &shown)
}

/// True when the bytes start with the network magic.
pub fn looks_like_network(bytes: &[u8]) -> bool {
    bytes.len() >= 8 && bytes[..8] == MAGIC
}
