//! The evaluation plan of a spring list: dense offset bands plus a generic remainder.

use super::{pair_factor, squared_length};
use crate::Vec3;
use crate::columns::{Columns, ColumnsMut, invert_order, split_beads, split_beads_in};
use crate::layout::{SLACK, aligned_base, place, realign, split};
use std::collections::BTreeMap;

mod lanes;

/// Springs i → i + `offset` for i in `start .. start + len`; k = 0 where there is none. The
/// stiffnesses and rest lengths live in the plan's coefficients at `k_at` and `rest_at`.
#[derive(Debug, Clone)]
struct Band {
    offset: usize,
    start: usize,
    len: usize,
    k_at: usize,
    rest_at: usize,
    springs: usize,
}

/// Bands, the generic remainder, and one buffer for every array the kernel touches.
///
/// The buffer holds nine work arrays of length `beads` (positions x, y, z; the first beads'
/// force shares; the second beads' shares), reused every step (no allocation in the hot loop),
/// then the bands' coefficients, laid out by [`crate::layout`] (aligned, staggered modulo
/// 4 KiB).
#[derive(Debug, Clone)]
pub(super) struct Plan {
    beads: usize,
    bands: Vec<Band>,
    generic: Generic,
    /// The order the plan evaluates the beads in (`order[slot] = bead`; `None`: natural), see
    /// [`best_order`]. Bands, generic springs and work arrays are in slots.
    order: Option<Vec<u32>>,
    /// The layout below, starting at `base`: up to [`SLACK`] doubles in, so that it starts
    /// on a 4 KiB boundary.
    buf: Vec<f64>,
    base: usize,
    /// Length of the layout.
    len: usize,
    /// Where the coefficients begin (everything before is work arrays).
    coef_at: usize,
    work: [usize; 9],
}

/// A band is used when it would be at least this full.
const MIN_FILL: f64 = 0.5;
/// ... and has at least this many springs.
const MIN_SPRINGS: usize = 16;
/// The cost model that picks the bead order, in band elements: a generic spring costs about
/// this many (it takes a gather, a pair-factor pass and a scatter) ...
const GENERIC_COST: usize = 5;
/// ... and each band this many more (the loop's start-up and scalar tail).
const BAND_COST: usize = 16;

/// Springs grouped by offset in some bead numbering: the bands (offset, lower index → spring)
/// and the springs left to the generic list (with their spring index).
struct Grouping {
    bands: Vec<(usize, BTreeMap<usize, usize>)>,
    generic: Vec<([usize; 2], usize)>,
}

impl Grouping {
    fn new(ij: &[[u32; 2]]) -> Self {
        // group by offset d = |j - i|, keyed by the lower index
        let mut by_offset: BTreeMap<usize, BTreeMap<usize, usize>> = BTreeMap::new();
        let mut generic = Vec::new();
        for (s, &[i, j]) in ij.iter().enumerate() {
            let (lo, hi) = (i.min(j) as usize, i.max(j) as usize);
            let slot = by_offset.entry(hi - lo).or_default();
            if hi == lo || slot.contains_key(&lo) {
                generic.push(([i as usize, j as usize], s));
            } else {
                slot.insert(lo, s);
            }
        }
        let mut bands = Vec::new();
        for (offset, members) in by_offset {
            let span = span(&members);
            if offset == 0
                || members.len() < MIN_SPRINGS
                || (members.len() as f64) < MIN_FILL * span as f64
            {
                for (&lo, &s) in &members {
                    generic.push(([lo, lo + offset], s));
                }
            } else {
                bands.push((offset, members));
            }
        }
        Self { bands, generic }
    }

    /// Band elements (springs and fillers) plus the cost model's extras.
    fn cost(&self) -> usize {
        let bands: usize = self.bands.iter().map(|(_, m)| span(m) + BAND_COST).sum();
        bands + GENERIC_COST * self.generic.len()
    }
}

/// Lower indices first .. last of a band: its length with fillers.
fn span(members: &BTreeMap<usize, usize>) -> usize {
    match (members.first_key_value(), members.last_key_value()) {
        (Some((&first, _)), Some((&last, _))) => last - first + 1,
        _ => 0,
    }
}

