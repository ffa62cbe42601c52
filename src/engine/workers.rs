//! Keeping the rayon workers awake through the time steps (an "active" wait policy,
//! as OpenMP runtimes and MPI ranks wait).
//!
//! A step alternates short parallel sweeps (hundreds of microseconds on the thesis
//! decks) with serial work (fixes, output, bonds). An idle rayon worker goes to
//! sleep after a few rounds without work, and the next sweep has to wake it (a futex
//! wake, then a wait for the scheduler): on a busy machine the woken thread often
//! starts after the thread that split the sweep has run both halves itself, and the
//! second core adds nothing. [`hot`] runs the step loop with every other worker
//! polling for work (`rayon::yield_now`) until the loop ends, so a split sweep's
//! second half is taken at once. `OMP_WAIT_POLICY=passive` (as for OpenMP) turns
//! it off. Nothing computed depends on it: the same blocks run, on other threads.

use std::sync::atomic::{AtomicBool, Ordering};

/// Polls without finding work after which a polling worker also yields its core to
/// the operating system between polls (about 50 µs of spinning).
const SPIN_POLLS: u32 = 2000;

/// Is the active wait policy on: more than one rayon thread, called on a worker of
/// the pool, and `OMP_WAIT_POLICY` not `passive`.
fn active() -> bool {
    rayon::current_num_threads() > 1
        && rayon::current_thread_index().is_some()
        && !std::env::var("OMP_WAIT_POLICY").is_ok_and(|v| v.trim().eq_ignore_ascii_case("passive"))
}

/// Run `f` on the current thread while every other worker of the current rayon pool
/// polls for work (runs the jobs `f`'s parallel loops leave) until `f` returns.
/// Without the active policy (see [`active`]) just `f()`.
pub fn hot<R>(f: impl FnOnce() -> R) -> R {
    if !active() {
        return f();
    }
    let Some(me) = rayon::current_thread_index() else {
        return f();
    };
    let stop = AtomicBool::new(false);
    // set on every exit of the body, a panic included, so that the pollers end and
    // the scope can close
    struct Stop<'a>(&'a AtomicBool);
    impl Drop for Stop<'_> {
        fn drop(&mut self) {
            self.0.store(true, Ordering::Release);
        }
    }
    rayon::in_place_scope(|s| {
        // one job per worker, each in that worker's own queue (a worker never runs
        // another's); this thread's copy returns at once when it comes to it
        s.spawn_broadcast(|_, ctx| {
            if ctx.index() != me {
                poll(&stop);
            }
        });
        let _stop = Stop(&stop);
        f()
    })
}

/// Run the pool's pending jobs until `stop` is set.
fn poll(stop: &AtomicBool) {
    let mut idle = 0u32;
    while !stop.load(Ordering::Acquire) {
        match rayon::yield_now() {
            Some(rayon::Yield::Executed) => idle = 0,
            Some(rayon::Yield::Idle) => {
                idle = idle.saturating_add(1);
                if idle < SPIN_POLLS {
                    for _ in 0..16 {
                        std::hint::spin_loop();
                    }
                } else {
                    std::thread::yield_now();
                }
            }
            None => return,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The body's parallel loops give what they give without the pollers, on any
    /// pool size, and `hot` returns the body's value.
    #[test]
    fn hot_runs_the_body_and_its_parallel_loops() {
        use rayon::prelude::*;
        let want: u64 = (0..100_000u32)
            .map(|i| u64::from(i) * u64::from(i) % 7)
            .sum();
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let got = pool.install(|| {
                hot(|| {
                    let mut s = 0;
                    for _ in 0..50 {
                        s = (0..100_000u32)
                            .into_par_iter()
                            .with_min_len(1000)
                            .map(|i| u64::from(i) * u64::from(i) % 7)
                            .sum::<u64>();
                    }
                    s
                })
            });
            assert_eq!(got, want);
        }
        // outside a pool's worker: just the body
        assert_eq!(hot(|| 5), 5);
    }

    /// A panic in the body ends the pollers and reaches the caller.
    #[test]
    fn hot_body_panic_propagates() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| hot(|| panic!("body")))
        }));
        assert!(r.is_err());
    }
}
