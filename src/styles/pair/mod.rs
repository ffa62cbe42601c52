//! Pair styles. OWNER: engine helper.
//!
//! A pair style is created by `pair_style NAME args...` through [`REGISTRY`]; the engine
//! stores it in `sim.force.pair`. Its life cycle, in LAMMPS's order:
//! 1. [`Pair::settings`] with the `pair_style` arguments (again when the same style is
//!    re-issued: coefficients are kept then);
//! 2. [`Pair::coeff`] for every `pair_coeff` line (type wildcards via
//!    [`type_range`]);
//! 3. [`Pair::init`] at every run setup (and before `create_bonds many`): it checks the
//!    coefficients and returns the per-type-pair cutoffs, from which the neighbour list
//!    cutoffs (pair cutoff + skin) are derived;
//! 4. [`Pair::compute`] at every force evaluation, over the half neighbour list
//!    `sim.neighbor.list` (see [`crate::engine::neighbor::NeighList`]). The pair style
//!    is taken out of `sim.force` while it runs, so it may use all of `sim`.
//!
//! The half list holds each interacting pair once, periodic images included: entry
//! `(i, e)` stands for atom `e.j` shifted by `list.shifts[e.shift]`, so
//! `del = x[i] - (x[e.j] + shift)`. Forces go to both `i` and `e.j` (this is LAMMPS's
//! newton-on half list with the reverse communication already folded in). A pair
//! style tallies its energy into `sim.force.eng_vdwl`/`eng_coul` and its virial with
//! [`crate::engine::force::Force::virial_tally`].
//!
//! The styles run their per-pair kernels through [`crate::engine::pairloop`] (and the
//! Morris loop [`sph_batch`], which runs the 4-lane AVX2 loops of [`sph_simd`] as does
//! sph/rhosum; sph/rhosum hands the pairs inside its cutoff to the SPH force styles
//! through [`crate::engine::neighbor::TightList`]), parallel over
//! atoms with the rayon pool the run executes on:
//! `RAYON_NUM_THREADS` selects the number of threads (default: all cores). Energy and
//! virial are tallied only when `sim.force.evflag` is set (the run loop sets it on
//! steps whose output needs them). The virial is LAMMPS's default f·r sum, so the
//! Morris viscous force is included. Under `hybrid`/`hybrid/overlay` each sub-style
//! gets [`Pair::init_sub`] with its type pairs and sees only those (a skip list);
//! `fix adapt` uses [`Pair::sub_style_mut`], [`Pair::set_param`] and [`Pair::reinit`].
//! A hybrid of one SPH force style with heat conduction and/or soft runs them in one
//! sweep of the list ([`sph_fused`]).

pub mod hybrid;
pub mod soft;
pub mod sph_batch;
pub mod sph_common;
pub mod sph_fused;
pub mod sph_heatconduction;
pub mod sph_idealgas;
pub mod sph_lanes;
pub mod sph_lj;
pub mod sph_rhosum;
pub mod sph_simd;
pub mod sph_taitwater;
pub mod sph_taitwater_morris;
#[cfg(test)]
mod tests;
pub mod zero;

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// What [`Pair::init`] returns.
#[derive(Debug, Clone, Default)]
pub struct PairInit {
    /// `cut[i][j]` for types 1..=ntypes (index 0 unused), symmetric. A cutoff of 0
    /// means the pair of types never interacts.
    pub cut: Vec<Vec<f64>>,
    /// `(mixed, total)` for the `Generated M of N mixed pair_coeff terms from geometric
    /// mixing rule` line, when the style mixes coefficients; `None` prints nothing.
    pub mixed: Option<(usize, usize)>,
}

/// One neighbour-list request of a pair style (for the `Neighbor list info` block).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ListRequest {
    /// The (sub-)style name.
    pub name: String,
    /// Full list (sph/rhosum) rather than half.
    pub full: bool,
    /// A hybrid sub-style that does not cover every type pair (a skip list).
    pub skip: bool,
    /// The list has its own cutoff, the master one, for every type pair (LAMMPS's
    /// `set_cutoff` of a hybrid's only sub-style; printed as `cut X`).
    pub cut: bool,
}