/// The bead order a plan evaluates in (`order[slot] = bead`), `None` for the natural one: the
/// cheapest ([`Grouping::cost`]) of the natural order and, for each divisor p of the bead
/// count N, the transpose that reads the beads as rows of p and numbers them column by column
/// (slot = (b mod p) · N/p + b div p). A tube of rings of p beads numbered ring by ring becomes
/// numbered position by position, which makes every spring family one dense band (no k = 0
/// fillers between families, no generic springs where a ring closes). Ties keep the natural
/// order; springs that name a bead beyond `beads` keep it too.
fn best_order(ij: &[[u32; 2]], beads: usize) -> Option<Vec<u32>> {
    if ij.iter().flatten().any(|&b| b as usize >= beads) {
        return None;
    }
    let transpose = |p: usize, b: u32| ((b as usize % p) * (beads / p) + b as usize / p) as u32;
    let mut best = (Grouping::new(ij).cost(), None);
    for p in (2..beads).filter(|p| beads.is_multiple_of(*p)) {
        let mapped: Vec<[u32; 2]> = ij
            .iter()
            .map(|&[i, j]| [transpose(p, i), transpose(p, j)])
            .collect();
        let cost = Grouping::new(&mapped).cost();
        if cost < best.0 {
            best = (cost, Some(p));
        }
    }
    best.1.map(|p| {
        let mut order = vec![0; beads];
        for b in 0..beads as u32 {
            order[transpose(p, b) as usize] = b;
        }
        order
    })
}

impl Plan {
    pub(super) fn new(ij: &[[u32; 2]], k: &[f64], rest: &[f64], beads: usize) -> Self {
        let order = best_order(ij, beads);
        let slots: Vec<[u32; 2]> = match &order {
            Some(order) => {
                let mut slot_of = Vec::new();
                invert_order(order, &mut slot_of);
                ij.iter()
                    .map(|&[i, j]| [slot_of[i as usize], slot_of[j as usize]])
                    .collect()
            }
            None => ij.to_vec(),
        };
        let Grouping {
            bands: grouped,
            generic: left,
        } = Grouping::new(&slots);
        let generic = left.iter().map(|&(ij, s)| (ij, k[s], rest[s])).collect();
        // the work arrays first, so that the positions sit where an integrator's position
        // columns do modulo 4 KiB (slots 0–2 of a 4 KiB-aligned layout, see `crate::layout`)
        let (mut end, mut slot) = (0, 0);
        let work: [usize; 9] = std::array::from_fn(|_| place(&mut end, &mut slot, beads));
        let coef_at = end;
        let mut bands = Vec::new();
        let mut coefficients: Vec<(usize, f64, f64)> = Vec::new();
        for (offset, members) in grouped {
            let (Some(&first), span) = (members.keys().next(), span(&members)) else {
                continue;
            };
            let band = Band {
                offset,
                start: first,
                len: span,
                k_at: place(&mut end, &mut slot, span) - coef_at,
                rest_at: place(&mut end, &mut slot, span) - coef_at,
                springs: members.len(),
            };
            for (&lo, &s) in &members {
                coefficients.push((lo - first + band.k_at, k[s], rest[s]));
            }
            bands.push(band);
        }
        // the longest band first: it writes instead of adding (see `evaluate`)
        if let Some(longest) =
            (0..bands.len()).max_by_key(|&q| (bands[q].len, std::cmp::Reverse(q)))
        {
            bands.swap(0, longest);
        }
        let mut buf = vec![0.0; end + SLACK];
        let base = aligned_base(&buf);
        for b in &bands {
            for (at, k, l0) in coefficients
                .iter()
                .filter(|c| (b.k_at..b.k_at + b.len).contains(&c.0))
            {
                buf[base + coef_at + at] = *k;
                buf[base + coef_at + at - b.k_at + b.rest_at] = *l0;
            }
        }
        Self {
            beads,
            bands,
            generic: Generic::new(generic),
            order,
            buf,
            base,
            len: end,
            coef_at,
            work,
        }
    }

    pub(super) fn beads(&self) -> usize {
        self.beads
    }

    pub(super) fn banded_springs(&self) -> usize {
        self.bands.iter().map(|b| b.springs).sum()
    }

