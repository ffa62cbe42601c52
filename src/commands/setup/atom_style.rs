//! `atom_style atomic|bond|sph|hybrid ...`: before the box exists.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::AtomStyle;

/// The `atom_style` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if sim.domain.box_exist {
        bail!("Atom_style command after simulation box is defined\nFor more information see https://docs.lammps.org/err0034");
    }
    sim.atoms.style = AtomStyle::from_args(args)?;
    Ok(())
}
