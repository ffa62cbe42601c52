//! A progress line for long runs (rlmp's own, issue 9): steps done, simulated time,
//! steps per second and the time left, rewritten in place on standard error about
//! once a second. It is shown only when standard error is a terminal (so pipes, logs
//! and the tests never see it) and `RLMP_PROGRESS` is not `0`; `RLMP_PROGRESS=1`
//! shows it on any standard error. Nothing of it goes to the screen or log output
//! that LAMMPS writes.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// How often the line is rewritten.
const EVERY: Duration = Duration::from_secs(1);

/// The progress line of one run loop.
pub struct Progress {
    on: bool,
    start: Instant,
    next: Instant,
    first: i64,
    last: i64,
    shown: bool,
}

impl Progress {
    /// A progress line for the steps after `first` up to `last`.
    pub fn new(first: i64, last: i64) -> Progress {
        let on = match std::env::var("RLMP_PROGRESS").as_deref() {
            Ok("0") => false,
            Ok("1") => true,
            _ => std::io::stderr().is_terminal(),
        };
        let start = Instant::now();
        Progress {
            on,
            start,
            next: start + EVERY,
            first,
            last,
            shown: false,
        }
    }

    /// After step `step` (simulated time `time`): rewrite the line when it is due.
    #[inline]
    pub fn tick(&mut self, step: i64, time: f64) {
        if !self.on {
            return;
        }
        let now = Instant::now();
        if now < self.next {
            return;
        }
        self.next = now + EVERY;
        let done = (step - self.first).max(0) as f64;
        let total = (self.last - self.first).max(1) as f64;
        let secs = now.duration_since(self.start).as_secs_f64();
        let rate = if secs > 0.0 { done / secs } else { 0.0 };
        let left = if rate > 0.0 {
            (total - done) / rate
        } else {
            0.0
        };
        let line = format!(
            "\rrlmp: step {step} ({:.1} %)  time {time:.6e}  {rate:.1} steps/s  {} left ",
            100.0 * done / total,
            hms(left)
        );
        let mut e = std::io::stderr().lock();
        let _ = e.write_all(line.as_bytes());
        let _ = e.flush();
        self.shown = true;
    }

    /// The run loop ended: clear the line if one was shown.
    pub fn finish(&mut self) {
        if self.shown {
            let mut e = std::io::stderr().lock();
            let _ = e.write_all(b"\r\x1b[K");
            let _ = e.flush();
            self.shown = false;
        }
    }
}

impl Drop for Progress {
    /// A loop left by an error clears its line too.
    fn drop(&mut self) {
        self.finish();
    }
}

/// Seconds as h:mm:ss.
fn hms(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}

#[cfg(test)]
mod tests {
    #[test]
    fn hms_formats() {
        assert_eq!(super::hms(3725.2), "1:02:05");
        assert_eq!(super::hms(-3.0), "0:00:00");
    }
}
