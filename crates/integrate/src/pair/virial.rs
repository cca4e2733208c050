//! The virial of the pair forces per layer, Σ f_L(ij) r_ij ⊗ F_ij with the Irving–Kirkwood
//! slab shares of [`crate::stress::share_segment`]: a separate pass over the neighbour list,
//! taken only at the steps that sample the stress, so the force loop of every other step is
//! untouched.
//!
//! Rows are processed in fixed chunks of slots, each into its own per-layer buffer, and the
//! buffers are summed in chunk order: the result does not depend on the thread count. The
//! buffers are kept between calls (no allocation once they have their size).

use super::forces::PairForces;
use super::list::{INDEX_BITS, INDEX_MASK};
use crate::Vec3;
use crate::layers::Layers;
use crate::simbox::SimBox;
use crate::stress::{Sym6, outer, share_segment};
use rayon::prelude::*;

/// Slots per work item of the virial pass.
const CHUNK: usize = 256;

impl PairForces {
    /// Overwrites `out` (one entry per layer of `layers`) with the per-layer virial
    /// Σ f_L(ij) r_ij ⊗ F_ij over every pair within its cut-off, at positions `x` (the list must
    /// be current for them, as it is after a step). Along a periodic z a segment through the
    /// boundary is shared between the top and bottom layers.
    pub fn layer_virial(&mut self, x: &[Vec3], bx: &SimBox, layers: &Layers, out: &mut Vec<Sym6>) {
        self.gather_slots(x);
        let n = x.len();
        let chunks = n.div_ceil(CHUNK);
        let nl = layers.count;
        let mut parts = std::mem::take(&mut self.virial_parts);
        parts.clear();
        parts.resize(chunks * nl, [0.0; 6]);
        let period = bx.periodic[2].then_some(bx.lengths[2]);
        let (list, table, xs) = (&self.list, &self.table, self.slots_x());
        if nl > 0 {
            parts.par_chunks_mut(nl).enumerate().for_each(|(c, acc)| {
                let nt = list.n_types();
                let types = list.slot_types();
                for p in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    let tp = types[p] as usize;
                    let seg = &list.segments()[2 * p * nt..=2 * (p + 1) * nt];
                    let xp = xs[p];
                    for t in 0..nt {
                        let pot = &table[tp * nt + t];
                        for &e in &list.entries()[seg[2 * t] as usize..seg[2 * t + 2] as usize] {
                            let q = (e & INDEX_MASK) as usize;
                            let s = list.shift(e >> INDEX_BITS);
                            let d = [0, 1, 2].map(|a| xp[a] - xs[q][a] - s[a]);
                            let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                            if r2 >= pot.cutoff2 {
                                continue;
                            }
                            let w = pot.force_over_r(r2);
                            let rf = outer(&d, &d, w);
                            share_segment(xp[2] - d[2], xp[2], layers, period, |k, f| {
                                for (a, b) in acc[k].iter_mut().zip(rf) {
                                    *a += f * b;
                                }
                            });
                        }
                    }
                }
            });
        }
        out.clear();
        out.resize(nl, [0.0; 6]);
        for chunk in parts.chunks(nl.max(1)) {
            for (o, a) in out.iter_mut().zip(chunk) {
                for (s, v) in o.iter_mut().zip(a) {
                    *s += v;
                }
            }
        }
        self.virial_parts = parts;
    }
}
