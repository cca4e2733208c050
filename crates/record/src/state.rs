//! The full-precision state channels (`/hydra/state`, `/micelle/state`): protobuf messages
//! with their `FileDescriptorSet` stored as the channel's schema, so Foxglove, the `mcap` CLI
//! and any MCAP library with protobuf support decode them with nothing but the file.
//!
//! The layout, as `.proto` ([`PROTO_SOURCE`]):
//!
//! ```text
//! syntax = "proto3";
//! package somersault;
//! message HydraState   { uint64 step = 1; double time = 2;
//!                        repeated double x = 3; repeated double y = 4; repeated double z = 5;
//!                        repeated double vx = 6; repeated double vy = 7; repeated double vz = 8; }
//! message MicelleState { ... the same eight fields ...; repeated uint32 zone = 9; }
//! ```
//!
//! One array per coordinate (structure of arrays) rather than one flat `xyz` array: Foxglove's
//! message paths then address bead `i` directly (`/hydra/state.z[249]` in a Plot panel is the
//! height of bead 249), and numpy builds `(beads, 3)` with one `column_stack`. The arrays are
//! packed doubles, bit for bit the simulation's `f64`s, so the file stays exact enough for
//! analysis and restart; prost writes fields in tag order, so the same state gives the same
//! bytes. Both models share one Rust message ([`StateMessage`]): a Hydra state has no zones,
//! and an empty repeated field is not written, so its bytes are a valid `HydraState`.

use prost::Message;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};

/// Message encoding of the state channels (format 2 on).
pub const ENCODING: &str = "protobuf";
/// Schema name of a Hydra state.
pub const HYDRA_SCHEMA: &str = "somersault.HydraState";
/// Schema name of a micelle state.
pub const MICELLE_SCHEMA: &str = "somersault.MicelleState";
/// The messages as `.proto` source, for readers that generate code instead of using the
/// descriptor stored in the file (the same fields as [`file_descriptor_set`]).
pub const PROTO_SOURCE: &str = r#"syntax = "proto3";
package somersault;

// One recorded state of a Hydra run: step, time [su], positions [su] and velocities [su]
// of every bead, one array per coordinate (bead index = ring * beads_per_ring + position).
message HydraState {
  uint64 step = 1;
  double time = 2;
  repeated double x = 3;
  repeated double y = 4;
  repeated double z = 5;
  repeated double vx = 6;
  repeated double vy = 7;
  repeated double vz = 8;
}

// One recorded state of a micelle run: lengths in sigma, time in tau; monomer i is type A
// for even i, B for odd i; zone 0 bulk, 1 bottom wall, 2 top wall.
message MicelleState {
  uint64 step = 1;
  double time = 2;
  repeated double x = 3;
  repeated double y = 4;
  repeated double z = 5;
  repeated double vx = 6;
  repeated double vy = 7;
  repeated double vz = 8;
  repeated uint32 zone = 9;
}
"#;

/// A state message of either model (see the module doc); kept by a recorder and refilled
/// for every frame, so recording allocates nothing after the first frame.
#[derive(Clone, PartialEq, Message)]
pub struct StateMessage {
    /// Step index.
    #[prost(uint64, tag = "1")]
    pub step: u64,
    /// Time (su for Hydra, τ for micelles).
    #[prost(double, tag = "2")]
    pub time: f64,
    /// x of every bead or monomer.
    #[prost(double, repeated, tag = "3")]
    pub x: Vec<f64>,
    /// y of every bead or monomer.
    #[prost(double, repeated, tag = "4")]
    pub y: Vec<f64>,
    /// z of every bead or monomer.
    #[prost(double, repeated, tag = "5")]
    pub z: Vec<f64>,
    /// x velocity.
    #[prost(double, repeated, tag = "6")]
    pub vx: Vec<f64>,
    /// y velocity.
    #[prost(double, repeated, tag = "7")]
    pub vy: Vec<f64>,
    /// z velocity.
    #[prost(double, repeated, tag = "8")]
    pub vz: Vec<f64>,
    /// Zone of each monomer (micelles only; empty for Hydra).
    #[prost(uint32, repeated, tag = "9")]
    pub zone: Vec<u32>,
}

impl StateMessage {
    /// Refills the message from a state (zones empty for Hydra) and encodes it into `out`
    /// (cleared first).
    pub fn encode_state(
        &mut self,
        step: u64,
        time: f64,
        x: &[[f64; 3]],
        v: &[[f64; 3]],
        zone: &[u8],
        out: &mut Vec<u8>,
    ) -> Result<(), String> {
        self.step = step;
        self.time = time;
        split(x, [&mut self.x, &mut self.y, &mut self.z]);
        split(v, [&mut self.vx, &mut self.vy, &mut self.vz]);
        self.zone.clear();
        self.zone.extend(zone.iter().map(|&z| u32::from(z)));
        out.clear();
        self.encode(out).map_err(|e| e.to_string())
    }
}

/// Writes the columns of `rows` into `cols` (each cleared first).
fn split(rows: &[[f64; 3]], cols: [&mut Vec<f64>; 3]) {
    for (k, col) in cols.into_iter().enumerate() {
        col.clear();
        col.extend(rows.iter().map(|r| r[k]));
    }
}

