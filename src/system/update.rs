//! Time-stepping bookkeeping (LAMMPS's `Update`): step counter, timestep, run bounds.

/// Step counters and the timestep.
#[derive(Debug, Clone)]
pub struct Update {
    pub ntimestep: i64,
    pub dt: f64,
    /// True once the user gave `timestep` (units no longer resets dt).
    pub dt_default: bool,
    /// First and last step of the current run (or chunk).
    pub firststep: i64,
    pub laststep: i64,
    /// Overall bounds of `run N start/stop` (for `ramp()` and friends).
    pub beginstep: i64,
    pub endstep: i64,
    /// Simulation time at `atimestep` (time = atime + (ntimestep - atimestep)*dt).
    pub atime: f64,
    pub atimestep: i64,
    /// True while a run is in progress (between setup and the end of the last step).
    pub running: bool,
    /// Number of runs started (setup count), used by computes to know what is current.
    pub setup_count: u64,
}

impl Default for Update {
    fn default() -> Self {
        Update {
            ntimestep: 0,
            dt: 0.005,
            dt_default: true,
            firststep: 0,
            laststep: 0,
            beginstep: 0,
            endstep: 0,
            atime: 0.0,
            atimestep: 0,
            running: false,
            setup_count: 0,
        }
    }
}

impl Update {
    /// Elapsed simulation time at the current step.
    pub fn time(&self) -> f64 {
        self.atime + (self.ntimestep - self.atimestep) as f64 * self.dt
    }
}
