//! Compute styles. One style, one file, registered by name in [`REGISTRY`].
//! OWNER: output helper (the trait is shared: extend it, don't break it).
//!
//! Computes are evaluated on demand (when thermo, a dump, a variable or another compute
//! asks), through [`crate::styles::modify::with_compute`].

pub mod chunk_atom;
pub mod com;
pub mod count_type;
pub mod displace_atom;
pub mod ke;
pub mod ke_atom;
pub mod nbond_atom;
pub mod pe;
pub mod pressure;
pub mod property_atom;
pub mod reduce;
pub mod reduce_chunk;
pub mod refs;
pub mod sph_e_atom;
pub mod sph_rho_atom;
pub mod sph_t_atom;
pub mod stress_atom;
pub mod temp;

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::styles::modify::ComputeSlot;

/// What a compute is told about itself when it is created.
#[derive(Debug, Clone)]
pub struct ComputeInfo {
    pub id: String,
    pub style: String,
    pub group: usize,
    pub groupbit: u32,
}

/// A compute: global scalar, global vector and/or per-atom values, computed on demand.
#[allow(unused_variables)]
pub trait Compute: Send {
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn has_scalar(&self) -> bool {
        false
    }
    fn scalar(&mut self, sim: &mut Sim) -> Result<f64> {
        bail!("Compute does not compute a scalar")
    }
    fn size_vector(&self) -> usize {
        0
    }
    /// Element `i` (0-based) of the global vector.
    fn vector(&mut self, sim: &mut Sim, i: usize) -> Result<f64> {
        bail!("Compute does not compute a vector")
    }
    /// Whether scalar/vector are extensive (thermo norm divides them by N).
    fn extensive(&self) -> bool {
        false
    }
    /// Rows and columns of the global array (`c_ID[i][j]`); (0, 0) if none.
    fn size_array(&self) -> (usize, usize) {
        (0, 0)
    }
    /// True when the array's row count varies (LAMMPS `size_array_rows_variable`):
    /// formulas read rows beyond the current count as 0.
    fn array_rows_variable(&self) -> bool {
        false
    }
    /// Element (`i`, `j`) (0-based) of the global array.
    fn array(&mut self, sim: &mut Sim, i: usize, j: usize) -> Result<f64> {
        bail!("Compute does not compute an array")
    }
    /// Number of per-atom columns (0 none, 1 a per-atom vector, n an array).
    fn peratom_cols(&self) -> usize {
        0
    }
    /// Per-atom column `col` (0-based) for every local atom.
    fn peratom(&mut self, sim: &mut Sim, col: usize) -> Result<Vec<f64>> {
        bail!("Compute does not compute per-atom values")
    }
    /// Degrees-of-freedom based temperature computes report their dof here.
    fn dof(&self) -> f64 {
        0.0
    }
    /// True for temperature computes (usable by `thermo_modify temp`, `compute pressure`).
    fn is_temperature(&self) -> bool {
        false
    }
    /// True for pressure computes (usable by `thermo_modify press`).
    fn is_pressure(&self) -> bool {
        false
    }
    /// True for computes that read the per-atom virials (LAMMPS's `pressatomflag`, as
    /// `compute stress/atom`): the run loop tallies them only on the steps the output
    /// asked for ([`crate::styles::modify::Modify::vflag_atom`]).
    fn peratom_virial(&self) -> bool {
        false
    }
    /// Whether invoking the compute again while the simulation does not change can only
    /// give the same values (it draws no random numbers, evaluates no variable that
    /// does): formulas referencing it may then be evaluated once for several uses
    /// ([`crate::input::variable::with_scope`]).
    fn pure(&self, _sim: &Sim) -> bool {
        false
    }
    /// `compute_modify` keywords specific to the style; return the words consumed
    /// (0 = unknown keyword).
    fn modify_param(&mut self, args: &[String]) -> Result<usize> {
        Ok(0)
    }
    /// Replace the ID of a compute this one uses (pressure's temperature), as
    /// LAMMPS's `reset_extra_compute_fix`.
    fn reset_extra_compute(&mut self, id: &str) -> Result<()> {
        bail!("Compute does not allow an extra compute or fix to be reset")
    }
    /// The compute as a `chunk/atom` compute (for the per-chunk fixes and computes).
    fn as_chunk_atom(&mut self) -> Option<&mut chunk_atom::ComputeChunkAtom> {
        None
    }
}

