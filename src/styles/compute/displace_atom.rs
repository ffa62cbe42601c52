//! `compute ID group displace/atom` (LAMMPS's `ComputeDisplaceAtom`): per-atom
//! displacement from the unwrapped position at the time the compute was defined, 4
//! columns dx dy dz |d| (0 outside the group). As in LAMMPS the original positions
//! live in a fix `ID_COMPUTE_STORE` of style STORE/ATOM (so they follow the atoms
//! through sorting, deletion and restarts like any fix's per-atom state), created
//! with the compute and deleted with it; an atom created later starts from its
//! position then. The `refresh` keyword (for `dump_modify refresh`) is left out.

use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::styles::fix::common::PerAtom;
use crate::styles::fix::store_atom::FixStoreAtom;
use crate::styles::fix::FixInfo;
use crate::styles::modify::{with_fix, FixSlot};

/// The `displace/atom` compute.
pub struct ComputeDisplaceAtom {
    groupbit: u32,
    id_fix: String,
}

/// Factory.
pub fn create(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if let Some(a) = args.first() {
        if a == "refresh" {
            bail!("Compute displace/atom refresh is not supported by rlmp");
        }
        bail!("Illegal compute displace/atom command");
    }
    let id_fix = format!("{}_COMPUTE_STORE", info.id);
    if sim.modify.find_fix(&id_fix).is_some() {
        bail!("Reuse of fix ID {id_fix}");
    }
    let (atoms, domain) = (&sim.atoms, &sim.domain);
    let groupbit = info.groupbit;
    let vals = PerAtom::new(atoms, |i| {
        if atoms.mask[i] & groupbit != 0 {
            let u = domain.unmap(&atoms.x[i], &atoms.image[i]);
            vec![u.x, u.y, u.z]
        } else {
            vec![0.0; 3]
        }
    });
    let store = FixStoreAtom::with_values(3, true, vals, true);
    sim.modify.fixes.push(FixSlot {
        info: FixInfo {
            id: id_fix.clone(),
            style: "STORE/ATOM".into(),
            group: info.group,
            groupbit,
        },
        energy: false,
        virial: false,
        fix: Some(Box::new(store)),
    });
    // after read_restart the stored original positions replace these (LAMMPS's
    // add_fix restart check: "Resetting peratom fix info from restart file")
    let k = sim.modify.fixes.len() - 1;
    crate::output::restart::restore_fix(sim, k)?;
    Ok(Box::new(ComputeDisplaceAtom { groupbit, id_fix }))
}

impl ComputeDisplaceAtom {
    fn columns(&self, sim: &mut Sim) -> Result<Vec<[f64; 4]>> {
        let Some(k) = sim.modify.find_fix(&self.id_fix) else {
            bail!(
                "Could not find compute displace/atom fix with ID {}",
                self.id_fix
            );
        };
        let mut orig = Vec::with_capacity(3);
        for c in 0..3 {
            orig.push(with_fix(sim, k, |f, s| f.peratom(s, c))?);
        }
        let a = &sim.atoms;
        let prd = sim.domain.prd();
        Ok((0..a.len())
            .map(|i| {
                if a.mask[i] & self.groupbit == 0 {
                    return [0.0; 4];
                }
                let im = a.image[i];
                let dx = a.x[i].x + im[0] as f64 * prd.x - orig[0][i];
                let dy = a.x[i].y + im[1] as f64 * prd.y - orig[1][i];
                let dz = a.x[i].z + im[2] as f64 * prd.z - orig[2][i];
                [dx, dy, dz, (dx * dx + dy * dy + dz * dz).sqrt()]
            })
            .collect())
    }
}

impl Compute for ComputeDisplaceAtom {
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        if sim.modify.find_fix(&self.id_fix).is_none() {
            bail!(
                "Could not find compute displace/atom fix with ID {}",
                self.id_fix
            );
        }
        Ok(())
    }
    fn peratom_cols(&self) -> usize {
        4
    }
    fn peratom(&mut self, sim: &mut Sim, col: usize) -> Result<Vec<f64>> {
        if col >= 4 {
            bail!("Compute displace/atom column is out of range");
        }
        Ok(self.columns(sim)?.iter().map(|r| r[col]).collect())
    }
}
