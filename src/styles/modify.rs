//! The defined fixes and computes (LAMMPS's `Modify`), and the calls of fix hooks in
//! definition order.

use super::compute::{Compute, ComputeInfo};
use super::fix::{Fix, FixInfo};
use crate::error::Result;
use crate::sim::Sim;
use crate::{bail, err};

/// A defined fix. `fix` is `None` only while the fix's own hook is running.
pub struct FixSlot {
    pub info: FixInfo,
    /// `fix_modify energy yes`.
    pub energy: bool,
    pub fix: Option<Box<dyn Fix>>,
}

/// A defined compute.
pub struct ComputeSlot {
    pub info: ComputeInfo,
    pub compute: Option<Box<dyn Compute>>,
}

/// Fixes and computes in definition order.
#[derive(Default)]
pub struct Modify {
    pub fixes: Vec<FixSlot>,
    pub computes: Vec<ComputeSlot>,
}

impl Modify {
    pub fn find_fix(&self, id: &str) -> Option<usize> {
        self.fixes.iter().position(|s| s.info.id == id)
    }
    pub fn find_compute(&self, id: &str) -> Option<usize> {
        self.computes.iter().position(|s| s.info.id == id)
    }
    /// Tell every fix that atoms were reordered/deleted (see `Fix::reorder`).
    pub fn reorder(&mut self, order: &[usize]) {
        for s in self.fixes.iter_mut() {
            if let Some(f) = s.fix.as_mut() {
                f.reorder(order);
            }
        }
    }
}

/// Run `hook` on fix slot `k` with the fix taken out of its slot, so the hook can use the
/// whole `Sim` (including other fixes).
pub fn with_fix<R>(
    sim: &mut Sim,
    k: usize,
    hook: impl FnOnce(&mut dyn Fix, &mut Sim) -> Result<R>,
) -> Result<R> {
    let mut f = sim.modify.fixes[k].fix.take().ok_or_else(|| {
        err!(
            "Fix {} is referenced recursively",
            sim.modify.fixes[k].info.id
        )
    })?;
    let r = hook(f.as_mut(), sim);
    sim.modify.fixes[k].fix = Some(f);
    r
}

/// Run `hook` on compute slot `k` with the compute taken out of its slot.
pub fn with_compute<R>(
    sim: &mut Sim,
    k: usize,
    hook: impl FnOnce(&mut dyn Compute, &mut Sim) -> Result<R>,
) -> Result<R> {
    let mut c = sim.modify.computes[k].compute.take().ok_or_else(|| {
        err!(
            "Compute {} is referenced recursively",
            sim.modify.computes[k].info.id
        )
    })?;
    let r = hook(c.as_mut(), sim);
    sim.modify.computes[k].compute = Some(c);
    r
}

/// Call `hook` on every fix whose mask has `bit`, in definition order.
pub fn call_fixes(
    sim: &mut Sim,
    bit: u32,
    hook: impl Fn(&mut dyn Fix, &mut Sim) -> Result<()>,
) -> Result<()> {
    for k in 0..sim.modify.fixes.len() {
        let has = match sim.modify.fixes[k].fix.as_ref() {
            Some(f) => bit == 0 || f.mask() & bit != 0,
            None => false,
        };
        if has {
            with_fix(sim, k, |f, s| hook(f, s))?;
        }
    }
    Ok(())
}

/// Look up a fix by ID or fail with LAMMPS's message.
pub fn fix_index(sim: &Sim, id: &str) -> Result<usize> {
    match sim.modify.find_fix(id) {
        Some(k) => Ok(k),
        None => bail!("Could not find fix ID {id}"),
    }
}

/// Look up a compute by ID or fail with LAMMPS's message.
pub fn compute_index(sim: &Sim, id: &str) -> Result<usize> {
    match sim.modify.find_compute(id) {
        Some(k) => Ok(k),
        None => bail!("Could not find compute ID {id}"),
    }
}
