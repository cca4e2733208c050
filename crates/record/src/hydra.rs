//! What a Hydra run records besides its frames: its topics and schema names, metadata,
//! attachments and the scene style.

use crate::scene::SceneStyle;
use crate::writer::RunHeader;
use network::{Network, Region};
use std::collections::BTreeMap;

/// Topic of Hydra's full-precision states.
pub const TOPIC_STATE: &str = "/hydra/state";
/// Topic of Hydra's observables.
pub const TOPIC_OBSERVABLES: &str = "/hydra/observables";
/// Topic of Hydra's 3-D scene.
pub const TOPIC_SCENE: &str = "/hydra/scene";
/// Schema name of Hydra's state frames.
pub const STATE_SCHEMA: &str = crate::state::HYDRA_SCHEMA;
/// Schema name of Hydra's observables.
pub const OBSERVABLES_SCHEMA: &str = "somersault.Observables";
/// Name of the attachment that holds the built network (network file format), so analysis
/// needs nothing but the recording.
pub const NETWORK_ATTACHMENT: &str = "network.bin";

/// Bead colours: shoulder, body, anchored head ring, basal ring (RGBA).
pub const SHOULDER: [f64; 4] = [0.95, 0.55, 0.15, 1.0];
/// Body bead colour.
pub const BODY: [f64; 4] = [0.15, 0.6, 0.7, 1.0];
/// Anchored bead colour.
pub const ANCHORED: [f64; 4] = [0.5, 0.5, 0.5, 1.0];
/// Basal-tip bead colour.
pub const BASAL: [f64; 4] = [0.85, 0.15, 0.2, 1.0];

/// How the scene draws this network.
pub fn scene_style(net: &Network) -> SceneStyle {
    let basal = net.basal_ring();
    let colours = (0..net.bead_count())
        .map(|b| {
            if net.anchored[b] {
                ANCHORED
            } else if basal.contains(&b) {
                BASAL
            } else if net.region_of(b) == Region::Shoulder {
                SHOULDER
            } else {
                BODY
            }
        })
        .collect();
    SceneStyle {
        entity: "hydra".into(),
        pairs: net.springs.iter().map(|s| [s.i, s.j]).collect(),
        colours,
        bead_diameter: 0.5
            * net
                .report
                .radius
                .min(net.report.length / f64::from(net.rings.max(2) - 1)),
        floor_height: net.floor.map(|f| f.height),
        floor_half_width: 0.75 * net.report.length,
    }
}

/// The metadata and attachments recorded with every run.
pub fn header(net: &network::Network, spec_text: Option<&str>) -> RunHeader {
    let run = BTreeMap::from([
        ("kind".to_string(), "hydra".to_string()),
        ("spec_toml".to_string(), net.spec_toml.clone()),
        (
            "seed".to_string(),
            "none (the Hydra model has no random numbers)".to_string(),
        ),
        ("code_version".to_string(), net.code_version.clone()),
        (
            crate::RECORDING_FORMAT_KEY.to_string(),
            crate::RECORDING_FORMAT_VERSION.to_string(),
        ),
        (
            "network_format_version".to_string(),
            network::file::FORMAT_VERSION.to_string(),
        ),
        (
            "time_step_su".to_string(),
            format!("{:e}", net.plan.time_step),
        ),
        ("steps_planned".to_string(), net.plan.steps.to_string()),
    ]);
    let u = &net.units;
    let mut units = BTreeMap::new();
    for row in u.table() {
        units.insert(
            format!("{} [{}]", row.dimension, row.unit),
            format!("{:e}", row.si),
        );
    }
    units.insert("xi".into(), format!("{:e}", u.xi));
    units.insert("drag_sim".into(), format!("{:e}", u.drag_sim));
    units.insert("gravity_sim".into(), format!("{:e}", u.gravity_sim));
    units.insert("log_time".into(), "nanoseconds of physical time".into());
    let r = &net.report;
    let build = BTreeMap::from([
        ("k0".to_string(), format!("{:e}", r.k0)),
        ("alpha".to_string(), format!("{}", r.alpha)),
        (
            "target_energy".to_string(),
            format!("{:e}", r.target_energy),
        ),
        ("pose_energy".to_string(), format!("{:e}", r.pose_energy)),
        (
            "pose_energy_shoulder".to_string(),
            format!("{:e}", r.pose_energy_shoulder),
        ),
        (
            "strain_shoulder".to_string(),
            format!("{}", r.strain_shoulder),
        ),
        ("strain_body".to_string(), format!("{}", r.strain_body)),
        ("length".to_string(), format!("{}", r.length)),
        ("radius".to_string(), format!("{}", r.radius)),
        (
            "elastogravity_body".to_string(),
            format!("{}", r.elastogravity_body),
        ),
        ("beads".to_string(), net.bead_count().to_string()),
        ("springs".to_string(), net.springs.len().to_string()),
    ]);
    let mut attachments = vec![
        (
            "resolved-spec.toml".to_string(),
            "application/toml".to_string(),
            net.spec_toml.clone().into_bytes(),
        ),
        (
            NETWORK_ATTACHMENT.to_string(),
            "application/octet-stream".to_string(),
            network::file::to_bytes(net),
        ),
    ];
    if let Some(text) = spec_text {
        attachments.insert(
            0,
            (
                "spec.toml".to_string(),
                "application/toml".to_string(),
                text.as_bytes().to_vec(),
            ),
        );
    }
    RunHeader {
        metadata: vec![
            ("run".into(), run),
            ("units".into(), units),
            ("build".into(), build),
        ],
        attachments,
        time_unit_s: u.time_s,
        scene: Some(scene_style(net)),
    }
}
