//! The recorder: a [`trajectory::Sink`] that writes an MCAP file.

use crate::{
    OBSERVABLES_SCHEMA, RecordError, STATE_ENCODING, STATE_SCHEMA, STATE_SCHEMA_TEXT,
    STATUS_METADATA, TOPIC_OBSERVABLES, TOPIC_STATE, log_time_ns,
};
use mcap::records::{MessageHeader, Metadata};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use trajectory::{Observables, Sink, StateFrame};

/// Everything recorded about a run before its first frame.
#[derive(Debug, Clone, Default)]
pub struct RunHeader {
    /// Named metadata records (e.g. "run", "units", "build"), each a string map.
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
    /// Attachments: (name, media type, bytes), e.g. the spec file.
    pub attachments: Vec<(String, String, Vec<u8>)>,
    /// Time unit [s] for log times.
    pub time_unit_s: f64,
    /// How the 3-D scene is drawn; `None` writes no scene channel.
    pub scene: Option<crate::scene::SceneStyle>,
}

/// How the run ended, written as the `status` metadata record.
#[derive(Debug, Clone, PartialEq)]
pub struct RunStatus {
    /// "completed", "blow-up", "interrupted" or "failed".
    pub outcome: String,
    /// Steps taken.
    pub steps: u64,
    /// Details (the error message for a failed run).
    pub message: String,
}

/// Writes one run to `PATH.part`, renamed to `PATH` by [`Recorder::finish`].
pub struct Recorder {
    writer: mcap::Writer<BufWriter<File>>,
    partial: PathBuf,
    path: PathBuf,
    state_channel: u16,
    observables_channel: u16,
    scene_channel: Option<u16>,
    scene_style: Option<crate::scene::SceneStyle>,
    state_seq: u32,
    observables_seq: u32,
    scene_seq: u32,
    time_unit_s: f64,
    scratch: Vec<u8>,
}

impl Recorder {
    /// The temporary name a run is written under until it finishes.
    pub fn partial_path(path: &Path) -> PathBuf {
        let mut name = path.as_os_str().to_owned();
        name.push(".part");
        PathBuf::from(name)
    }

