//! `fix ID group enforce2d` (LAMMPS `FixEnforce2D`): zero vz and fz of the group's
//! atoms after the forces are computed. It removes no degrees of freedom (point
//! particles' z freedom is already excluded by the 2d temperature).

use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// Keeps a 2d simulation in the xy plane.
pub struct FixEnforce2d {
    groupbit: u32,
}

/// Factory: `fix ID group enforce2d` takes no arguments.
pub fn create(_sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if !args.is_empty() {
        bail!("Illegal fix enforce2d command");
    }
    Ok(Box::new(FixEnforce2d {
        groupbit: info.groupbit,
    }))
}

impl Fix for FixEnforce2d {
    fn mask(&self) -> u32 {
        mask::POST_FORCE
    }

    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        if sim.domain.dimension == 3 {
            bail!("Cannot use fix enforce2d with 3d simulation");
        }
        Ok(())
    }

    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        self.post_force(sim)
    }

    fn post_force(&mut self, sim: &mut Sim) -> Result<()> {
        let a = &mut sim.atoms;
        for i in 0..a.len() {
            if a.mask[i] & self.groupbit != 0 {
                a.v[i][2] = 0.0;
                a.f[i][2] = 0.0;
            }
        }
        // then the fixes with an enforce2d method (fix rigid: its body values), in
        // definition order wherever they stand (LAMMPS 2025 no longer requires
        // them before fix enforce2d)
        for s in sim.modify.fixes.iter_mut() {
            if let Some(f) = s.fix.as_mut() {
                if f.has_enforce2d() {
                    f.enforce2d();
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
    fn zeroes_z() {
        let mut sim = sim_with(&[(1, [1.0, 1.0, 0.0])]);
        let info = FixInfo {
            id: "1".into(),
            style: "enforce2d".into(),
            group: 0,
            groupbit: 1,
        };
        let mut f = create(&mut sim, &info, &[]).unwrap();
        assert!(f.init(&mut sim).is_err());
        sim.domain.dimension = 2;
        f.init(&mut sim).unwrap();
        sim.atoms.v[0] = Vec3::new(1.0, 2.0, 3.0);
        sim.atoms.f[0] = Vec3::new(1.0, 2.0, 3.0);
        f.setup(&mut sim).unwrap();
        assert_eq!(sim.atoms.v[0], Vec3::new(1.0, 2.0, 0.0));
        assert_eq!(sim.atoms.f[0], Vec3::new(1.0, 2.0, 0.0));
        assert!(create(&mut sim, &info, &words("1")).is_err());
    }
}
