//! Keeping a thread pool's workers awake through a stretch of short parallel regions.
//!
//! A micelle step runs several parallel regions of a few hundred microseconds each (the
//! integration pass, the list check, the two slab phases of the pair forces, the kicks). Between
//! two regions a rayon worker that finds no work goes to sleep within microseconds, and the
//! next region must wake it: on a virtual machine a wake-up can take about as long as a slab
//! (measured on the 2-core machine of the benchmarks: with 2 threads each slab phase took
//! about 15 % longer than half of its slabs' summed time, while the slabs themselves were
//! balanced to a few per cent). MPI ranks busy-wait instead, which is part of why LAMMPS scales
//! better at 2 ranks. [`awake`] runs a closure while every other worker of the current pool
//! polls for work instead of sleeping, so each region starts on every thread at once.
//!
//! Only scheduling changes: which thread runs which work item never decides a result (see
//! [`crate::pair::forces`]), so the bits are the same with or without it.

use std::sync::atomic::{AtomicBool, Ordering};

/// Runs `f` in the current rayon pool (installing into the global one when called from
/// outside a pool) while the pool's other workers poll for work instead of sleeping. The other
/// cores stay busy until `f` returns, so wrap stretches of parallel stepping, not I/O or
/// waiting. With one thread it just runs `f`. A panic in `f` still releases the workers.
pub fn awake<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    if rayon::current_num_threads() <= 1 {
        return f();
    }
    let done = AtomicBool::new(false);
    rayon::scope(|s| {
        let me = rayon::current_thread_index();
        let done = &done;
        s.spawn_broadcast(move |_, ctx| {
            // the caller runs `f`; its own copy of this job returns at once (it may pick it up
            // while waiting inside `f`, and must not spin there)
            if Some(ctx.index()) == me {
                return;
            }
            while !done.load(Ordering::Acquire) {
                if rayon::yield_now() != Some(rayon::Yield::Executed) {
                    std::hint::spin_loop();
                }
            }
        });
        let _release = Release(done);
        f()
    })
}

/// Sets the flag when dropped: on return and on unwinding.
struct Release<'a>(&'a AtomicBool);

impl Drop for Release<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool")
    }

    #[test]
    fn runs_parallel_work_and_returns_its_value_at_any_thread_count() {
        for threads in [1, 2, 3] {
            let sum = pool(threads).install(|| {
                awake(|| {
                    (0..50)
                        .map(|k| {
                            use rayon::prelude::*;
                            (0..1000u64).into_par_iter().map(|i| i * k).sum::<u64>()
                        })
                        .sum::<u64>()
                })
            });
            assert_eq!(sum, 499_500 * (0..50).sum::<u64>(), "{threads} threads");
        }
    }

    #[test]
    fn nested_calls_and_calls_from_outside_a_pool_finish() {
        let inner = awake(|| awake(|| rayon::join(|| 1, || 2)));
        assert_eq!(inner, (1, 2));
    }

    #[test]
    fn a_panic_inside_releases_the_workers_and_propagates() {
        let pool = pool(2);
        let caught = pool.install(|| {
            std::panic::catch_unwind(|| awake(|| -> u32 { panic!("inside") })).is_err()
        });
        assert!(caught, "the panic reaches the caller");
        // the pool is still usable: the workers left their polling loop
        assert_eq!(pool.install(|| awake(|| rayon::join(|| 3, || 4))), (3, 4));
    }
}
