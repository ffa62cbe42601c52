//! `fix ID group sph/stationary` (LAMMPS `FixSPHStationary`): half-kicks of `rho` and
//! `esph` only; x, v and vest are left alone. Boundary particles use it.
//!
//! Also reachable as `fix ID group meso/stationary` (its pre-2020 name).

use super::sph::alias_note;
use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// The `sph/stationary` fix for the atoms of one group.
pub struct FixSphStationary {
    groupbit: u32,
    /// `0.5 * dt * ftm2v`, set at init and on timestep changes.
    dtf: f64,
}

fn check(sim: &Sim, args: &[String]) -> Result<()> {
    if !sim.atoms.style.sph {
        bail!("Fix sph/stationary requires atom attributes energy and density, e.g. in atom_style sph");
    }
    if !args.is_empty() {
        bail!("Illegal number of arguments for fix sph/stationary command");
    }
    Ok(())
}

/// Factory: `fix ID group sph/stationary` takes no arguments.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    check(sim, args)?;
    Ok(Box::new(FixSphStationary {
        groupbit: info.groupbit,
        dtf: super::common::dtf(sim),
    }))
}

/// Factory for the pre-2020 name `fix ID group meso/stationary`: a NOTE, then
/// `fix sph/stationary`.
pub fn create_meso(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    check(sim, args)?;
    sim.message(&alias_note("fix style", &info.style, "sph/stationary"));
    create(sim, info, args)
}

impl FixSphStationary {
    /// `esph += dtf desph`, `rho += dtf drho` for the atoms of the group.
    fn kick(&self, sim: &mut Sim) {
        let dtf = self.dtf;
        let a = &mut sim.atoms;
        let n = a.len().min(a.rho.len());
        for i in 0..n {
            if a.mask[i] & self.groupbit != 0 {
                a.esph[i] += dtf * a.desph[i];
                a.rho[i] += dtf * a.drho[i];
            }
        }
    }
}

impl Fix for FixSphStationary {
    fn stability(&self, _sim: &Sim, _info: &FixInfo, out: &mut crate::engine::stability::Info) {
        out.integrated |= self.groupbit;
    }
    fn mask(&self) -> u32 {
        mask::INITIAL_INTEGRATE | mask::FINAL_INTEGRATE
    }

    /// LAMMPS sets `time_integrate = 0`: not counted as an integrator.
    fn time_integrate(&self) -> bool {
        false
    }

    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        self.dtf = super::common::dtf(sim);
        Ok(())
    }

    fn reset_dt(&mut self, sim: &mut Sim) -> Result<()> {
        self.dtf = super::common::dtf(sim);
        Ok(())
    }

    fn initial_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        self.kick(sim);
        Ok(())
    }

    fn final_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        self.kick(sim);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::common::testutil::*;
    use super::super::sph::tests::sph_sim;
    use super::*;
    use crate::system::Vec3;

    fn info(groupbit: u32) -> FixInfo {
        FixInfo {
            id: "w".into(),
            style: "sph/stationary".into(),
            group: 0,
            groupbit,
        }
    }

    #[test]
    fn kicks_rho_and_e_only() {
        let mut sim = sph_sim();
        let mut f = create(&mut sim, &info(1), &[]).unwrap();
        f.init(&mut sim).unwrap();
        let (x0, v0) = (sim.atoms.x.clone(), sim.atoms.v.clone());
        f.initial_integrate(&mut sim).unwrap();
        f.final_integrate(&mut sim).unwrap();
        assert_eq!(sim.atoms.x, x0);
        assert_eq!(sim.atoms.v, v0);
        assert_eq!(sim.atoms.vest[0], Vec3::zeros());
        assert!((sim.atoms.rho[1] - 1001.0).abs() < 1e-12);
        assert!((sim.atoms.esph[0] - 1.9).abs() < 1e-15);
        assert!(!f.time_integrate());
        assert!(create(&mut sim, &info(1), &words("1")).is_err());
        let mut plain = sim_with(&[(1, [0.0; 3])]);
        assert!(create(&mut plain, &info(1), &[]).is_err());
    }
}
