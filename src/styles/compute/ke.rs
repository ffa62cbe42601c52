//! `compute ID group ke`: total kinetic energy ½ Σ m v² · mvv2e (extensive).

use super::{Compute, ComputeInfo};
use crate::error::Result;
use crate::sim::Sim;

/// The `ke` compute.
pub struct ComputeKe {
    groupbit: u32,
}

/// Factory.
pub fn create(_sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    super::no_more(args, "ke")?;
    Ok(Box::new(ComputeKe {
        groupbit: info.groupbit,
    }))
}

impl Compute for ComputeKe {
    fn has_scalar(&self) -> bool {
        true
    }
    fn scalar(&mut self, sim: &mut Sim) -> Result<f64> {
        let a = &sim.atoms;
        let mut ke = 0.0;
        for i in 0..a.len() {
            if a.mask[i] & self.groupbit != 0 {
                let v = &a.v[i];
                ke += a.mass_of(i) * (v.x * v.x + v.y * v.y + v.z * v.z);
            }
        }
        Ok(0.5 * sim.units.mvv2e * ke)
    }
    fn extensive(&self) -> bool {
        true
    }
}
