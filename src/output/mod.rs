//! Output: screen/log ([`console`]), thermo, dumps, data files, number formatting.
//! OWNER: output helper (console and the three run hooks below are shared API).

pub mod console;
pub mod format;
pub mod thermo;
pub mod write_data;

use crate::error::Result;
use crate::sim::Sim;
use console::Console;

/// Everything that writes: the console, thermo settings, dumps.
pub struct Output {
    pub console: Console,
}

impl Output {
    pub fn new(console: Console) -> Output {
        Output { console }
    }
}

/// Run setup: thermo header and first line, dumps due at this step (LAMMPS
/// `Output::setup`). Called by the run loop after the setup force evaluation.
pub fn setup(_sim: &mut Sim) -> Result<()> {
    Ok(())
}

/// Called by the run loop at the end of every step (after end_of_step fixes); writes the
/// thermo line and dumps due at `sim.update.ntimestep` (thermo also at the run's last step).
pub fn write_step(_sim: &mut Sim) -> Result<()> {
    Ok(())
}

/// Called once after a run's last step: the "Loop time of ..." summary.
pub fn finish_run(_sim: &mut Sim, _loop_seconds: f64, _nsteps: i64) -> Result<()> {
    Ok(())
}
