//! `compute ID group sph/e/atom` (LAMMPS `ComputeSPHEAtom`): per-atom SPH internal
//! energy `esph`, 0 outside the group. Also reachable by its pre-2020 names
//! `meso/e/atom` and `meso_e/atom` (a NOTE is printed).

use super::sph_rho_atom::{masked, warn_duplicates};
use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::styles::fix::sph::alias_note;

/// Style names that all mean `sph/e/atom`.
pub const NAMES: &[&str] = &["sph/e/atom", "meso/e/atom", "meso_e/atom"];

/// The `sph/e/atom` compute.
pub struct ComputeSphEAtom {
    groupbit: u32,
}

/// Factory: no arguments; the atom style must have `esph`.
pub fn create(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if !args.is_empty() {
        bail!("Number of arguments for compute sph/e/atom command != 3");
    }
    if !sim.atoms.style.sph {
        bail!("Compute sph/e/atom requires atom attribute energy, e.g. in atom_style sph");
    }
    if info.style != NAMES[0] {
        sim.message(&alias_note("compute style", &info.style, NAMES[0]));
    }
    Ok(Box::new(ComputeSphEAtom {
        groupbit: info.groupbit,
    }))
}

impl Compute for ComputeSphEAtom {
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        warn_duplicates(sim, NAMES, NAMES[0]);
        Ok(())
    }
    fn peratom_cols(&self) -> usize {
        1
    }
    fn peratom(&mut self, sim: &mut Sim, _col: usize) -> Result<Vec<f64>> {
        Ok(masked(sim, &sim.atoms.esph, self.groupbit))
    }
}

#[cfg(test)]
mod tests {
    use super::super::sph_rho_atom::tests::{info, sph_sim};
    use super::*;

    #[test]
    fn esph_in_group() {
        let mut sim = sph_sim();
        let mut c = create(&mut sim, &info("sph/e/atom"), &[]).unwrap();
        assert_eq!(c.peratom(&mut sim, 0).unwrap(), vec![0.0, 0.0, 4.0]);
        assert!(create(&mut sim, &info("meso_e/atom"), &[]).is_ok());
        assert!(create(&mut sim, &info("sph/e/atom"), &["1".into()]).is_err());
    }
}
