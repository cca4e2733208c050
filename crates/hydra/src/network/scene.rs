//! How the generic 3-D scene draws a Hydra network (`model::SceneStyle`): the recording's
//! scene and the Hydra model's [`model::Model::scene_style`] both use it.

use super::{Network, Region};
use model::SceneStyle;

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