/// Creates a compute from the arguments after `compute ID group style`.
pub type ComputeFactory =
    fn(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>>;

/// Compute styles by LAMMPS name.
pub const REGISTRY: &[(&str, ComputeFactory)] = &[
    ("com", com::create),
    ("count/type", count_type::create),
    ("displace/atom", displace_atom::create),
    ("chunk/atom", chunk_atom::create),
    ("ke", ke::create),
    ("ke/atom", ke_atom::create),
    ("nbond/atom", nbond_atom::create),
    ("pe", pe::create),
    ("pressure", pressure::create),
    ("property/atom", property_atom::create),
    ("reduce", reduce::create),
    ("reduce/region", reduce::create_region),
    ("reduce/chunk", reduce_chunk::create),
    ("sph/e/atom", sph_e_atom::create),
    ("sph/rho/atom", sph_rho_atom::create),
    ("sph/t/atom", sph_t_atom::create),
    ("meso/e/atom", sph_e_atom::create),
    ("meso/rho/atom", sph_rho_atom::create),
    ("meso/t/atom", sph_t_atom::create),
    ("meso_e/atom", sph_e_atom::create),
    ("meso_rho/atom", sph_rho_atom::create),
    ("meso_t/atom", sph_t_atom::create),
    ("stress/atom", stress_atom::create),
    ("temp", temp::create),
];

/// Look up a compute style.
pub fn factory(style: &str) -> Option<ComputeFactory> {
    REGISTRY.iter().find(|(n, _)| *n == style).map(|(_, f)| *f)
}

/// Names of all compute styles, for `-help`.
pub fn names() -> Vec<&'static str> {
    REGISTRY.iter().map(|(n, _)| *n).collect()
}

/// Define a compute from `ID group style args...` (the `compute` command).
pub fn add_compute(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() < 3 {
        bail!("Illegal compute command: missing argument(s)");
    }
    let id = &args[0];
    if !id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        bail!("Compute ID {id} must only have alphanumeric or underscore characters");
    }
    if sim.modify.find_compute(id).is_some() {
        bail!("Reuse of compute ID '{id}'");
    }
    let group = match sim.groups.find(&args[1]) {
        Some(g) => g,
        None => bail!(
            "Group ID {} requested by compute {} does not exist",
            args[1],
            args[2]
        ),
    };
    let style = &args[2];
    let Some(f) = factory(style) else {
        bail!("Unrecognized compute style '{style}'");
    };
    let info = ComputeInfo {
        id: id.clone(),
        style: style.clone(),
        group,
        groupbit: crate::system::Groups::bit(group),
    };
    let c = f(sim, &info, &args[3..])?;
    sim.modify.computes.push(ComputeSlot {
        info,
        compute: Some(c),
        invoked: false,
        tlist: Vec::new(),
    });
    Ok(())
}

/// Make sure LAMMPS's default computes `thermo_temp`, `thermo_press` and `thermo_pe`
/// exist (LAMMPS creates them with the Output class). Cheap when they already do.
pub fn ensure_defaults(sim: &mut Sim) -> Result<()> {
    let defaults: [(&str, &[&str]); 3] = [
        ("thermo_temp", &["all", "temp"]),
        ("thermo_press", &["all", "pressure", "thermo_temp"]),
        ("thermo_pe", &["all", "pe"]),
    ];
    // Appended (never inserted) so that compute indices held elsewhere stay valid.
    for (id, rest) in defaults.iter() {
        if sim.modify.find_compute(id).is_some() {
            continue;
        }
        let mut args = vec![id.to_string()];
        args.extend(rest.iter().map(|s| s.to_string()));
        add_compute(sim, &args)?;
    }
    Ok(())
}

/// Count of atoms in a group bit.
pub fn group_count(sim: &Sim, groupbit: u32) -> usize {
    sim.atoms
        .mask
        .iter()
        .filter(|&&m| m & groupbit != 0)
        .count()
}

/// Check that `args` has no leftover words.
pub(crate) fn no_more(args: &[String], style: &str) -> Result<()> {
    if let Some(w) = args.first() {
        bail!("Illegal compute {style} command: unknown keyword {w}");
    }
    Ok(())
}
