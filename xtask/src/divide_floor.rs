//! The divide unit's floor under the Hydra spring kernel, measured in the same run: the time of
//! the kernel's square root and division alone (r = √r², then c / max(r, r_min)), element by
//! element over as many values as the kernel has band elements, with nothing else to do. The
//! kernel cannot beat this figure without dropping exact IEEE square roots and divisions, so
//! docs/performance.md reports it next to the kernel's own time per element.

use std::hint::black_box;
use std::time::Instant;

/// Repetitions of the whole array per timing, and timings (the minimum is reported: the floor
/// is what the hardware can do, and interruptions only ever add time).
const PASSES: usize = 20_000;
const TIMINGS: usize = 7;

/// Nanoseconds per element of `sqrt` then divide over `squared` (squared spring lengths),
/// repeated to `elements` values; `None` for an empty input.
pub fn ns_per_element(squared: &[f64], elements: usize) -> Option<f64> {
    if squared.is_empty() || elements == 0 {
        return None;
    }
    let r2: Vec<f64> = squared.iter().copied().cycle().take(elements).collect();
    let c: Vec<f64> = r2.iter().map(|v| 1.0 + 1e-3 * v).collect();
    let mut out = vec![0.0; elements];
    let mut best = f64::INFINITY;
    for _ in 0..TIMINGS {
        let t0 = Instant::now();
        for _ in 0..PASSES {
            sqrt_then_divide(black_box(&r2), black_box(&c), &mut out);
            black_box(&mut out);
        }
        best = best.min(t0.elapsed().as_secs_f64());
    }
    Some(best / (PASSES * elements) as f64 * 1e9)
}

/// out = c / max(√r², r_min): the kernel's two divide-unit operations, compiled for the same
/// instruction sets as the kernel.
#[multiversion::multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2", "aarch64+neon"))]
fn sqrt_then_divide(r2: &[f64], c: &[f64], out: &mut [f64]) {
    for ((r2, c), o) in r2.iter().zip(c).zip(out.iter_mut()) {
        *o = c / r2.sqrt().max(integrate::springs::MIN_SEPARATION);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_floor_is_a_positive_finite_time_and_none_without_input() {
        assert_eq!(ns_per_element(&[], 10), None);
        assert_eq!(ns_per_element(&[1.0], 0), None);
        let ns = ns_per_element(&[1.0, 2.0, 4.0], 64).expect("a time");
        assert!(ns.is_finite() && ns > 0.0, "{ns}");
    }
}
