//! `compute ID all pe [pair] [bond] [fix] ...`: potential energy (extensive).

use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// The `pe` compute.
pub struct ComputePe {
    pair: bool,
    bond: bool,
    fix: bool,
}

/// Factory.
pub fn create(_sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if info.group != 0 {
        bail!("Compute pe must use group all");
    }
    let mut c = ComputePe {
        pair: args.is_empty(),
        bond: args.is_empty(),
        fix: args.is_empty(),
    };
    for a in args {
        match a.as_str() {
            "pair" => c.pair = true,
            "bond" => c.bond = true,
            "fix" => c.fix = true,
            "angle" | "dihedral" | "improper" | "kspace" => {}
            _ => bail!("Illegal compute pe command: unknown keyword {a}"),
        }
    }
    Ok(Box::new(c))
}

/// Sum of `fix_modify energy yes` fix energies (LAMMPS's `Modify::energy_global`).
pub fn fix_energy(sim: &mut Sim) -> Result<f64> {
    let mut e = 0.0;
    for k in 0..sim.modify.fixes.len() {
        if sim.modify.fixes[k].energy && sim.modify.fixes[k].fix.is_some() {
            e += crate::styles::modify::with_fix(sim, k, |f, s| f.energy(s))?;
        }
    }
    Ok(e)
}

impl Compute for ComputePe {
    fn has_scalar(&self) -> bool {
        true
    }
    fn scalar(&mut self, sim: &mut Sim) -> Result<f64> {
        let mut one = 0.0;
        if self.pair {
            one += sim.force.eng_vdwl + sim.force.eng_coul;
        }
        if self.bond {
            one += sim.force.eng_bond;
        }
        if self.fix {
            one += fix_energy(sim)?;
        }
        Ok(one)
    }
    fn extensive(&self) -> bool {
        true
    }
}
