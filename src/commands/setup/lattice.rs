//! `lattice style scale [keywords]`: defines the lattice and prints its spacings.

use crate::error::Result;
use crate::output::format::format_g;
use crate::sim::Sim;
use crate::system::Lattice;

/// The `lattice` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    let lj = sim.units.style == "lj";
    let lat = Lattice::from_args(args, sim.domain.dimension, lj)?;
    let none = lat.style == "none";
    sim.lattice = lat;
    if !none {
        let l = &sim.lattice;
        let msg = format!(
            "Lattice spacing in x,y,z = {} {} {}",
            format_g(l.xlattice, 8, false),
            format_g(l.ylattice, 8, false),
            format_g(l.zlattice, 8, false)
        );
        sim.message(&msg);
    }
    Ok(())
}
