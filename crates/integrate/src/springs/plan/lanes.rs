//! The lane layout's measurement: a plan's band kernel over several interleaved copies of the
//! positions, as runs advanced together in vector lanes would lay them out (`cargo xtask bench
//! --only lanes`).

use super::{Plan, band_kernel};
use crate::columns::Columns;

impl Plan {
    /// Seconds that `steps` passes of this plan's bands take over `lanes` interleaved copies
    /// of the positions `x` (in the plan's slots): slot s of lane l at `s · lanes + l`, every
    /// band's range and offset scaled by `lanes`, coefficients repeated per lane, so the band
    /// kernel runs unchanged over arrays `lanes` times as long. With `lanes` = 1 it is the
    /// bands of one evaluation. This is the layout of runs advanced together in vector lanes
    /// (each lane's arithmetic the same as alone); it measures what that layout gains per
    /// spring and lane, for `cargo xtask bench`. The generic springs are not timed.
    pub(in crate::springs) fn time_lanes(&self, x: Columns<'_>, lanes: usize, steps: u64) -> f64 {
        let lanes = lanes.max(1);
        let n = self.beads * lanes;
        let mut store = crate::layout::Staggered::<9>::new(n);
        let [x0, x1, x2, a0, a1, a2, b0, b1, b2] = store.arrays();
        for (c, xl) in [&mut *x0, &mut *x1, &mut *x2].into_iter().enumerate() {
            for (e, slot) in xl.iter_mut().enumerate() {
                // lanes differ slightly, as runs of one batch would
                *slot = x[c][e / lanes] + 1e-9 * (e % lanes) as f64;
            }
        }
        let coef = &self.buf[self.base + self.coef_at..self.base + self.len];
        let widen = |at: usize, len: usize| -> Vec<f64> {
            coef[at..at + len]
                .iter()
                .flat_map(|&c| std::iter::repeat_n(c, lanes))
                .collect()
        };
        let k: Vec<Vec<f64>> = self.bands.iter().map(|b| widen(b.k_at, b.len)).collect();
        let rest: Vec<Vec<f64>> = self.bands.iter().map(|b| widen(b.rest_at, b.len)).collect();
        let (xs, mut fa, mut fb) = ([&*x0, &*x1, &*x2], [a0, a1, a2], [b0, b1, b2]);
        let started = std::time::Instant::now();
        for _ in 0..steps {
            for (q, band) in self.bands.iter().enumerate() {
                let (len, a) = (band.len * lanes, band.start * lanes);
                let b = a + band.offset * lanes;
                let [fax, fay, faz] = &mut fa;
                let [fbx, fby, fbz] = &mut fb;
                band_kernel(
                    [&xs[0][a..a + len], &xs[1][a..a + len], &xs[2][a..a + len]],
                    [&xs[0][b..b + len], &xs[1][b..b + len], &xs[2][b..b + len]],
                    &k[q],
                    &rest[q],
                    [
                        &mut fax[a..a + len],
                        &mut fay[a..a + len],
                        &mut faz[a..a + len],
                    ],
                    [
                        &mut fbx[b..b + len],
                        &mut fby[b..b + len],
                        &mut fbz[b..b + len],
                    ],
                    q == 0,
                );
            }
        }
        let seconds = started.elapsed().as_secs_f64();
        std::hint::black_box(&fa);
        seconds
    }
}
