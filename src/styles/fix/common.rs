//! Helpers shared by the fix styles: arguments that may be numbers, `NULL` or `v_name`
//! variable references; the variable values of one step; region lookup; integration
//! constants; LAMMPS's `remap_near`; per-atom state that follows atom sorting.

use crate::bail;
use crate::error::Result;
use crate::input::variable::{self, VarKind};
use crate::sim::Sim;
use crate::styles::region::Region;
use crate::system::{Atoms, Domain, Vec3};
use crate::util;
use std::sync::Arc;

/// One fix argument as given in the input: a number, `NULL`, or `v_name`.
#[derive(Debug, Clone, PartialEq)]
pub enum Arg {
    /// `NULL`: leave this component alone.
    Null,
    /// A number.
    Const(f64),
    /// `v_name`: a variable, resolved at run init.
    Var(String),
}

impl Arg {
    /// Parse a number or `v_name` (LAMMPS: `utils::strmatch(arg,"^v_")` else
    /// `utils::numeric`).
    pub fn parse(s: &str) -> Result<Arg> {
        match s.strip_prefix("v_") {
            Some(name) => Ok(Arg::Var(name.to_string())),
            None => Ok(Arg::Const(util::numeric(s)?)),
        }
    }

    /// Like [`Arg::parse`], also accepting `NULL`.
    pub fn parse_or_null(s: &str) -> Result<Arg> {
        if s == "NULL" {
            Ok(Arg::Null)
        } else {
            Arg::parse(s)
        }
    }

    /// True for `v_name`.
    pub fn is_var(&self) -> bool {
        matches!(self, Arg::Var(_))
    }

    /// True for `NULL`.
    pub fn is_null(&self) -> bool {
        matches!(self, Arg::Null)
    }
}

/// Error texts used when a variable does not resolve.
pub struct VarErrors<'a> {
    /// Message when the variable is undefined (`{}` is replaced by the name).
    pub missing: &'a str,
    /// Message when its style is not allowed (`{}` is replaced by the name).
    pub invalid: &'a str,
}

/// Resolve `v_name` to its kind; `allow_atom` permits atom-style variables. Equal-like
/// (equal, internal) variables are always allowed; text styles are invalid.
pub fn resolve_var(sim: &Sim, name: &str, allow_atom: bool, e: &VarErrors) -> Result<VarKind> {
    match variable::kind(sim, name) {
        None => bail!("{}", e.missing.replace("{}", name)),
        Some(VarKind::Equal) => Ok(VarKind::Equal),
        Some(VarKind::Atom) if allow_atom => Ok(VarKind::Atom),
        Some(_) => bail!("{}", e.invalid.replace("{}", name)),
    }
}

/// The value of one argument during one step.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `NULL` component.
    Null,
    /// Same value for every atom (number or equal-style variable).
    Scalar(f64),
    /// One value per local atom (atom-style variable; 0 outside the group).
    PerAtom(Vec<f64>),
}

impl Value {
    /// Value for local atom `i` (0 for `NULL`).
    #[inline]
    pub fn at(&self, i: usize) -> f64 {
        match self {
            Value::Null => 0.0,
            Value::Scalar(v) => *v,
            Value::PerAtom(a) => a.get(i).copied().unwrap_or(0.0),
        }
    }

    /// True unless `NULL`.
    pub fn is_set(&self) -> bool {
        !matches!(self, Value::Null)
    }
}

/// Evaluate one argument for this step: numbers as they are, variables through the
/// variable module (atom-style ones for the atoms of `groupbit`).
pub fn evaluate(
    sim: &mut Sim,
    arg: &Arg,
    allow_atom: bool,
    groupbit: u32,
    e: &VarErrors,
) -> Result<Value> {
    match arg {
        Arg::Null => Ok(Value::Null),
        Arg::Const(v) => Ok(Value::Scalar(*v)),
        Arg::Var(name) => match resolve_var(sim, name, allow_atom, e)? {
            VarKind::Atom => Ok(Value::PerAtom(variable::evaluate_atom(
                sim, name, groupbit,
            )?)),
            _ => Ok(Value::Scalar(variable::evaluate_equal(sim, name)?)),
        },
    }
}

