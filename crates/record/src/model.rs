//! Any [`model::Model`] on the generic stages: its MCAP recording (written by
//! [`ModelRecorder`], the generic runner's [`Sink`]), its checkpoints, and reading both back.
//!
//! A recording holds metadata `run` (kind, code version, seed, the spec text when given, any
//! further fields the caller adds), the built system as the attachment `system.json` (so its
//! analysis needs no spec), `/KIND/observables` (one JSON object per sample: `step`, `time` and
//! each observable by name, with its JSON Schema, for Foxglove's Plot panel) and
//! `/KIND/scene` (`foxglove.SceneUpdate`, [`crate::scene`]). A checkpoint is one sealed frame
//! (magic, format, length, CRC-32; `network::frame`) of the postcard of (kind, system, state),
//! written atomically; it is refused when its kind is not the reader's.

use crate::file::McapFile;
use crate::{RecordError, scene};
use model::run::Sink;
use model::schedule::Operation;
use model::{Clock, Model, SceneStyle, Vec3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Magic bytes of a generic model checkpoint.
pub const CHECKPOINT_MAGIC: [u8; 8] = *b"SMSLTGCK";
/// Format of a generic model checkpoint.
pub const CHECKPOINT_VERSION: u32 = 1;
/// Name of the attachment that holds the built system (JSON).
pub const SYSTEM_ATTACHMENT: &str = "system.json";
/// Log time per unit of model time: a model time unit is logged as one second.
const TIME_UNIT_S: f64 = 1.0;

/// The topic of a model's observables.
pub fn observables_topic(kind: &str) -> String {
    format!("/{kind}/observables")
}

/// The topic of a model's 3-D scene.
pub fn scene_topic(kind: &str) -> String {
    format!("/{kind}/scene")
}

/// A run of model `M` being recorded.
pub struct ModelRecorder<M: Model> {
    file: McapFile,
    observables: u16,
    scene: u16,
    names: Vec<String>,
    style: SceneStyle,
    sequence: [u32; 2],
    checkpoint: Option<PathBuf>,
    buffer: Vec<u8>,
    values: Vec<f64>,
    _model: std::marker::PhantomData<M>,
}

impl<M: Model> ModelRecorder<M> {
    /// Creates `path` (as `path.part` until [`ModelRecorder::finish`]) for a run of `system`;
    /// `run` adds metadata fields (seed, spec text, units); checkpoints go to `checkpoint`.
    pub fn create(
        path: &Path,
        system: &M::System,
        run: &[(&str, String)],
        checkpoint: Option<PathBuf>,
    ) -> Result<Self, RecordError> {
        let mut meta = BTreeMap::from([("kind".to_string(), M::KIND.to_string())]);
        meta.extend(run.iter().map(|(k, v)| (k.to_string(), v.clone())));
        let system_json = serde_json::to_vec_pretty(system).map_err(|e| RecordError::Io {
            path: path.display().to_string(),
            source: std::io::Error::other(format!("the system does not serialise: {e}")),
        })?;
        let mut file = McapFile::create(
            path,
            &[("run".to_string(), meta)],
            &[(
                SYSTEM_ATTACHMENT.to_string(),
                "application/json".to_string(),
                system_json,
            )],
            TIME_UNIT_S,
        )?;
        let names = M::observable_names(system);
        let schema = observables_schema(&names);
        let observables = file.channel(
            (
                "somersault.ModelObservables",
                "jsonschema",
                schema.as_bytes(),
            ),
            &observables_topic(M::KIND),
            "json",
        )?;
        let (name, encoding, data) = scene::schema();
        let scene = file.channel((&name, &encoding, &data), &scene_topic(M::KIND), "protobuf")?;
        Ok(Self {
            file,
            observables,
            scene,
            names,
            style: M::scene_style(system),
            sequence: [0; 2],
            checkpoint,
            buffer: Vec::new(),
            values: Vec::new(),
            _model: std::marker::PhantomData,
        })
    }

    /// Finishes the file (status `outcome` after `steps` steps, with `message`) and renames it
    /// to its final name.
    pub fn finish(self, outcome: &str, steps: u64, message: &str) -> Result<PathBuf, RecordError> {
        self.file.finish(outcome, steps, message)
    }
}

/// JSON Schema of an observables message with these names.
fn observables_schema(names: &[String]) -> String {
    let mut props = serde_json::Map::new();
    for key in ["step", "time"]
        .iter()
        .map(|s| s.to_string())
        .chain(names.iter().cloned())
    {
        props.insert(key, serde_json::json!({ "type": "number" }));
    }
    serde_json::json!({ "type": "object", "properties": props }).to_string()
}

impl<M: Model> ModelRecorder<M> {
    fn observables(&mut self, clock: Clock, values: &[f64]) -> Result<(), String> {
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "observable `{}` is {} at step {}: not written (the file would not read back)",
                self.names.get(k).map_or("?", |s| s.as_str()),
                values[k],
                clock.step
            ));
        }
        let mut object = serde_json::Map::new();
        object.insert("step".into(), clock.step.into());
        object.insert("time".into(), serde_json::json!(clock.time));
        for (name, v) in self.names.iter().zip(values) {
            object.insert(name.clone(), serde_json::json!(v));
        }
        let data = serde_json::to_vec(&object).map_err(|e| e.to_string())?;
        self.file
            .write(self.observables, self.sequence[0], clock.time, &data)
            .map_err(|e| e.to_string())?;
        self.sequence[0] += 1;
        Ok(())
    }

    fn scene(&mut self, clock: Clock, x: &[Vec3]) -> Result<(), String> {
        let log = self.file.log_time(clock.time);
        scene::encode_frame(&self.style, x, log, &mut self.buffer)?;
        self.file
            .write(self.scene, self.sequence[1], clock.time, &self.buffer)
            .map_err(|e| e.to_string())?;
        self.sequence[1] += 1;
        Ok(())
    }
}

