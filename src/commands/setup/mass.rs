//! `mass I value`: per-type masses; I may be a wildcard.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util::{bounds, numeric};

/// Set the mass of the types in range `t` (used by `mass` and the data-file Masses).
pub fn set_mass(sim: &mut Sim, t: &str, value: &str) -> Result<()> {
    if sim.atoms.ntypes == 0 {
        bail!("Mass command before simulation box is defined");
    }
    let (lo, hi) = bounds(t, 1, sim.atoms.ntypes as i64)?;
    let m = numeric(value)?;
    if m <= 0.0 {
        bail!(
            "Invalid atom mass value {} for type {t}",
            crate::output::write_data::fmt_shortest(m)
        );
    }
    for i in lo..=hi {
        sim.atoms.mass[i as usize] = m;
        sim.atoms.mass_set[i as usize] = true;
    }
    Ok(())
}

/// The `mass` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() != 2 {
        bail!(
            "Illegal mass command: expected 2 arguments but found {}",
            args.len()
        );
    }
    if !sim.domain.box_exist {
        bail!("Mass command before simulation box is defined\nFor more information see https://docs.lammps.org/err0033");
    }
    set_mass(sim, &args[0], &args[1])
}
