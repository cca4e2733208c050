//! The evaluation plan of a spring list: dense offset bands plus a generic remainder.

use super::MIN_SEPARATION;
use crate::Vec3;

/// Springs i → i + `offset` for i in `start .. start + len`; k = 0 where there is none. The
/// stiffnesses and rest lengths live in the plan's buffer at `k_at` and `rest_at`.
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
/// The buffer holds the bands' coefficients, then nine work arrays of length `beads`
/// (positions x, y, z; the first beads' force shares; the second beads' shares), reused every
/// step (no allocation in the hot loop). Each array starts 320 bytes further along modulo
/// 4096 than the one before: arrays that start at the same address modulo 4 KiB make the
/// CPU's store-to-load check see false dependencies between the kernel's stores and its next
/// loads ("4K aliasing"), which slowed the kernel 2–4× in a microbenchmark on this machine —
/// separately allocated 500-bead arrays land 16 bytes apart modulo 4 KiB, the worst case.
#[derive(Debug, Clone)]
pub(super) struct Plan {
    beads: usize,
    bands: Vec<Band>,
    generic: Generic,
    /// The layout below, starting at `base`: up to [`SLACK`] doubles in, so that it starts
    /// on a 64-byte boundary (vector stores that straddle cache lines cost the kernel about 8 % in
    /// a microbenchmark).
    buf: Vec<f64>,
    base: usize,
    /// Length of the layout.
    len: usize,
    /// Where the work arrays begin (everything before is coefficients).
    work_at: usize,
    work: [usize; 9],
}

/// A band is used when it would be at least this full.
const MIN_FILL: f64 = 0.5;
/// ... and has at least this many springs.
const MIN_SPRINGS: usize = 16;
/// Stagger between consecutive arrays, in doubles (320 bytes; 192 and 448 measured the same within noise), and the 4 KiB period.
const STAGGER: usize = 40;
const PERIOD: usize = 512;
/// Doubles of room in front of the layout for aligning it (64 bytes).
const SLACK: usize = 8;

/// Where a 64-byte aligned layout starts in `buf` (a `Vec<f64>` is only 8- or 16-byte aligned).
fn aligned_base(buf: &[f64]) -> usize {
    buf.as_ptr().align_offset(64).min(SLACK - 1)
}

/// Reserves `len` doubles for the next array of a staggered layout: the first offset from
/// `*end` on that is `STAGGER · slot` modulo `PERIOD`.
fn place(end: &mut usize, slot: &mut usize, len: usize) -> usize {
    let want = (STAGGER * *slot) % PERIOD;
    let at = *end + (want + PERIOD - *end % PERIOD) % PERIOD;
    *end = at + len;
    *slot += 1;
    at
}

