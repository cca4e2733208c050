//! A constant force on each bead (effective gravity with buoyancy): F_i = g_i, U = −Σ g_i · x_i.

use crate::Vec3;
use crate::columns::{ColumnForce, Columns, ColumnsMut, add_columns};
use crate::force::{Force, add_per_bead};

/// Constant per-bead forces.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantForce {
    per_bead: Vec<Vec3>,
    /// The same values as coordinate arrays.
    columns: [Vec<f64>; 3],
}

impl ConstantForce {
    /// One force vector per bead.
    pub fn new(per_bead: Vec<Vec3>) -> Self {
        let columns = std::array::from_fn(|c| per_bead.iter().map(|g| g[c]).collect());
        Self { per_bead, columns }
    }

    fn column_view(&self) -> Columns<'_> {
        let [x, y, z] = &self.columns;
        [x, y, z]
    }
}

impl Force for ConstantForce {
    fn name(&self) -> &'static str {
        "gravity"
    }

    fn accumulate(&mut self, _x: &[Vec3], f: &mut [Vec3]) {
        add_per_bead(&self.per_bead, f);
    }

    fn constant(&self) -> Option<&[Vec3]> {
        Some(&self.per_bead)
    }

    fn columns(&mut self) -> Option<&mut dyn ColumnForce> {
        Some(self)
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

impl ColumnForce for ConstantForce {
    fn accumulate_columns(&mut self, _x: Columns<'_>, f: ColumnsMut<'_>) {
        add_columns(self.column_view(), f);
    }

    fn constant_columns(&self) -> Option<Columns<'_>> {
        Some(self.column_view())
    }

    /// The columns are permuted to `order` (once, here).
    fn set_order(&mut self, order: Option<&[u32]>) -> bool {
        let n = self.per_bead.len();
        if order.is_some_and(|o| o.len() != n || o.iter().any(|&b| b as usize >= n)) {
            return false;
        }
        let bead = |s: usize| order.map_or(s, |o| o[s] as usize);
        for (c, column) in self.columns.iter_mut().enumerate() {
            for (s, slot) in column.iter_mut().enumerate() {
                *slot = self.per_bead[bead(s)][c];
            }
        }
        true
    }
}
