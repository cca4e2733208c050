//! The substrate: a WCA wall that pushes beads up only (eq. 2.10–2.12).
//!
//! With h = z − z₀ the height above the plane and r_c = 2^(1/6) σ,
//! U(h) = 4ε[(σ/h)¹² − (σ/h)⁶] + ε and F_z(h) = 24ε/h [2(σ/h)¹² − (σ/h)⁶] for h < r_c, else 0.
//! The force is continuous and zero at r_c (eq. 2.12's shift F_LJ(2^(1/6)σ) is zero).
//! A bead at or below the plane gets the force at h = σ/10⁴ (huge, finite), so the run's
//! blow-up checks see it rather than a division by zero.

use crate::Vec3;
use crate::columns::{ColumnForce, Columns, ColumnsMut};
use crate::force::Force;

/// Beads tested together for contact with the floor.
const CHUNK: usize = 16;

/// The WCA floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WcaFloor {
    /// Height of the plane z₀.
    pub height: f64,
    /// σ.
    pub sigma: f64,
    /// ε.
    pub epsilon: f64,
}

impl WcaFloor {
    /// Cut-off height above the plane, 2^(1/6) σ (the rest height of a bead under a tiny load).
    pub fn cutoff(&self) -> f64 {
        2f64.powf(1.0 / 6.0) * self.sigma
    }

    /// (energy, upward force) at height h above the plane.
    pub fn at(&self, h: f64) -> (f64, f64) {
        if h >= self.cutoff() {
            return (0.0, 0.0);
        }
        let (_, s6) = self.reduced(h);
        (
            4.0 * self.epsilon * (s6 * s6 - s6) + self.epsilon,
            self.force_below_cutoff(h),
        )
    }

    /// The upward force at a height h already known to be below the cut-off (what
    /// [`WcaFloor::at`] returns with the energy, without recomputing the cut-off).
    #[inline(always)]
    fn force_below_cutoff(&self, h: f64) -> f64 {
        let (h, s6) = self.reduced(h);
        let s12 = s6 * s6;
        24.0 * self.epsilon / h * (2.0 * s12 - s6)
    }

    /// h raised to σ/10⁴, and (σ/h)⁶.
    #[inline(always)]
    fn reduced(&self, h: f64) -> (f64, f64) {
        let h = h.max(self.sigma * 1e-4);
        (h, (self.sigma / h).powi(6))
    }

    /// Adds the wall's force to the z component of each bead within reach: `height` reads a
    /// bead's z from `x`, `up` its z force in `f` (per-bead vectors or a coordinate array).
    fn push_up<X, F>(
        &self,
        x: &[X],
        f: &mut [F],
        height: impl Fn(&X) -> f64,
        up: impl Fn(&mut F) -> &mut f64,
    ) {
        let cutoff = self.cutoff();
        // most beads are far above the floor: a branch-free test per chunk of beads skips them
        for (xc, fc) in x.chunks(CHUNK).zip(f.chunks_mut(CHUNK)) {
            let touching = xc
                .iter()
                .fold(false, |any, xi| any | (height(xi) - self.height < cutoff));
            if !touching {
                continue;
            }
            for (xi, fi) in xc.iter().zip(fc.iter_mut()) {
                let h = height(xi) - self.height;
                if h < cutoff {
                    *up(fi) += self.force_below_cutoff(h);
                }
            }
        }
    }
}

impl Force for WcaFloor {
    fn name(&self) -> &'static str {
        "floor"
    }

    fn accumulate(&mut self, x: &[Vec3], f: &mut [Vec3]) {
        self.push_up(x, f, |p| p[2], |f| &mut f[2]);
    }

    fn columns(&mut self) -> Option<&mut dyn ColumnForce> {
        Some(self)
    }

    fn energy(&self, x: &[Vec3]) -> f64 {
        let cutoff = self.cutoff();
        x.iter()
            .map(|xi| xi[2] - self.height)
            .filter(|h| *h < cutoff)
            .map(|h| self.at(h).0)
            .sum()
    }
}

impl ColumnForce for WcaFloor {
    /// Only the heights are read and only the z forces written.
    fn accumulate_columns(&mut self, x: Columns<'_>, f: ColumnsMut<'_>) {
        let [_, _, fz] = f;
        push_up_column(self, x[2], fz);
    }

    /// A bead's force depends on its own height only: any order.
    fn set_order(&mut self, _order: Option<&[u32]>) -> bool {
        true
    }
}

/// [`WcaFloor::push_up`] on a column of heights, compiled for several instruction sets (the
/// contact test of each chunk is most of its time and vectorises).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn push_up_column(floor: &WcaFloor, z: &[f64], fz: &mut [f64]) {
    floor.push_up(z, fz, |z| *z, |f| f);
}
