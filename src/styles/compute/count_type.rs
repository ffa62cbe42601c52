//! `compute ID group count/type atom|bond` (LAMMPS's `ComputeCountType`): a global
//! vector with the number of atoms of each atom type in the group, or of bonds of
//! each bond type with both atoms in the group (negative types counted as positive);
//! in `bond` mode the scalar counts broken bonds (type 0), whatever the group. Thermo
//! does not normalise them. Sized by the type counts at definition. The angle, dihedral and
//! improper modes are refused (rlmp has no such interactions).

use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// The `count/type` compute.
pub struct ComputeCountType {
    groupbit: u32,
    bond: bool,
    size: usize,
}

/// Factory.
pub fn create(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if args.len() != 1 {
        bail!("Incorrect number of args for compute count/type command");
    }
    let bond = match args[0].as_str() {
        "atom" => false,
        "bond" => true,
        "angle" | "dihedral" | "improper" => {
            bail!("Compute count/type {} is not supported by rlmp", args[0])
        }
        w => bail!("Invalid compute count/type keyword {w}"),
    };
    if bond && sim.atoms.nbondtypes == 0 {
        bail!("Compute count/type bond command with no bonds defined");
    }
    let size = if bond {
        sim.atoms.nbondtypes
    } else {
        sim.atoms.ntypes
    };
    Ok(Box::new(ComputeCountType {
        groupbit: info.groupbit,
        bond,
        size,
    }))
}

impl ComputeCountType {
    fn counts(&self, sim: &Sim) -> Result<Vec<u64>> {
        let a = &sim.atoms;
        let mut count = vec![0u64; self.size];
        if !self.bond {
            for i in 0..a.len() {
                if a.mask[i] & self.groupbit != 0 {
                    if let Some(c) = count.get_mut(a.typ[i] as usize - 1) {
                        *c += 1;
                    }
                }
            }
            return Ok(count);
        }
        let mut missing = false;
        for i in 0..a.len() {
            for &(t, partner) in a.bonds.get(i).map_or(&[][..], |b| &b[..]) {
                if t == 0 {
                    continue;
                }
                let Some(j) = a.index_of(partner) else {
                    missing = true;
                    continue;
                };
                if a.mask[i] & self.groupbit != 0 && a.mask[j] & self.groupbit != 0 {
                    if let Some(c) = count.get_mut(t.unsigned_abs() as usize - 1) {
                        *c += 1;
                    }
                }
            }
        }
        if missing {
            bail!("Missing bond atom in compute count/type");
        }
        if !sim.force.newton_bond {
            for c in count.iter_mut() {
                *c /= 2;
            }
        }
        Ok(count)
    }
}

impl Compute for ComputeCountType {
    fn has_scalar(&self) -> bool {
        self.bond
    }
    fn scalar(&mut self, sim: &mut Sim) -> Result<f64> {
        if !self.bond {
            bail!("Compute count/type does not compute a scalar");
        }
        let a = &sim.atoms;
        let mut n: u64 = a
            .bonds
            .iter()
            .map(|b| b.iter().filter(|(t, _)| *t == 0).count() as u64)
            .sum();
        if !sim.force.newton_bond {
            n /= 2;
        }
        Ok(n as f64)
    }
    fn size_vector(&self) -> usize {
        self.size
    }
    fn vector(&mut self, sim: &mut Sim, i: usize) -> Result<f64> {
        if i >= self.size {
            bail!("Compute count/type vector is accessed out-of-range");
        }
        Ok(self.counts(sim)?[i] as f64)
    }
    /// Intensive: LAMMPS 22 Jul 2025 does not normalise them under `thermo_modify norm
    /// yes` (checked: `c_ct[1]` prints 27 for 27 atoms in lj units).
    fn extensive(&self) -> bool {
        false
    }
}
