//! The pair forces of analytic potentials in vector lanes, over the same half list, slabs and
//! order of sums as the tabulated loop of [`super::forces`].
//!
//! A slab's rows are taken in blocks of list entries: first a scalar pass that computes each
//! entry's separation (the neighbour's position is a load from anywhere, which vector lanes
//! cannot do in safe Rust) and keeps, in list order, the entries within their pair's cut-off
//! (the others add nothing); then one branch-free loop over the block's force factors, which
//! the compiler runs in vector lanes (the analytic form needs no table lookup, so nothing in
//! it is a gather); then a scalar pass that applies f_pq to p and −f_pq to q in list order,
//! each row's sum onto p at the row's end, exactly the sequence of additions the tabulated
//! loop makes. The result does not depend on the thread count (the slabs decide the order)
//! nor on the block size (blocks only cut the sequence, never reorder it).

use super::list::{INDEX_BITS, INDEX_MASK, NeighbourList};
use super::potential::{AnalyticForce, PairPotential};
use crate::Vec3;

/// Entries per block: enough for several rows (about 20 entries each within the cut-off in
/// the default system), few enough to stay in the L1 cache (about 10 kB).
const BLOCK: usize = 256;

/// The coefficient sets of the lane path, when it applies: every potential analytic, at most
/// two types, symmetric (the pair type of types a, b is a + b: AA, AB, BB).
pub(super) fn pair_types(table: &[PairPotential], nt: usize) -> Option<[AnalyticForce; 3]> {
    if table.iter().any(PairPotential::is_tabulated) {
        return None;
    }
    match nt {
        1 => Some([table[0].analytic(); 3]),
        2 if table[1] == table[2] => Some([
            table[0].analytic(),
            table[1].analytic(),
            table[3].analytic(),
        ]),
        _ => None,
    }
}

/// The rows of slab `k` (see [`super::forces`]): f_pq onto `own` and −f_pq onto `own` or
/// `next`.
#[inline(always)]
pub(super) fn slab_rows(
    list: &NeighbourList,
    pairs: &[AnalyticForce; 3],
    table: &[PairPotential],
    x: &[Vec3],
    k: usize,
    own: &mut [Vec3],
    next: Option<&mut [Vec3]>,
) {
    let nt = list.n_types();
    let starts = list.slab_starts();
    let mut block = Block::new(
        starts[k] as usize,
        list.next_slab(k).map_or(0, |j| starts[j] as usize),
        own,
        next,
    );
    let (entries, segments, types) = (list.entries(), list.segments(), list.slot_types());
    for p in starts[k] as usize..starts[k + 1] as usize {
        let xp = x[p];
        let tp = types[p] as usize;
        let seg = &segments[2 * p * nt..=2 * (p + 1) * nt];
        for t in 0..nt {
            let cutoff2 = table[tp * nt + t].cutoff2;
            let tag = (tp + t) as u8;
            for side in 0..2 {
                let run = &entries[seg[2 * t + side] as usize..seg[2 * t + side + 1] as usize];
                let side_bit = (side as u32) << 31;
                let mut start = block.m;
                for &e in run {
                    if block.m == BLOCK {
                        block.tag[start..].fill(tag);
                        block.flush(pairs);
                        start = 0;
                    }
                    let q = e & INDEX_MASK;
                    let s = list.shift(e >> INDEX_BITS);
                    let xq = &x[q as usize];
                    let d = [
                        xp[0] - xq[0] - s[0],
                        xp[1] - xq[1] - s[1],
                        xp[2] - xq[2] - s[2],
                    ];
                    let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    let m = block.m;
                    block.q[m] = q | side_bit;
                    block.d[0][m] = d[0];
                    block.d[1][m] = d[1];
                    block.d[2][m] = d[2];
                    block.m = m + usize::from(r2 < cutoff2);
                }
                let m = block.m;
                block.tag[start..m].fill(tag);
            }
        }
        block.end_row(p);
        if block.rows == ROWS {
            block.flush(pairs);
        }
    }
    block.flush(pairs);
}

/// Rows per block.
const ROWS: usize = 64;

/// A block of list entries within their cut-off (on the stack: the hot loop allocates
/// nothing), the rows they belong to, and where their forces go.
struct Block<'a> {
    /// Neighbour slot, with the side (0: own slab, 1: next slab) in the top bit.
    q: [u32; BLOCK],
    d: [[f64; BLOCK]; 3],
    tag: [u8; BLOCK],
    w: [f64; BLOCK],
    m: usize,
    /// (end of its entries, slot) of each row ended in the block, in order.
    row_end: [(u16, u32); ROWS],
    rows: usize,
    /// The sum of the current row's forces so far, when a block ended inside it.
    acc: Vec3,
    own_first: usize,
    next_first: usize,
    own: &'a mut [Vec3],
    next: Option<&'a mut [Vec3]>,
}

impl<'a> Block<'a> {
    fn new(
        own_first: usize,
        next_first: usize,
        own: &'a mut [Vec3],
        next: Option<&'a mut [Vec3]>,
    ) -> Self {
        // lanes never filled hold separations of 1: a finite force factor, never used
        Self {
            q: [0; BLOCK],
            d: [[1.0; BLOCK]; 3],
            tag: [0; BLOCK],
            w: [0.0; BLOCK],
            m: 0,
            row_end: [(0, 0); ROWS],
            rows: 0,
            acc: [0.0; 3],
            own_first,
            next_first,
            own,
            next,
        }
    }

    /// Marks the end of row `p`'s entries.
    #[inline(always)]
    fn end_row(&mut self, p: usize) {
        self.row_end[self.rows] = (self.m as u16, p as u32);
        self.rows += 1;
    }

    /// The block's force factors, then its forces applied in list order; the sum of a row
    /// that continues in the next block is carried over. Empties the block.
    #[inline(always)]
    fn flush(&mut self, pairs: &[AnalyticForce; 3]) {
        let m = self.m;
        // whole vectors of lanes; the lanes past m hold finite separations from before
        let lanes = m.next_multiple_of(8).min(BLOCK);
        AnalyticForce::force_over_r_lanes(
            pairs,
            &self.tag[..lanes],
            [
                &self.d[0][..lanes],
                &self.d[1][..lanes],
                &self.d[2][..lanes],
            ],
            &mut self.w[..lanes],
        );
        let mut j = 0;
        let mut acc = self.acc;
        let rows = self.rows;
        for r in 0..=rows {
            let end = if r < rows {
                self.row_end[r].0 as usize
            } else {
                m
            };
            for j in j..end {
                let w = self.w[j];
                let fv = [w * self.d[0][j], w * self.d[1][j], w * self.d[2][j]];
                acc[0] += fv[0];
                acc[1] += fv[1];
                acc[2] += fv[2];
                let q = self.q[j];
                let fq = if q >> 31 == 0 {
                    &mut self.own[(q & INDEX_MASK) as usize - self.own_first]
                } else if let Some(next) = self.next.as_deref_mut() {
                    &mut next[(q & INDEX_MASK) as usize - self.next_first]
                } else {
                    // no next slab: its segments are empty
                    continue;
                };
                fq[0] -= fv[0];
                fq[1] -= fv[1];
                fq[2] -= fv[2];
            }
            j = end;
            if r < rows {
                let fp = &mut self.own[self.row_end[r].1 as usize - self.own_first];
                fp[0] += acc[0];
                fp[1] += acc[1];
                fp[2] += acc[2];
                acc = [0.0; 3];
            }
        }
        self.acc = acc;
        self.m = 0;
        self.rows = 0;
    }
}
