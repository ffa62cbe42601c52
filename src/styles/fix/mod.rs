//! Fix styles. One style, one file, registered by name in [`REGISTRY`].
//! OWNER: fixes helper (the trait is shared: extend it, don't break it).

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

pub mod adapt;
pub mod addforce;
pub mod ave_chunk;
pub mod ave_time;
pub mod common;
pub mod dt_reset;
pub mod enforce2d;
pub mod gravity;
pub mod move_;
pub mod nve;
pub mod print;
pub mod setforce;
pub mod sph;
pub mod sph_stationary;
pub mod spring_self;
pub mod viscous;

/// Hook bits (LAMMPS's FixConst masks).
pub mod mask {
    pub const INITIAL_INTEGRATE: u32 = 1 << 0;
    pub const POST_INTEGRATE: u32 = 1 << 1;
    pub const PRE_EXCHANGE: u32 = 1 << 2;
    pub const PRE_NEIGHBOR: u32 = 1 << 3;
    pub const POST_NEIGHBOR: u32 = 1 << 4;
    pub const PRE_FORCE: u32 = 1 << 5;
    pub const PRE_REVERSE: u32 = 1 << 6;
    pub const POST_FORCE: u32 = 1 << 7;
    pub const FINAL_INTEGRATE: u32 = 1 << 8;
    pub const END_OF_STEP: u32 = 1 << 9;
    pub const POST_RUN: u32 = 1 << 10;
}

/// What a fix is told about itself when it is created.
#[derive(Debug, Clone)]
pub struct FixInfo {
    pub id: String,
    pub style: String,
    pub group: usize,
    pub groupbit: u32,
}