/// Look up a region by ID for a fix; LAMMPS's "Region X for fix Y does not exist".
pub fn find_region(sim: &Sim, id: &str, style: &str) -> Result<Arc<dyn Region>> {
    match sim.regions.find(id) {
        Some(r) => Ok(r),
        None => bail!("Region {id} for fix {style} does not exist"),
    }
}

/// `dtf = 0.5 * dt * ftm2v`, the half-step force factor of velocity Verlet.
pub fn dtf(sim: &Sim) -> f64 {
    0.5 * sim.update.dt * sim.units.ftm2v
}

/// LAMMPS's `Domain::remap_near` (orthogonal box): shift `xnew` by whole periods along
/// each periodic dimension so it lies within half a box length of `xold`. Image flags
/// are not changed.
pub fn remap_near(domain: &Domain, xnew: &mut Vec3, xold: &Vec3) {
    let prd = domain.prd();
    for d in 0..3 {
        if !domain.periodic(d) {
            continue;
        }
        let period = prd[d];
        let half = 0.5 * period;
        if xnew[d] - xold[d] > period {
            let n = ((xnew[d] - xold[d]) / period) as i64;
            xnew[d] -= n as f64 * period;
        }
        // (a step that no longer changes a huge or infinite coordinate ends the loop,
        // which never would in LAMMPS)
        while xnew[d] - xold[d] > half && xnew[d] - period != xnew[d] {
            xnew[d] -= period;
        }
        if xold[d] - xnew[d] > period {
            let n = ((xold[d] - xnew[d]) / period) as i64;
            xnew[d] += n as f64 * period;
        }
        while xold[d] - xnew[d] > half && xnew[d] + period != xnew[d] {
            xnew[d] += period;
        }
    }
}

/// Per-atom state of a fix (one value per local atom, in storage order), kept in step
/// with atom sorting and deletion through [`PerAtom::reorder`]. The atom IDs are kept
/// alongside so that [`PerAtom::sync`] can re-match values to atoms if the storage
/// order changed without a `reorder` call, or atoms were added.
#[derive(Debug, Clone, Default)]
pub struct PerAtom<T: Clone> {
    /// Values, indexed like the atom arrays.
    pub vals: Vec<T>,
    tags: Vec<i64>,
}

impl<T: Clone> PerAtom<T> {
    /// One value per current local atom, computed by `f(i)`.
    pub fn new(atoms: &Atoms, f: impl FnMut(usize) -> T) -> Self {
        PerAtom {
            vals: (0..atoms.len()).map(f).collect(),
            tags: atoms.tag.clone(),
        }
    }

    /// New index `k` takes old index `order[k]` (the `Fix::reorder` contract).
    pub fn reorder(&mut self, order: &[usize]) {
        if order.iter().all(|&i| i < self.vals.len()) {
            self.vals = order.iter().map(|&i| self.vals[i].clone()).collect();
            self.tags = order.iter().map(|&i| self.tags[i]).collect();
        }
    }

    /// Make the values match the current atoms. Storage permutations arrive through
    /// [`PerAtom::reorder`], so existing values stay where they are (atom IDs may have
    /// been renumbered, e.g. by `delete_atoms compress yes`) and atoms appended at the
    /// end get `fill(i)`. Only when atoms vanished without a `reorder` call are the
    /// values re-matched by atom ID.
    pub fn sync(&mut self, atoms: &Atoms, mut fill: impl FnMut(usize) -> T) {
        if self.tags == atoms.tag {
            return;
        }
        let n = atoms.len();
        if n >= self.vals.len() {
            for i in self.vals.len()..n {
                let v = fill(i);
                self.vals.push(v);
            }
        } else {
            let old: std::collections::HashMap<i64, T> =
                self.tags.iter().copied().zip(self.vals.drain(..)).collect();
            self.vals = (0..n)
                .map(|i| match old.get(&atoms.tag[i]) {
                    Some(v) => v.clone(),
                    None => fill(i),
                })
                .collect();
        }
        self.tags = atoms.tag.clone();
    }
}

