//! `compute ID group sph/t/atom` (LAMMPS `ComputeSPHTAtom`): per-atom SPH temperature
//! `esph / cv`, 0 outside the group. Also reachable by its pre-2020 names `meso/t/atom`
//! and `meso_t/atom` (a NOTE is printed).
//!
//! As in LAMMPS, an atom of the group with `cv <= 0` keeps whatever its slot of the
//! result held before (0 on first use).

use super::sph_rho_atom::warn_duplicates;
use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::styles::fix::sph::alias_note;

/// Style names that all mean `sph/t/atom`.
pub const NAMES: &[&str] = &["sph/t/atom", "meso/t/atom", "meso_t/atom"];

/// The `sph/t/atom` compute.
pub struct ComputeSphTAtom {
    groupbit: u32,
    /// The result, kept between calls (LAMMPS's `tvector`).
    tvector: Vec<f64>,
}

/// Factory: no arguments; the atom style must have `esph` and `cv`.
pub fn create(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if !args.is_empty() {
        bail!("Number of arguments for compute sph/t/atom command != 3");
    }
    if !sim.atoms.style.sph {
        bail!("Compute sph/t/atom requires atom attributes energy and specific heat, e.g. in atom_style sph");
    }
    if info.style != NAMES[0] {
        sim.message(&alias_note("compute style", &info.style, NAMES[0]));
    }
    Ok(Box::new(ComputeSphTAtom {
        groupbit: info.groupbit,
        tvector: Vec::new(),
    }))
}

impl Compute for ComputeSphTAtom {
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        warn_duplicates(sim, NAMES, NAMES[0]);
        Ok(())
    }
    fn peratom_cols(&self) -> usize {
        1
    }
    fn peratom(&mut self, sim: &mut Sim, _col: usize) -> Result<Vec<f64>> {
        let a = &sim.atoms;
        self.tvector.resize(a.len(), 0.0);
        for i in 0..a.len() {
            if a.mask[i] & self.groupbit != 0 {
                let cv = a.cv.get(i).copied().unwrap_or(0.0);
                if cv > 0.0 {
                    self.tvector[i] = a.esph.get(i).copied().unwrap_or(0.0) / cv;
                }
            } else {
                self.tvector[i] = 0.0;
            }
        }
        Ok(self.tvector.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::super::sph_rho_atom::tests::{info, sph_sim};
    use super::*;

    #[test]
    fn temperature_in_group() {
        let mut sim = sph_sim();
        let mut c = create(&mut sim, &info("sph/t/atom"), &[]).unwrap();
        // atom 3 has cv = 0: left at its previous value (0 the first time)
        assert_eq!(c.peratom(&mut sim, 0).unwrap(), vec![0.0, 0.0, 0.0]);
        sim.atoms.esph[0] = 3.0;
        sim.atoms.cv[2] = 4.0;
        assert_eq!(c.peratom(&mut sim, 0).unwrap(), vec![1.5, 0.0, 1.0]);
        sim.atoms.cv[2] = -1.0;
        assert_eq!(c.peratom(&mut sim, 0).unwrap(), vec![1.5, 0.0, 1.0]);
        assert!(create(&mut sim, &info("meso/t/atom"), &[]).is_ok());
        assert!(create(&mut sim, &info("sph/t/atom"), &["a".into()]).is_err());
    }
}