/// The generic writers: observables (`/KIND/observables`), the scene (`/KIND/scene`) and
/// checkpoints; a generic recording has no state channel, so [`Operation::State`] and
/// [`Operation::Progress`] write nothing.
impl<M: Model> Sink<M> for ModelRecorder<M> {
    type Error = String;

    fn fire(&mut self, op: Operation, system: &M::System, sim: &mut M::Sim) -> Result<(), String> {
        let clock = M::clock(sim);
        match op {
            Operation::Observe => {
                let mut values = std::mem::take(&mut self.values);
                M::observe(system, sim, &mut values);
                let written = self.observables(clock, &values);
                self.values = values;
                written
            }
            Operation::Scene => self.scene(clock, M::positions(sim)),
            Operation::Checkpoint => match &self.checkpoint {
                Some(path) => {
                    write_checkpoint::<M>(path, system, &M::state(sim)).map_err(|e| e.to_string())
                }
                None => Ok(()),
            },
            Operation::State
            | Operation::Progress
            | Operation::Check
            | Operation::Measure(_)
            | Operation::Phase => Ok(()),
        }
    }
}

/// What a generic checkpoint holds.
#[derive(Serialize, Deserialize)]
struct Stored<S, T> {
    kind: String,
    system: S,
    state: T,
}

/// Writes a checkpoint of `system` at `state` to `path`, atomically.
pub fn write_checkpoint<M: Model>(
    path: &Path,
    system: &M::System,
    state: &M::State,
) -> Result<(), RecordError> {
    let stored = Stored {
        kind: M::KIND.to_string(),
        system,
        state,
    };
    let bytes = network::frame::encode(&CHECKPOINT_MAGIC, CHECKPOINT_VERSION, &stored);
    network::frame::write_atomic(path, &bytes).map_err(|source| RecordError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Reads a checkpoint of model `M`: its system and state. Refuses other files, damaged ones,
/// other formats and other models' checkpoints, naming what the file is.
pub fn read_checkpoint<M: Model>(path: &Path) -> Result<(M::System, M::State), RecordError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: shown.clone(),
        source,
    })?;
    let bad = |detail: String| RecordError::Checkpoint {
        path: shown.clone(),
        detail,
    };
    // the kind first (a string at the payload's start), so another model's checkpoint is named
    // as such rather than failing to decode
    if let Ok(payload) = network::frame::payload(&bytes, &CHECKPOINT_MAGIC, CHECKPOINT_VERSION)
        && let Ok((kind, _)) = postcard::take_from_bytes::<String>(payload)
        && kind != M::KIND
    {
        return Err(bad(format!(
            "a checkpoint of model `{kind}`; this reader takes model `{}`",
            M::KIND
        )));
    }
    let stored: Stored<M::System, M::State> =
        network::frame::decode(&bytes, &CHECKPOINT_MAGIC, CHECKPOINT_VERSION)
            .map_err(|e| match e {
                network::frame::FrameError::Damaged(detail) => RecordError::Damaged {
                    path: shown.clone(),
                    detail,
                },
                network::frame::FrameError::Magic(found) => bad(format!(
                    "not a model checkpoint (it starts with {found}; a generic model checkpoint starts with {:?})",
                    String::from_utf8_lossy(&CHECKPOINT_MAGIC)
                )),
                network::frame::FrameError::Version(v) => bad(format!(
                    "checkpoint format {v}; this build reads format {CHECKPOINT_VERSION}"
                )),
                network::frame::FrameError::Body(detail) => {
                    bad(format!("its contents do not decode as this model's: {detail}"))
                }
            })?;
    Ok((stored.system, stored.state))
}

