//! The force trait and a set of forces evaluated together.

use crate::Vec3;

/// A conservative force field over all beads.
///
/// Life cycle: built once from data, then [`Force::accumulate`] is called once per step and
/// [`Force::energy`] only when an observer asks (energies are not needed to integrate).
/// Implementations must not allocate in `accumulate`.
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
    /// Potential energy at positions `x`.
    fn energy(&self, x: &[Vec3]) -> f64;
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

    /// Overwrites `f` with the sum of every force at `x` (the first assigns, the rest add).
    pub fn compute(&mut self, x: &[Vec3], f: &mut [Vec3]) {
        let Some((first, rest)) = self.forces.split_first_mut() else {
            f.fill([0.0; 3]);
            return;
        };
        first.assign(x, f);
        for force in rest {
            force.accumulate(x, f);
        }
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
