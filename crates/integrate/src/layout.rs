//! Where the hot loops' work arrays live: one buffer per owner, 64-byte aligned, its arrays
//! staggered modulo 4 KiB.
//!
//! Arrays that start at the same address modulo 4 KiB make the CPU's store-to-load check see
//! false dependencies between a loop's stores into one array and its next loads from another
//! ("4K aliasing"; its cost on the spring kernel is measured in `docs/performance-bounds.md`):
//! separately allocated 500-bead arrays land 16 bytes apart modulo 4 KiB, the worst case. So
//! each array starts [`STAGGER`] doubles further along modulo [`PERIOD`] than the one before,
//! and every layout starts on a 4 KiB boundary, so that the k-th array of any layout sits at
//! the same place modulo 4 KiB: the integrator's position columns (its first three arrays) and
//! the spring plan's own position arrays (its first three) coincide, and the plan's force
//! arrays keep the same distance from either. (Vector stores that straddle cache lines cost the
//! kernel too; 4 KiB alignment avoids those as well.) A
//! `Vec<f64>` is only 8- or 16-byte aligned, so the boundary is found in the buffer
//! (`align_offset`, no unsafe code) and a clone, whose buffer lands elsewhere, moves its layout
//! onto its own boundary before use.

/// Stagger between consecutive arrays, in doubles (320 bytes; `docs/performance-bounds.md`
/// has the staggers measured).
pub(crate) const STAGGER: usize = 40;
/// The aliasing period, 4 KiB, in doubles.
pub(crate) const PERIOD: usize = 512;
/// Doubles of room in front of a layout for aligning it (4 KiB).
pub(crate) const SLACK: usize = PERIOD;

/// Where a 4 KiB-aligned layout starts in `buf`.
pub(crate) fn aligned_base(buf: &[f64]) -> usize {
    buf.as_ptr().align_offset(8 * PERIOD).min(SLACK - 1)
}

/// Reserves `len` doubles for the next array of a staggered layout: the first offset from
/// `*end` on that is `STAGGER · slot` modulo `PERIOD`.
pub(crate) fn place(end: &mut usize, slot: &mut usize, len: usize) -> usize {
    let want = (STAGGER * *slot) % PERIOD;
    let at = *end + (want + PERIOD - *end % PERIOD) % PERIOD;
    *end = at + len;
    *slot += 1;
    at
}

/// Moves a layout of `len` doubles that started at `*base` onto the buffer's aligned
/// boundary, if the buffer moved (a clone), and returns the layout.
pub(crate) fn realign<'a>(buf: &'a mut [f64], base: &mut usize, len: usize) -> &'a mut [f64] {
    let aligned = aligned_base(buf);
    if aligned != *base {
        buf.copy_within(*base..*base + len, aligned);
        *base = aligned;
    }
    &mut buf[aligned..aligned + len]
}

/// The `N` arrays of length `len` that start at `starts` (offsets into the layout that
/// `work` is the part of from `from` on) as separate slices.
pub(crate) fn split<'a, const N: usize>(
    work: &'a mut [f64],
    starts: &[usize; N],
    from: usize,
    len: usize,
) -> [&'a mut [f64]; N] {
    let mut rest = work;
    let mut at = from;
    std::array::from_fn(|q| {
        let (_, tail) = std::mem::take(&mut rest).split_at_mut(starts[q] - at);
        let (array, tail) = tail.split_at_mut(len);
        rest = tail;
        at = starts[q] + len;
        array
    })
}

/// `N` arrays of one length in one staggered, aligned buffer, allocated once and reused.
#[derive(Debug, Clone)]
pub(crate) struct Staggered<const N: usize> {
    buf: Vec<f64>,
    base: usize,
    len: usize,
    starts: [usize; N],
    n: usize,
}

impl<const N: usize> Staggered<N> {
    /// `N` zeroed arrays of length `n`.
    pub(crate) fn new(n: usize) -> Self {
        let (mut end, mut slot) = (0, 0);
        let starts = std::array::from_fn(|_| place(&mut end, &mut slot, n));
        let buf = vec![0.0; end + SLACK];
        let base = aligned_base(&buf);
        Self {
            buf,
            base,
            len: end,
            starts,
            n,
        }
    }

    /// Length of each array.
    pub(crate) fn array_len(&self) -> usize {
        self.n
    }

    /// The arrays.
    pub(crate) fn arrays(&mut self) -> [&mut [f64]; N] {
        let layout = realign(&mut self.buf, &mut self.base, self.len);
        split(layout, &self.starts, 0, self.n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn staggered_arrays_are_aligned_disjoint_and_survive_a_clone() {
        let mut a = Staggered::<5>::new(500);
        for (q, arr) in a.arrays().into_iter().enumerate() {
            assert_eq!(arr.len(), 500);
            assert_eq!(
                arr.as_ptr().align_offset(64),
                0,
                "array {q} is 64-byte aligned"
            );
            arr.fill(q as f64);
        }
        assert_eq!(
            a.arrays()[0].as_ptr().align_offset(8 * PERIOD),
            0,
            "the layout is 4 KiB aligned"
        );
        let mut b = a.clone();
        let starts: Vec<usize> = b.arrays().iter().map(|s| s.as_ptr() as usize).collect();
        for (q, arr) in b.arrays().into_iter().enumerate() {
            assert!(
                arr.iter().all(|&v| v == q as f64),
                "array {q} kept its values"
            );
        }
        for w in starts.windows(2) {
            let gap = (w[1] - w[0]) % (PERIOD * 8);
            assert_eq!(
                gap,
                STAGGER * 8,
                "consecutive arrays are staggered modulo 4 KiB"
            );
        }
    }
}