    /// Band elements evaluated per step (springs plus k = 0 fillers).
    pub(super) fn band_slots(&self) -> usize {
        self.bands.iter().map(|b| b.len).sum()
    }

    /// The order the plan evaluates the beads in (`order[slot] = bead`), `None` when natural.
    pub(super) fn order(&self) -> Option<&[u32]> {
        self.order.as_deref()
    }

    /// Adds the spring forces at `x` to `f`, or writes them (plus a constant) over `f`.
    pub(super) fn evaluate(&mut self, x: &[Vec3], f: &mut [Vec3], out: Output<&[Vec3]>) {
        let (mut xs, fa, w, order) = self.work();
        match order {
            Some(order) => split_beads_in(x, order, &mut xs),
            None => split_beads(x, &mut xs),
        }
        let (fa, fb) = w.run([&*xs[0], &*xs[1], &*xs[2]], fa);
        match order {
            Some(order) => gather_forces_in(&fa, &fb, f, out, order),
            None => gather_forces(&fa, &fb, f, out),
        }
    }

    /// [`Plan::evaluate`] with positions and forces as coordinate arrays, in the plan's order
    /// when `in_order` (the integrator keeps its columns so, [`Plan::order`]), else in the
    /// natural order: the same bits.
    pub(super) fn evaluate_columns(
        &mut self,
        x: Columns<'_>,
        f: ColumnsMut<'_>,
        out: Output<Columns<'_>>,
        in_order: bool,
    ) {
        let n = self.beads;
        let (mut xs, fa, w, order) = self.work();
        match order.filter(|_| !in_order) {
            // natural-order columns, a permuted plan: through the plan's own arrays
            Some(order) => {
                split_columns_in(x, order, &mut xs);
                let (fa, fb) = w.run([&*xs[0], &*xs[1], &*xs[2]], fa);
                gather_columns_in(&fa, &fb, f, out, order);
            }
            None => {
                let x = [&x[0][..n], &x[1][..n], &x[2][..n]];
                match out {
                    // the first beads' shares go straight into `f`, which then takes the
                    // second beads' shares (and the constant): the same sums, three arrays
                    // fewer to stream
                    Output::Assign | Output::AssignPlus(_) if f.iter().all(|c| c.len() == n) => {
                        let (f, fb) = w.run(x, f);
                        finish_columns(f, &fb, out);
                    }
                    _ => {
                        let (fa, fb) = w.run(x, fa);
                        gather_columns(&fa, &fb, f, out);
                    }
                }
            }
        }
    }

    /// The buffer split into the plan's own position arrays (for positions given per bead or
    /// in another order), the rest of one evaluation's view, and the plan's order.
    #[allow(clippy::type_complexity)]
    fn work(&mut self) -> ([&mut [f64]; 3], [&mut [f64]; 3], Work<'_>, Option<&[u32]>) {
        let layout = realign(&mut self.buf, &mut self.base, self.len);
        let (work, coef) = layout.split_at_mut(self.coef_at);
        let [x0, x1, x2, f0, f1, f2, g0, g1, g2] = split(work, &self.work, 0, self.beads);
        let work = Work {
            bands: &self.bands,
            generic: &mut self.generic,
            coef,
            fb: [g0, g1, g2],
        };
        ([x0, x1, x2], [f0, f1, f2], work, self.order.as_deref())
    }
}

/// One evaluation's view of a plan: coefficients and force shares.
struct Work<'a> {
    bands: &'a [Band],
    generic: &'a mut Generic,
    coef: &'a [f64],
    fb: [&'a mut [f64]; 3],
}

