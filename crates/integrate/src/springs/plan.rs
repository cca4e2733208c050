//! The evaluation plan of a spring list: dense offset bands plus a generic remainder.

use crate::Vec3;

/// Springs i → i + `offset` for i in `start .. start + k.len()`; k = 0 where there is none.
#[derive(Debug, Clone)]
struct Band {
    offset: usize,
    start: usize,
    k: Vec<f64>,
    rest: Vec<f64>,
    springs: usize,
}

/// Structure-of-arrays work space, reused every step (no allocation in the hot loop).
#[derive(Debug, Clone, Default)]
struct Work {
    x: [Vec<f64>; 3],
    f: [Vec<f64>; 3],
    g: [Vec<f64>; 3],
    e: Vec<f64>,
}

/// Bands, the generic remainder and the work space.
#[derive(Debug, Clone)]
pub(super) struct Plan {
    beads: usize,
    bands: Vec<Band>,
    generic: Vec<([usize; 2], f64, f64)>,
    work: Work,
}

/// A band is used when it would be at least this full.
const MIN_FILL: f64 = 0.5;
/// ... and has at least this many springs.
const MIN_SPRINGS: usize = 16;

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
        let mut bands = Vec::new();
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
            let mut band = Band {
                offset,
                start: first,
                k: vec![0.0; span],
                rest: vec![0.0; span],
                springs: members.len(),
            };
            for (&lo, &s) in &members {
                band.k[lo - first] = k[s];
                band.rest[lo - first] = rest[s];
            }
            bands.push(band);
        }
        let longest = bands.iter().map(|b| b.k.len()).max().unwrap_or(0);
        let work = Work {
            x: std::array::from_fn(|_| vec![0.0; beads]),
            f: std::array::from_fn(|_| vec![0.0; beads]),
            g: std::array::from_fn(|_| vec![0.0; longest]),
            e: vec![0.0; longest],
        };
        Self {
            beads,
            bands,
            generic,
            work,
        }
    }

    pub(super) fn beads(&self) -> usize {
        self.beads
    }

    pub(super) fn banded_springs(&self) -> usize {
        self.bands.iter().map(|b| b.springs).sum()
    }

    pub(super) fn accumulate(&mut self, x: &[Vec3], f: &mut [Vec3]) -> f64 {
        let w = &mut self.work;
        for (i, p) in x.iter().enumerate() {
            for c in 0..3 {
                w.x[c][i] = p[c];
                w.f[c][i] = 0.0;
            }
        }
        let mut energy = 0.0;
        for band in &self.bands {
            energy += band_forces(band, w);
        }
        for &([i, j], k, l0) in &self.generic {
            let d = [
                w.x[0][j] - w.x[0][i],
                w.x[1][j] - w.x[1][i],
                w.x[2][j] - w.x[2][i],
            ];
            let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let stretch = r - l0;
            let m = k * stretch / r.max(f64::MIN_POSITIVE);
            energy += 0.5 * k * stretch * stretch;
            for c in 0..3 {
                w.f[c][i] += m * d[c];
                w.f[c][j] -= m * d[c];
            }
        }
        for (i, fi) in f.iter_mut().enumerate() {
            for c in 0..3 {
                fi[c] += w.f[c][i];
            }
        }
        energy
    }
}

/// Forces of one band into `w.f`; returns its energy.
fn band_forces(band: &Band, w: &mut Work) -> f64 {
    let n = band.k.len();
    let (a, b) = (band.start, band.start + band.offset);
    let [gx, gy, gz] = &mut w.g;
    let [fx, fy, fz] = &mut w.f;
    band_kernel(
        [&w.x[0][a..a + n], &w.x[1][a..a + n], &w.x[2][a..a + n]],
        [&w.x[0][b..b + n], &w.x[1][b..b + n], &w.x[2][b..b + n]],
        &band.k,
        &band.rest,
        [&mut gx[..n], &mut gy[..n], &mut gz[..n]],
        [&mut fx[a..a + n], &mut fy[a..a + n], &mut fz[a..a + n]],
        &mut w.e[..n],
    );
    subtract(
        [&gx[..n], &gy[..n], &gz[..n]],
        [&mut fx[b..b + n], &mut fy[b..b + n], &mut fz[b..b + n]],
    );
    lane_sum(&w.e[..n])
}

/// The vectorised inner loop, compiled for several instruction sets and chosen at run time:
/// pair forces g into `g` and added to the first beads' forces `fa`, energies into `e`.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn band_kernel(
    xa: [&[f64]; 3],
    xb: [&[f64]; 3],
    k: &[f64],
    rest: &[f64],
    g: [&mut [f64]; 3],
    fa: [&mut [f64]; 3],
    e: &mut [f64],
) {
    let [gx, gy, gz] = g;
    let [fax, fay, faz] = fa;
    let n = k.len();
    let (xa0, xa1, xa2) = (&xa[0][..n], &xa[1][..n], &xa[2][..n]);
    let (xb0, xb1, xb2) = (&xb[0][..n], &xb[1][..n], &xb[2][..n]);
    let (gx, gy, gz, e, rest) = (
        &mut gx[..n],
        &mut gy[..n],
        &mut gz[..n],
        &mut e[..n],
        &rest[..n],
    );
    let (fax, fay, faz) = (&mut fax[..n], &mut fay[..n], &mut faz[..n]);
    for t in 0..n {
        let dx = xb0[t] - xa0[t];
        let dy = xb1[t] - xa1[t];
        let dz = xb2[t] - xa2[t];
        let r = (dx * dx + dy * dy + dz * dz).sqrt();
        let stretch = r - rest[t];
        let m = k[t] * stretch / r.max(f64::MIN_POSITIVE);
        let (px, py, pz) = (m * dx, m * dy, m * dz);
        gx[t] = px;
        gy[t] = py;
        gz[t] = pz;
        fax[t] += px;
        fay[t] += py;
        faz[t] += pz;
        e[t] = 0.5 * k[t] * stretch * stretch;
    }
}

/// fb −= g, the reaction on the second beads (a separate pass: fb may overlap fa).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn subtract(g: [&[f64]; 3], fb: [&mut [f64]; 3]) {
    for (gc, fc) in g.into_iter().zip(fb) {
        for (f, x) in fc.iter_mut().zip(gc) {
            *f -= x;
        }
    }
}

/// Sum with four partial sums in a fixed order (vectorisable, and independent of vector width).
fn lane_sum(v: &[f64]) -> f64 {
    let mut lanes = [0.0; 4];
    let mut chunks = v.chunks_exact(4);
    for c in &mut chunks {
        for l in 0..4 {
            lanes[l] += c[l];
        }
    }
    let tail: f64 = chunks.remainder().iter().sum();
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}
