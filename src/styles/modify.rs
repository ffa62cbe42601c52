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
    /// `fix_modify virial yes` (LAMMPS's `thermo_virial`).
    pub virial: bool,
    pub fix: Option<Box<dyn Fix>>,
}

/// A defined compute.
pub struct ComputeSlot {
    pub info: ComputeInfo,
    pub compute: Option<Box<dyn Compute>>,
    /// Invoked since the last [`Modify::clearstep`] (LAMMPS's `invoked_flag`).
    pub invoked: bool,
    /// Steps on which the compute will be invoked, ascending (LAMMPS's `tlist`; kept
    /// only for computes that need per-atom virials, [`Compute::peratom_virial`]).
    pub tlist: Vec<i64>,
}

/// Fixes and computes in definition order.
#[derive(Default)]
pub struct Modify {
    pub fixes: Vec<FixSlot>,
    pub computes: Vec<ComputeSlot>,
    /// Fix state read by `read_restart`, until the first init (see
    /// [`crate::output::restart::RestartFix`]).
    pub restart_fixes: Vec<crate::output::restart::RestartFix>,
}

impl Modify {
    pub fn find_fix(&self, id: &str) -> Option<usize> {
        self.fixes.iter().position(|s| s.info.id == id)
    }
    pub fn find_compute(&self, id: &str) -> Option<usize> {
        self.computes.iter().position(|s| s.info.id == id)
    }
    /// LAMMPS's `clearstep_compute`: forget which computes were invoked.
    pub fn clearstep(&mut self) {
        for c in self.computes.iter_mut() {
            c.invoked = false;
        }
    }

    /// LAMMPS's `addstep_compute(step)`: computes that need per-atom virials and were
    /// invoked since the last [`Modify::clearstep`] will be invoked again at `step`;
    /// with `all`, every such compute (`addstep_compute_all`). Whatever invokes
    /// computes on its own schedule (thermo, dumps, fix addforce's variables; a fix
    /// ave/* or fix print would too) wraps the invocation in `clearstep` and calls this
    /// with its next step, as in LAMMPS; otherwise a `compute stress/atom` it reads
    /// finds no per-atom virial on that step and stops with an error.
    pub fn addstep(&mut self, step: i64, all: bool) {
        for c in self.computes.iter_mut() {
            let needs = c.compute.as_ref().is_some_and(|x| x.peratom_virial());
            if needs && (all || c.invoked) {
                if let Err(p) = c.tlist.binary_search(&step) {
                    c.tlist.insert(p, step);
                }
            }
        }
    }

    /// LAMMPS's `Integrate::ev_set` for `vflag_atom`: true when a compute that needs
    /// per-atom virials is due at `step` (its `matchstep`; earlier steps are dropped).
    pub fn vflag_atom(&mut self, step: i64) -> bool {
        let mut any = false;
        for c in self.computes.iter_mut() {
            let k = c.tlist.partition_point(|&t| t < step);
            c.tlist.drain(..k);
            if c.tlist.first() == Some(&step) {
                any = true;
            }
        }
        any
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
    sim.modify.computes[k].invoked = true;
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

/// A compute or a fix seen as a source of values (`c_ID` / `f_ID` references in
/// formulas, thermo and dumps): one interface for both, so that callers handle their
/// scalar/vector/per-atom shapes once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Provider {
    Compute(usize),
    Fix(usize),
}

/// The shape of a [`Provider`]'s outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shape {
    pub scalar: bool,
    /// Length of the global vector (0: none).
    pub nvec: usize,
    /// Per-atom columns (0: none, 1: a per-atom vector).
    pub ncols: usize,
    /// Rows and columns of the global array ((0, 0): none).
    pub array: (usize, usize),
    pub extensive: bool,
}

impl Provider {
    /// `"compute"` or `"fix"`, for messages.
    pub fn kind(self) -> &'static str {
        match self {
            Provider::Compute(_) => "compute",
            Provider::Fix(_) => "fix",
        }
    }

    /// The outputs it has; an error while the provider is itself running.
    pub fn shape(self, sim: &Sim) -> Result<Shape> {
        match self {
            Provider::Compute(k) => {
                let s = &sim.modify.computes[k];
                let c = s
                    .compute
                    .as_ref()
                    .ok_or_else(|| err!("Compute {} is referenced recursively", s.info.id))?;
                Ok(Shape {
                    scalar: c.has_scalar(),
                    nvec: c.size_vector(),
                    ncols: c.peratom_cols(),
                    array: c.size_array(),
                    extensive: c.extensive(),
                })
            }
            Provider::Fix(k) => {
                let s = &sim.modify.fixes[k];
                let f = s
                    .fix
                    .as_ref()
                    .ok_or_else(|| err!("Fix {} is referenced recursively", s.info.id))?;
                Ok(Shape {
                    scalar: f.has_scalar(),
                    nvec: f.size_vector(),
                    ncols: f.peratom_cols(),
                    array: f.size_array(),
                    extensive: f.extensive(),
                })
            }
        }
    }

    /// The global scalar.
    pub fn scalar(self, sim: &mut Sim) -> Result<f64> {
        match self {
            Provider::Compute(k) => with_compute(sim, k, |c, s| c.scalar(s)),
            Provider::Fix(k) => with_fix(sim, k, |f, s| f.compute_scalar(s)),
        }
    }

    /// Element `i` (0-based) of the global vector.
    pub fn vector(self, sim: &mut Sim, i: usize) -> Result<f64> {
        match self {
            Provider::Compute(k) => with_compute(sim, k, |c, s| c.vector(s, i)),
            Provider::Fix(k) => with_fix(sim, k, |f, s| f.compute_vector(s, i)),
        }
    }

    /// Element (`i`, `j`) (0-based) of the global array.
    pub fn array(self, sim: &mut Sim, i: usize, j: usize) -> Result<f64> {
        match self {
            Provider::Compute(k) => with_compute(sim, k, |c, s| c.array(s, i, j)),
            Provider::Fix(k) => with_fix(sim, k, |f, s| f.compute_array(s, i, j)),
        }
    }

    /// Per-atom column `col` (0-based) for every local atom.
    pub fn peratom(self, sim: &mut Sim, col: usize) -> Result<Vec<f64>> {
        match self {
            Provider::Compute(k) => with_compute(sim, k, |c, s| c.peratom(s, col)),
            Provider::Fix(k) => with_fix(sim, k, |f, s| f.peratom(s, col)),
        }
    }
}