impl<'a> Work<'a> {
    /// Every band and the generic springs at positions `xs` (as long as the plan's beads):
    /// the first beads' shares and the second beads' shares of the forces, whose sum is the
    /// spring force on each bead.
    fn run<'f>(
        self,
        xs: Columns<'_>,
        mut fa: [&'f mut [f64]; 3],
    ) -> ([&'f mut [f64]; 3], [&'a mut [f64]; 3]) {
        let Work {
            bands,
            generic,
            coef,
            mut fb,
        } = self;
        // the first (longest) band writes its range instead of adding to it: zero the rest
        let (a0, b0, n0) = bands
            .first()
            .map_or((0, 0, 0), |b| (b.start, b.start + b.offset, b.len));
        for c in 0..3 {
            fa[c][..a0].fill(0.0);
            fa[c][a0 + n0..].fill(0.0);
            fb[c][..b0].fill(0.0);
            fb[c][b0 + n0..].fill(0.0);
        }
        for (q, band) in bands.iter().enumerate() {
            let (n, a, b) = (band.len, band.start, band.start + band.offset);
            let [fax, fay, faz] = &mut fa;
            let [fbx, fby, fbz] = &mut fb;
            band_kernel(
                [&xs[0][a..a + n], &xs[1][a..a + n], &xs[2][a..a + n]],
                [&xs[0][b..b + n], &xs[1][b..b + n], &xs[2][b..b + n]],
                &coef[band.k_at..band.k_at + n],
                &coef[band.rest_at..band.rest_at + n],
                [&mut fax[a..a + n], &mut fay[a..a + n], &mut faz[a..a + n]],
                [&mut fbx[b..b + n], &mut fby[b..b + n], &mut fbz[b..b + n]],
                q == 0,
            );
        }
        generic.add_to(xs, &mut fa);
        (fa, fb)
    }
}

/// What the plan does with the forces it computes; `P` is the form of the constant (per-bead
/// vectors, or coordinate arrays).
#[derive(Debug, Clone, Copy)]
pub(super) enum Output<P> {
    /// f += spring forces.
    Add,
    /// f = spring forces.
    Assign,
    /// f = spring forces + a constant per bead (the next force of a set, folded into this
    /// pass; the same sums in the same order as assigning and then adding it). As long as `f`.
    AssignPlus(P),
}

/// The springs outside the bands, evaluated in three passes so that the square roots and
/// divisions vectorise: separations gathered into contiguous arrays, the pair factors
/// m = k (r − l₀)/r computed over them (the same arithmetic as the band kernel), then the forces
/// added bead by bead in list order.
#[derive(Debug, Clone)]
struct Generic {
    ij: Vec<[usize; 2]>,
    k: Vec<f64>,
    rest: Vec<f64>,
    /// Work arrays, one entry per spring: separations (x, y, z) and pair factors.
    d: [Vec<f64>; 3],
    m: Vec<f64>,
}

impl Generic {
    fn new(springs: Vec<([usize; 2], f64, f64)>) -> Self {
        let n = springs.len();
        Self {
            ij: springs.iter().map(|s| s.0).collect(),
            k: springs.iter().map(|s| s.1).collect(),
            rest: springs.iter().map(|s| s.2).collect(),
            d: std::array::from_fn(|_| vec![0.0; n]),
            m: vec![0.0; n],
        }
    }

    /// fa += the forces of these springs at `xs` (first beads +, second beads −).
    fn add_to(&mut self, xs: [&[f64]; 3], fa: &mut [&mut [f64]; 3]) {
        let [dx, dy, dz] = &mut self.d;
        for (s, &[i, j]) in self.ij.iter().enumerate() {
            dx[s] = xs[0][j] - xs[0][i];
            dy[s] = xs[1][j] - xs[1][i];
            dz[s] = xs[2][j] - xs[2][i];
        }
        pair_factors([dx, dy, dz], &self.k, &self.rest, &mut self.m);
        scatter_pairs(&self.ij, &self.m, &self.d, fa);
    }
}

/// fa += m d on each pair's first bead and −m d on its second, in list order (compiled for
/// several instruction sets so that the fused multiply-adds are instructions, not calls).
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn scatter_pairs(ij: &[[usize; 2]], m: &[f64], d: &[Vec<f64>; 3], fa: &mut [&mut [f64]; 3]) {
    for (s, &[i, j]) in ij.iter().enumerate() {
        let m = m[s];
        for (c, d) in d.iter().enumerate() {
            fa[c][i] = m.mul_add(d[s], fa[c][i]);
            fa[c][j] = (-m).mul_add(d[s], fa[c][j]);
        }
    }
}

/// m = k (r − l₀)/r with r = |d| ([`pair_factor`]), element by element: the band kernel's arithmetic
/// (compiled for several instruction sets).
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn pair_factors(d: [&[f64]; 3], k: &[f64], rest: &[f64], m: &mut [f64]) {
    let n = m.len();
    let (dx, dy, dz) = (&d[0][..n], &d[1][..n], &d[2][..n]);
    let (k, rest) = (&k[..n], &rest[..n]);
    for t in 0..n {
        m[t] = pair_factor(squared_length(dx[t], dy[t], dz[t]), k[t], rest[t]);
    }
}

