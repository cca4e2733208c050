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
    f2: [Vec<f64>; 3],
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
        let work = Work {
            x: std::array::from_fn(|_| vec![0.0; beads]),
            f: std::array::from_fn(|_| vec![0.0; beads]),
            f2: std::array::from_fn(|_| vec![0.0; beads]),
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

    pub(super) fn accumulate(&mut self, x: &[Vec3], f: &mut [Vec3]) {
        let w = &mut self.work;
        scatter_positions(x, &mut w.x);
        for c in 0..3 {
            w.f[c].fill(0.0);
            w.f2[c].fill(0.0);
        }
        for band in &self.bands {
            band_forces(band, w);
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
            for c in 0..3 {
                w.f[c][i] += m * d[c];
                w.f[c][j] -= m * d[c];
            }
        }
        gather_forces(&w.f, &w.f2, f);
    }
}

/// Forces of one band: the first beads' share into `w.f`, the second beads' into `w.f2`.
fn band_forces(band: &Band, w: &mut Work) {
    let n = band.k.len();
    let (a, b) = (band.start, band.start + band.offset);
    let [fx, fy, fz] = &mut w.f;
    let [gx, gy, gz] = &mut w.f2;
    band_kernel(
        [&w.x[0][a..a + n], &w.x[1][a..a + n], &w.x[2][a..a + n]],
        [&w.x[0][b..b + n], &w.x[1][b..b + n], &w.x[2][b..b + n]],
        &band.k,
        &band.rest,
        [&mut fx[a..a + n], &mut fy[a..a + n], &mut fz[a..a + n]],
        [&mut gx[b..b + n], &mut gy[b..b + n], &mut gz[b..b + n]],
    );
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
        let m = k[t] * stretch / r.max(f64::MIN_POSITIVE);
        let (px, py, pz) = (m * dx, m * dy, m * dz);
        fax[t] += px;
        fay[t] += py;
        faz[t] += pz;
        fbx[t] -= px;
        fby[t] -= py;
        fbz[t] -= pz;
    }
}

/// Array-of-structs positions into three coordinate arrays.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn scatter_positions(x: &[Vec3], soa: &mut [Vec<f64>; 3]) {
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

/// f += fa + fb, coordinate arrays back into array-of-structs forces.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn gather_forces(fa: &[Vec<f64>; 3], fb: &[Vec<f64>; 3], f: &mut [Vec3]) {
    for (i, fi) in f.iter_mut().enumerate().take(fa[0].len()) {
        fi[0] += fa[0][i] + fb[0][i];
        fi[1] += fa[1][i] + fb[1][i];
        fi[2] += fa[2][i] + fb[2][i];
    }
}
