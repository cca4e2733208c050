//! A constant force on each bead (effective gravity with buoyancy): F_i = g_i, U = −Σ g_i · x_i.

use crate::Vec3;
use crate::force::Force;

/// Constant per-bead forces.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantForce {
    per_bead: Vec<Vec3>,
}

impl ConstantForce {
    /// One force vector per bead.
    pub fn new(per_bead: Vec<Vec3>) -> Self {
        Self { per_bead }
    }
}

impl Force for ConstantForce {
    fn name(&self) -> &'static str {
        "gravity"
    }

    fn accumulate(&mut self, _x: &[Vec3], f: &mut [Vec3]) {
        add_constant(&self.per_bead, f);
    }

    fn energy(&self, x: &[Vec3]) -> f64 {
        -self
            .per_bead
            .iter()
            .zip(x)
            .map(|(g, xi)| g[0] * xi[0] + g[1] * xi[1] + g[2] * xi[2])
            .sum::<f64>()
    }
}

/// f += g (compiled for several instruction sets).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn add_constant(per_bead: &[Vec3], f: &mut [Vec3]) {
    for (g, fi) in per_bead.iter().zip(f.iter_mut()) {
        fi[0] += g[0];
        fi[1] += g[1];
        fi[2] += g[2];
    }
}