/// A fix. Hooks run in fix-definition order; each gets the whole simulation (the fix
/// itself is taken out of its slot while it runs).
#[allow(unused_variables)]
pub trait Fix: Send {
    /// Which hooks this fix uses (bits of [`mask`]).
    fn mask(&self) -> u32;
    /// Called at every run's init (before setup).
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn setup_pre_neighbor(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn setup_pre_force(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    /// Called at the end of run setup (most force fixes call their post_force here).
    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn initial_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn post_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn pre_exchange(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn pre_neighbor(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn pre_force(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn post_force(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn final_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn end_of_step(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn post_run(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    /// Global scalar (`f_ID`), if the fix has one.
    fn has_scalar(&self) -> bool {
        false
    }
    fn compute_scalar(&mut self, sim: &mut Sim) -> Result<f64> {
        bail!("Fix does not compute a scalar")
    }
    /// Length of the global vector (`f_ID[i]`, i = 1..=n); 0 if none.
    fn size_vector(&self) -> usize {
        0
    }
    /// Element `i` (0-based) of the global vector.
    fn compute_vector(&mut self, sim: &mut Sim, i: usize) -> Result<f64> {
        bail!("Fix does not compute a vector")
    }
    /// Rows and columns of the global array (`f_ID[i][j]`); (0, 0) if none.
    fn size_array(&self) -> (usize, usize) {
        (0, 0)
    }
    /// True when the array's row count varies (LAMMPS `size_array_rows_variable`):
    /// rows beyond the current count read as 0 instead of being an error.
    fn array_rows_variable(&self) -> bool {
        false
    }
    /// Element (`i`, `j`) (0-based) of the global array.
    fn compute_array(&mut self, sim: &mut Sim, i: usize, j: usize) -> Result<f64> {
        bail!("Fix does not compute an array")
    }
    /// Whether the global scalar/vector is extensive (divided by N under thermo norm).
    fn extensive(&self) -> bool {
        true
    }
    /// Whether element `i` of the global vector is extensive (LAMMPS's `extlist`,
    /// for fixes whose elements differ); the fix's [`Fix::extensive`] by default.
    fn extensive_vector(&self, i: usize) -> bool {
        let _ = i;
        self.extensive()
    }
    /// Number of per-atom columns (0: none, 1: a vector).
    fn peratom_cols(&self) -> usize {
        0
    }
    /// Per-atom value column `col` (0-based) for every local atom.
    fn peratom(&mut self, sim: &mut Sim, col: usize) -> Result<Vec<f64>> {
        bail!("Fix does not compute per-atom values")
    }
    /// Energy this fix adds to `pe` when `fix_modify energy yes` is set.
    fn energy(&mut self, sim: &mut Sim) -> Result<f64> {
        Ok(0.0)
    }
    /// Fix-specific `fix_modify` keywords; return how many words were consumed (0 =
    /// unknown keyword).
    fn modify_param(&mut self, args: &[String]) -> Result<usize> {
        Ok(0)
    }
    // ---- Per-atom state: one protocol for every fix that owns per-atom data ----
    // (LAMMPS's grow_arrays / copy_arrays / pack_restart / unpack_restart.)
    // A fix keeps its per-atom arrays indexed like `sim.atoms` and keeps them in step
    // through these four hooks; nothing else touches them.

    /// Atoms were reordered or deleted: new index `k` was old index `order[k]`. Fixes
    /// with per-atom state permute it here (deletion is a shorter `order`).
    fn reorder(&mut self, order: &[usize]) {}
    /// Called when atoms are appended (create_atoms/read_data after the fix exists):
    /// extend per-atom arrays to `sim.atoms.len()` with the values a new atom gets.
    fn grow(&mut self, sim: &Sim) {}
    /// Restart: the fix's global state (RNG state, counters, body data) as numbers;
    /// empty when it has none. Integers up to 2^53 round-trip exactly through f64.
    fn pack_global(&self, sim: &Sim) -> Vec<f64> {
        Vec::new()
    }
    /// Restart: restore what [`Fix::pack_global`] wrote. Called right after the fix
    /// is created with the ID and style it had when the restart file was written.
    fn unpack_global(&mut self, sim: &mut Sim, data: &[f64]) -> Result<()> {
        Ok(())
    }
    /// Restart: append local atom `i`'s per-atom state to `out` (nothing when none).
    fn pack_atom(&self, i: usize, out: &mut Vec<f64>) {}
    /// Restart: restore local atom `i`'s per-atom state from what
    /// [`Fix::pack_atom`] wrote for the atom with the same ID.
    fn unpack_atom(&mut self, i: usize, data: &[f64]) {}
    /// Degrees of freedom this fix removes from a group (fix rigid, enforce2d...).
    fn dof(&self, sim: &Sim, groupbit: u32) -> f64 {
        0.0
    }
    /// Time-step limits or body accelerations of the fix (rlmp's stability report).
    fn stability(&self, sim: &Sim, info: &FixInfo, out: &mut crate::engine::stability::Info) {}
    /// The timestep changed (a `timestep` command between runs, or fix dt/reset during
    /// one, as LAMMPS's `Fix::reset_dt`): refresh what was cached from it.
    fn reset_dt(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    /// Whether the fix may read the energy or virial on step `step` (LAMMPS's
    /// `addstep_compute`): the run loop tallies them on steps where a fix says so.
    /// Fixes not listed as free of them in the run loop are asked; true by default.
    fn needs_ev(&self, step: i64) -> bool {
        let _ = step;
        true
    }
    /// True for fixes that integrate positions (LAMMPS `time_integrate`): the run loop
    /// warns "No fixes with time integration, atoms won't move" when none has it.
    fn time_integrate(&self) -> bool {
        false
    }
    /// True when `fix_modify energy yes` is allowed (LAMMPS `energy_global_flag`).
    fn energy_global(&self) -> bool {
        false
    }
    /// True when `fix_modify virial yes` is allowed (LAMMPS `virial_global_flag`).
    fn virial_global(&self) -> bool {
        false
    }
    /// True when `fix_modify respa N` is allowed (LAMMPS `respa_level_support`).
    fn respa_support(&self) -> bool {
        false
    }
}

/// Creates a fix from its arguments after `fix ID group style`.
pub type FixFactory = fn(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>>;

/// Fix styles by LAMMPS name.
pub const REGISTRY: &[(&str, FixFactory)] = &[
    ("adapt", adapt::create),
    ("ave/chunk", ave_chunk::create),
    ("ave/time", ave_time::create),
    ("addforce", addforce::create),
    ("dt/reset", dt_reset::create),
    ("enforce2d", enforce2d::create),
    ("gravity", gravity::create),
    ("move", move_::create),
    ("nve", nve::create),
    ("print", print::create),
    ("setforce", setforce::create),
    ("spring/self", spring_self::create),
    ("sph", sph::create),
    ("sph/stationary", sph_stationary::create),
    ("meso", sph::create_meso),
    ("meso/stationary", sph_stationary::create_meso),
    ("viscous", viscous::create),
];

/// Look up a fix style.
pub fn factory(style: &str) -> Option<FixFactory> {
    REGISTRY.iter().find(|(n, _)| *n == style).map(|(_, f)| *f)
}

/// Names of all fix styles, for `-help`.
pub fn names() -> Vec<&'static str> {
    REGISTRY.iter().map(|(n, _)| *n).collect()
}

/// The run-init warnings about time integration, in LAMMPS's words: "No fixes with
/// time integration, atoms won't move" (Verlet::init) when no fix integrates, and "One
/// or more atoms are time integrated more than once" (Modify::init) when two
/// integrating fixes share an atom. The run loop calls this once per run init.
pub fn integrate_warnings(sim: &mut Sim) {
    let bits: Vec<u32> = sim
        .modify
        .fixes
        .iter()
        .filter(|s| s.fix.as_ref().is_some_and(|f| f.time_integrate()))
        .map(|s| s.info.groupbit)
        .collect();
    if bits.is_empty() {
        sim.warning("No fixes with time integration, atoms won't move");
        return;
    }
    let twice = sim
        .atoms
        .mask
        .iter()
        .any(|m| bits.iter().filter(|&&b| m & b != 0).count() > 1);
    if twice {
        sim.warning("One or more atoms are time integrated more than once");
    }
}
