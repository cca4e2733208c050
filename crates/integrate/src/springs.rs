//! Harmonic springs U = ½ k (r − l₀)², r = |x_j − x_i|, F_i = k (r − l₀) (x_j − x_i)/r.
//!
//! Stored as flat arrays (structure of arrays) so the per-step loop is one pass over memory.

use crate::Vec3;
use crate::force::Force;

/// A list of harmonic springs, each tagged with an energy group (e.g. shoulder / body).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HarmonicSprings {
    ij: Vec<[u32; 2]>,
    k: Vec<f64>,
    rest: Vec<f64>,
    group: Vec<u8>,
}

impl HarmonicSprings {
    /// An empty list.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a spring between beads i and j with stiffness k, rest length l₀ and energy group.
    pub fn add(&mut self, i: u32, j: u32, k: f64, rest: f64, group: u8) {
        self.ij.push([i, j]);
        self.k.push(k);
        self.rest.push(rest);
        self.group.push(group);
    }

    /// Number of springs.
    pub fn len(&self) -> usize {
        self.k.len()
    }

    /// True when there are no springs.
    pub fn is_empty(&self) -> bool {
        self.k.is_empty()
    }

    /// Energy of each group added into `out` (indexed by group).
    pub fn group_energies(&self, x: &[Vec3], out: &mut [f64]) {
        for s in 0..self.len() {
            let (_, r) = self.delta(x, s);
            out[self.group[s] as usize] += 0.5 * self.k[s] * (r - self.rest[s]).powi(2);
        }
    }

    /// Force that spring `s` exerts on its first bead i (towards j when stretched).
    pub fn force_on_first(&self, x: &[Vec3], s: usize) -> Vec3 {
        let (d, r) = self.delta(x, s);
        let m = self.k[s] * (r - self.rest[s]) / r;
        [m * d[0], m * d[1], m * d[2]]
    }

    fn delta(&self, x: &[Vec3], s: usize) -> (Vec3, f64) {
        let [i, j] = self.ij[s];
        let (a, b) = (x[i as usize], x[j as usize]);
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        (d, (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt())
    }
}

impl Force for HarmonicSprings {
    fn name(&self) -> &'static str {
        "springs"
    }

    fn accumulate(&mut self, x: &[Vec3], f: &mut [Vec3]) -> f64 {
        let mut energy = 0.0;
        for ((&[i, j], &k), &l0) in self.ij.iter().zip(&self.k).zip(&self.rest) {
            let (i, j) = (i as usize, j as usize);
            let (a, b) = (x[i], x[j]);
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let stretch = r - l0;
            energy += 0.5 * k * stretch * stretch;
            let m = k * stretch / r;
            let g = [m * d[0], m * d[1], m * d[2]];
            let fi = &mut f[i];
            fi[0] += g[0];
            fi[1] += g[1];
            fi[2] += g[2];
            let fj = &mut f[j];
            fj[0] -= g[0];
            fj[1] -= g[1];
            fj[2] -= g[2];
        }
        energy
    }
}
