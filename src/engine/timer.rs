//! Wall time per section of the run loop (LAMMPS's `Timer`), for the "MPI task
//! timing breakdown" table printed after each run.

use std::time::Instant;

/// The sections of LAMMPS's table, in its order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    Pair = 0,
    Bond = 1,
    Neigh = 2,
    Comm = 3,
    Output = 4,
    Modify = 5,
}

/// Section names, indexed by [`Section`].
pub const NAMES: [&str; 6] = ["Pair", "Bond", "Neigh", "Comm", "Output", "Modify"];

/// Accumulated seconds per section since the last [`Timer::reset`].
#[derive(Debug, Clone)]
pub struct Timer {
    pub sec: [f64; 6],
    last: Instant,
}

impl Default for Timer {
    fn default() -> Self {
        Timer {
            sec: [0.0; 6],
            last: Instant::now(),
        }
    }
}

impl Timer {
    /// Zero the sections and start timing now (start of a run's loop).
    pub fn reset(&mut self) {
        self.sec = [0.0; 6];
        self.last = Instant::now();
    }

    /// Start a new interval now without charging the one that ended (LAMMPS's
    /// `stamp()` with no section).
    pub fn stamp(&mut self) {
        self.last = Instant::now();
    }

    /// Charge the time since the last stamp to `s` and start a new interval.
    pub fn stamp_to(&mut self, s: Section) {
        let now = Instant::now();
        self.sec[s as usize] += (now - self.last).as_secs_f64();
        self.last = now;
    }
}
