//! Pair forces and energies over a half neighbour list, independent of the thread count.
//!
//! The list (see [`super::list`]) cuts the box into K slabs and names, in the row of a slot of
//! slab k, only particles of slabs k and k + 1. Forces are then evaluated in two phases: first
//! the rows of the even slabs, then those of the odd ones. Within a phase no two slabs write to
//! the same particle, so each slab is one work item that applies f_pq to p and −f_pq to q
//! directly (each pair evaluated once, Newton's third law), in row order, with no atomics,
//! buffers per pair, or per-thread copies of the forces. Every particle's sum has one fixed
//! order — its slab's rows in slot order during one phase, the previous slab's during the
//! other — that depends only on the list, never on how the work was split between threads,
//! so the result is the same whatever the thread count.
//!
//! Per evaluation: positions are gathered into slot order, the two phases run, and the forces
//! go back to particle order.

use super::list::{INDEX_BITS, INDEX_MASK, NeighbourList};
use super::potential::PairPotential;
use crate::Vec3;
use crate::simbox::SimBox;
use rayon::prelude::*;

/// Slots per parallel work item: large enough to amortise scheduling, small enough to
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
    slot_x: Vec<Vec3>,
    slot_f: Vec<Vec3>,
    slot_e: Vec<f64>,
    /// Per-chunk layer sums of the virial pass ([`super::virial`]).
    pub(crate) virial_parts: Vec<crate::stress::Sym6>,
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
            slot_x: Vec::new(),
            slot_f: Vec::new(),
            slot_e: Vec::new(),
            virial_parts: Vec::new(),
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
    pub fn compute_with_current_list(&mut self, x: &[Vec3], skip: &[bool], f: &mut [Vec3]) {
        self.gather(x);
        self.slot_f.clear();
        self.slot_f.resize(x.len(), [0.0; 3]);
        let slot_f = &mut self.slot_f;
        let this = Slabs {
            list: &self.list,
            table: &self.table,
            x: &self.slot_x,
        };
        for phase in 0..2 {
            this.phase(phase, slot_f);
        }
        let (slots, slot_f) = (self.list.slots(), &self.slot_f);
        f.par_chunks_mut(CHUNK).enumerate().for_each(|(c, out)| {
            for (k, fi) in out.iter_mut().enumerate() {
                let i = c * CHUNK + k;
                *fi = if skip.get(i).copied().unwrap_or(false) {
                    [0.0; 3]
                } else {
                    slot_f[slots[i] as usize]
                };
            }
        });
    }

    /// Gathers `x` into slot order (for passes over the list outside this module).
    pub(crate) fn gather_slots(&mut self, x: &[Vec3]) {
        self.gather(x);
    }

    /// The positions in slot order, as last gathered.
    pub(crate) fn slots_x(&self) -> &[Vec3] {
        &self.slot_x
    }

    /// The positions in slot order.
    fn gather(&mut self, x: &[Vec3]) {
        self.slot_x.resize(x.len(), [0.0; 3]);
        let order = self.list.order();
        self.slot_x
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, out)| {
                for (k, xs) in out.iter_mut().enumerate() {
                    *xs = x[order[c * CHUNK + k] as usize];
                }
            });
    }

    /// Total pair energy (each pair once), summed in slot order whatever the thread count.
    pub fn energy(&mut self, x: &[Vec3], bx: &SimBox) -> f64 {
        self.update(x, bx);
        self.gather(x);
        self.slot_e.resize(x.len(), 0.0);
        let (list, table, xs) = (&self.list, &self.table, &self.slot_x);
        self.slot_e
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, out)| row_energies(list, table, xs, c * CHUNK, out));
        self.slot_e.iter().sum()
    }
}

/// The pair energy of each row from slot `first` on into `out` (each pair once, in list
/// order), compiled for several instruction sets like the force loop.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn row_energies(
    list: &NeighbourList,
    table: &[PairPotential],
    xs: &[Vec3],
    first: usize,
    out: &mut [f64],
) {
    let nt = list.n_types();
    for (k, ep) in out.iter_mut().enumerate() {
        let p = first + k;
        let tp = list.slot_types()[p] as usize;
        let seg = &list.segments()[2 * p * nt..=2 * (p + 1) * nt];
        let mut e_sum = 0.0;
        for t in 0..nt {
            let pot = &table[tp * nt + t];
            // both sides (own slab, next slab) of type t are contiguous
            for &e in &list.entries()[seg[2 * t] as usize..seg[2 * t + 2] as usize] {
                let q = (e & INDEX_MASK) as usize;
                let s = list.shift(e >> INDEX_BITS);
                let d = [0, 1, 2].map(|a| xs[p][a] - xs[q][a] - s[a]);
                e_sum += pot.energy((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt());
            }
        }
        *ep = e_sum;
    }
}

/// What one phase of slabs reads: the list, the potentials, the positions in slot order.
struct Slabs<'a> {
    list: &'a NeighbourList,
    table: &'a [PairPotential],
    x: &'a [Vec3],
}

