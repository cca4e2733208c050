//! The simulation box: edge lengths and which axes are periodic.

use crate::Vec3;

/// An orthorhombic box [0, L_x) × [0, L_y) × [0, L_z); periodic axes use the minimum image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimBox {
    /// Edge lengths.
    pub lengths: Vec3,
    /// Periodic axes.
    pub periodic: [bool; 3],
}

impl SimBox {
    /// The separation vector a − b, folded to the minimum image along periodic axes.
    #[inline(always)]
    pub fn delta(&self, a: &Vec3, b: &Vec3) -> Vec3 {
        let mut d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        // positions are folded into the box, so one image shift suffices; comparisons instead
        // of `round` (a library call on baseline x86-64) keep the pair loop cheap
        for k in 0..3 {
            if self.periodic[k] {
                let l = self.lengths[k];
                let h = 0.5 * l;
                if d[k] > h {
                    d[k] -= l;
                } else if d[k] < -h {
                    d[k] += l;
                }
            }
        }
        d
    }

    /// Folds a position into the box along periodic axes.
    #[inline(always)]
    pub fn wrap(&self, x: &mut Vec3) {
        for k in 0..3 {
            if self.periodic[k] {
                let l = self.lengths[k];
                if x[k] < 0.0 || x[k] >= l {
                    x[k] -= l * (x[k] / l).floor();
                    // floor can leave exactly l for a tiny negative x
                    if x[k] >= l {
                        x[k] = 0.0;
                    }
                }
            }
        }
    }

    /// The box volume.
    pub fn volume(&self) -> f64 {
        self.lengths[0] * self.lengths[1] * self.lengths[2]
    }
}