    /// Creates the file and writes the header, channels, metadata and attachments. Fails
    /// before the run starts when the file cannot be created.
    pub fn create(path: &Path, header: &RunHeader) -> Result<Self, RecordError> {
        let partial = Self::partial_path(path);
        let shown = partial.display().to_string();
        let file = File::create(&partial).map_err(|source| RecordError::Io {
            path: shown.clone(),
            source,
        })?;
        let mcap_err = |source| RecordError::Mcap {
            path: shown.clone(),
            source,
        };
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(256 * 1024))
            .profile("")
            .library(concat!("somersault-record ", env!("CARGO_PKG_VERSION")));
        let mut writer = options.create(BufWriter::new(file)).map_err(mcap_err)?;
        let state_schema = writer
            .add_schema(STATE_SCHEMA, "", STATE_SCHEMA_TEXT.as_bytes())
            .map_err(mcap_err)?;
        let obs_schema_json =
            serde_json::to_vec(&schemars::schema_for!(Observables)).unwrap_or_default();
        let obs_schema = writer
            .add_schema(OBSERVABLES_SCHEMA, "jsonschema", &obs_schema_json)
            .map_err(mcap_err)?;
        let state_channel = writer
            .add_channel(state_schema, TOPIC_STATE, STATE_ENCODING, &BTreeMap::new())
            .map_err(mcap_err)?;
        let observables_channel = writer
            .add_channel(obs_schema, TOPIC_OBSERVABLES, "json", &BTreeMap::new())
            .map_err(mcap_err)?;
        let scene_channel = match &header.scene {
            Some(_) => {
                let (name, encoding, data) = crate::scene::schema();
                let id = writer
                    .add_schema(&name, &encoding, &data)
                    .map_err(mcap_err)?;
                Some(
                    writer
                        .add_channel(id, crate::scene::TOPIC_SCENE, "protobuf", &BTreeMap::new())
                        .map_err(mcap_err)?,
                )
            }
            None => None,
        };
        for (name, map) in &header.metadata {
            writer
                .write_metadata(&Metadata {
                    name: name.clone(),
                    metadata: map.clone(),
                })
                .map_err(mcap_err)?;
        }
        for (name, media_type, data) in &header.attachments {
            writer
                .attach(&mcap::Attachment {
                    log_time: 0,
                    create_time: 0,
                    name: name.clone(),
                    media_type: media_type.clone(),
                    data: std::borrow::Cow::Borrowed(data),
                })
                .map_err(mcap_err)?;
        }
        writer.flush().map_err(mcap_err)?;
        Ok(Self {
            writer,
            partial,
            path: path.to_path_buf(),
            state_channel,
            observables_channel,
            scene_channel,
            scene_style: header.scene.clone(),
            state_seq: 0,
            observables_seq: 0,
            scene_seq: 0,
            time_unit_s: header.time_unit_s,
            scratch: Vec::with_capacity(64 * 1024),
        })
    }

    fn err(&self, source: mcap::McapError) -> RecordError {
        RecordError::Mcap {
            path: self.partial.display().to_string(),
            source,
        }
    }

    fn write(&mut self, channel: u16, seq: u32, time: f64) -> Result<(), RecordError> {
        let t = log_time_ns(time, self.time_unit_s);
        let header = MessageHeader {
            channel_id: channel,
            sequence: seq,
            log_time: t,
            publish_time: t,
        };
        let data = std::mem::take(&mut self.scratch);
        let result = self
            .writer
            .write_to_known_channel(&header, &data)
            .map_err(|e| self.err(e));
        self.scratch = data;
        result
    }

    /// Writes the `status` record and the summary, then renames `PATH.part` to `PATH`.
    /// Returns the final path. Call it explicitly: dropping a recorder leaves the `.part` file.
    pub fn finish(mut self, status: &RunStatus) -> Result<PathBuf, RecordError> {
        let map = BTreeMap::from([
            ("outcome".to_string(), status.outcome.clone()),
            ("steps".to_string(), status.steps.to_string()),
            ("message".to_string(), status.message.clone()),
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

impl Sink for Recorder {
    type Error = RecordError;

    fn state(&mut self, frame: &StateFrame) -> Result<(), RecordError> {
        self.scratch.clear();
        let bytes = postcard::to_extend(frame, std::mem::take(&mut self.scratch)).map_err(|e| {
            RecordError::Decode {
                path: self.partial.display().to_string(),
                topic: TOPIC_STATE.into(),
                index: self.state_seq as usize,
                detail: e.to_string(),
            }
        })?;
        self.scratch = bytes;
        let seq = self.state_seq;
        self.state_seq += 1;
        self.write(self.state_channel, seq, frame.time)
    }

    fn observables(&mut self, sample: &Observables) -> Result<(), RecordError> {
        self.scratch.clear();
        serde_json::to_writer(&mut self.scratch, sample).map_err(|e| RecordError::Decode {
            path: self.partial.display().to_string(),
            topic: TOPIC_OBSERVABLES.into(),
            index: self.observables_seq as usize,
            detail: e.to_string(),
        })?;
        let seq = self.observables_seq;
        self.observables_seq += 1;
        self.write(self.observables_channel, seq, sample.time)
    }

    fn scene(&mut self, time: f64, x: &[[f64; 3]]) -> Result<(), RecordError> {
        let (Some(channel), Some(style)) = (self.scene_channel, self.scene_style.as_ref()) else {
            return Ok(());
        };
        let mut buf = std::mem::take(&mut self.scratch);
        let encoded =
            crate::scene::encode_frame(style, x, log_time_ns(time, self.time_unit_s), &mut buf);
        self.scratch = buf;
        encoded.map_err(|detail| RecordError::Decode {
            path: self.partial.display().to_string(),
            topic: crate::scene::TOPIC_SCENE.into(),
            index: self.scene_seq as usize,
            detail,
        })?;
        let seq = self.scene_seq;
        self.scene_seq += 1;
        self.write(channel, seq, time)
    }
}
