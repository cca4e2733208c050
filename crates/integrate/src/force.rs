//! The force trait and a set of forces evaluated together.

use crate::Vec3;
use crate::columns::{ColumnForce, Columns, ColumnsMut};

/// A conservative force field over all beads.
///
/// Life cycle: built once from data, then once per step one of [`Force::accumulate`],
/// [`Force::assign`] (the first force of a set) or [`Force::assign_plus`] (the first force of a
/// set whose second is [`Force::constant`]), and [`Force::energy`] only when an observer asks
/// (energies are not needed to integrate). Implementations must not allocate in the per-step
/// calls. A force with a column form ([`Force::columns`]) is called through that instead when
/// the integrator runs on coordinate arrays.
pub trait Force: Send + Sync {
    /// A short name used in energy breakdowns ("springs", "gravity", "floor").
    fn name(&self) -> &'static str;
    /// Adds this force at positions `x` to `f`.
    fn accumulate(&mut self, x: &[Vec3], f: &mut [Vec3]);
    /// Writes this force at positions `x` over `f` (called for the first force of a set, so
    /// a force that can write without reading `f` saves the set its zeroing pass; the default
    /// zeroes `f` and accumulates).
    fn assign(&mut self, x: &[Vec3], f: &mut [Vec3]) {
        f.fill([0.0; 3]);
        self.accumulate(x, f);
    }
    /// Writes this force at `x` plus `plus` (one vector per bead) over `f`: bit for bit what
    /// [`Force::assign`] followed by adding `plus` gives. A set calls it when the next force is
    /// [`Force::constant`], so that a force with a final pass over the beads can fold the
    /// constant into it; the default assigns, then adds.
    fn assign_plus(&mut self, x: &[Vec3], f: &mut [Vec3], plus: &[Vec3]) {
        self.assign(x, f);
        add_per_bead(plus, f);
    }
    /// The per-bead values of a force that does not depend on the positions (gravity), so that
    /// a set can fold it into the previous force's pass; `None` (the default) for any other.
    fn constant(&self) -> Option<&[Vec3]> {
        None
    }
    /// This force's column form ([`crate::columns`]), when it has one: the same forces on
    /// coordinate arrays. `None` (the default) keeps a set that holds this force on the
    /// per-bead path.
    fn columns(&mut self) -> Option<&mut dyn ColumnForce> {
        None
    }
    /// Potential energy at positions `x`.
    fn energy(&self, x: &[Vec3]) -> f64;
}

/// f += g bead by bead (compiled for several instruction sets).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
pub fn add_per_bead(g: &[Vec3], f: &mut [Vec3]) {
    for (g, fi) in g.iter().zip(f.iter_mut()) {
        fi[0] += g[0];
        fi[1] += g[1];
        fi[2] += g[2];
    }
}

/// Forces evaluated together.
pub struct ForceSet {
    forces: Vec<Box<dyn Force>>,
}

impl ForceSet {
    /// A set of forces.
    pub fn new(forces: Vec<Box<dyn Force>>) -> Self {
        Self { forces }
    }

    /// Adds a force (e.g. a user's own) to the set.
    pub fn push(&mut self, force: Box<dyn Force>) {
        self.forces.push(force);
    }

    /// Overwrites `f` with the sum of every force at `x`, in the set's order: the first
    /// assigns, the rest add. A constant second force (gravity after the springs) is folded
    /// into the first one's pass ([`Force::assign_plus`]): the same sums, one pass fewer.
    pub fn compute(&mut self, x: &[Vec3], f: &mut [Vec3]) {
        let Some((first, rest)) = self.forces.split_first_mut() else {
            f.fill([0.0; 3]);
            return;
        };
        let folded = match rest.first().and_then(|second| second.constant()) {
            Some(plus) => {
                first.assign_plus(x, f, plus);
                1
            }
            _ => {
                first.assign(x, f);
                0
            }
        };
        for force in &mut rest[folded..] {
            force.accumulate(x, f);
        }
    }

    /// True when every force of the set has a column form ([`Force::columns`]).
    pub fn has_columns(&mut self) -> bool {
        self.forces.iter_mut().all(|f| f.columns().is_some())
    }

    /// Agrees a bead order for a run on coordinate arrays: the first order a force prefers
    /// ([`ColumnForce::preferred_order`]) that every force takes ([`ColumnForce::set_order`])
    /// is written into `order` (`order[slot] = bead`) and its inverse into `slot_of`, and true
    /// returned. Otherwise every force is set back to the natural order and false returned.
    /// The order holds for [`ForceSet::compute_columns`] until [`ForceSet::natural_order`].
    /// Allocates nothing once the two vectors have grown to `beads`.
    pub fn agree_order(
        &mut self,
        beads: usize,
        order: &mut Vec<u32>,
        slot_of: &mut Vec<u32>,
    ) -> bool {
        order.clear();
        for force in &mut self.forces {
            if let Some(preferred) = force.columns().and_then(|c| c.preferred_order(beads)) {
                order.extend_from_slice(preferred);
                break;
            }
        }
        // a permutation of the beads, or no order at all
        slot_of.clear();
        slot_of.resize(beads, u32::MAX);
        let permutation = order.len() == beads
            && order.iter().enumerate().all(|(s, &b)| {
                slot_of
                    .get_mut(b as usize)
                    .is_some_and(|slot| std::mem::replace(slot, s as u32) == u32::MAX)
            });
        if beads > 0 && permutation {
            let taken = self
                .forces
                .iter_mut()
                .all(|f| f.columns().is_some_and(|c| c.set_order(Some(order))));
            if taken {
                return true;
            }
        }
        self.natural_order();
        false
    }

    /// Sets every force back to columns in the natural bead order.
    pub fn natural_order(&mut self) {
        for force in &mut self.forces {
            if let Some(columns) = force.columns() {
                columns.set_order(None);
            }
        }
    }

    /// [`ForceSet::compute`] on coordinate arrays: the same sums in the same order, so the
    /// same bits. Returns false, with `f` unspecified, when a force has no column form. The
    /// columns are in the order last agreed ([`ForceSet::agree_order`]), natural until then.
    pub fn compute_columns(&mut self, x: Columns<'_>, mut f: ColumnsMut<'_>) -> bool {
        let Some((first, rest)) = self.forces.split_first_mut() else {
            for c in &mut f {
                c.fill(0.0);
            }
            return true;
        };
        let Some(first) = first.columns() else {
            return false;
        };
        let plus = rest
            .first_mut()
            .and_then(|second| second.columns())
            .and_then(|second| second.constant_columns());
        let folded = match plus {
            Some(plus) => {
                first.assign_plus_columns(x, crate::columns::reborrow(&mut f), plus);
                1
            }
            None => {
                first.assign_columns(x, crate::columns::reborrow(&mut f));
                0
            }
        };
        for force in &mut rest[folded..] {
            let Some(force) = force.columns() else {
                return false;
            };
            force.accumulate_columns(x, crate::columns::reborrow(&mut f));
        }
        true
    }

    /// Total potential energy at `x`.
    pub fn potential(&self, x: &[Vec3]) -> f64 {
        self.forces.iter().map(|f| f.energy(x)).sum()
    }

    /// (name, energy) of each force at `x`.
    pub fn breakdown<'a>(
        &'a self,
        x: &'a [Vec3],
    ) -> impl Iterator<Item = (&'static str, f64)> + 'a {
        self.forces.iter().map(move |f| (f.name(), f.energy(x)))
    }
}