impl Slabs<'_> {
    /// The rows of every slab k with k mod 2 = `phase`, slabs in parallel, into `slot_f`.
    fn phase(&self, phase: usize, slot_f: &mut [Vec3]) {
        let k_slabs = self.list.slabs();
        if phase >= k_slabs {
            return;
        }
        let starts = self.list.slab_starts();
        // the slabs before the phase's first one: slab 0 in the odd phase, which the rows of
        // slab K − 1 name on a periodic axis
        let (head, rest) = slot_f.split_at_mut(starts[phase] as usize);
        let wrap = (self.list.next_slab(k_slabs - 1) == Some(0)).then_some(head);
        let tasks = (k_slabs - phase).div_ceil(2);
        self.split(phase, tasks, rest, wrap);
    }

    /// Runs `tasks` slabs `first`, `first + 2`, …, owning `region` (from the start of slab
    /// `first` to the end of the last one's next slab, or of the box), in halves on rayon.
    fn split(&self, first: usize, tasks: usize, region: &mut [Vec3], wrap: Option<&mut [Vec3]>) {
        let starts = self.list.slab_starts();
        if tasks == 1 {
            let own_len = (starts[first + 1] - starts[first]) as usize;
            let (own, after) = region.split_at_mut(own_len);
            let next = match self.list.next_slab(first) {
                Some(0) => wrap,
                Some(_) => Some(after),
                None => None,
            };
            self.slab(first, own, next);
            return;
        }
        let half = tasks / 2;
        let mid = first + 2 * half;
        let (lo, hi) = region.split_at_mut((starts[mid] - starts[first]) as usize);
        rayon::join(
            || self.split(first, half, lo, None),
            || self.split(mid, tasks - half, hi, wrap),
        );
    }

    /// The rows of slab `k`: f_pq onto `own` (the forces of slab k) and −f_pq onto `own` or
    /// `next` (the forces of the next slab).
    fn slab(&self, k: usize, own: &mut [Vec3], next: Option<&mut [Vec3]>) {
        slab_rows(self.list, self.table, self.x, k, own, next);
    }
}

/// [`Slabs::slab`]'s loop, compiled for several instruction sets and chosen at run time.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn slab_rows(
    list: &NeighbourList,
    table: &[PairPotential],
    x: &[Vec3],
    k: usize,
    own: &mut [Vec3],
    mut next: Option<&mut [Vec3]>,
) {
    let nt = list.n_types();
    let starts = list.slab_starts();
    let own_first = starts[k] as usize;
    let next_first = list.next_slab(k).map_or(0, |j| starts[j] as usize);
    let (entries, segments, types) = (list.entries(), list.segments(), list.slot_types());
    if let Some(pairs) = super::lanes::pair_types(table, nt) {
        super::lanes::slab_rows(list, &pairs, table, x, k, own, next);
        return;
    }
    for p in own_first..starts[k + 1] as usize {
        let xp = x[p];
        let tp = types[p] as usize;
        let seg = &segments[2 * p * nt..=2 * (p + 1) * nt];
        let mut acc = [0.0; 3];
        for t in 0..nt {
            let pot = &table[tp * nt + t];
            for side in 0..2 {
                let (out, first) = match (side, next.as_deref_mut()) {
                    (0, _) => (&mut *own, own_first),
                    (_, Some(n)) => (n, next_first),
                    // no next slab: its segments are empty
                    (_, None) => continue,
                };
                let run = &entries[seg[2 * t + side] as usize..seg[2 * t + side + 1] as usize];
                for &e in run {
                    let q = (e & INDEX_MASK) as usize;
                    let s = list.shift(e >> INDEX_BITS);
                    let xq = &x[q];
                    let d = [
                        xp[0] - xq[0] - s[0],
                        xp[1] - xq[1] - s[1],
                        xp[2] - xq[2] - s[2],
                    ];
                    let w = pot.force_over_r(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                    let fv = [w * d[0], w * d[1], w * d[2]];
                    acc[0] += fv[0];
                    acc[1] += fv[1];
                    acc[2] += fv[2];
                    let fq = &mut out[q - first];
                    fq[0] -= fv[0];
                    fq[1] -= fv[1];
                    fq[2] -= fv[2];
                }
            }
        }
        let fp = &mut own[p - own_first];
        fp[0] += acc[0];
        fp[1] += acc[1];
        fp[2] += acc[2];
    }
}
