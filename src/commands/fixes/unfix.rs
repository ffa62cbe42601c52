//! `unfix ID` (LAMMPS `Modify::delete_fix`).

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// Delete a fix; the fixes after it keep their relative order.
pub fn unfix(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() != 1 {
        bail!("Illegal unfix command");
    }
    match sim.modify.find_fix(&args[0]) {
        Some(k) => {
            sim.modify.fixes.remove(k);
            Ok(())
        }
        None => bail!("Could not find fix ID {} to delete", args[0]),
    }
}
