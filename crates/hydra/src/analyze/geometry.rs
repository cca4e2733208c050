//! Geometric sanity of a state: inverted segments, flipped axial springs and kinks.
//!
//! With c_i the centre of ring i and f_i the ring's orientation (the normal of the polygon of
//! its beads, signed so that it points from ring i towards ring i+1 in the built pose):
//! - ring i is *inverted* when (c_{i+1} − c_i) · f_i < 0 — ring i+1 has passed through ring i;
//! - an axial spring is *flipped* when (x_j − x_i) · (c_{i+1} − c_i) < 0;
//! - there is a *kink* at ring i when the angle between c_i − c_{i−1} and c_{i+1} − c_i exceeds
//!   the threshold.

use crate::network::{Family, Network};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Result of the geometric check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GeometryCheck {
    /// Rings found inverted relative to their neighbour.
    pub inverted_rings: Vec<u32>,
    /// Number of axial springs pointing against the local axis.
    pub flipped_axial_springs: usize,
    /// Rings at which the centre line bends more than the kink threshold.
    pub kinks: Vec<u32>,
    /// Largest bend between consecutive segments [deg].
    pub max_bend_deg: f64,
}

impl GeometryCheck {
    /// True when there are no inverted rings, flipped springs or kinks.
    pub fn is_clean(&self) -> bool {
        self.inverted_rings.is_empty() && self.flipped_axial_springs == 0 && self.kinks.is_empty()
    }
}

/// Ring centres of a configuration.
pub fn ring_centres(net: &Network, x: &[[f64; 3]]) -> Vec<[f64; 3]> {
    (0..net.rings)
        .map(|r| mean(&x[net.ring_beads(r)]))
        .collect()
}

fn mean(p: &[[f64; 3]]) -> [f64; 3] {
    let n = p.len() as f64;
    let mut c = [0.0; 3];
    for q in p {
        for k in 0..3 {
            c[k] += q[k] / n;
        }
    }
    c
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn ring_normal(x: &[[f64; 3]], beads: std::ops::Range<usize>) -> [f64; 3] {
    let c = mean(&x[beads.clone()]);
    let pts = &x[beads];
    let mut n = [0.0; 3];
    for k in 0..pts.len() {
        let a = sub(pts[k], c);
        let b = sub(pts[(k + 1) % pts.len()], c);
        let t = cross(a, b);
        for d in 0..3 {
            n[d] += t[d];
        }
    }
    n
}

/// Checks configuration `x` of `net` (sign conventions taken from the built pose).
pub fn check(net: &Network, x: &[[f64; 3]]) -> GeometryCheck {
    let c = ring_centres(net, x);
    let c0 = ring_centres(net, &net.positions);
    let rings = net.rings as usize;
    let mut inverted = Vec::new();
    for i in 0..rings - 1 {
        let sign0 = dot(
            sub(c0[i + 1], c0[i]),
            ring_normal(&net.positions, net.ring_beads(i as u32)),
        )
        .signum();
        let now = dot(
            sub(c[i + 1], c[i]),
            ring_normal(x, net.ring_beads(i as u32)),
        );
        if now * sign0 < 0.0 {
            inverted.push(i as u32);
        }
    }
    let per_ring = net.beads_per_ring as usize;
    let flipped = net
        .springs
        .iter()
        .filter(|s| s.family == Family::Axial)
        .filter(|s| {
            let ring = s.i as usize / per_ring;
            dot(
                sub(x[s.j as usize], x[s.i as usize]),
                sub(c[ring + 1], c[ring]),
            ) < 0.0
        })
        .count();
    let mut kinks = Vec::new();
    let mut max_bend: f64 = 0.0;
    for i in 1..rings - 1 {
        let a = sub(c[i], c[i - 1]);
        let b = sub(c[i + 1], c[i]);
        let cosang = dot(a, b) / (dot(a, a).sqrt() * dot(b, b).sqrt()).max(f64::MIN_POSITIVE);
        let bend = cosang.clamp(-1.0, 1.0).acos().to_degrees();
        max_bend = max_bend.max(bend);
        if bend > net.criteria.kink_angle_deg {
            kinks.push(i as u32);
        }
    }
    GeometryCheck {
        inverted_rings: inverted,
        flipped_axial_springs: flipped,
        kinks,
        max_bend_deg: max_bend,
    }
}
