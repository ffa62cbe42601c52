//! `fix ID group viscous gamma [scale type s]...` (LAMMPS `FixViscous`): a drag force
//! `f -= gamma[type] v`.

use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util;

/// Velocity-proportional damping.
pub struct FixViscous {
    groupbit: u32,
    /// Damping coefficient per atom type (index 1..=ntypes).
    gamma: Vec<f64>,
}

/// Factory for `fix ID group viscous gamma [scale type s]...`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.is_empty() {
        bail!("Illegal fix viscous command");
    }
    let gamma_one = util::numeric(&args[0])?;
    let ntypes = sim.atoms.ntypes;
    let mut gamma = vec![gamma_one; ntypes + 1];
    let mut i = 1;
    while i < args.len() {
        if args[i] == "scale" {
            if i + 3 > args.len() {
                bail!("Illegal fix viscous command");
            }
            let itype = util::inumeric(&args[i + 1])?;
            let scale = util::numeric(&args[i + 2])?;
            if itype <= 0 || itype as usize > ntypes {
                bail!("Illegal fix viscous command");
            }
            gamma[itype as usize] = gamma_one * scale;
            i += 3;
        } else {
            bail!("Illegal fix viscous command");
        }
    }
    Ok(Box::new(FixViscous {
        groupbit: info.groupbit,
        gamma,
    }))
}

impl Fix for FixViscous {
    fn mask(&self) -> u32 {
        mask::POST_FORCE
    }

    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        self.post_force(sim)
    }

    fn post_force(&mut self, sim: &mut Sim) -> Result<()> {
        let a = &mut sim.atoms;
        for i in 0..a.len() {
            if a.mask[i] & self.groupbit != 0 {
                let drag = self.gamma.get(a.typ[i] as usize).copied().unwrap_or(0.0);
                for d in 0..3 {
                    a.f[i][d] -= drag * a.v[i][d];
                }
            }
        }
        Ok(())
    }

    fn respa_support(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::super::common::testutil::*;
    use super::*;
    use crate::system::Vec3;

    #[test]
    fn drag_with_type_scale() {
        let mut sim = sim_with(&[(1, [1.0, 1.0, 1.0]), (2, [2.0, 2.0, 2.0])]);
        let info = FixInfo {
            id: "1".into(),
            style: "viscous".into(),
            group: 0,
            groupbit: 1,
        };
        let mut f = create(&mut sim, &info, &words("0.5 scale 2 3")).unwrap();
        sim.atoms.v[0] = Vec3::new(1.0, -2.0, 0.0);
        sim.atoms.v[1] = Vec3::new(1.0, 0.0, 0.0);
        f.setup(&mut sim).unwrap();
        assert_eq!(sim.atoms.f[0], Vec3::new(-0.5, 1.0, 0.0));
        assert_eq!(sim.atoms.f[1], Vec3::new(-1.5, 0.0, 0.0));
        for bad in ["", "x", "1 scale", "1 scale 3 2", "1 foo", "1 scale * 2"] {
            assert!(create(&mut sim, &info, &words(bad)).is_err(), "{bad}");
        }
    }
}
