//! `dimension 2|3`: before the box exists.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// The `dimension` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() != 1 {
        bail!(
            "Illegal dimension command: expected 1 argument but found {}",
            args.len()
        );
    }
    if sim.domain.box_exist {
        bail!("Dimension command after simulation box is defined\nFor more information see https://docs.lammps.org/err0034");
    }
    let d = crate::util::inumeric(&args[0])?;
    if d != 2 && d != 3 {
        bail!("Invalid dimension argument: {}", args[0]);
    }
    sim.domain.dimension = d as usize;
    Ok(())
}
