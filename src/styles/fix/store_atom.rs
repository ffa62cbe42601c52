//! `fix ID group STORE/ATOM n1 n2 gflag rflag` (LAMMPS's `FixStoreAtom`): per-atom
//! storage for other commands, n1 values per atom (n2 must be 0). LAMMPS creates it
//! internally (e.g. `compute displace/atom` keeps the original positions in a fix
//! `ID_COMPUTE_STORE`); it has no hooks. The values follow the atoms through the
//! per-atom state protocol (`reorder`, `grow`, `pack_atom`/`unpack_atom` when rflag
//! is 1), and are readable as `f_ID` / `f_ID[i]`.

use super::common::PerAtom;
use super::{Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util;

/// Per-atom storage.
pub struct FixStoreAtom {
    /// Values per atom.
    n1: usize,
    /// Store in restart files.
    restart: bool,
    /// Values, one row of `n1` per local atom.
    pub vals: PerAtom<Vec<f64>>,
    /// A new atom gets its current position as its values (LAMMPS's `set_arrays` of
    /// `compute displace/atom`); otherwise zeros.
    pub new_from_x: bool,
}

/// Factory.
pub fn create(sim: &mut Sim, _info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.len() != 4 {
        bail!("Illegal fix STORE/ATOM command: number of args");
    }
    let n1 = util::inumeric(&args[0])?;
    let n2 = util::inumeric(&args[1])?;
    let gflag = util::inumeric(&args[2])?;
    let rflag = util::inumeric(&args[3])?;
    if n1 <= 0 || n2 < 0 || !(0..=1).contains(&gflag) || !(0..=1).contains(&rflag) {
        bail!("Illegal fix STORE/ATOM command: invalid args");
    }
    if n2 != 0 {
        bail!("Fix STORE/ATOM with n2 > 0 is not supported by rlmp");
    }
    if n1 > 64 {
        bail!("Fix STORE/ATOM with more than 64 values per atom is not supported by rlmp");
    }
    let n1 = n1 as usize;
    Ok(Box::new(FixStoreAtom {
        n1,
        restart: rflag == 1,
        vals: PerAtom::new(&sim.atoms, |_| vec![0.0; n1]),
        new_from_x: false,
    }))
}

/// The values a new atom gets: zeros, or its position.
fn fill(n1: usize, from_x: bool, sim: &Sim, i: usize) -> Vec<f64> {
    let mut v = vec![0.0; n1];
    if from_x {
        for (c, x) in v.iter_mut().zip(sim.atoms.x[i].iter()) {
            *c = *x;
        }
    }
    v
}

impl FixStoreAtom {
    /// A store with `n1` values per atom given as `vals` (rows of length `n1`).
    pub fn with_values(
        n1: usize,
        restart: bool,
        vals: PerAtom<Vec<f64>>,
        new_from_x: bool,
    ) -> Self {
        FixStoreAtom {
            n1,
            restart,
            vals,
            new_from_x,
        }
    }

    /// Bring the rows in step with the current atoms.
    pub fn sync(&mut self, sim: &Sim) {
        let (n1, from_x) = (self.n1, self.new_from_x);
        self.vals.sync(&sim.atoms, |i| fill(n1, from_x, sim, i));
    }
}

impl Fix for FixStoreAtom {
    fn mask(&self) -> u32 {
        0
    }
    fn peratom_cols(&self) -> usize {
        self.n1
    }
    fn peratom(&mut self, sim: &mut Sim, col: usize) -> Result<Vec<f64>> {
        if col >= self.n1 {
            bail!("Fix STORE/ATOM column is out of range");
        }
        self.sync(sim);
        Ok(self.vals.vals.iter().map(|r| r[col]).collect())
    }
    fn reorder(&mut self, order: &[usize]) {
        self.vals.reorder(order);
    }
    fn grow(&mut self, sim: &Sim) {
        self.sync(sim);
    }
    fn pack_atom(&self, i: usize, out: &mut Vec<f64>) {
        if self.restart {
            if let Some(r) = self.vals.vals.get(i) {
                out.extend_from_slice(r);
            }
        }
    }
    fn unpack_atom(&mut self, i: usize, data: &[f64]) {
        if let Some(r) = self.vals.vals.get_mut(i) {
            for (a, b) in r.iter_mut().zip(data) {
                *a = *b;
            }
        }
    }
    fn extensive(&self) -> bool {
        false
    }
}
