//! Keeping a thread pool's workers awake through a stretch of short parallel regions.
//!
//! A micelle step runs several parallel regions of a few hundred microseconds each (the
//! integration pass, the list check, the two slab phases of the pair forces, the kicks). Between
//! two regions a rayon worker that finds no work goes to sleep within microseconds, and the
//! next region must wake it: on a virtual machine a wake-up can take about as long as a slab
//! (`docs/performance-bounds.md` has the measurement). MPI ranks busy-wait instead, which is part of why LAMMPS scales
//! better at 2 ranks. [`awake`] runs a closure while every other worker of the current pool
//! polls for work instead of sleeping, so each region starts on every thread at once.
//!
//! Only scheduling changes: which thread runs which work item never decides a result (see
//! [`crate::pair::forces`]), so the bits are the same with or without it.

use std::sync::atomic::{AtomicBool, Ordering};

/// Polls in a row that find no work before a poller hands its thread back (see [`awake`]),
/// per thread of the pool: at two threads about a hundred microseconds, longer than the gaps
/// between a step's regions, so that in a run the hand-backs are rare.
const IDLE_POLLS: u32 = 1024;

/// Runs `f` in the current rayon pool (installing into the global one when called from
/// outside a pool) while the pool's other workers poll for work instead of sleeping. The other
/// cores stay busy until `f` returns, so wrap stretches of parallel stepping, not I/O or
/// waiting. With one thread it just runs `f`. A panic in `f` still releases the workers.
///
/// Each other worker runs a polling job that executes whatever work appears (through
/// [`rayon::yield_now`]) and, after a bounded number of polls in a row that found nothing,
/// hands its thread back: it broadcasts its successor (a job only that thread runs, so the
/// polling stays where it is) and returns. No poller holds a thread for long, so a worker that
/// picks one up while it waits inside other work (a nested join, another stretch, an outer
/// parallel loop) gets its thread back within microseconds, and nothing can wait on a poller
/// forever (a poller that polled until its stretch ended deadlocked so).
pub fn awake<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    let threads = rayon::current_num_threads();
    if threads <= 1 {
        return f();
    }
    let done = AtomicBool::new(false);
    rayon::scope(|s| {
        let caller = rayon::current_thread_index();
        let poller = Poller {
            done: &done,
            patience: IDLE_POLLS.saturating_mul(threads as u32),
        };
        s.spawn_broadcast(move |s, ctx| {
            if Some(ctx.index()) != caller {
                poller.run(s, ctx.index());
            }
        });
        let _release = Release(&done);
        f()
    })
}

/// The polling job of [`awake`] on one thread.
#[derive(Clone, Copy)]
struct Poller<'a> {
    done: &'a AtomicBool,
    /// Idle polls before handing the thread back.
    patience: u32,
}

impl<'a> Poller<'a> {
    fn run(self, s: &rayon::Scope<'a>, home: usize) {
        let mut idle = 0;
        while !self.done.load(Ordering::Acquire) {
            if idle >= self.patience {
                s.spawn_broadcast(move |s, ctx| {
                    if ctx.index() == home {
                        self.run(s, home);
                    }
                });
                return;
            }
            if rayon::yield_now() == Some(rayon::Yield::Executed) {
                idle = 0;
            } else {
                idle += 1;
                std::hint::spin_loop();
            }
        }
    }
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

    /// A poller picked up by a thread that waits inside other work (here: inside a piece of
    /// the stretch's own nested joins, or of another stretch running at the same time) must
    /// give the thread back: a poller that polled until its own stretch ended deadlocked so.
    #[test]
    fn stretches_with_nested_joins_one_after_another_and_side_by_side_finish() {
        use rayon::prelude::*;
        fn nested(k: u64) -> u64 {
            let (a, b) = rayon::join(
                || {
                    (0..4_000usize)
                        .into_par_iter()
                        .with_max_len(16)
                        .map(|i| i as u64)
                        .sum::<u64>()
                },
                || {
                    (0..4_000usize)
                        .into_par_iter()
                        .with_max_len(16)
                        .map(|i| i as u64 * k)
                        .sum::<u64>()
                },
            );
            a + b
        }
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let pool = pool(2);
            // from outside any pool (into the global one) and from inside one
            let outside: u64 = (0..2_000).map(|_| awake(|| nested(1))).sum();
            let inside: u64 = pool.install(|| (0..2_000).map(|_| awake(|| nested(1))).sum());
            let one_after_another = outside + inside;
            let side_by_side: Vec<u64> = pool.install(|| {
                (0..64u64)
                    .into_par_iter()
                    .map(|k| awake(|| (0..30).map(|_| nested(k)).sum()))
                    .collect()
            });
            let _ = tx.send((one_after_another, side_by_side));
        });
        let (one_after_another, side_by_side) = rx
            .recv_timeout(std::time::Duration::from_secs(120))
            .expect("the stretches finish (no deadlock)");
        let sum = |k: u64| 7_998_000 * (1 + k);
        assert_eq!(one_after_another, 4_000 * sum(1));
        for (k, s) in side_by_side.into_iter().enumerate() {
            assert_eq!(s, 30 * sum(k as u64));
        }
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
