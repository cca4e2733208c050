//! What a micelle run records (chapter 5).
//!
//! Channels:
//! - [`TOPIC_STATE`]: full-precision [`MicelleFrame`]s as `somersault.MicelleState` (protobuf,
//!   its descriptor stored in the file; see [`record::state`]);
//! - [`TOPIC_OBSERVABLES`]: [`MicelleObservables`] as JSON with its JSON Schema (temperature,
//!   pair energy, chain statistics, and the layer profiles as arrays, for the Plot panel);
//! - [`TOPIC_POINTS`]: `foxglove.PointCloud` of every monomer (x, y, z as float32, colour by
//!   type: A orange, B blue, wall monomers grey);
//! - [`TOPIC_BOX`]: one `foxglove.SceneUpdate` with the box outline and the two wall slabs.
//!
//! Log time is simulation time with 1 τ shown as 1 s. Metadata: `run` (resolved spec, seed,
//! code version, monomer count), `units`; attachment `system.bin` (the built system).

pub mod checkpoint;

use crate::system::MicelleSystem;
use crate::trajectory::{MicelleFrame, MicelleObservables};
use foxglove::Encode;
use foxglove::schemas::{
    Color, CubePrimitive, PackedElementField, PointCloud, Pose, Quaternion, SceneEntity,
    SceneUpdate, Timestamp, Vector3, packed_element_field::NumericType,
};
use record::RecordError;
use record::file::McapFile;
use record::reader::{Recording, Topics};
use record::state::StateMessage;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use trajectory::Sink;

/// Topic of full-precision states.
pub const TOPIC_STATE: &str = "/micelle/state";
/// Topic of observables.
pub const TOPIC_OBSERVABLES: &str = "/micelle/observables";
/// Topic of monomer point clouds.
pub const TOPIC_POINTS: &str = "/micelle/monomers";
/// Topic of the box and walls.
pub const TOPIC_BOX: &str = "/micelle/box";
/// Schema name of states.
pub const STATE_SCHEMA: &str = record::state::MICELLE_SCHEMA;
/// The topics [`read`] decodes.
pub const TOPICS: Topics<MicelleFrame> = Topics {
    state: TOPIC_STATE,
    observables: TOPIC_OBSERVABLES,
    decode_state,
};

/// A micelle recording as read back.
pub type MicelleRecording = Recording<MicelleFrame, MicelleObservables>;

/// Reads a micelle recording, recovering every complete chunk of a cut-off file
/// ([`record::reader::read`]).
pub fn read(path: &Path) -> Result<MicelleRecording, RecordError> {
    record::reader::read(path, &TOPICS)
}

/// [`read`] on bytes; `shown` names the source in errors.
pub fn read_bytes(bytes: &[u8], shown: &str) -> Result<MicelleRecording, RecordError> {
    record::reader::read_bytes(bytes, shown, &TOPICS)
}

/// Decodes a `somersault.MicelleState` message.
pub fn decode_state(data: &[u8]) -> Result<MicelleFrame, String> {
    let m = <StateMessage as prost::Message>::decode(data).map_err(|e| e.to_string())?;
    let (x, v) = record::state::rows(&m)?;
    if m.zone.len() != x.len() {
        return Err(format!(
            "field `zone` holds {} values for {} monomers",
            m.zone.len(),
            x.len()
        ));
    }
    let zone = m
        .zone
        .iter()
        .map(|&z| match z {
            0..=2 => Ok(z as u8),
            _ => Err(format!(
                "field `zone` holds {z}; allowed: 0 (bulk), 1 (bottom wall), 2 (top wall)"
            )),
        })
        .collect::<Result<_, _>>()?;
    Ok(MicelleFrame {
        step: m.step,
        time: m.time,
        x,
        v,
        zone,
    })
}

/// Seconds of log time per τ.
pub const TIME_UNIT_S: f64 = 1.0;

/// Writes a micelle run.
pub struct MicelleRecorder {
    file: McapFile,
    channels: [u16; 4],
    seq: [u32; 4],
    types: Vec<u8>,
    box_lengths: [f64; 3],
    wall: f64,
    box_written: bool,
    scratch: Vec<u8>,
    /// The state message, refilled for every frame (its arrays keep their capacity).
    state_message: StateMessage,
}

fn schema_of<T: Encode>(fallback: &str) -> (String, String, Vec<u8>) {
    match T::get_schema() {
        Some(s) => (s.name, s.encoding, s.data.into_owned()),
        None => (fallback.into(), String::new(), Vec::new()),
    }
}

