//! `compute ID group nbond/atom [bond/type N]` (LAMMPS's `ComputeNBondAtom`, BPM
//! package): per-atom number of bonds (of type N), counted on both atoms of each
//! bond of positive type whose partner exists; 0 outside the group.

use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util;

/// The `nbond/atom` compute.
pub struct ComputeNBondAtom {
    groupbit: u32,
    btype: Option<i32>,
}

/// Factory.
pub fn create(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if !sim.atoms.style.molecular {
        bail!("Compute nbond/atom used in system without bonds");
    }
    let mut btype = None;
    let mut i = 0;
    while i < args.len() {
        if args[i] == "bond/type" {
            let Some(v) = args.get(i + 1) else {
                bail!("Illegal compute nbond/atom bond/type command: missing argument(s)");
            };
            btype = Some(util::inumeric32(v)? as i32);
            i += 2;
        } else {
            bail!("Unknown compute nbond/type command {}", args[i]);
        }
    }
    Ok(Box::new(ComputeNBondAtom {
        groupbit: info.groupbit,
        btype,
    }))
}

impl Compute for ComputeNBondAtom {
    fn peratom_cols(&self) -> usize {
        1
    }
    fn peratom(&mut self, sim: &mut Sim, _col: usize) -> Result<Vec<f64>> {
        let a = &sim.atoms;
        let mut nb = vec![0.0; a.len()];
        let newton = sim.force.newton_bond;
        for i in 0..a.len() {
            for &(t, partner) in a.bonds.get(i).map_or(&[][..], |b| &b[..]) {
                if t <= 0 || self.btype.is_some_and(|b| b != t) {
                    continue;
                }
                let Some(k) = a.index_of(partner) else {
                    continue;
                };
                nb[i] += 1.0;
                if newton {
                    nb[k] += 1.0;
                }
            }
        }
        for i in 0..a.len() {
            if a.mask[i] & self.groupbit == 0 {
                nb[i] = 0.0;
            }
        }
        Ok(nb)
    }
}
