//! The pressure tensor per layer (a measurement the thesis lists as future work, section 5.6):
//! a kinetic part from the velocities relative to the layer flow and the virial of the pair
//! forces shared among the layers by the Irving–Kirkwood slab rule.
//!
//! For layer L of volume V_L = L_x L_y Δz:
//!
//! P_L = (1/V_L) \[ N_L/(N_L − 1) Σ_{i∈L} m (v_i − u_L) ⊗ (v_i − u_L)
//!        + Σ_{pairs ij} f_L(ij) r_ij ⊗ F_ij \]
//!
//! with u_L the layer's mean velocity (what the `relative` thermostat and the `layer_flow`
//! friction use as the flow; the factor N_L/(N_L − 1) restores the degrees of freedom the mean
//! takes, so an ideal gas gives ρk_BT exactly in expectation), r_ij = x_i − x_j (nearest
//! image), F_ij the pair force on i from j, and f_L(ij) the fraction of the z-extent of the
//! segment from x_j to x_i that lies in layer L (the Irving–Kirkwood slab rule, equivalent to
//! the method of planes for slabs; a pair with equal heights counts fully in its layer; the
//! parts of a segment outside the layers, in the walls, are dropped). Every pair counts, the
//! frozen wall monomers' included: they exert forces on the bulk. The stress is σ = −P; the
//! shear stress of the flow curve is σ_xz = −P_xz.
//!
//! Components are stored as \[xx, yy, zz, xy, xz, yz\] ([`Sym6`]); pair forces are central, so
//! the tensor is symmetric.

use crate::Vec3;
use crate::layers::{LayerMoments, Layers};

/// A symmetric tensor as \[xx, yy, zz, xy, xz, yz\].
pub type Sym6 = [f64; 6];

/// The names of the [`Sym6`] components, in order.
pub const COMPONENTS: [&str; 6] = ["xx", "yy", "zz", "xy", "xz", "yz"];

/// a ⊗ b of two vectors along one line (symmetric part), scaled by `w`.
#[inline(always)]
pub fn outer(a: &Vec3, b: &Vec3, w: f64) -> Sym6 {
    [
        w * a[0] * b[0],
        w * a[1] * b[1],
        w * a[2] * b[2],
        w * a[0] * b[1],
        w * a[0] * b[2],
        w * a[1] * b[2],
    ]
}

/// Calls `visit(k, fraction)` for every layer k that the z-extent of a segment from height
/// `za` to `zb` overlaps, with the fraction of that extent inside layer k (the
/// Irving–Kirkwood slab rule). A segment with `za == zb` gives its layer the fraction 1. With
/// `period` (a periodic z of that length) the segment's images one period up and down count
/// too, so a segment through the periodic boundary is shared between the top and bottom layers.
#[inline]
pub fn share_segment(
    za: f64,
    zb: f64,
    layers: &Layers,
    period: Option<f64>,
    mut visit: impl FnMut(usize, f64),
) {
    let (lo, hi) = if za <= zb { (za, zb) } else { (zb, za) };
    let len = hi - lo;
    let images: &[f64] = if period.is_some() {
        &[0.0, -1.0, 1.0]
    } else {
        &[0.0]
    };
    let p = period.unwrap_or(0.0);
    if len.is_nan() || len <= 0.0 {
        for m in images {
            if let Some(k) = layers.of(lo + m * p) {
                visit(k, 1.0);
                return;
            }
        }
        return;
    }
    let t = layers.thickness;
    let top = layers.count as f64;
    for m in images {
        let (a, b) = (lo + m * p, hi + m * p);
        let fa = ((a - layers.z0) / t).floor().max(0.0);
        let fb = ((b - layers.z0) / t).floor().min(top - 1.0);
        if fa.is_nan() || fb.is_nan() || fa > fb {
            continue;
        }
        for k in fa as usize..=fb as usize {
            let (bottom, ceiling) = (layers.z0 + k as f64 * t, layers.z0 + (k + 1) as f64 * t);
            let overlap = b.min(ceiling) - a.max(bottom);
            if overlap > 0.0 {
                visit(k, overlap / len);
            }
        }
    }
}