impl MicelleRecorder {
    /// Creates the file for a run of `sys` (metadata, attachment, channels).
    pub fn create(
        path: &Path,
        sys: &MicelleSystem,
        code_version: &str,
    ) -> Result<Self, RecordError> {
        let metadata = vec![
            (
                "run".to_string(),
                BTreeMap::from([
                    ("kind".to_string(), "micelle".to_string()),
                    ("spec_toml".to_string(), sys.spec_toml.clone()),
                    ("seed".to_string(), sys.seed.to_string()),
                    ("code_version".to_string(), code_version.to_string()),
                    (
                        record::RECORDING_FORMAT_KEY.to_string(),
                        record::RECORDING_FORMAT_VERSION.to_string(),
                    ),
                    ("monomers".to_string(), sys.x.len().to_string()),
                ]),
            ),
            (
                "units".to_string(),
                BTreeMap::from([
                    ("length".to_string(), "sigma (monomer diameter)".to_string()),
                    ("energy".to_string(), "k_B T".to_string()),
                    ("mass".to_string(), "monomer mass".to_string()),
                    (
                        "time".to_string(),
                        "tau = sigma sqrt(m / k_B T)".to_string(),
                    ),
                    ("log_time".to_string(), format!("{TIME_UNIT_S} s per tau")),
                ]),
            ),
        ];
        let attachments = vec![(
            "system.bin".to_string(),
            "application/x-somersault-micelle".to_string(),
            sys.to_bytes(),
        )];
        let mut file = McapFile::create(path, &metadata, &attachments, TIME_UNIT_S)?;
        let obs_schema =
            serde_json::to_vec(&schemars::schema_for!(MicelleObservables)).unwrap_or_default();
        let (pn, pe, pd) = schema_of::<PointCloud>("foxglove.PointCloud");
        let (bn, be, bd) = schema_of::<SceneUpdate>("foxglove.SceneUpdate");
        let channels = [
            file.channel(
                (
                    STATE_SCHEMA,
                    record::state::ENCODING,
                    &record::state::file_descriptor_set(),
                ),
                TOPIC_STATE,
                record::state::ENCODING,
            )?,
            file.channel(
                ("somersault.MicelleObservables", "jsonschema", &obs_schema),
                TOPIC_OBSERVABLES,
                "json",
            )?,
            file.channel((&pn, &pe, &pd), TOPIC_POINTS, "protobuf")?,
            file.channel((&bn, &be, &bd), TOPIC_BOX, "protobuf")?,
        ];
        Ok(Self {
            file,
            channels,
            seq: [0; 4],
            types: sys.types.clone(),
            box_lengths: sys.box_lengths,
            wall: sys.plan.wall_thickness,
            box_written: false,
            scratch: Vec::with_capacity(256 * 1024),
            state_message: StateMessage::default(),
        })
    }

    fn emit(&mut self, k: usize, time: f64) -> Result<(), RecordError> {
        let seq = self.seq[k];
        self.seq[k] += 1;
        self.file.write(self.channels[k], seq, time, &self.scratch)
    }

    fn decode_err(&self, topic: &str, k: usize, detail: String) -> RecordError {
        RecordError::Decode {
            path: self.file.partial().display().to_string(),
            topic: topic.into(),
            index: self.seq[k] as usize,
            detail,
        }
    }

    /// Finishes the file with its status (see [`McapFile::finish`]).
    pub fn finish(self, outcome: &str, steps: u64, message: &str) -> Result<PathBuf, RecordError> {
        self.file.finish(outcome, steps, message)
    }

