//! Bond styles. OWNER: engine helper.
//!
//! A bond style gives, for one bond type and squared length, the energy and the force
//! factor; the engine loops over the bond list (built at every reneighbour, closest
//! periodic image) and applies `f_i += del * fbond`, `f_j -= del * fbond`,
//! `del = x_i - x_j`, tallying energy into `sim.force.eng_bond` and the virial
//! ([`crate::engine::forces::BondJob`], run by [`Bond::compute`] with the style's
//! kernel inlined).

pub mod harmonic;
pub mod zero;

use crate::engine::forces::BondJob;
use crate::error::Result;

/// A bond style.
pub trait Bond: Send + Sync {
    /// The style name as given to `bond_style`.
    fn style(&self) -> &str;
    /// The arguments of `bond_style` after the style name.
    fn settings(&mut self, args: &[String]) -> Result<()>;
    /// One `bond_coeff` line (all its arguments, starting with the type range).
    fn coeff(&mut self, nbondtypes: usize, args: &[String]) -> Result<()>;
    /// Check that every bond type has coefficients (every run setup).
    fn init(&mut self, nbondtypes: usize) -> Result<()>;
    /// `(energy, fbond)` of one bond of type `btype` (>= 1) with squared length `rsq`;
    /// the force on the first atom is `del * fbond`.
    fn single(&self, btype: usize, rsq: f64) -> (f64, f64);
    /// The bond compute over a whole list: [`BondJob::run`] with this style's
    /// [`Bond::single`] (this default is compiled for each style, so the kernel is
    /// inlined in the loop rather than called through the trait object per bond).
    fn compute(&self, job: &mut BondJob<'_>) {
        job.run(|t, rsq| self.single(t, rsq));
    }
    /// Equilibrium length of a bond type.
    fn equilibrium_distance(&self, btype: usize) -> f64;
    /// Time-step limits of the style (rlmp's stability report at run setup).
    fn stability(&self, _sim: &crate::sim::Sim, _info: &mut crate::engine::stability::Info) {}
    /// Lines of the data file's `Bond Coeffs` section (`None`: left out).
    fn write_data(&self, _nbondtypes: usize) -> Option<Vec<String>> {
        None
    }
}

/// Creates a bond style (before `settings` is called).
pub type BondFactory = fn() -> Box<dyn Bond>;

/// Bond styles by LAMMPS name (`none` is handled by the `bond_style` command).
pub const REGISTRY: &[(&str, BondFactory)] =
    &[("harmonic", harmonic::create), ("zero", zero::create)];

/// Look up a bond style.
pub fn factory(style: &str) -> Option<BondFactory> {
    REGISTRY.iter().find(|(n, _)| *n == style).map(|(_, f)| *f)
}

/// Names of all bond styles, for `-help`.
pub fn names() -> Vec<&'static str> {
    let mut v: Vec<&'static str> = REGISTRY.iter().map(|(n, _)| *n).collect();
    v.push("none");
    v.sort();
    v
}

/// LAMMPS's `All bond coeffs are not set. Status:` message.
pub fn coeff_status(setflag: &[bool], n: usize) -> String {
    let mut s = String::from("All bond coeffs are not set. Status:\n");
    for t in 1..=n {
        let set = setflag.get(t).copied().unwrap_or(false);
        s += &format!("{t:>6}: {}\n", if set { "is set" } else { "is not set" });
    }
    s
}

/// The bond types addressed by the first `bond_coeff` argument (wildcards allowed).
pub fn type_list(nbondtypes: usize, s: &str) -> Result<std::ops::RangeInclusive<usize>> {
    let (lo, hi) = crate::util::bounds(s, 1, nbondtypes as i64)?;
    Ok(lo as usize..=hi as usize)
}