/// A model's recording as read back.
#[derive(Debug, Clone)]
pub struct ModelRecording<S> {
    /// The built system the run recorded.
    pub system: S,
    /// Metadata `run`.
    pub run: BTreeMap<String, String>,
    /// The observables' names, in the order of each sample's values.
    pub names: Vec<String>,
    /// The samples: their clock and values.
    pub samples: Vec<(Clock, Vec<f64>)>,
    /// Scene frames in the file.
    pub scene_frames: usize,
    /// Whether the run finished (the file is complete and its status written).
    pub finished: bool,
    /// Where reading stopped in a cut-off or damaged file.
    pub damage: Option<String>,
}

/// Reads a recording of model `M`, finished or cut off: refuses another model's file.
pub fn read<M: Model>(path: &Path) -> Result<ModelRecording<M::System>, RecordError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: shown.clone(),
        source,
    })?;
    let rec = crate::reader::list_bytes(&bytes, &shown)?;
    let bad = |detail: String| RecordError::Checkpoint {
        path: shown.clone(),
        detail,
    };
    let run = rec.metadata.get("run").cloned().unwrap_or_default();
    match run.get("kind") {
        Some(k) if k == M::KIND => {}
        other => {
            return Err(bad(format!(
                "metadata `run.kind` is {other:?}: not a recording of model `{}`",
                M::KIND
            )));
        }
    }
    let system: M::System = rec
        .attachments
        .get(SYSTEM_ATTACHMENT)
        .ok_or_else(|| bad(format!("no attachment `{SYSTEM_ATTACHMENT}`")))
        .and_then(|b| {
            serde_json::from_slice(b)
                .map_err(|e| bad(format!("attachment `{SYSTEM_ATTACHMENT}`: {e}")))
        })?;
    let names = M::observable_names(&system);
    let topic = observables_topic(M::KIND);
    let usable = crate::guard::scan(&bytes).usable;
    let stream = mcap::MessageStream::new_with_options(
        &bytes[..usable],
        mcap::read::Options::IgnoreEndMagic.into(),
    )
    .map_err(|source| RecordError::Mcap {
        path: shown.clone(),
        source,
    })?;
    let mut samples = Vec::new();
    // messages up to the first damage, which `read_bytes` has reported
    for message in stream.map_while(Result::ok) {
        if message.channel.topic != topic {
            continue;
        }
        let index = samples.len();
        let object: BTreeMap<String, f64> =
            serde_json::from_slice(&message.data).map_err(|e| RecordError::Decode {
                path: shown.clone(),
                topic: topic.clone(),
                index,
                detail: e.to_string(),
            })?;
        let field = |k: &str| {
            object.get(k).copied().ok_or_else(|| RecordError::Decode {
                path: shown.clone(),
                topic: topic.clone(),
                index,
                detail: format!("no field `{k}`"),
            })
        };
        let clock = Clock {
            step: field("step")? as u64,
            time: field("time")?,
        };
        let values = names.iter().map(|n| field(n)).collect::<Result<_, _>>()?;
        samples.push((clock, values));
    }
    let scene_frames = rec
        .channels
        .iter()
        .find(|c| c.topic == scene_topic(M::KIND))
        .map_or(0, |c| c.messages);
    Ok(ModelRecording {
        system,
        run,
        names,
        samples,
        scene_frames,
        finished: rec.finished,
        damage: rec.damage,
    })
}
