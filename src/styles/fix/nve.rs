//! `fix ID group nve`: velocity-Verlet integration of x and v (LAMMPS `FixNVE`).

use super::common::dtf;
use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// Constant-NVE integrator for the atoms of a group.
pub struct FixNve {
    groupbit: u32,
}

/// Factory: `fix ID group nve` takes no arguments.
pub fn create(_sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if !args.is_empty() {
        bail!("Unsupported additional arguments for fix nve");
    }
    Ok(Box::new(FixNve {
        groupbit: info.groupbit,
    }))
}

impl Fix for FixNve {
    fn mask(&self) -> u32 {
        mask::INITIAL_INTEGRATE | mask::FINAL_INTEGRATE
    }

    fn time_integrate(&self) -> bool {
        true
    }

    /// `v += dtf/m f`, then `x += dt v`.
    fn initial_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        let dtf = dtf(sim);
        let dtv = sim.update.dt;
        let a = &mut sim.atoms;
        for i in 0..a.len() {
            if a.mask[i] & self.groupbit != 0 {
                let dtfm = dtf / a.mass[a.typ[i] as usize];
                for d in 0..3 {
                    a.v[i][d] += dtfm * a.f[i][d];
                    a.x[i][d] += dtv * a.v[i][d];
                }
            }
        }
        Ok(())
    }

    /// `v += dtf/m f`.
    fn final_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        let dtf = dtf(sim);
        let a = &mut sim.atoms;
        for i in 0..a.len() {
            if a.mask[i] & self.groupbit != 0 {
                let dtfm = dtf / a.mass[a.typ[i] as usize];
                for d in 0..3 {
                    a.v[i][d] += dtfm * a.f[i][d];
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::common::testutil::*;
    use super::*;
    use crate::system::Vec3;

    #[test]
    fn verlet_step_uses_type_mass() {
        let mut sim = sim_with(&[(1, [1.0, 1.0, 1.0]), (2, [2.0, 2.0, 2.0])]);
        sim.update.dt = 0.1;
        let info = FixInfo {
            id: "1".into(),
            style: "nve".into(),
            group: 0,
            groupbit: 1,
        };
        let mut f = create(&mut sim, &info, &[]).unwrap();
        sim.atoms.f[0] = Vec3::new(1.0, 0.0, 0.0);
        sim.atoms.f[1] = Vec3::new(1.0, 0.0, 0.0);
        f.initial_integrate(&mut sim).unwrap();
        assert!((sim.atoms.v[0].x - 0.05).abs() < 1e-15);
        assert!((sim.atoms.v[1].x - 0.025).abs() < 1e-15);
        assert!((sim.atoms.x[0].x - 1.005).abs() < 1e-15);
        f.final_integrate(&mut sim).unwrap();
        assert!((sim.atoms.v[0].x - 0.1).abs() < 1e-15);
        assert!(create(&mut sim, &info, &words("extra")).is_err());
    }
}