/// A pair style.
pub trait Pair: Send {
    /// The style name as given to `pair_style`.
    fn style(&self) -> &str;
    /// The arguments of `pair_style` after the style name.
    fn settings(&mut self, sim: &Sim, args: &[String]) -> Result<()>;
    /// One `pair_coeff` line (all its arguments, starting with the two type ranges).
    fn coeff(&mut self, sim: &Sim, args: &[String]) -> Result<()>;
    /// Check the coefficients and give the per-type-pair cutoffs (every run setup).
    fn init(&mut self, sim: &Sim) -> Result<PairInit>;
    /// Add the pair forces to `sim.atoms.f` and tally energy and virial into
    /// `sim.force`, using the half list `sim.neighbor.list`.
    fn compute(&mut self, sim: &mut Sim) -> Result<()>;
    /// Lines of the data file's `Pair Coeffs` section (`None`: the section is left out).
    fn write_data(&self, _sim: &Sim) -> Option<Vec<String>> {
        None
    }
    /// Lines of the `PairIJ Coeffs` section (`write_data ... pair ij`, LAMMPS's
    /// `write_data_all`); `None` where rlmp does not write it for the style.
    fn write_data_all(&self, _sim: &Sim) -> Option<Vec<String>> {
        None
    }
    /// Atoms were reordered or deleted: new index `k` was old index `order[k]` (for
    /// styles with per-atom state).
    fn reorder(&mut self, _order: &[usize]) {}

    /// [`Pair::init`] as a sub-style of `pair_style hybrid[/overlay]`: only the type
    /// pairs with `assigned[i][j]` (i <= j) belong to this style; the others must not
    /// interact (cutoff 0) and its atom list only holds types that take part.
    fn init_sub(&mut self, _sim: &Sim, _assigned: &[Vec<bool>]) -> Result<PairInit> {
        bail!(
            "Pair style {} cannot be used as a hybrid sub-style",
            self.style()
        )
    }

    /// LAMMPS's `Pair::extract` for `fix adapt`: true when the style has a per-type-
    /// pair parameter called `name`.
    fn has_param(&self, _name: &str) -> bool {
        false
    }

    /// Value of parameter `name` for types (i, j).
    fn get_param(&self, _name: &str, _i: usize, _j: usize) -> Option<f64> {
        None
    }

    /// Set parameter `name` for types (i, j), i <= j (call [`Pair::reinit`] after).
    fn set_param(&mut self, name: &str, _i: usize, _j: usize, _value: f64) -> Result<()> {
        bail!("Fix adapt pair style param {name} not supported")
    }

    /// LAMMPS's `Pair::reinit`: redo the per-type-pair setup (mixing) after
    /// parameters changed.
    fn reinit(&mut self, sim: &Sim) -> Result<()> {
        self.init(sim).map(|_| ())
    }

    /// The sub-style called `name` (`soft`, `soft:2`) of a hybrid style; a plain style
    /// returns itself when `name` is its own style.
    fn sub_style_mut(&mut self, name: &str) -> Option<&mut dyn Pair>;

    /// Time-step limits, smallest SPH kernel length and rho0 per type of the style
    /// (rlmp's stability report at run setup; see [`crate::engine::stability`]).
    fn stability(&self, _sim: &Sim, _info: &mut crate::engine::stability::Info) {}

    /// The coefficient tables through which [`sph_fused`] runs this style together
    /// with the other sub-styles of a hybrid in one sweep (`None`: it cannot).
    fn fused_part(&self) -> Option<sph_fused::Part<'_>> {
        None
    }

    /// With `-sf mixed`: whether the style's pair loop runs in mixed precision during
    /// steps (alone or as a sub-style: through [`sph_fused::run`]).
    fn runs_mixed(&self) -> bool {
        false
    }

    /// With `-sf mixed`: the setup line saying in which precision the style's pair
    /// loop runs during steps ([`report_precision`]).
    fn mixed_line(&self) -> String {
        if self.runs_mixed() {
            sph_fused::mixed_line(self.style())
        } else {
            format!(
                "rlmp: -sf mixed: pair {} runs in double precision (no mixed-precision \
                 variant of it here)",
                self.style()
            )
        }
    }

    /// What [`Pair::compute`] adds after the forces on steps with
    /// `sim.force.vflag_atom` (the per-atom virial pass), alone: the hybrid runs it
    /// after [`sph_fused`] computed the forces of a style with a [`Pair::fused_part`].
    fn vatom_pass(&mut self, _sim: &mut Sim) {}

    /// The neighbour lists this style requests (after [`Pair::init`]).
    fn list_requests(&self) -> Vec<ListRequest> {
        vec![ListRequest {
            name: self.style().to_string(),
            full: false,
            skip: false,
            cut: false,
        }]
    }
}

