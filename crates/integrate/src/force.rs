//! The force trait and a set of forces evaluated together.

use crate::Vec3;

/// A conservative force field over all beads.
///
/// Life cycle: built once from data, then [`Force::accumulate`] is called once per step.
/// Implementations must not allocate in `accumulate`.
pub trait Force: Send + Sync {
    /// A short name used in energy breakdowns ("springs", "gravity", "floor").
    fn name(&self) -> &'static str;
    /// Adds this force at positions `x` to `f` and returns its potential energy.
    fn accumulate(&mut self, x: &[Vec3], f: &mut [Vec3]) -> f64;
}

/// Forces evaluated together; keeps the energy of each from the last evaluation.
pub struct ForceSet {
    forces: Vec<Box<dyn Force>>,
    energies: Vec<f64>,
}

impl ForceSet {
    /// A set of forces.
    pub fn new(forces: Vec<Box<dyn Force>>) -> Self {
        let energies = vec![0.0; forces.len()];
        Self { forces, energies }
    }

    /// Adds a force (e.g. a user's own) to the set.
    pub fn push(&mut self, force: Box<dyn Force>) {
        self.forces.push(force);
        self.energies.push(0.0);
    }

    /// Zeroes `f`, then accumulates every force at `x`.
    pub fn compute(&mut self, x: &[Vec3], f: &mut [Vec3]) {
        f.fill([0.0; 3]);
        for (force, e) in self.forces.iter_mut().zip(self.energies.iter_mut()) {
            *e = force.accumulate(x, f);
        }
    }

    /// Total potential energy of the last evaluation.
    pub fn potential(&self) -> f64 {
        self.energies.iter().sum()
    }

    /// (name, energy) of each force from the last evaluation.
    pub fn breakdown(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.forces
            .iter()
            .zip(&self.energies)
            .map(|(f, e)| (f.name(), *e))
    }
}