/// The vectorised inner loop, compiled for several instruction sets and chosen at run time.
/// The pair force is added to the first beads in `fa` and subtracted from the second beads in
/// `fb`, a separate accumulator, so the two never alias and no iteration depends on another.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn band_kernel(
    xa: [&[f64]; 3],
    xb: [&[f64]; 3],
    k: &[f64],
    rest: &[f64],
    fa: [&mut [f64]; 3],
    fb: [&mut [f64]; 3],
    assign: bool,
) {
    let [fax, fay, faz] = fa;
    let [fbx, fby, fbz] = fb;
    let n = k.len();
    let (xa0, xa1, xa2) = (&xa[0][..n], &xa[1][..n], &xa[2][..n]);
    let (xb0, xb1, xb2) = (&xb[0][..n], &xb[1][..n], &xb[2][..n]);
    let rest = &rest[..n];
    let (fax, fay, faz) = (&mut fax[..n], &mut fay[..n], &mut faz[..n]);
    let (fbx, fby, fbz) = (&mut fbx[..n], &mut fby[..n], &mut fbz[..n]);
    for t in 0..n {
        let dx = xb0[t] - xa0[t];
        let dy = xb1[t] - xa1[t];
        let dz = xb2[t] - xa2[t];
        let m = pair_factor(squared_length(dx, dy, dz), k[t], rest[t]);
        // hoisted out of the loop by the compiler: two loops, one branch per call
        if assign {
            let (px, py, pz) = (m * dx, m * dy, m * dz);
            fax[t] = px;
            fay[t] = py;
            faz[t] = pz;
            fbx[t] = -px;
            fby[t] = -py;
            fbz[t] = -pz;
        } else {
            // f ± m d, rounded once
            fax[t] = m.mul_add(dx, fax[t]);
            fay[t] = m.mul_add(dy, fay[t]);
            faz[t] = m.mul_add(dz, faz[t]);
            fbx[t] = (-m).mul_add(dx, fbx[t]);
            fby[t] = (-m).mul_add(dy, fby[t]);
            fbz[t] = (-m).mul_add(dz, fbz[t]);
        }
    }
}

/// fa + fb, coordinate arrays back into array-of-structs forces: added to `f`, written over it,
/// or written over it plus a constant, as `out` says.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn gather_forces(fa: &[&mut [f64]; 3], fb: &[&mut [f64]; 3], f: &mut [Vec3], out: Output<&[Vec3]>) {
    let n = f.len().min(fa[0].len());
    let [ax, ay, az] = fa;
    let [bx, by, bz] = fb;
    let (ax, ay, az) = (&ax[..n], &ay[..n], &az[..n]);
    let (bx, by, bz) = (&bx[..n], &by[..n], &bz[..n]);
    // one loop per case, no branch inside
    match out {
        Output::AssignPlus(plus) => {
            let n = n.min(plus.len());
            let plus = &plus[..n];
            for (i, fi) in f[..n].iter_mut().enumerate() {
                let g = plus[i];
                *fi = [
                    (ax[i] + bx[i]) + g[0],
                    (ay[i] + by[i]) + g[1],
                    (az[i] + bz[i]) + g[2],
                ];
            }
        }
        Output::Assign => {
            for (i, fi) in f[..n].iter_mut().enumerate() {
                *fi = [ax[i] + bx[i], ay[i] + by[i], az[i] + bz[i]];
            }
        }
        Output::Add => {
            for (i, fi) in f[..n].iter_mut().enumerate() {
                fi[0] += ax[i] + bx[i];
                fi[1] += ay[i] + by[i];
                fi[2] += az[i] + bz[i];
            }
        }
    }
}