/// True when fix `info`'s group contains atom `i`.
#[inline]
pub fn in_group(atoms: &Atoms, i: usize, groupbit: u32) -> bool {
    atoms.mask[i] & groupbit != 0
}

#[cfg(test)]
pub(crate) mod testutil {
    //! A small hand-built simulation for the fix unit tests.
    use crate::output::console::Console;
    use crate::output::Output;
    use crate::sim::Sim;
    use crate::system::atoms::NewAtom;
    use crate::system::Vec3;

    /// A 10x10x10 periodic box at the origin, `ntypes` types of mass 1 (type 2: mass 2).
    pub fn sim_with(atoms: &[(i32, [f64; 3])]) -> Sim {
        let mut sim = Sim::new(Output::new(Console::silent()));
        sim.domain.boxlo = Vec3::new(0.0, 0.0, 0.0);
        sim.domain.boxhi = Vec3::new(10.0, 10.0, 10.0);
        sim.domain.box_exist = true;
        sim.atoms.set_ntypes(2);
        sim.atoms.mass[1] = 1.0;
        sim.atoms.mass[2] = 2.0;
        sim.atoms.mass_set[1] = true;
        sim.atoms.mass_set[2] = true;
        for (k, (t, x)) in atoms.iter().enumerate() {
            sim.atoms.push(NewAtom {
                tag: k as i64 + 1,
                typ: *t,
                x: Vec3::new(x[0], x[1], x[2]),
                ..Default::default()
            });
        }
        sim
    }

    /// Words of a command line.
    pub fn words(s: &str) -> Vec<String> {
        s.split_whitespace().map(|w| w.to_string()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::testutil::*;
    use super::*;

    #[test]
    fn args_parse() {
        assert_eq!(Arg::parse("1.5").unwrap(), Arg::Const(1.5));
        assert_eq!(Arg::parse("v_f").unwrap(), Arg::Var("f".into()));
        assert!(Arg::parse("NULL").is_err());
        assert_eq!(Arg::parse_or_null("NULL").unwrap(), Arg::Null);
        assert!(Arg::parse("x").is_err());
    }

    #[test]
    fn remap_near_keeps_image() {
        let sim = sim_with(&[]);
        let mut x = Vec3::new(10.2, 5.0, -9.9);
        remap_near(&sim.domain, &mut x, &Vec3::new(0.1, 5.0, 0.0));
        assert!((x.x - 0.2).abs() < 1e-12);
        assert!((x.z - 0.1).abs() < 1e-12);
        let mut y = Vec3::new(25.0, 0.0, 0.0);
        remap_near(&sim.domain, &mut y, &Vec3::new(4.0, 0.0, 0.0));
        assert!((y.x - 5.0).abs() < 1e-12);
    }

    #[test]
    fn peratom_follows_order() {
        let mut sim = sim_with(&[(1, [1.0, 0.0, 0.0]), (1, [2.0, 0.0, 0.0])]);
        let mut p = PerAtom::new(&sim.atoms, |i| sim.atoms.x[i].x);
        sim.atoms.permute(&[1, 0]);
        p.reorder(&[1, 0]);
        assert_eq!(p.vals, vec![2.0, 1.0]);
        // renumbered IDs keep the values in place
        sim.atoms.tag = vec![10, 20];
        p.sync(&sim.atoms, |_| -1.0);
        assert_eq!(p.vals, vec![2.0, 1.0]);
        // atoms deleted without a reorder call are re-matched by ID
        sim.atoms.retain(&[false, true]);
        p.sync(&sim.atoms, |_| -1.0);
        assert_eq!(p.vals, vec![1.0]);
        sim.atoms.push(crate::system::atoms::NewAtom {
            tag: 3,
            typ: 1,
            ..Default::default()
        });
        p.sync(&sim.atoms, |_| -1.0);
        assert_eq!(p.vals, vec![1.0, -1.0]);
    }
}
