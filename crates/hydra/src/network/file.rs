//! The network file: a [`network::frame`]d postcard [`Network`] (magic `SMSLTNET`).

use super::Network;
use network::frame::{self, FrameError};
use std::path::Path;

/// Magic bytes at the start of every network file.
pub const MAGIC: [u8; 8] = *b"SMSLTNET";
/// The format version this code writes and reads (2: the network carries its
/// [`super::Damping`]; 3: the header carries the payload's length and CRC-32; 4: the network
/// carries its [`super::RunLabel`]). Format 3 is still read ([`super::legacy`]), and no single
/// flipped bit turns 4 into 3 or 2 (the checksum does not cover the version field).
pub const FORMAT_VERSION: u32 = 4;

/// The sealed format before the network carried its label.
pub const UNLABELLED_VERSION: u32 = 3;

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
        "{path}: network format version {found} is not supported (this build reads version {supported}); {}",
        if found < supported { "rebuild the network from its spec with `somersault build`" } else { "it was written by a newer build of somersault: run it with that build" }
    )]
    Version {
        /// The file.
        path: String,
        /// Version in the file.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },
    /// The file is damaged: its length or checksum does not match (a flipped bit, a cut-off
    /// copy).
    #[error("{path}: the network file is damaged ({detail}); rebuild it from its spec")]
    Damaged {
        /// The file.
        path: String,
        /// Which check failed.
        detail: String,
    },
    /// The payload is intact but does not decode as a network.
    #[error("{path}: network body does not decode ({detail})")]
    Corrupt {
        /// The file.
        path: String,
        /// Decoder message.
        detail: String,
    },
    /// The payload decodes but its contents are not a network that can run (a file built
    /// wrong or edited).
    #[error("{path}: invalid network: {detail}")]
    Invalid {
        /// The file.
        path: String,
        /// The field and what is allowed.
        detail: String,
    },
}

/// Encodes a network to bytes (header + postcard body).
pub fn to_bytes(network: &Network) -> Vec<u8> {
    frame::encode(&MAGIC, FORMAT_VERSION, network)
}

/// Decodes a network from bytes and validates it ([`Network::check`]); `path` names the source
/// in errors.
pub fn from_bytes(bytes: &[u8], path: &str) -> Result<Network, NetworkFileError> {
    // the version in the header picks the layout (an older sealed file passes the checksum
    // under its own version only)
    let found = frame::header_version(bytes, &MAGIC);
    let decoded = match found {
        Some(UNLABELLED_VERSION) => {
            frame::decode::<super::legacy::NetworkV3>(bytes, &MAGIC, UNLABELLED_VERSION)
                .and_then(|old| old.upgrade().map_err(FrameError::Body))
        }
        _ => frame::decode(bytes, &MAGIC, FORMAT_VERSION),
    };
    let network: Network = decoded.map_err(|e| match e {
        FrameError::Magic(found) => NetworkFileError::NotANetwork {
            path: path.into(),
            expected: String::from_utf8_lossy(&MAGIC).into_owned(),
            found,
        },
        FrameError::Version(found) => NetworkFileError::Version {
            path: path.into(),
            found,
            supported: FORMAT_VERSION,
        },
        FrameError::Damaged(detail) => NetworkFileError::Damaged {
            path: path.into(),
            detail,
        },
        FrameError::Body(detail) => NetworkFileError::Corrupt {
            path: path.into(),
            detail,
        },
    })?;
    checked(network, path)
}

/// The decoded network if its contents are valid (`Network::check`), else the field at fault.
fn checked(network: Network, path: &str) -> Result<Network, NetworkFileError> {
    network
        .check()
        .map_err(|detail| NetworkFileError::Invalid {
            path: path.into(),
            detail,
        })?;
    Ok(network)
}

/// The network format before the header carried a length and checksum.
pub const UNSEALED_VERSION: u32 = 2;

/// Decodes the network attached to a recording: the current format, or version 2, which
/// recordings made before the checksum carry (the recording's attachment CRC, checked by the
/// reader, covers those bytes). A network *file* of version 2 is refused by [`from_bytes`].
pub fn from_attachment(bytes: &[u8], path: &str) -> Result<Network, NetworkFileError> {
    match from_bytes(bytes, path) {
        Err(NetworkFileError::Version { found, .. }) if found == UNSEALED_VERSION => {
            let network =
                frame::decode_unsealed::<super::legacy::NetworkV3>(bytes, &MAGIC, UNSEALED_VERSION)
                    .map_err(|e| format!("{e:?}"))
                    .and_then(super::legacy::NetworkV3::upgrade)
                    .map_err(|detail| NetworkFileError::Corrupt {
                        path: path.into(),
                        detail,
                    })?;
            checked(network, path)
        }
        other => other,
    }
}

/// Writes a network file atomically (to `PATH.part`, then renamed).
pub fn write(network: &Network, path: &Path) -> Result<(), NetworkFileError> {
    frame::write_atomic(path, &to_bytes(network)).map_err(|source| NetworkFileError::Io {
        path: path.display().to_string(),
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
    frame::has_magic(bytes, &MAGIC)
}
