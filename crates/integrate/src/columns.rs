//! Coordinates as three arrays (x, y and z of every bead: structure of arrays), the form the
//! integrator's fast path keeps positions, velocities and forces in, and [`ColumnForce`], the
//! form of a force that can work on them.
//!
//! A force that has a column form gives the same bits in both forms; the integrator uses the
//! columns only when every force of its set has one (see [`crate::verlet::DampedVerlet`]),
//! and otherwise the per-bead form.

use crate::Vec3;

/// Read-only coordinate arrays (x, y, z), one entry per bead.
pub type Columns<'a> = [&'a [f64]; 3];
/// Writable coordinate arrays (x, y, z), one entry per bead.
pub type ColumnsMut<'a> = [&'a mut [f64]; 3];

/// A force's column form. Life cycle as [`crate::force::Force`]: once per step one of
/// [`ColumnForce::accumulate_columns`], [`ColumnForce::assign_columns`] or
/// [`ColumnForce::assign_plus_columns`]; none may allocate.
pub trait ColumnForce {
    /// Adds this force at positions `x` to `f`.
    fn accumulate_columns(&mut self, x: Columns<'_>, f: ColumnsMut<'_>);
    /// Writes this force at `x` over `f` (the default zeroes `f` and accumulates).
    fn assign_columns(&mut self, x: Columns<'_>, mut f: ColumnsMut<'_>) {
        for c in &mut f {
            c.fill(0.0);
        }
        self.accumulate_columns(x, f);
    }
    /// Writes this force at `x` plus `plus` over `f`: bit for bit what assigning and then
    /// adding `plus` gives (the default does that).
    fn assign_plus_columns(&mut self, x: Columns<'_>, mut f: ColumnsMut<'_>, plus: Columns<'_>) {
        self.assign_columns(x, reborrow(&mut f));
        add_columns(plus, f);
    }
    /// The per-bead values of a force that does not depend on the positions, as columns
    /// (see [`crate::force::Force::constant`]).
    fn constant_columns(&self) -> Option<Columns<'_>> {
        None
    }
    /// The bead order this force runs fastest in, for `beads` beads, as `order[slot] = bead`
    /// (a permutation), when it has one; an integrator may keep its columns in that order for
    /// a run ([`ColumnForce::set_order`]). `None` (the default): the natural order.
    fn preferred_order(&mut self, _beads: usize) -> Option<&[u32]> {
        None
    }
    /// From now on columns come in `order` (`order[slot] = bead`; `None`: the natural order).
    /// Returns false when this force cannot work on them in that order; the default takes the
    /// natural order only. A force whose result for a bead depends on that bead alone takes
    /// any order; one with per-bead data permutes it here (not per step).
    fn set_order(&mut self, order: Option<&[u32]>) -> bool {
        order.is_none()
    }
}

/// A shorter-lived copy of writable columns.
pub fn reborrow<'a>(f: &'a mut ColumnsMut<'_>) -> ColumnsMut<'a> {
    let [x, y, z] = f;
    [&mut **x, &mut **y, &mut **z]
}

/// Read-only view of writable columns.
pub fn view<'a>(f: &'a ColumnsMut<'_>) -> Columns<'a> {
    [&*f[0], &*f[1], &*f[2]]
}

/// f += g, array by array.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
pub fn add_columns(g: Columns<'_>, f: ColumnsMut<'_>) {
    for (g, f) in g.into_iter().zip(f) {
        for (g, f) in g.iter().zip(f.iter_mut()) {
            *f += g;
        }
    }
}

/// Per-bead vectors into three coordinate arrays.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
pub fn split_beads(x: &[Vec3], soa: &mut ColumnsMut<'_>) {
    let [sx, sy, sz] = soa;
    for (((p, a), b), c) in x
        .iter()
        .zip(sx.iter_mut())
        .zip(sy.iter_mut())
        .zip(sz.iter_mut())
    {
        *a = p[0];
        *b = p[1];
        *c = p[2];
    }
}

/// Per-bead vectors into three coordinate arrays in `order`: slot s takes bead `order[s]`.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
pub fn split_beads_in(x: &[Vec3], order: &[u32], soa: &mut ColumnsMut<'_>) {
    let [sx, sy, sz] = soa;
    for (s, &b) in order.iter().enumerate() {
        let p = x[b as usize];
        sx[s] = p[0];
        sy[s] = p[1];
        sz[s] = p[2];
    }
}

/// Three coordinate arrays in `order` back into per-bead vectors: bead `order[s]` takes slot s.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
pub fn join_beads_in(soa: Columns<'_>, order: &[u32], x: &mut [Vec3]) {
    let [sx, sy, sz] = soa;
    for (s, &b) in order.iter().enumerate() {
        x[b as usize] = [sx[s], sy[s], sz[s]];
    }
}

/// The inverse of a bead order: `slot_of[order[s]] = s`, written into `slot_of`.
pub fn invert_order(order: &[u32], slot_of: &mut Vec<u32>) {
    slot_of.clear();
    slot_of.resize(order.len(), 0);
    for (s, &b) in order.iter().enumerate() {
        slot_of[b as usize] = s as u32;
    }
}

/// Three coordinate arrays back into per-bead vectors.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
pub fn join_beads(soa: Columns<'_>, x: &mut [Vec3]) {
    let [sx, sy, sz] = soa;
    for (((p, a), b), c) in x.iter_mut().zip(sx).zip(sy).zip(sz) {
        *p = [*a, *b, *c];
    }
}

/// True when no value is NaN or infinite. Branch-free over the magnitudes' bit patterns (an
/// integer maximum, which vectorises; the non-finite doubles are exactly those whose
/// magnitude bits are at least infinity's), so a run's periodic check costs little.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
pub fn all_finite(values: &[f64]) -> bool {
    const MAGNITUDE: u64 = !(1 << 63);
    let largest = values
        .iter()
        .fold(0u64, |m, v| m.max(v.to_bits() & MAGNITUDE));
    largest < f64::INFINITY.to_bits()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_finite_finds_every_kind_of_non_finite_value_anywhere() {
        let finite = [
            0.0,
            -0.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            -1.5,
        ];
        assert!(all_finite(&finite));
        assert!(all_finite(&[]));
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN] {
            for at in [0, 3, 36] {
                let mut v: Vec<f64> = (0..37).map(|i| finite[i % finite.len()]).collect();
                v[at] = bad;
                assert!(!all_finite(&v), "{bad} at {at} not found");
            }
        }
    }
}
