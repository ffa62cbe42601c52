//! `units style`: sets the physical constants and resets the timestep and neighbour
//! skin to the style's defaults (warning when a `timestep` is overridden). Must come
//! before the box exists.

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
    // LAMMPS's Update::set_units resets the timestep and the skin every time.
    let dt_old = sim.update.dt;
    sim.update.dt = u.dt;
    sim.neighbor.skin = None;
    if !sim.update.dt_default {
        let f = crate::output::write_data::fmt_shortest;
        sim.warning(&format!(
            "Changing timestep from {} to {} due to changing units to {}",
            f(dt_old),
            f(u.dt),
            u.style
        ));
    }
    sim.update.dt_default = true;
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
