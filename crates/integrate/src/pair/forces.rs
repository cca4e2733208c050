//! Pair forces and energies over a neighbour list.

use super::list::{INDEX_BITS, INDEX_MASK, NeighbourList};
use super::potential::PairPotential;
use crate::Vec3;
use crate::simbox::SimBox;
use rayon::prelude::*;

/// Particles per parallel work item: large enough to amortise scheduling, small enough to
/// balance two to a few dozen threads.
const CHUNK: usize = 256;

/// Pair interactions between particles of a few types.
#[derive(Debug, Clone)]
pub struct PairForces {
    /// Type of each particle (index into the potential table).
    pub types: Vec<u8>,
    /// Number of types.
    pub n_types: usize,
    /// Potential of each type pair, `table[a * n_types + b]`; symmetric.
    pub table: Vec<PairPotential>,
    /// The neighbour list.
    pub list: NeighbourList,
    energies: Vec<f64>,
}

impl PairForces {
    /// Pair forces for particles of `types` with the symmetric `table` and list `skin`.
    pub fn new(types: Vec<u8>, n_types: usize, table: Vec<PairPotential>, skin: f64) -> Self {
        let cutoffs: Vec<f64> = table.iter().map(|p| p.params.cutoff).collect();
        Self {
            types,
            n_types,
            table,
            list: NeighbourList::new(&cutoffs, n_types, skin),
            energies: Vec::new(),
        }
    }

    /// The potential between particles of types `a` and `b`.
    #[inline(always)]
    pub fn potential(&self, a: u8, b: u8) -> &PairPotential {
        &self.table[a as usize * self.n_types + b as usize]
    }

    /// Rebuilds the neighbour list if it is stale; returns whether it did.
    pub fn update(&mut self, x: &[Vec3], bx: &SimBox) -> bool {
        self.list.update(x, &self.types, bx)
    }

    /// Builds the neighbour list from `x`.
    pub fn rebuild(&mut self, x: &[Vec3], bx: &SimBox) {
        self.list.build(x, &self.types, bx);
    }

    /// Overwrites `f` with the pair force on every particle for which `skip` is false (skipped
    /// particles get zero). Rebuilds the neighbour list first if it is stale.
    pub fn compute(&mut self, x: &[Vec3], bx: &SimBox, skip: &[bool], f: &mut [Vec3]) {
        self.update(x, bx);
        self.compute_with_current_list(x, skip, f);
    }

    /// As [`PairForces::compute`], with the list as it is (the caller keeps it current).
    pub fn compute_with_current_list(&self, x: &[Vec3], skip: &[bool], f: &mut [Vec3]) {
        let this = self;
        f.par_chunks_mut(CHUNK).enumerate().for_each(|(c, out)| {
            for (k, fi) in out.iter_mut().enumerate() {
                let i = c * CHUNK + k;
                *fi = if skip.get(i).copied().unwrap_or(false) {
                    [0.0; 3]
                } else {
                    this.force_on(i, x)
                };
            }
        });
    }

    /// The pair force on particle `i` (the list must be current).
    #[inline]
    pub fn force_on(&self, i: usize, x: &[Vec3]) -> Vec3 {
        let ti = self.types[i];
        let xi = x[i];
        let mut acc = [0.0; 3];
        for t in 0..self.n_types {
            let p = self.potential(ti, t as u8);
            for &e in self.list.of_type(i, t) {
                let j = (e & INDEX_MASK) as usize;
                let s = self.list.shift(e >> INDEX_BITS);
                let xj = &x[j];
                let d = [
                    xi[0] - xj[0] - s[0],
                    xi[1] - xj[1] - s[1],
                    xi[2] - xj[2] - s[2],
                ];
                let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                let f = p.force_over_r(r2);
                acc[0] += f * d[0];
                acc[1] += f * d[1];
                acc[2] += f * d[2];
            }
        }
        acc
    }

    /// Total pair energy (each pair once), summed in particle order whatever the thread count.
    pub fn energy(&mut self, x: &[Vec3], bx: &SimBox) -> f64 {
        self.update(x, bx);
        self.energies.resize(x.len(), 0.0);
        let mut energies = std::mem::take(&mut self.energies);
        let this = &*self;
        energies
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, out)| {
                for (k, e) in out.iter_mut().enumerate() {
                    *e = 0.5 * this.energy_of(c * CHUNK + k, x);
                }
            });
        let total = energies.iter().sum();
        self.energies = energies;
        total
    }

    /// The pair energy of particle `i` with all its neighbours (each pair in full).
    pub fn energy_of(&self, i: usize, x: &[Vec3]) -> f64 {
        let ti = self.types[i];
        let mut e = 0.0;
        for &entry in self.list.of(i) {
            let j = (entry & INDEX_MASK) as usize;
            let s = self.list.shift(entry >> INDEX_BITS);
            let d = [
                x[i][0] - x[j][0] - s[0],
                x[i][1] - x[j][1] - s[1],
                x[i][2] - x[j][2] - s[2],
            ];
            let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            e += self.potential(ti, self.types[j]).energy(r);
        }
        e
    }
}
