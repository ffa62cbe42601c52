//! `compute ID group property/atom attr1 attr2 ...`: per-atom attributes (a vector for one
//! attribute, an array for several); atoms outside the group get 0.

use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::output::peratom::Attr;
use crate::sim::Sim;

/// The `property/atom` compute.
pub struct ComputePropertyAtom {
    groupbit: u32,
    attrs: Vec<Attr>,
}

/// Factory.
pub fn create(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if args.is_empty() {
        bail!("Illegal compute property/atom command: missing argument(s)");
    }
    let mut attrs = Vec::new();
    for a in args {
        // LAMMPS gives one message (trailing space included) for an unknown keyword and
        // for one the atom style lacks (e.g. rho without atom_style sph).
        match Attr::parse(a) {
            Some(attr) if attr.check(sim).is_ok() => attrs.push(attr),
            _ => bail!(
                "Invalid keyword {a} for atom style {} in compute property/atom command ",
                sim.atoms.style.name
            ),
        }
    }
    Ok(Box::new(ComputePropertyAtom {
        groupbit: info.groupbit,
        attrs,
    }))
}

impl Compute for ComputePropertyAtom {
    fn peratom_cols(&self) -> usize {
        self.attrs.len()
    }
    fn peratom(&mut self, sim: &mut Sim, col: usize) -> Result<Vec<f64>> {
        let Some(attr) = self.attrs.get(col) else {
            bail!("Compute property/atom column is out of range");
        };
        Ok((0..sim.atoms.len())
            .map(|i| {
                if sim.atoms.mask[i] & self.groupbit != 0 {
                    attr.value(sim, i)
                } else {
                    0.0
                }
            })
            .collect())
    }
}
