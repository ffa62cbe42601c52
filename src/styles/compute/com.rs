//! `compute ID group com` (LAMMPS `ComputeCOM`): the centre of mass of the group
//! from unwrapped coordinates, a global 3-vector (intensive). The group mass is
//! taken at run init, as LAMMPS's `init()`; before the first run it is counted on
//! the spot.

use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// The `com` compute.
pub struct ComputeCom {
    groupbit: u32,
    /// Group mass at the last init (None before any).
    masstotal: Option<f64>,
}

/// Factory.
pub fn create(_sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if !args.is_empty() {
        bail!("Illegal compute com command");
    }
    Ok(Box::new(ComputeCom {
        groupbit: info.groupbit,
        masstotal: None,
    }))
}

fn group_mass(sim: &Sim, bit: u32) -> f64 {
    let a = &sim.atoms;
    (0..a.len())
        .filter(|&i| a.mask[i] & bit != 0)
        .map(|i| a.mass_of(i))
        .sum()
}

impl Compute for ComputeCom {
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        self.masstotal = Some(group_mass(sim, self.groupbit));
        Ok(())
    }
    fn size_vector(&self) -> usize {
        3
    }
    /// LAMMPS's `Group::xcm`: Σ m x_unwrapped / M (0 for an empty group).
    fn vector(&mut self, sim: &mut Sim, i: usize) -> Result<f64> {
        if i >= 3 {
            bail!("Compute com vector is accessed out-of-range");
        }
        let masstotal = match self.masstotal {
            Some(m) => m,
            None => group_mass(sim, self.groupbit),
        };
        let a = &sim.atoms;
        let mut c = 0.0;
        for k in 0..a.len() {
            if a.mask[k] & self.groupbit != 0 {
                let u = sim.domain.unmap(&a.x[k], &a.image[k]);
                c += u[i] * a.mass_of(k);
            }
        }
        Ok(if masstotal > 0.0 { c / masstotal } else { c })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::styles::fix::common::testutil::*;

    #[test]
    fn unwrapped_mass_weighted_centre() {
        // type 1 (mass 1) at x = 9.5 with image -1 (unwrapped -0.5), type 2 (mass 2) at 1
        let mut sim = sim_with(&[(1, [9.5, 1.0, 1.0]), (2, [1.0, 4.0, 1.0])]);
        sim.atoms.image[0] = [-1, 0, 0];
        sim.atoms.mask = vec![1, 1];
        let info = ComputeInfo {
            id: "c".into(),
            style: "com".into(),
            group: 0,
            groupbit: 1,
        };
        let mut c = create(&mut sim, &info, &[]).unwrap();
        assert!((c.vector(&mut sim, 0).unwrap() - 0.5).abs() < 1e-14);
        assert!((c.vector(&mut sim, 1).unwrap() - 3.0).abs() < 1e-14);
        c.init(&mut sim).unwrap();
        assert!((c.vector(&mut sim, 2).unwrap() - 1.0).abs() < 1e-14);
        assert!(c.vector(&mut sim, 3).is_err());
        assert!(create(&mut sim, &info, &["x".to_string()]).is_err());
    }
}