/// fa + fb into coordinate arrays: added to `f`, written over it, or written over it plus a
/// constant, as `out` says (the arithmetic of [`gather_forces`]).
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn gather_columns(
    fa: &[&mut [f64]; 3],
    fb: &[&mut [f64]; 3],
    f: ColumnsMut<'_>,
    out: Output<Columns<'_>>,
) {
    for (c, f) in f.into_iter().enumerate() {
        let n = f.len().min(fa[c].len());
        let (a, b, f) = (&fa[c][..n], &fb[c][..n], &mut f[..n]);
        // one loop per case, no branch inside
        match out {
            Output::AssignPlus(plus) => {
                let n = n.min(plus[c].len());
                let plus = &plus[c][..n];
                for i in 0..n {
                    f[i] = (a[i] + b[i]) + plus[i];
                }
            }
            Output::Assign => {
                for i in 0..n {
                    f[i] = a[i] + b[i];
                }
            }
            Output::Add => {
                for i in 0..n {
                    f[i] += a[i] + b[i];
                }
            }
        }
    }
}

/// f (holding the first beads' shares) + fb, plus the constant if `out` has one, in place:
/// the arithmetic of [`gather_columns`] with `fa` = `f`.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn finish_columns(f: ColumnsMut<'_>, fb: &[&mut [f64]; 3], out: Output<Columns<'_>>) {
    for (c, f) in f.into_iter().enumerate() {
        let n = f.len().min(fb[c].len());
        let (f, b) = (&mut f[..n], &fb[c][..n]);
        match out {
            Output::AssignPlus(plus) => {
                let n = n.min(plus[c].len());
                let plus = &plus[c][..n];
                for i in 0..n {
                    f[i] = (f[i] + b[i]) + plus[i];
                }
            }
            Output::Assign | Output::Add => {
                for i in 0..n {
                    f[i] += b[i];
                }
            }
        }
    }
}

/// Coordinate arrays in the natural order into the plan's own, in `order` (slot s takes bead
/// `order[s]`; a bead beyond the input reads as 0).
fn split_columns_in(x: Columns<'_>, order: &[u32], xs: &mut ColumnsMut<'_>) {
    for (x, xs) in x.iter().zip(xs.iter_mut()) {
        for (slot, &b) in xs.iter_mut().zip(order) {
            *slot = x.get(b as usize).copied().unwrap_or(0.0);
        }
    }
}

/// [`gather_forces`] from slots in `order` to per-bead forces: bead `order[s]` takes slot s
/// (beads beyond `f` or the constant are left alone).
fn gather_forces_in(
    fa: &[&mut [f64]; 3],
    fb: &[&mut [f64]; 3],
    f: &mut [Vec3],
    out: Output<&[Vec3]>,
    order: &[u32],
) {
    for (s, &b) in order.iter().enumerate() {
        let b = b as usize;
        let sum: Vec3 = std::array::from_fn(|c| fa[c][s] + fb[c][s]);
        match out {
            Output::AssignPlus(plus) => {
                if let (Some(fi), Some(g)) = (f.get_mut(b), plus.get(b)) {
                    *fi = [sum[0] + g[0], sum[1] + g[1], sum[2] + g[2]];
                }
            }
            Output::Assign => {
                if let Some(fi) = f.get_mut(b) {
                    *fi = sum;
                }
            }
            Output::Add => {
                if let Some(fi) = f.get_mut(b) {
                    for c in 0..3 {
                        fi[c] += sum[c];
                    }
                }
            }
        }
    }
}

/// [`gather_columns`] from slots in `order` to natural-order columns: bead `order[s]` takes
/// slot s (beads beyond `f` or the constant are left alone).
fn gather_columns_in(
    fa: &[&mut [f64]; 3],
    fb: &[&mut [f64]; 3],
    f: ColumnsMut<'_>,
    out: Output<Columns<'_>>,
    order: &[u32],
) {
    for (c, f) in f.into_iter().enumerate() {
        for (s, &b) in order.iter().enumerate() {
            let sum = fa[c][s] + fb[c][s];
            let b = b as usize;
            match out {
                Output::AssignPlus(plus) => {
                    if let (Some(fi), Some(g)) = (f.get_mut(b), plus[c].get(b)) {
                        *fi = sum + g;
                    }
                }
                Output::Assign => {
                    if let Some(fi) = f.get_mut(b) {
                        *fi = sum;
                    }
                }
                Output::Add => {
                    if let Some(fi) = f.get_mut(b) {
                        *fi += sum;
                    }
                }
            }
        }
    }
}
