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

    fn accumulate(&mut self, x: &[Vec3], f: &mut [Vec3]) -> f64 {
        add_constant(&self.per_bead, x, f)
    }
}

/// f += g and returns −Σ g·x, with four partial sums in a fixed order.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn add_constant(per_bead: &[Vec3], x: &[Vec3], f: &mut [Vec3]) -> f64 {
    let mut lanes = [0.0; 4];
    for (t, ((g, xi), fi)) in per_bead.iter().zip(x).zip(f.iter_mut()).enumerate() {
        fi[0] += g[0];
        fi[1] += g[1];
        fi[2] += g[2];
        lanes[t % 4] -= g[0] * xi[0] + g[1] * xi[1] + g[2] * xi[2];
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3])
}
