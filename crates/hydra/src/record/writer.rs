//! The recorder: a [`trajectory::Sink`] that writes an MCAP file.

use crate::record::{OBSERVABLES_SCHEMA, STATE_SCHEMA, TOPIC_OBSERVABLES, TOPIC_STATE};
use crate::trajectory::{Observables, StateFrame};
use record::file::McapFile;
use record::state::StateMessage;
use record::{RecordError, STATE_ENCODING};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use trajectory::Sink;

/// Everything recorded about a run before its first frame.
#[derive(Debug, Clone, Default)]
pub struct RunHeader {
    /// Named metadata records (e.g. "run", "units", "build"), each a string map.
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
    /// Attachments: (name, media type, bytes), e.g. the spec file.
    pub attachments: Vec<(String, String, Vec<u8>)>,
    /// Time unit \[s\] for log times.
    pub time_unit_s: f64,
    /// How the 3-D scene is drawn; `None` writes no scene channel.
    pub scene: Option<record::scene::SceneStyle>,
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
    file: McapFile,
    state_channel: u16,
    observables_channel: u16,
    scene_channel: Option<u16>,
    scene_style: Option<record::scene::SceneStyle>,
    state_seq: u32,
    observables_seq: u32,
    scene_seq: u32,
    scratch: Vec<u8>,
    /// The state message, refilled for every frame (its arrays keep their capacity).
    state_message: StateMessage,
}

impl Recorder {
    /// The temporary name a run is written under until it finishes.
    pub fn partial_path(path: &Path) -> PathBuf {
        McapFile::partial_path(path)
    }

    /// Creates the file and writes the header, channels, metadata and attachments. Fails
    /// before the run starts when the file cannot be created.
    pub fn create(path: &Path, header: &RunHeader) -> Result<Self, RecordError> {
        let mut file = McapFile::create(
            path,
            &header.metadata,
            &header.attachments,
            header.time_unit_s,
        )?;
        let state_channel = file.channel(
            (
                STATE_SCHEMA,
                record::state::ENCODING,
                &record::state::file_descriptor_set(),
            ),
            TOPIC_STATE,
            STATE_ENCODING,
        )?;
        let obs_schema_json =
            serde_json::to_vec(&schemars::schema_for!(Observables)).unwrap_or_default();
        let observables_channel = file.channel(
            (OBSERVABLES_SCHEMA, "jsonschema", &obs_schema_json),
            TOPIC_OBSERVABLES,
            "json",
        )?;
        let scene_channel = match &header.scene {
            Some(_) => {
                let (name, encoding, data) = record::scene::schema();
                Some(file.channel(
                    (&name, &encoding, &data),
                    crate::record::TOPIC_SCENE,
                    "protobuf",
                )?)
            }
            None => None,
        };
        Ok(Self {
            file,
            state_channel,
            observables_channel,
            scene_channel,
            scene_style: header.scene.clone(),
            state_seq: 0,
            observables_seq: 0,
            scene_seq: 0,
            scratch: Vec::with_capacity(64 * 1024),
            state_message: StateMessage::default(),
        })
    }

    fn write(&mut self, channel: u16, seq: u32, time: f64) -> Result<(), RecordError> {
        self.file.write(channel, seq, time, &self.scratch)
    }

    /// Writes the `status` record and the summary, then renames `PATH.part` to `PATH`.
    /// Returns the final path. Call it explicitly: dropping a recorder leaves the `.part` file.
    pub fn finish(self, status: &RunStatus) -> Result<PathBuf, RecordError> {
        self.file
            .finish(&status.outcome, status.steps, &status.message)
    }
}

impl Sink<StateFrame, Observables> for Recorder {
    type Error = RecordError;

    fn state(&mut self, frame: &StateFrame) -> Result<(), RecordError> {
        self.state_message
            .encode_state(
                frame.step,
                frame.time,
                &frame.x,
                &frame.v,
                &[],
                &mut self.scratch,
            )
            .map_err(|detail| RecordError::Decode {
                path: self.file.partial().display().to_string(),
                topic: TOPIC_STATE.into(),
                index: self.state_seq as usize,
                detail,
            })?;
        let seq = self.state_seq;
        self.state_seq += 1;
        self.write(self.state_channel, seq, frame.time)
    }

    fn observables(&mut self, sample: &Observables) -> Result<(), RecordError> {
        self.scratch.clear();
        serde_json::to_writer(&mut self.scratch, sample).map_err(|e| RecordError::Decode {
            path: self.file.partial().display().to_string(),
            topic: TOPIC_OBSERVABLES.into(),
            index: self.observables_seq as usize,
            detail: e.to_string(),
        })?;
        record::finite_json(&self.scratch).map_err(|detail| RecordError::Decode {
            path: self.file.partial().display().to_string(),
            topic: TOPIC_OBSERVABLES.into(),
            index: self.observables_seq as usize,
            detail,
        })?;
        let seq = self.observables_seq;
        self.observables_seq += 1;
        self.write(self.observables_channel, seq, sample.time)
    }

    /// The scene is drawn in the header's style (Hydra's regions), so `zone` is not read.
    fn scene(&mut self, time: f64, x: &[[f64; 3]], _zone: &[u8]) -> Result<(), RecordError> {
        let (Some(channel), Some(style)) = (self.scene_channel, self.scene_style.as_ref()) else {
            return Ok(());
        };
        let mut buf = std::mem::take(&mut self.scratch);
        let encoded = record::scene::encode_frame(style, x, self.file.log_time(time), &mut buf);
        self.scratch = buf;
        encoded.map_err(|detail| RecordError::Decode {
            path: self.file.partial().display().to_string(),
            topic: crate::record::TOPIC_SCENE.into(),
            index: self.scene_seq as usize,
            detail,
        })?;
        let seq = self.scene_seq;
        self.scene_seq += 1;
        self.write(channel, seq, time)
    }
}
