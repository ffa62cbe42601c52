//! `compute ID group ke/atom`: per-atom kinetic energy ½ m v² · mvv2e (0 outside the group).

use super::{Compute, ComputeInfo};
use crate::error::Result;
use crate::sim::Sim;

/// The `ke/atom` compute.
pub struct ComputeKeAtom {
    groupbit: u32,
}

/// Factory.
pub fn create(_sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    super::no_more(args, "ke/atom")?;
    Ok(Box::new(ComputeKeAtom {
        groupbit: info.groupbit,
    }))
}

impl Compute for ComputeKeAtom {
    fn peratom_cols(&self) -> usize {
        1
    }
    fn peratom(&mut self, sim: &mut Sim, _col: usize) -> Result<Vec<f64>> {
        let a = &sim.atoms;
        let mvv2e = sim.units.mvv2e;
        Ok((0..a.len())
            .map(|i| {
                if a.mask[i] & self.groupbit != 0 {
                    let v = &a.v[i];
                    0.5 * mvv2e * a.mass_of(i) * (v.x * v.x + v.y * v.y + v.z * v.z)
                } else {
                    0.0
                }
            })
            .collect())
    }
}