    fn write_box(&mut self, time: f64) -> Result<(), RecordError> {
        let [lx, ly, lz] = self.box_lengths;
        let ts = self.stamp(time);
        let slab = |id: &str, z0: f64, h: f64, c: [f64; 4]| SceneEntity {
            timestamp: ts,
            frame_id: "world".into(),
            id: id.into(),
            cubes: vec![CubePrimitive {
                pose: Some(Pose {
                    position: Some(Vector3 {
                        x: lx / 2.0,
                        y: ly / 2.0,
                        z: z0 + h / 2.0,
                    }),
                    orientation: Some(Quaternion {
                        x: 0.0,
                        y: 0.0,
                        z: 0.0,
                        w: 1.0,
                    }),
                }),
                size: Some(Vector3 { x: lx, y: ly, z: h }),
                color: Some(Color {
                    r: c[0],
                    g: c[1],
                    b: c[2],
                    a: c[3],
                }),
            }],
            ..Default::default()
        };
        let update = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![
                slab("box", 0.0, lz, [0.8, 0.8, 0.9, 0.05]),
                slab("bottom wall", 0.0, self.wall, [0.4, 0.5, 0.9, 0.25]),
                slab("top wall", lz - self.wall, self.wall, [0.4, 0.5, 0.9, 0.25]),
            ],
        };
        self.scratch.clear();
        update
            .encode(&mut self.scratch)
            .map_err(|e| self.decode_err(TOPIC_BOX, 3, e.to_string()))?;
        self.emit(3, time)
    }

    fn stamp(&self, time: f64) -> Option<Timestamp> {
        let ns = self.file.log_time(time);
        Some(Timestamp::new(
            (ns / 1_000_000_000) as u32,
            (ns % 1_000_000_000) as u32,
        ))
    }
}

/// RGBA of a monomer by type and zone.
fn rgba(t: u8, zone: u8) -> [u8; 4] {
    match (zone, t) {
        (1 | 2, _) => [150, 150, 150, 255],
        (_, 0) => [240, 140, 40, 255],
        _ => [50, 110, 230, 255],
    }
}

impl Sink<MicelleFrame, MicelleObservables> for MicelleRecorder {
    type Error = RecordError;

    fn state(&mut self, frame: &MicelleFrame) -> Result<(), RecordError> {
        let encoded = self.state_message.encode_state(
            frame.step,
            frame.time,
            &frame.x,
            &frame.v,
            &frame.zone,
            &mut self.scratch,
        );
        encoded.map_err(|detail| self.decode_err(TOPIC_STATE, 0, detail))?;
        self.emit(0, frame.time)
    }

    fn observables(&mut self, sample: &MicelleObservables) -> Result<(), RecordError> {
        self.scratch.clear();
        serde_json::to_writer(&mut self.scratch, sample)
            .map_err(|e| self.decode_err(TOPIC_OBSERVABLES, 1, e.to_string()))?;
        record::finite_json(&self.scratch)
            .map_err(|detail| self.decode_err(TOPIC_OBSERVABLES, 1, detail))?;
        self.emit(1, sample.time)
    }

    fn scene(&mut self, time: f64, x: &[[f64; 3]], zone: &[u8]) -> Result<(), RecordError> {
        if !self.box_written {
            self.write_box(time)?;
            self.box_written = true;
        }
        const STRIDE: usize = 16;
        let mut data = Vec::with_capacity(x.len() * STRIDE);
        for (i, p) in x.iter().enumerate() {
            for c in p {
                data.extend_from_slice(&(*c as f32).to_le_bytes());
            }
            let t = self.types.get(i).copied().unwrap_or(0);
            data.extend_from_slice(&rgba(t, zone.get(i).copied().unwrap_or(0)));
        }
        let field = |name: &str, offset: u32, ty: NumericType| PackedElementField {
            name: name.into(),
            offset,
            r#type: ty as i32,
        };
        let cloud = PointCloud {
            timestamp: self.stamp(time),
            frame_id: "world".into(),
            pose: None,
            point_stride: STRIDE as u32,
            fields: vec![
                field("x", 0, NumericType::Float32),
                field("y", 4, NumericType::Float32),
                field("z", 8, NumericType::Float32),
                field("red", 12, NumericType::Uint8),
                field("green", 13, NumericType::Uint8),
                field("blue", 14, NumericType::Uint8),
                field("alpha", 15, NumericType::Uint8),
            ],
            data: data.into(),
        };
        self.scratch.clear();
        cloud
            .encode(&mut self.scratch)
            .map_err(|e| self.decode_err(TOPIC_POINTS, 2, e.to_string()))?;
        self.emit(2, time)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use prost::Message;

    #[test]
    fn a_micelle_state_keeps_its_zones_and_bad_zones_are_refused() {
        let mut buf = Vec::new();
        let x = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        let mut m = StateMessage::default();
        m.encode_state(3, 1.5, &x, &x, &[0, 2], &mut buf)
            .expect("encode");
        assert_eq!(decode_state(&buf).expect("decode").zone, vec![0, 2]);
        m.zone[1] = 7;
        buf.clear();
        m.encode(&mut buf).expect("encode");
        let err = decode_state(&buf).expect_err("zone 7");
        assert!(err.contains("`zone` holds 7"), "{err}");
    }
}