/// Joins three equally long columns into rows; an error names the first that differs.
fn join(cols: [(&str, &[f64]); 3], n: usize) -> Result<Vec<[f64; 3]>, String> {
    if let Some((name, c)) = cols.iter().find(|(_, c)| c.len() != n) {
        return Err(format!(
            "field `{name}` holds {} values where `x` holds {n}; every coordinate array must have one value per bead",
            c.len()
        ));
    }
    Ok((0..n)
        .map(|i| [cols[0].1[i], cols[1].1[i], cols[2].1[i]])
        .collect())
}

/// Positions and velocities as rows of \[x, y, z\].
pub type Rows = (Vec<[f64; 3]>, Vec<[f64; 3]>);

/// Decodes the positions and velocities of a state message.
pub fn rows(m: &StateMessage) -> Result<Rows, String> {
    let n = m.x.len();
    let x = join([("x", &m.x), ("y", &m.y), ("z", &m.z)], n)?;
    let v = join([("vx", &m.vx), ("vy", &m.vy), ("vz", &m.vz)], n)?;
    Ok((x, v))
}

fn field(name: &str, number: i32, ty: Type, label: Label) -> FieldDescriptorProto {
    FieldDescriptorProto {
        name: Some(name.into()),
        number: Some(number),
        label: Some(label as i32),
        r#type: Some(ty as i32),
        json_name: Some(name.into()),
        ..Default::default()
    }
}

fn message(name: &str, zones: bool) -> DescriptorProto {
    let mut fields = vec![
        field("step", 1, Type::Uint64, Label::Optional),
        field("time", 2, Type::Double, Label::Optional),
    ];
    for (k, name) in ["x", "y", "z", "vx", "vy", "vz"].into_iter().enumerate() {
        fields.push(field(name, 3 + k as i32, Type::Double, Label::Repeated));
    }
    if zones {
        fields.push(field("zone", 9, Type::Uint32, Label::Repeated));
    }
    DescriptorProto {
        name: Some(name.into()),
        field: fields,
        ..Default::default()
    }
}

/// The `FileDescriptorSet` of both state messages (`somersault/state.proto`), as stored in
/// the schema record of the state channels.
pub fn file_descriptor_set() -> Vec<u8> {
    FileDescriptorSet {
        file: vec![FileDescriptorProto {
            name: Some("somersault/state.proto".into()),
            package: Some("somersault".into()),
            message_type: vec![message("HydraState", false), message("MicelleState", true)],
            syntax: Some("proto3".into()),
            ..Default::default()
        }],
    }
    .encode_to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_round_trips_bit_for_bit() {
        let (step, time) = (7, 0.1 + 0.2);
        let x = vec![[1.0, -0.0, f64::MIN_POSITIVE], [3.5, 1e300, -2.25]];
        let v = vec![[0.1, 0.2, 0.3], [-1.0, 5e-324, 9.0]];
        let mut buf = Vec::new();
        StateMessage::default()
            .encode_state(step, time, &x, &v, &[], &mut buf)
            .expect("encode");
        let back = StateMessage::decode(buf.as_slice()).expect("decode");
        assert_eq!(back.step, step);
        assert_eq!(back.time.to_bits(), time.to_bits());
        assert!(back.zone.is_empty(), "no zones given, none written");
        let (bx, bv) = rows(&back).expect("rows");
        let bits = |a: &[[f64; 3]]| a.iter().flatten().map(|f| f.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&bx), bits(&x));
        assert_eq!(bits(&bv), bits(&v));
    }

    #[test]
    fn arrays_of_different_lengths_are_refused_naming_the_field() {
        let m = StateMessage {
            x: vec![1.0, 2.0],
            y: vec![1.0, 2.0],
            z: vec![1.0],
            vx: vec![0.0; 2],
            vy: vec![0.0; 2],
            vz: vec![0.0; 2],
            ..Default::default()
        };
        let err = rows(&m).expect_err("short z");
        assert!(err.contains("field `z` holds 1 values"), "{err}");
    }

    #[test]
    fn the_descriptor_declares_both_messages_with_every_field() {
        let set = FileDescriptorSet::decode(file_descriptor_set().as_slice()).expect("decode");
        let file = &set.file[0];
        assert_eq!(file.package.as_deref(), Some("somersault"));
        let names: Vec<_> = file.message_type.iter().map(|m| m.name()).collect();
        assert_eq!(names, ["HydraState", "MicelleState"]);
        assert_eq!(file.message_type[0].field.len(), 8);
        assert_eq!(file.message_type[1].field.len(), 9);
        assert_eq!(
            format!("{}.{}", file.package(), names[0]),
            HYDRA_SCHEMA,
            "schema name is package.message"
        );
        // the descriptor and PROTO_SOURCE name the same fields
        for m in &file.message_type {
            for f in &m.field {
                assert!(
                    PROTO_SOURCE.contains(&format!("{} = {};", f.name(), f.number())),
                    "{} missing from PROTO_SOURCE",
                    f.name()
                );
            }
        }
    }
}
