//! One MCAP file being written: created as `PATH.part` with its metadata and attachments,
//! messages appended to channels, then finished with a `status` record and renamed to `PATH`.
//! Shared by the Hydra and micelle recorders.

use crate::{RecordError, STATUS_METADATA, log_time_ns};
use mcap::records::{MessageHeader, Metadata};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Chunk size before compression [bytes]: small enough that a killed run loses little.
const CHUNK_SIZE: u64 = 256 * 1024;

/// An MCAP file open for writing.
pub struct McapFile {
    writer: mcap::Writer<BufWriter<File>>,
    partial: PathBuf,
    path: PathBuf,
    time_unit_s: f64,
}

impl McapFile {
    /// The temporary name a run is written under until it finishes.
    pub fn partial_path(path: &Path) -> PathBuf {
        let mut name = path.as_os_str().to_owned();
        name.push(".part");
        PathBuf::from(name)
    }

    /// Creates `PATH.part` and writes the metadata and attachments (name, media type, bytes).
    /// Fails before a run starts when the file cannot be created.
    pub fn create(
        path: &Path,
        metadata: &[(String, BTreeMap<String, String>)],
        attachments: &[(String, String, Vec<u8>)],
        time_unit_s: f64,
    ) -> Result<Self, RecordError> {
        let partial = Self::partial_path(path);
        let shown = partial.display().to_string();
        let file = File::create(&partial).map_err(|source| RecordError::Io {
            path: shown.clone(),
            source,
        })?;
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(CHUNK_SIZE))
            .profile("")
            .library(concat!("somersault-record ", env!("CARGO_PKG_VERSION")));
        let writer = options
            .create(BufWriter::new(file))
            .map_err(|source| RecordError::Mcap {
                path: shown,
                source,
            })?;
        let mut this = Self {
            writer,
            partial,
            path: path.to_path_buf(),
            time_unit_s,
        };
        for (name, map) in metadata {
            this.writer
                .write_metadata(&Metadata {
                    name: name.clone(),
                    metadata: map.clone(),
                })
                .map_err(|e| this.err(e))?;
        }
        for (name, media_type, data) in attachments {
            this.writer
                .attach(&mcap::Attachment {
                    log_time: 0,
                    create_time: 0,
                    name: name.clone(),
                    media_type: media_type.clone(),
                    data: std::borrow::Cow::Borrowed(data),
                })
                .map_err(|e| this.err(e))?;
        }
        this.writer.flush().map_err(|e| this.err(e))?;
        Ok(this)
    }

    /// The file being written.
    pub fn partial(&self) -> &Path {
        &self.partial
    }

    /// An error about this file.
    pub fn err(&self, source: mcap::McapError) -> RecordError {
        RecordError::Mcap {
            path: self.partial.display().to_string(),
            source,
        }
    }

    /// Adds a schema and a channel on `topic`; returns the channel id.
    pub fn channel(
        &mut self,
        schema: (&str, &str, &[u8]),
        topic: &str,
        message_encoding: &str,
    ) -> Result<u16, RecordError> {
        let id = self
            .writer
            .add_schema(schema.0, schema.1, schema.2)
            .map_err(|e| self.err(e))?;
        self.writer
            .add_channel(id, topic, message_encoding, &BTreeMap::new())
            .map_err(|e| self.err(e))
    }

    /// Appends a message at simulation time `time`.
    pub fn write(
        &mut self,
        channel: u16,
        sequence: u32,
        time: f64,
        data: &[u8],
    ) -> Result<(), RecordError> {
        let t = log_time_ns(time, self.time_unit_s);
        let header = MessageHeader {
            channel_id: channel,
            sequence,
            log_time: t,
            publish_time: t,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| self.err(e))
    }

    /// Log time \[ns\] of a simulation time.
    pub fn log_time(&self, time: f64) -> u64 {
        log_time_ns(time, self.time_unit_s)
    }

    /// Writes the `status` record (outcome, steps, message) and the summary, syncs, and renames
    /// `PATH.part` to `PATH`. Dropping an unfinished file leaves the `.part` file.
    pub fn finish(
        mut self,
        outcome: &str,
        steps: u64,
        message: &str,
    ) -> Result<PathBuf, RecordError> {
        let map = BTreeMap::from([
            ("outcome".to_string(), outcome.to_string()),
            ("steps".to_string(), steps.to_string()),
            ("message".to_string(), message.to_string()),
        ]);
        self.writer
            .write_metadata(&Metadata {
                name: STATUS_METADATA.into(),
                metadata: map,
            })
            .map_err(|e| self.err(e))?;
        self.writer.finish().map_err(|e| self.err(e))?;
        let partial = self.partial.clone();
        let path = self.path.clone();
        let inner = self.writer.into_inner();
        let file = inner.into_inner().map_err(|e| RecordError::Io {
            path: partial.display().to_string(),
            source: e.into_error(),
        })?;
        file.sync_all().map_err(|source| RecordError::Io {
            path: partial.display().to_string(),
            source,
        })?;
        std::fs::rename(&partial, &path).map_err(|source| RecordError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Ok(path)
    }
}