/// With `-sf mixed` ([`sph_fused::Precision::Mixed`]): print the line naming the
/// precision the pair style runs in (run setup, screen and log).
pub fn report_precision(sim: &mut Sim) {
    if sim.force.precision != sph_fused::Precision::Mixed {
        return;
    }
    let line = match &sim.force.pair {
        Some(p) => p.mixed_line(),
        None => "rlmp: -sf mixed: no pair style, nothing runs in mixed precision".to_string(),
    };
    sim.message(&line);
}

/// Creates a pair style (before `settings` is called).
pub type PairFactory = fn() -> Box<dyn Pair>;

/// Pair styles by LAMMPS name (`none` is handled by the `pair_style` command itself).
pub const REGISTRY: &[(&str, PairFactory)] = &[
    ("hybrid", hybrid::create_hybrid),
    ("hybrid/overlay", hybrid::create_overlay),
    ("soft", soft::create),
    ("sph/heatconduction", sph_heatconduction::create),
    ("sph/idealgas", sph_idealgas::create),
    ("sph/lj", sph_lj::create),
    ("sph/rhosum", sph_rhosum::create),
    ("sph/taitwater", sph_taitwater::create),
    ("sph/taitwater/morris", sph_taitwater_morris::create),
    ("zero", zero::create),
];

/// Look up a pair style.
pub fn factory(style: &str) -> Option<PairFactory> {
    REGISTRY.iter().find(|(n, _)| *n == style).map(|(_, f)| *f)
}

/// Names of all pair styles, for `-help`.
pub fn names() -> Vec<&'static str> {
    let mut v: Vec<&'static str> = REGISTRY.iter().map(|(n, _)| *n).collect();
    v.push("none");
    v.sort();
    v
}

/// Expand the two type arguments of `pair_coeff` (wildcards `*`, `N*`, `*M`, `N*M`)
/// into the list of type pairs (i, j) with i <= j that they address, as LAMMPS's
/// `utils::bounds` + `j = max(jlo, i)` loop does. Errors when the box has no types.
pub fn type_pairs(sim: &Sim, a: &str, b: &str) -> Result<Vec<(usize, usize)>> {
    let n = sim.atoms.ntypes as i64;
    if n < 1 {
        bail!("Pair coeffs are set before the simulation box is defined");
    }
    let (ilo, ihi) = type_range(a, n)?;
    let (jlo, jhi) = type_range(b, n)?;
    let mut v = Vec::new();
    for i in ilo..=ihi {
        for j in jlo.max(i)..=jhi {
            v.push((i as usize, j as usize));
        }
    }
    if v.is_empty() {
        bail!("Incorrect args for pair coefficients");
    }
    Ok(v)
}

/// One type range `N`, `*`, `N*`, `*M`, `N*M` within 1..=ntypes.
pub fn type_range(s: &str, ntypes: i64) -> Result<(i64, i64)> {
    crate::util::bounds(s, 1, ntypes)
}

/// LAMMPS's `All pair coeffs are not set. Status:` message with one line per type
/// pair (`setflag[i][j]`, i <= j).
pub fn coeff_status(setflag: &[Vec<bool>], n: usize) -> String {
    let mut s = String::from("All pair coeffs are not set. Status:\n");
    for i in 1..=n {
        for j in i..=n {
            let set = setflag
                .get(i)
                .and_then(|r| r.get(j))
                .copied()
                .unwrap_or(false);
            s += &format!(
                "{i:>6} {j:>6}: {}\n",
                if set { "is set" } else { "is not set" }
            );
        }
    }
    s
}

/// Geometric mixing of a distance (`sqrt(a*b)`), LAMMPS's default `mix_distance`.
pub fn mix_distance(a: f64, b: f64) -> f64 {
    (a * b).sqrt()
}
