//! `units style`: sets the physical constants and, unless `timestep` was given, the
//! default timestep. Must come before the box exists.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Units;

/// The `units` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() != 1 {
        bail!(
            "Illegal units command: expected 1 argument but found {}",
            args.len()
        );
    }
    if sim.domain.box_exist {
        bail!("Units command after simulation box is defined\nFor more information see https://docs.lammps.org/err0034");
    }
    let u = Units::new(&args[0])?;
    if sim.update.dt_default {
        sim.update.dt = u.dt;
    }
    sim.units = u;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{console::Console, Output};

    #[test]
    fn sets_dt() {
        let mut sim = Sim::new(Output::new(Console::silent()));
        command(&mut sim, &["si".to_string()]).unwrap();
        assert_eq!(sim.update.dt, 1e-8);
        assert_eq!(sim.units.boltz, 1.3806504e-23);
        assert!(command(&mut sim, &["foo".to_string()]).is_err());
    }
}
