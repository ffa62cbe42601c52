//! `compute ID group sph/rho/atom` (LAMMPS `ComputeSPHRhoAtom`): per-atom SPH density
//! `rho`, 0 outside the group. Also reachable by its pre-2020 names `meso/rho/atom` and
//! `meso_rho/atom` (a NOTE is printed).

use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::styles::fix::sph::alias_note;

/// Style names that all mean `sph/rho/atom`.
pub const NAMES: &[&str] = &["sph/rho/atom", "meso/rho/atom", "meso_rho/atom"];

/// The `sph/rho/atom` compute.
pub struct ComputeSphRhoAtom {
    groupbit: u32,
}

/// Factory: no arguments; the atom style must have `rho`.
pub fn create(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if !args.is_empty() {
        bail!("Illegal compute sph/rho/atom command");
    }
    if !sim.atoms.style.sph {
        bail!("Compute sph/rho/atom requires atom attribute density, e.g. in atom_style sph");
    }
    if info.style != NAMES[0] {
        sim.message(&alias_note("compute style", &info.style, NAMES[0]));
    }
    Ok(Box::new(ComputeSphRhoAtom {
        groupbit: info.groupbit,
    }))
}

/// LAMMPS's init warning `More than one compute <style>` when several computes of the
/// style (under any of its `names`) exist; `style` is the name as given.
pub fn warn_duplicates(sim: &mut Sim, names: &[&str], style: &str) {
    let n = sim
        .modify
        .computes
        .iter()
        .filter(|c| names.contains(&c.info.style.as_str()))
        .count();
    if n > 1 {
        sim.warning(&format!("More than one compute {style}"));
    }
}

/// `field[i]` inside the group, 0 outside.
pub fn masked(sim: &Sim, field: &[f64], groupbit: u32) -> Vec<f64> {
    let a = &sim.atoms;
    (0..a.len())
        .map(|i| {
            if a.mask[i] & groupbit != 0 {
                field.get(i).copied().unwrap_or(0.0)
            } else {
                0.0
            }
        })
        .collect()
}

impl Compute for ComputeSphRhoAtom {
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        warn_duplicates(sim, NAMES, NAMES[0]);
        Ok(())
    }
    fn peratom_cols(&self) -> usize {
        1
    }
    fn peratom(&mut self, sim: &mut Sim, _col: usize) -> Result<Vec<f64>> {
        Ok(masked(sim, &sim.atoms.rho, self.groupbit))
    }
    fn pure(&self, _sim: &Sim) -> bool {
        true
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::output::console::Console;
    use crate::output::Output;
    use crate::system::atoms::NewAtom;
    use crate::system::AtomStyle;

    /// Three sph atoms; atom 2 is outside group bit 2.
    pub(crate) fn sph_sim() -> Sim {
        let mut sim = Sim::new(Output::new(Console::silent()));
        sim.domain.box_exist = true;
        sim.atoms.style = AtomStyle::from_args(&["sph".to_string()]).unwrap();
        sim.atoms.set_ntypes(1);
        for k in 0..3 {
            sim.atoms.push(NewAtom {
                tag: k + 1,
                typ: 1,
                rho: 1000.0 + k as f64,
                esph: 2.0 * k as f64,
                cv: [2.0, 1.0, 0.0][k as usize],
                ..Default::default()
            });
        }
        sim.atoms.mask = vec![3, 1, 3];
        sim
    }

    pub(crate) fn info(style: &str) -> ComputeInfo {
        ComputeInfo {
            id: "c".into(),
            style: style.into(),
            group: 1,
            groupbit: 2,
        }
    }

    #[test]
    fn rho_in_group() {
        let mut sim = sph_sim();
        let mut c = create(&mut sim, &info("sph/rho/atom"), &[]).unwrap();
        assert_eq!(c.peratom_cols(), 1);
        assert_eq!(c.peratom(&mut sim, 0).unwrap(), vec![1000.0, 0.0, 1002.0]);
        assert!(create(&mut sim, &info("meso/rho/atom"), &[]).is_ok());
        assert!(create(&mut sim, &info("sph/rho/atom"), &["x".into()]).is_err());
        sim.atoms.style = AtomStyle::default();
        let e = create(&mut sim, &info("sph/rho/atom"), &[]).err().unwrap();
        assert!(e.to_string().contains("requires atom attribute density"));
    }
}