impl Plan {
    pub(super) fn new(ij: &[[u32; 2]], k: &[f64], rest: &[f64], beads: usize) -> Self {
        use std::collections::BTreeMap;
        // group by offset d = |j - i|, keyed by the lower index
        let mut by_offset: BTreeMap<usize, BTreeMap<usize, usize>> = BTreeMap::new();
        let mut generic = Vec::new();
        for (s, &[i, j]) in ij.iter().enumerate() {
            let (lo, hi) = (i.min(j) as usize, i.max(j) as usize);
            let slot = by_offset.entry(hi - lo).or_default();
            if hi == lo || slot.contains_key(&lo) {
                generic.push(([i as usize, j as usize], k[s], rest[s]));
            } else {
                slot.insert(lo, s);
            }
        }
        let (mut end, mut slot) = (0, 0);
        let mut bands = Vec::new();
        let mut coefficients: Vec<(usize, f64, f64)> = Vec::new();
        for (offset, members) in by_offset {
            let (Some((&first, _)), Some((&last, _))) =
                (members.first_key_value(), members.last_key_value())
            else {
                continue;
            };
            let span = last - first + 1;
            if offset == 0
                || members.len() < MIN_SPRINGS
                || (members.len() as f64) < MIN_FILL * span as f64
            {
                for (&lo, &s) in &members {
                    generic.push(([lo, lo + offset], k[s], rest[s]));
                }
                continue;
            }
            let band = Band {
                offset,
                start: first,
                len: span,
                k_at: place(&mut end, &mut slot, span),
                rest_at: place(&mut end, &mut slot, span),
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
        let work_at = end;
        let work: [usize; 9] = std::array::from_fn(|_| place(&mut end, &mut slot, beads));
        let mut buf = vec![0.0; end + SLACK];
        let base = aligned_base(&buf);
        for b in &bands {
            for (at, k, l0) in coefficients
                .iter()
                .filter(|c| (b.k_at..b.k_at + b.len).contains(&c.0))
            {
                buf[base + at] = *k;
                buf[base + at - b.k_at + b.rest_at] = *l0;
            }
        }
        Self {
            beads,
            bands,
            generic: Generic::new(generic),
            buf,
            base,
            len: end,
            work_at,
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

    /// Adds the spring forces at `x` to `f`, or writes them (plus a constant) over `f`.
    pub(super) fn evaluate(&mut self, x: &[Vec3], f: &mut [Vec3], out: Output<'_>) {
        let base = aligned_base(&self.buf);
        if base != self.base {
            // a clone's buffer lands elsewhere: move the layout onto its boundary
            self.buf.copy_within(self.base..self.base + self.len, base);
            self.base = base;
        }
        let layout = &mut self.buf[base..base + self.len];
        let (coef, work) = layout.split_at_mut(self.work_at);
        let [x0, x1, x2, f0, f1, f2, g0, g1, g2] =
            split_work(work, &self.work, self.work_at, self.beads);
        let mut xs = [x0, x1, x2];
        scatter_positions(x, &mut xs);
        let xs = [&*xs[0], &*xs[1], &*xs[2]];
        let mut fa = [f0, f1, f2];
        let mut fb = [g0, g1, g2];
        // the first (longest) band writes its range instead of adding to it: zero the rest
        let (a0, b0, n0) = self
            .bands
            .first()
            .map_or((0, 0, 0), |b| (b.start, b.start + b.offset, b.len));
        for c in 0..3 {
            fa[c][..a0].fill(0.0);
            fa[c][a0 + n0..].fill(0.0);
            fb[c][..b0].fill(0.0);
            fb[c][b0 + n0..].fill(0.0);
        }
        for (q, band) in self.bands.iter().enumerate() {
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
        self.generic.add_to(xs, &mut fa);
        gather_forces(&fa, &fb, f, out);
    }
}

/// What the plan does with the forces it computes.
#[derive(Debug, Clone, Copy)]
pub(super) enum Output<'a> {
    /// f += spring forces.
    Add,
    /// f = spring forces.
    Assign,
    /// f = spring forces + a constant per bead (the next force of a set, folded into this
    /// pass; the same sums in the same order as assigning and then adding it). As long as `f`.
    AssignPlus(&'a [Vec3]),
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
        for (s, &[i, j]) in self.ij.iter().enumerate() {
            let m = self.m[s];
            for (c, d) in self.d.iter().enumerate() {
                fa[c][i] += m * d[s];
                fa[c][j] -= m * d[s];
            }
        }
    }
}

/// m = k (r − l₀)/max(r, r_min) with r = |d|, element by element: the band kernel's arithmetic
/// (compiled for several instruction sets).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn pair_factors(d: [&[f64]; 3], k: &[f64], rest: &[f64], m: &mut [f64]) {
    let n = m.len();
    let (dx, dy, dz) = (&d[0][..n], &d[1][..n], &d[2][..n]);
    let (k, rest) = (&k[..n], &rest[..n]);
    for t in 0..n {
        let r = (dx[t] * dx[t] + dy[t] * dy[t] + dz[t] * dz[t]).sqrt();
        let stretch = r - rest[t];
        m[t] = k[t] * stretch / r.max(MIN_SEPARATION);
    }
}

/// The nine work arrays (each `len` long, starting at `starts`, offsets into the buffer that
/// `work` begins at `base` of) as separate slices.
fn split_work<'a>(
    mut work: &'a mut [f64],
    starts: &[usize; 9],
    base: usize,
    len: usize,
) -> [&'a mut [f64]; 9] {
    let mut out: [&mut [f64]; 9] = Default::default();
    let mut at = base;
    for (o, &start) in out.iter_mut().zip(starts) {
        let (_, tail) = std::mem::take(&mut work).split_at_mut(start - at);
        let (array, tail) = tail.split_at_mut(len);
        *o = array;
        work = tail;
        at = start + len;
    }
    out
}

/// The vectorised inner loop, compiled for several instruction sets and chosen at run time.
/// The pair force is added to the first beads in `fa` and subtracted from the second beads in
/// `fb`, a separate accumulator, so the two never alias and no iteration depends on another.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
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
        let r = (dx * dx + dy * dy + dz * dz).sqrt();
        let stretch = r - rest[t];
        let m = k[t] * stretch / r.max(MIN_SEPARATION);
        let (px, py, pz) = (m * dx, m * dy, m * dz);
        // hoisted out of the loop by the compiler: two loops, one branch per call
        if assign {
            fax[t] = px;
            fay[t] = py;
            faz[t] = pz;
            fbx[t] = -px;
            fby[t] = -py;
            fbz[t] = -pz;
        } else {
            fax[t] += px;
            fay[t] += py;
            faz[t] += pz;
            fbx[t] -= px;
            fby[t] -= py;
            fbz[t] -= pz;
        }
    }
}

/// Array-of-structs positions into three coordinate arrays.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn scatter_positions(x: &[Vec3], soa: &mut [&mut [f64]; 3]) {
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

/// fa + fb, coordinate arrays back into array-of-structs forces: added to `f`, written over it,
/// or written over it plus a constant, as `out` says.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn gather_forces(fa: &[&mut [f64]; 3], fb: &[&mut [f64]; 3], f: &mut [Vec3], out: Output<'_>) {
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
