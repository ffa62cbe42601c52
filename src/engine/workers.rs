//! Keeping the rayon workers awake through the time steps (an "active" wait policy,
//! as OpenMP runtimes and MPI ranks wait).
//!
//! A step alternates short parallel sweeps (hundreds of microseconds on the thesis
//! decks) with serial work (fixes, output, bonds). An idle rayon worker goes to
//! sleep after a few rounds without work, and the next sweep has to wake it (a futex
//! wake, then a wait for the scheduler): on a busy machine the woken thread often
//! starts after the thread that split the sweep has run both halves itself, and the
//! second core adds nothing. [`hot`] runs the step loop with every other worker
//! polling for work (`rayon::yield_now`), from each step's start and each force
//! evaluation until no work came for a quarter millisecond, so a split sweep's
//! second half is taken at once. `OMP_WAIT_POLICY=passive` (as for OpenMP) turns
//! it off. Nothing computed depends on it: the same blocks run, on other threads.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How long a poller waits for work before it ends (its worker then sleeps as rayon
/// workers do, until [`Pollers::arm`] starts the pollers again): short serial
/// stretches (a fix, the bonds) keep the workers hot, long ones (output, atom-style
/// variables over every atom) do not hold a core that other processes could use,
/// as OpenMP runtimes spin for a while before they block.
const IDLE: Duration = Duration::from_micros(250);

/// Is the active wait policy on: more than one rayon thread, called on a worker of
/// the pool, and `OMP_WAIT_POLICY` not `passive`.
fn active() -> bool {
    rayon::current_num_threads() > 1
        && rayon::current_thread_index().is_some()
        && !std::env::var("OMP_WAIT_POLICY").is_ok_and(|v| v.trim().eq_ignore_ascii_case("passive"))
}

/// The pollers of a [`hot`] region: [`Pollers::arm`] starts one on every other
/// worker unless they still run.
pub struct Pollers<'a, 's> {
    /// `None`: the policy is off, arming does nothing.
    scope: Option<&'a rayon::Scope<'s>>,
    stop: &'s AtomicBool,
    /// Pollers running (or queued).
    live: &'s AtomicUsize,
    /// The index of the worker that runs the region's body.
    me: usize,
}

impl Pollers<'_, '_> {
    /// Start a poller on every other worker, unless some still run: each runs the
    /// pool's pending jobs until the region ends or it found none for [`IDLE`].
    /// Called where parallel work is coming (a step's start, a force evaluation).
    pub fn arm(&self) {
        let Some(s) = self.scope else { return };
        if self.live.load(Ordering::Acquire) > 0 {
            return;
        }
        let others = rayon::current_num_threads().saturating_sub(1);
        self.live.store(others, Ordering::Release);
        let (stop, live, me) = (self.stop, self.live, self.me);
        // one job per worker, each in that worker's own queue (a worker never runs
        // another's); this thread's copy returns at once when it comes to it
        s.spawn_broadcast(move |_, ctx| {
            if ctx.index() != me {
                poll(stop);
                live.fetch_sub(1, Ordering::AcqRel);
            }
        });
    }
}

/// Run `body` on the current thread; while it runs, [`Pollers::arm`] (it is armed
/// once at the start) keeps the other workers of the current rayon pool polling
/// for the jobs `body`'s parallel loops leave. Without the active policy (see
/// [`active`]) just `body` with pollers that do nothing.
pub fn hot<R>(body: impl FnOnce(&Pollers) -> R) -> R {
    let stop = AtomicBool::new(false);
    let live = AtomicUsize::new(0);
    let me = rayon::current_thread_index();
    let (true, Some(me)) = (active(), me) else {
        return body(&Pollers {
            scope: None,
            stop: &stop,
            live: &live,
            me: 0,
        });
    };
    // set on every exit of the body, a panic included, so that the pollers end and
    // the scope can close
    struct Stop<'a>(&'a AtomicBool);
    impl Drop for Stop<'_> {
        fn drop(&mut self) {
            self.0.store(true, Ordering::Release);
        }
    }
    rayon::in_place_scope(|s| {
        let _stop = Stop(&stop);
        let p = Pollers {
            scope: Some(s),
            stop: &stop,
            live: &live,
            me,
        };
        p.arm();
        body(&p)
    })
}

/// Run the pool's pending jobs until `stop` is set or none came for [`IDLE`]. Between
/// two looks at the queues it yields its core (`sched_yield`): on this project's
/// shared 2-core machines another process often holds one core, and a poller that
/// only spun then took a share of the other core from the thread whose serial work
/// (bonds, fixes) it waits for (mini_usp2's bond section, both threads on one core:
/// 17-37 ms spinning, 9-20 ms yielding, 6-10 ms on one thread).
fn poll(stop: &AtomicBool) {
    let mut last = Instant::now();
    let mut idle = 0u32;
    while !stop.load(Ordering::Acquire) {
        match rayon::yield_now() {
            Some(rayon::Yield::Executed) => {
                idle = 0;
                last = Instant::now();
            }
            Some(rayon::Yield::Idle) => {
                idle = idle.wrapping_add(1);
                // give the core away if another thread waits for it (the body's own
                // thread, when the scheduler put both on one core, or another
                // process): a spinning poller must not slow down the serial work it
                // waits for; alone on its core this returns at once
                std::thread::yield_now();
                if idle % 64 == 0 && last.elapsed() >= IDLE {
                    return;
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
                hot(|p| {
                    p.arm();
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
        assert_eq!(hot(|_| 5), 5);
    }

    /// A panic in the body ends the pollers and reaches the caller.
    #[test]
    fn hot_body_panic_propagates() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| hot(|_| panic!("body")))
        }));
        assert!(r.is_err());
    }
}