/// The per-layer sums of one stress sample (not yet divided by the layer volume).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LayerStress {
    /// N_L/(N_L − 1) Σ m (v − u_L) ⊗ (v − u_L) per layer (zero for fewer than two monomers).
    pub kinetic: Vec<Sym6>,
    /// Σ f_L r_ij ⊗ F_ij per layer.
    pub virial: Vec<Sym6>,
    moments: LayerMoments,
}

impl LayerStress {
    /// The kinetic sums of the free particles over `layers` into [`LayerStress::kinetic`]
    /// (buffers reused; sums in particle order).
    pub fn gather_kinetic(
        &mut self,
        layers: &Layers,
        x: &[Vec3],
        v: &[Vec3],
        free: &[bool],
        mass: f64,
    ) {
        self.moments.gather(layers, x, v, free);
        self.kinetic.clear();
        self.kinetic.resize(layers.count, [0.0; 6]);
        for i in 0..x.len() {
            if !free.get(i).copied().unwrap_or(false) {
                continue;
            }
            let Some(k) = layers.of(x[i][2]) else {
                continue;
            };
            let u = self.moments.mean_velocity(k);
            let w = [v[i][0] - u[0], v[i][1] - u[1], v[i][2] - u[2]];
            let t = outer(&w, &w, mass);
            for (s, d) in self.kinetic[k].iter_mut().zip(t) {
                *s += d;
            }
        }
        for (k, s) in self.kinetic.iter_mut().enumerate() {
            let n = self.moments.count[k];
            let bessel = if n >= 2 {
                n as f64 / (n - 1) as f64
            } else {
                0.0
            };
            for c in s.iter_mut() {
                *c *= bessel;
            }
        }
    }

    /// Particles counted in layer `k` by the last [`LayerStress::gather_kinetic`].
    pub fn count(&self, k: usize) -> u64 {
        self.moments.count.get(k).copied().unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shares(za: f64, zb: f64, layers: &Layers, period: Option<f64>) -> Vec<f64> {
        let mut out = vec![0.0; layers.count];
        share_segment(za, zb, layers, period, |k, f| out[k] += f);
        out
    }

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-14)
    }

    #[test]
    fn a_pair_across_layer_boundaries_is_shared_by_the_length_in_each_layer() {
        let layers = Layers {
            z0: 2.0,
            thickness: 1.0,
            count: 5,
        };
        // 2.3 … 4.8: 0.7 in layer 0, 1 in layer 1, 0.8 in layer 2, of 2.5
        let s = shares(4.8, 2.3, &layers, None);
        assert!(close(&s, &[0.28, 0.4, 0.32, 0.0, 0.0]), "{s:?}");
        // within one layer, and at equal heights
        assert!(close(
            &shares(3.2, 3.7, &layers, None),
            &[0.0, 1.0, 0.0, 0.0, 0.0]
        ));
        assert!(close(
            &shares(5.5, 5.5, &layers, None),
            &[0.0, 0.0, 0.0, 1.0, 0.0]
        ));
        // the part in a wall (below z0 or above the last layer) is dropped
        let s = shares(1.0, 3.0, &layers, None);
        assert!(close(&s, &[0.5, 0.0, 0.0, 0.0, 0.0]), "{s:?}");
        let s = shares(6.5, 8.5, &layers, None);
        assert!(close(&s, &[0.0, 0.0, 0.0, 0.0, 0.25]), "{s:?}");
        // across a periodic boundary: half in the top layer, half in the bottom one
        let ring = Layers {
            z0: 0.0,
            thickness: 1.0,
            count: 10,
        };
        let s = shares(9.5, 10.5, &ring, Some(10.0));
        let mut expected = vec![0.0; 10];
        (expected[9], expected[0]) = (0.5, 0.5);
        assert!(close(&s, &expected), "{s:?}");
        let s = shares(-0.25, 0.75, &ring, Some(10.0));
        (expected[9], expected[0]) = (0.25, 0.75);
        assert!(close(&s, &expected), "{s:?}");
    }
}
