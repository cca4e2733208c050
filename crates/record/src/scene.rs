//! The 3-D scene channel: `foxglove.SceneUpdate`, protobuf-encoded with the `foxglove` crate's
//! own types and schema, so Foxglove's 3D panel shows it with no extension.
//!
//! Protobuf rather than JSON: the schema is Foxglove's own (no hand-copied JSON Schema to keep
//! current), and binary doubles keep a 500-sphere, 2 220-line frame near 60 kB before
//! compression instead of several hundred in JSON. The independent reader decodes it with the
//! schema stored in the file.
//!
//! Each frame is one entity named by the model's style (Hydra's `hydra`: a sphere per bead
//! coloured by region, and one line list of every spring, indexed into the bead positions)
//! plus, when the style has a floor, an entity `floor` (a thin square).

use foxglove::Encode;
use foxglove::schemas::{
    Color, CubePrimitive, LinePrimitive, Point3, Pose, Quaternion, SceneEntity, SceneUpdate,
    SpherePrimitive, Timestamp, Vector3, line_primitive,
};

/// Frame of reference of every entity.
pub const FRAME: &str = "world";

pub use model::SceneStyle;

/// Colour of the spring lines.
const LINE_COLOUR: [f64; 4] = [0.75, 0.75, 0.8, 0.6];
/// Colour of the floor.
const FLOOR_COLOUR: [f64; 4] = [0.55, 0.45, 0.35, 0.5];

fn colour(c: [f64; 4]) -> Option<Color> {
    Some(Color {
        r: c[0],
        g: c[1],
        b: c[2],
        a: c[3],
    })
}

fn identity() -> Option<Quaternion> {
    Some(Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    })
}

/// The schema record (name, encoding, data) of the scene channel.
pub fn schema() -> (String, String, Vec<u8>) {
    match SceneUpdate::get_schema() {
        Some(s) => (s.name, s.encoding, s.data.into_owned()),
        None => ("foxglove.SceneUpdate".into(), String::new(), Vec::new()),
    }
}

/// Encodes one scene frame at log time `log_ns` into `out` (cleared first).
pub fn encode_frame(
    style: &SceneStyle,
    x: &[[f64; 3]],
    log_ns: u64,
    out: &mut Vec<u8>,
) -> Result<(), String> {
    let ts = Some(Timestamp::new(
        (log_ns / 1_000_000_000) as u32,
        (log_ns % 1_000_000_000) as u32,
    ));
    let d = style.bead_diameter;
    let spheres = x
        .iter()
        .enumerate()
        .map(|(b, p)| SpherePrimitive {
            pose: Some(Pose {
                position: Some(Vector3 {
                    x: p[0],
                    y: p[1],
                    z: p[2],
                }),
                orientation: identity(),
            }),
            size: Some(Vector3 { x: d, y: d, z: d }),
            color: colour(style.colours.get(b).copied().unwrap_or([1.0; 4])),
        })
        .collect();
    let lines = vec![LinePrimitive {
        r#type: line_primitive::Type::LineList as i32,
        pose: Some(Pose {
            position: Some(Vector3 {
                x: 0.0,
                y: 0.0,
                z: 0.0,
            }),
            orientation: identity(),
        }),
        thickness: 0.04,
        scale_invariant: false,
        points: x
            .iter()
            .map(|p| Point3 {
                x: p[0],
                y: p[1],
                z: p[2],
            })
            .collect(),
        color: colour(LINE_COLOUR),
        colors: Vec::new(),
        indices: style.pairs.iter().flatten().copied().collect(),
    }];
    let mut entities = vec![SceneEntity {
        timestamp: ts,
        frame_id: FRAME.into(),
        // the model's entity (Hydra's is `hydra`)
        id: if style.entity.is_empty() {
            "beads".into()
        } else {
            style.entity.clone()
        },
        spheres,
        lines,
        ..Default::default()
    }];
    if let Some(h) = style.floor_height {
        let w = style.floor_half_width;
        entities.push(SceneEntity {
            timestamp: ts,
            frame_id: FRAME.into(),
            id: "floor".into(),
            cubes: vec![CubePrimitive {
                pose: Some(Pose {
                    position: Some(Vector3 {
                        x: w * 0.5,
                        y: 0.0,
                        z: h - 0.01,
                    }),
                    orientation: identity(),
                }),
                size: Some(Vector3 {
                    x: 2.0 * w,
                    y: w,
                    z: 0.02,
                }),
                color: colour(FLOOR_COLOUR),
            }],
            ..Default::default()
        });
    }
    out.clear();
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
    .encode(out)
    .map_err(|e| e.to_string())
}
