//! Evaluation of parsed formulas ([`super::formula::Node`]) against the simulation:
//! equal style gives one number, atom style a value per selected local atom (vectorised:
//! every node evaluates to a scalar or to a column holding one value per atom of the
//! selection [`Ctx::sel`]).
//!
//! As in LAMMPS (`Variable::compute_atom` walks the formula's tree only for the atoms of
//! the asking command's group), per-atom values are computed only for the selected atoms,
//! so a division by zero, a square root of a negative number, ... is an error only when a
//! selected atom meets it. `ternary()` narrows the selection for its branches, so each
//! atom only evaluates the branch it takes (`Ctx::ternary_atom`). Other constant
//! subexpressions are evaluated whatever the selection (LAMMPS folds them before looping
//! over atoms). A formula drawing several random numbers per atom is evaluated atom by
//! atom (`variable::eval_formula`), which keeps LAMMPS's order of draws.
//!
//! Errors raised by the formula itself carry an internal marker so that the variable
//! being evaluated can prefix them with `Variable NAME: ` as LAMMPS does.

use super::formula::{BinOp, Index, Node};
use super::variable;
use crate::error::{Error, Result};
use crate::sim::Sim;
use crate::styles::modify::{with_compute, with_fix, Provider};
use crate::system::Vec3;

/// Marker for errors that still need the `Variable NAME: ` prefix.
pub(crate) const MARK: char = '\u{1}';

/// A formula error that the enclosing variable will prefix with its name.
/// Most nested node evaluations (over a formula's tree and the formulas of the
/// variables it references): each is a few hundred bytes of the run thread's stack.
pub const MAX_EVAL_DEPTH: usize = 3 * super::formula::MAX_DEPTH;

/// What a math-function node counts for in [`MAX_EVAL_DEPTH`] besides its own level.
const MATH_WEIGHT: usize = 3;

pub(crate) fn ferr(msg: impl Into<String>) -> Error {
    Error::new(format!("{MARK}{}", msg.into()))
}

/// Marker for the errors of a value (division by zero, square root of a negative number,
/// ...): prefixed in equal style; in atom style LAMMPS raises them while walking the
/// formula's tree, without the variable's name.
pub(crate) const VALUE_MARK: char = '\u{2}';

/// An error of a value met while computing (see [`VALUE_MARK`]).
pub(crate) fn verr(msg: &str) -> Error {
    Error::new(format!("{VALUE_MARK}{msg}"))
}

/// Resolve the markers: prefix with `Variable NAME: ` (or nothing for immediate `$()`,
/// nor for a value error of an atom-style formula).
pub(crate) fn finish_error(mut e: Error, name: Option<&str>, atom: bool) -> Error {
    let rest = match e.msg.strip_prefix(MARK) {
        Some(rest) => rest,
        None => match e.msg.strip_prefix(VALUE_MARK) {
            Some(rest) if atom => {
                e.msg = rest.to_string();
                return e;
            }
            Some(rest) => rest,
            None => return e,
        },
    };
    e.msg = match name {
        Some(n) => format!("Variable {n}: {rest}"),
        None => rest.to_string(),
    };
    e
}

/// A value: one number, or one number per selected atom (atom style only).
#[derive(Debug, Clone)]
pub enum Val {
    S(f64),
    V(Vec<f64>),
}

impl Val {
    /// The scalar, or an error when per-atom values reach an equal-style context.
    fn scalar(&self) -> Result<f64> {
        match self {
            Val::S(v) => Ok(*v),
            Val::V(_) => Err(ferr("Atom-style value in equal-style variable formula")),
        }
    }
    /// Element `i` (scalars broadcast).
    #[inline]
    pub fn at(&self, i: usize) -> f64 {
        match self {
            Val::S(v) => *v,
            Val::V(v) => v[i],
        }
    }
}

const BIG: f64 = 1.0e20;

/// Evaluation context.
pub struct Ctx<'a> {
    pub sim: &'a mut Sim,
    /// True for atom-style evaluation.
    pub atom: bool,
    /// Atom style: the local indices (ascending) of the atoms evaluated; element `k` of a
    /// [`Val::V`] belongs to atom `sel[k]`. Empty in equal style.
    pub sel: Vec<usize>,
    /// Atom style: inside a branch of a `ternary()` with a per-atom condition, where LAMMPS
    /// evaluates the formula per atom without folding constants first.
    pub lazy: bool,
}

/// `f` of every element (in place).
fn map1(a: Val, f: impl Fn(f64) -> Result<f64>) -> Result<Val> {
    match a {
        Val::S(x) => Ok(Val::S(f(x)?)),
        Val::V(mut v) => {
            for x in v.iter_mut() {
                *x = f(*x)?;
            }
            Ok(Val::V(v))
        }
    }
}

/// `f` of every element that cannot fail (in place).
fn map1_ok(a: Val, f: impl Fn(f64) -> f64) -> Val {
    match a {
        Val::S(x) => Val::S(f(x)),
        Val::V(mut v) => {
            for x in v.iter_mut() {
                *x = f(*x);
            }
            Val::V(v)
        }
    }
}

/// `f` of the elements of `a` and `b` pairwise (scalars broadcast), element by element
/// in order, stopping at the first error; written over the buffer of a per-atom operand.
fn map2(a: Val, b: Val, f: impl Fn(f64, f64) -> Result<f64>) -> Result<Val> {
    match (a, b) {
        (Val::S(x), Val::S(y)) => Ok(Val::S(f(x, y)?)),
        (Val::V(mut v), Val::S(y)) => {
            for x in v.iter_mut() {
                *x = f(*x, y)?;
            }
            Ok(Val::V(v))
        }
        (Val::S(x), Val::V(mut v)) => {
            for y in v.iter_mut() {
                *y = f(x, *y)?;
            }
            Ok(Val::V(v))
        }
        (Val::V(mut v), Val::V(w)) => {
            for (x, &y) in v.iter_mut().zip(&w) {
                *x = f(*x, y)?;
            }
            Ok(Val::V(v))
        }
    }
}

/// [`map2`] of an `f` that cannot fail: a plain loop the compiler can vectorise.
fn map2_ok(a: Val, b: Val, f: impl Fn(f64, f64) -> f64) -> Val {
    match (a, b) {
        (Val::S(x), Val::S(y)) => Val::S(f(x, y)),
        (Val::V(mut v), Val::S(y)) => {
            for x in v.iter_mut() {
                *x = f(*x, y);
            }
            Val::V(v)
        }
        (Val::S(x), Val::V(mut v)) => {
            for y in v.iter_mut() {
                *y = f(x, *y);
            }
            Val::V(v)
        }
        (Val::V(mut v), Val::V(w)) => {
            for (x, &y) in v.iter_mut().zip(&w) {
                *x = f(*x, y);
            }
            Val::V(v)
        }
    }
}

/// Whether some element of the right operand `b` of a binary operation is 0 (a
/// scalar counts only where there is an element to combine it with).
fn any_zero(a: &Val, b: &Val) -> bool {
    match (a, b) {
        (Val::V(v), Val::S(y)) => *y == 0.0 && !v.is_empty(),
        (_, Val::S(y)) => *y == 0.0,
        (_, Val::V(w)) => w.iter().any(|&y| y == 0.0),
    }
}

fn truth(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

/// LAMMPS's MYROUND: halves round up.
fn myround(a: f64) -> f64 {
    if a - a.floor() >= 0.5 {
        a.ceil()
    } else {
        a.floor()
    }
}

fn binop(op: BinOp, a: Val, b: Val, atom: bool) -> Result<Val> {
    use BinOp::*;
    let peratom = atom && (matches!(a, Val::V(_)) || matches!(b, Val::V(_)));
    Ok(match op {
        Add => map2_ok(a, b, |x, y| x + y),
        Sub => map2_ok(a, b, |x, y| x - y),
        Mul => map2_ok(a, b, |x, y| x * y),
        Div => {
            if any_zero(&a, &b) {
                return Err(verr("Divide by 0 in variable formula"));
            }
            map2_ok(a, b, |x, y| x / y)
        }
        Mod => {
            if any_zero(&a, &b) {
                return Err(verr("Modulo 0 in variable formula"));
            }
            map2_ok(a, b, |x, y| x % y)
        }
        Pow => map2(a, b, move |x, y| {
            if y == 0.0 {
                if peratom {
                    return Err(verr("Power by 0 in variable formula"));
                }
                Ok(1.0)
            } else if x == 0.0 && y < 0.0 {
                Err(verr("Invalid power expression in variable formula"))
            } else {
                Ok(x.powf(y))
            }
        })?,
        Lt => map2_ok(a, b, |x, y| truth(x < y)),
        Le => map2_ok(a, b, |x, y| truth(x <= y)),
        Gt => map2_ok(a, b, |x, y| truth(x > y)),
        Ge => map2_ok(a, b, |x, y| truth(x >= y)),
        Eq => map2_ok(a, b, |x, y| truth(x == y)),
        Ne => map2_ok(a, b, |x, y| truth(x != y)),
        And => map2_ok(a, b, |x, y| truth(x != 0.0 && y != 0.0)),
        Or => map2_ok(a, b, |x, y| truth(x != 0.0 || y != 0.0)),
        Xor => map2_ok(a, b, |x, y| truth((x == 0.0) != (y == 0.0))),
    })
}

impl<'a> Ctx<'a> {
    /// Number of atoms evaluated.
    fn nsel(&self) -> usize {
        self.sel.len()
    }

    /// Column `col` of a compute's or fix's per-atom output for the selected atoms (0 past
    /// its end); read once while a [`variable::with_scope`] is open.
    fn peratom_pick(&mut self, p: Provider, col: usize) -> Result<Val> {
        let pick = |v: &[f64], sel: &[usize]| {
            Val::V(
                sel.iter()
                    .map(|&i| v.get(i).copied().unwrap_or(0.0))
                    .collect(),
            )
        };
        if let Some(c) = &self.sim.vars.scope {
            if let Some((_, _, v)) = c.peratom.iter().find(|(q, k, _)| *q == p && *k == col) {
                return Ok(pick(v, &self.sel));
            }
        }
        let v = p.peratom(self.sim, col)?;
        let out = pick(&v, &self.sel);
        if let Some(c) = &mut self.sim.vars.scope {
            c.peratom.push((p, col, v));
        }
        Ok(out)
    }

    fn need_box(&self) -> Result<()> {
        if !self.sim.domain.box_exist {
            return Err(ferr("Variable evaluation before simulation box is defined"));
        }
        Ok(())
    }

    /// Evaluate a node. The recursion is bounded over all nested evaluations (a
    /// formula's tree, and the formulas of the variables it references).
    pub fn eval(&mut self, node: &Node) -> Result<Val> {
        if self.sim.vars.eval_depth >= MAX_EVAL_DEPTH {
            return Err(ferr("Variable formula is nested too deeply"));
        }
        self.sim.vars.eval_depth += 1;
        let r = self.eval_node(node);
        self.sim.vars.eval_depth -= 1;
        r
    }

    fn eval_node(&mut self, node: &Node) -> Result<Val> {
        match node {
            Node::Num(v) => Ok(Val::S(*v)),
            Node::Neg(a) => {
                let v = self.eval(a)?;
                Ok(map1_ok(v, |x| 0.0 - x))
            }
            Node::Not(a) => {
                let v = self.eval(a)?;
                Ok(map1_ok(v, |x| truth(x == 0.0)))
            }
            Node::Chain(first, rest) => {
                let mut acc = self.eval(first)?;
                for (op, b) in rest {
                    let y = self.eval(b)?;
                    acc = binop(*op, acc, y, self.atom)?;
                }
                Ok(acc)
            }
            Node::Math(name, args) => {
                // a math function's frame is several times a plain node's
                self.sim.vars.eval_depth += MATH_WEIGHT;
                let r = self.math(name, args);
                self.sim.vars.eval_depth -= MATH_WEIGHT;
                r
            }
            Node::Func(name, args) => self.func(name, args),
            Node::Compute { id, upper, idx } => self.compute_ref(id, *upper, idx),
            Node::Fix { id, upper, idx } => self.fix_ref(id, *upper, idx),
            Node::Var { name, idx } => self.var_ref(name, idx.as_ref()),
            Node::AtomValue { name, id } => {
                self.need_box()?;
                let tag = self.index(id)?;
                self.atom_value(name, tag)
            }
            Node::Word(w) => self.word(w),
        }
    }

    fn index(&mut self, idx: &Index) -> Result<i64> {
        match idx {
            Index::Num(n) => Ok(*n),
            Index::Var(name) => {
                if self.sim.vars.find(name).is_none() {
                    return Err(Error::new("Invalid variable name in variable formula"));
                }
                match variable::retrieve(self.sim, name)? {
                    Some(s) => {
                        let n = super::formula::atof(&s) as i64;
                        if n == 0 {
                            return Err(Error::new(
                                "Index between variable brackets must be positive",
                            ));
                        }
                        Ok(n)
                    }
                    None => Err(Error::new(
                        "Invalid variable evaluation in variable formula",
                    )),
                }
            }
        }
    }

    fn word(&mut self, w: &str) -> Result<Val> {
        if is_atom_vector(w) {
            self.need_box()?;
            if !self.atom {
                return Err(Error::new("Atom vector in equal-style variable formula"));
            }
            return self.atom_vector(w);
        }
        let c = match w {
            "PI" => Some(std::f64::consts::PI),
            "version" => Some(20250722.0),
            "yes" | "on" | "true" => Some(1.0),
            "no" | "off" | "false" => Some(0.0),
            _ => None,
        };
        if let Some(c) = c {
            return Ok(Val::S(c));
        }
        self.need_box()?;
        match crate::output::thermo::evaluate_keyword(self.sim, w)? {
            Some(v) => Ok(Val::S(v)),
            None => Err(ferr(format!(
                "Invalid thermo keyword '{w}' in variable formula"
            ))),
        }
    }

    fn atom_vector(&mut self, w: &str) -> Result<Val> {
        Ok(Val::V(self.atom_column(w, &self.sel)?))
    }

    /// Values of the per-atom property `w` for the local atoms `idx`.
    fn atom_column(&self, w: &str, idx: &[usize]) -> Result<Vec<f64>> {
        let a = &self.sim.atoms;
        if w == "mol" && !a.style.molecular {
            return Err(ferr("Variable uses atom property that isn't allocated"));
        }
        let col = |f: &dyn Fn(usize) -> f64| -> Vec<f64> { idx.iter().map(|&i| f(i)).collect() };
        let xyz = |v: &[Vec3], d: usize| -> Vec<f64> { idx.iter().map(|&i| v[i][d]).collect() };
        Ok(match w {
            "id" => idx.iter().map(|&i| a.tag[i] as f64).collect(),
            "mass" => col(&|i| a.mass_of(i)),
            "type" => idx.iter().map(|&i| a.typ[i] as f64).collect(),
            "mol" => idx.iter().map(|&i| a.molecule[i] as f64).collect(),
            "x" => xyz(&a.x, 0),
            "y" => xyz(&a.x, 1),
            "z" => xyz(&a.x, 2),
            "vx" => xyz(&a.v, 0),
            "vy" => xyz(&a.v, 1),
            "vz" => xyz(&a.v, 2),
            "fx" => xyz(&a.f, 0),
            "fy" => xyz(&a.f, 1),
            "fz" => xyz(&a.f, 2),
            _ => return Err(ferr("Variable uses atom property that isn't allocated")),
        })
    }

    /// LAMMPS needs an atom map to index per-atom values by atom ID.
    fn need_map(&self) -> Result<()> {
        let a = &self.sim.atoms;
        if !a.style.molecular && a.map_style.is_none() {
            return Err(Error::new(
                "Indexed per-atom vector in variable formula without atom map",
            ));
        }
        Ok(())
    }

    fn atom_value(&mut self, name: &str, tag: i64) -> Result<Val> {
        self.need_map()?;
        if !is_atom_vector(name) {
            return Err(ferr(format!(
                "Invalid atom vector '{name}' in variable formula"
            )));
        }
        if tag > self.sim.atoms.max_tag() {
            return Err(Error::new("Variable atom ID is too large"));
        }
        let i = match self.sim.atoms.index_of(tag) {
            Some(i) => i,
            None => return Ok(Val::S(0.0)),
        };
        Ok(Val::S(self.atom_column(name, &[i])?[0]))
    }

    fn compute_ref(&mut self, id: &str, upper: bool, idx: &[Index]) -> Result<Val> {
        self.need_box()?;
        let Some(k) = self.sim.modify.find_compute(id) else {
            return Err(ferr(format!(
                "Invalid compute ID '{id}' in variable formula"
            )));
        };
        self.provider_ref(Provider::Compute(k), upper, idx)
    }

    fn fix_ref(&mut self, id: &str, upper: bool, idx: &[Index]) -> Result<Val> {
        self.need_box()?;
        let Some(k) = self.sim.modify.find_fix(id) else {
            return Err(ferr(format!("Invalid fix ID '{id}' in variable formula")));
        };
        self.provider_ref(Provider::Fix(k), upper, idx)
    }

    /// `c_ID`, `c_ID[i]`, `C_ID[tag][col]` and the `f_` forms: the scalar, a vector
    /// element, or per-atom values (in atom style, or one atom's value by ID).
    fn provider_ref(&mut self, p: Provider, upper: bool, idx: &[Index]) -> Result<Val> {
        let kind = p.kind();
        let mut ids = Vec::new();
        for i in idx {
            ids.push(self.index(i)?);
        }
        let mismatch = || ferr(format!("Mismatched {kind} in variable formula"));
        let out_of_range = |what: &str| {
            ferr(format!(
                "Variable formula {kind} {what} is accessed out-of-range"
            ))
        };
        let atom = self.atom;
        let shape = p.shape(self.sim)?;
        if matches!(p, Provider::Compute(_)) && self.sim.update.setup_count == 0 {
            return Err(ferr(
                "Variable formula compute cannot be invoked before initialization by a run",
            ));
        }
        match (upper, ids.len()) {
            (false, 0) => {
                if atom {
                    if shape.ncols != 1 {
                        return Err(mismatch());
                    }
                    return self.peratom_pick(p, 0);
                }
                if !shape.scalar {
                    return Err(mismatch());
                }
                Ok(Val::S(p.scalar(self.sim)?))
            }
            (false, 1) => {
                let i = ids[0] as usize;
                if atom {
                    if shape.ncols < 2 {
                        return Err(mismatch());
                    }
                    if i > shape.ncols {
                        return Err(out_of_range("array"));
                    }
                    return self.peratom_pick(p, i - 1);
                }
                if shape.nvec == 0 {
                    return Err(mismatch());
                }
                if i > shape.nvec {
                    return Err(out_of_range("vector"));
                }
                Ok(Val::S(p.vector(self.sim, i - 1)?))
            }
            (false, 2) => {
                let (i, j) = (ids[0] as usize, ids[1] as usize);
                let (rows, cols) = shape.array;
                if atom || rows == 0 {
                    return Err(mismatch());
                }
                if i == 0 || j == 0 || i > rows || j > cols {
                    return Err(out_of_range("array"));
                }
                Ok(Val::S(p.array(self.sim, i - 1, j - 1)?))
            }
            (true, 1) | (true, 2) => {
                let ncols = shape.ncols;
                if ncols == 0 || (ids.len() == 1 && ncols != 1) || (ids.len() == 2 && ncols < 2) {
                    return Err(mismatch());
                }
                let col = if ids.len() == 2 { ids[1] as usize } else { 1 };
                if col > ncols {
                    return Err(out_of_range("array"));
                }
                let v = p.peratom(self.sim, col - 1)?;
                self.peratom_to_global(&v, ids[0])
            }
            _ => Err(mismatch()),
        }
    }

    /// Value of atom ID `tag` in a per-atom column (LAMMPS `peratom2global`).
    fn peratom_to_global(&self, v: &[f64], tag: i64) -> Result<Val> {
        self.need_map()?;
        if tag > self.sim.atoms.max_tag() {
            return Err(Error::new("Variable atom ID is too large"));
        }
        Ok(Val::S(
            self.sim
                .atoms
                .index_of(tag)
                .and_then(|i| v.get(i).copied())
                .unwrap_or(0.0),
        ))
    }

    fn var_ref(&mut self, name: &str, idx: Option<&Index>) -> Result<Val> {
        let kind = match self.sim.vars.find(name) {
            Some(k) => self.sim.vars.list[k].style,
            None => {
                return Err(Error::new(format!(
                    "Invalid variable reference v_{name} in variable formula"
                )))
            }
        };
        use variable::Style;
        match idx {
            None => match kind {
                Style::Internal => {
                    let k = self.sim.vars.find(name).unwrap_or(0);
                    Ok(Val::S(self.sim.vars.list[k].dvalue))
                }
                Style::Atom => {
                    if !self.atom {
                        return Err(ferr("Atom-style variable in equal-style variable formula"));
                    }
                    // evaluated for the same atoms, lazily if this is (LAMMPS inlines
                    // its tree into this one's)
                    variable::evaluate_atom_on(self.sim, name, &self.sel, self.lazy)
                }
                Style::Equal => {
                    // LAMMPS substitutes the value printed with %.15g: round to 15
                    // significant digits (exactly as printing and reading it back)
                    let k = self.sim.vars.find(name).unwrap_or(0);
                    let x = variable::compute_equal(self.sim, k)?;
                    if x.is_finite() {
                        use std::fmt::Write;
                        let mut b = crate::output::format::Stack::new();
                        if let Ok(r) = write!(b, "{x:.14e}")
                            .map_err(|_| ())
                            .and_then(|_| b.as_str().parse::<f64>().map_err(|_| ()))
                        {
                            return Ok(Val::S(r));
                        }
                    }
                    Ok(Val::S(super::formula::atof(&crate::util::fmt_g15(x))))
                }
                _ => {
                    let s = match variable::retrieve(self.sim, name)? {
                        Some(s) => s,
                        None => {
                            return Err(ferr("Invalid variable evaluation in variable formula"))
                        }
                    };
                    if !is_double(&s) {
                        return Err(ferr("Non-numeric variable value in variable formula"));
                    }
                    Ok(Val::S(super::formula::atof(&s)))
                }
            },
            Some(i) => {
                let tag = self.index(i)?;
                match kind {
                    Style::Atom => {
                        // one atom's value: LAMMPS evaluates the variable over group all
                        let v = variable::evaluate_atom(self.sim, name, 1)?;
                        self.peratom_to_global(&v, tag)
                    }
                    _ => Err(ferr("Mismatched variable in variable formula")),
                }
            }
        }
    }

    /// Atom-style `ternary(c,a,b)`, as LAMMPS evaluates its formula tree.
    ///
    /// A per-atom condition: each atom evaluates only the branch it takes (`a` runs on
    /// the atoms where `c` is nonzero, `b` on the others, a branch no atom takes not at
    /// all), inside which evaluation is lazy ([`Ctx::lazy`]).
    ///
    /// A constant condition outside such a branch is folded as LAMMPS's `collapse_tree`
    /// does before the per-atom loop: only the chosen branch is folded (its constant
    /// errors are raised, its per-atom parts are not evaluated) and, if it is not
    /// constant, the whole ternary is 0 for every atom (a LAMMPS quirk, kept). Inside a
    /// lazy branch a constant condition simply picks its branch.
    fn ternary_atom(&mut self, c: &Node, a: &Node, b: &Node) -> Result<Val> {
        let c = self.eval(c)?;
        let n = self.nsel();
        if let Val::S(cs) = c {
            let chosen = if cs != 0.0 { a } else { b };
            if self.lazy {
                return self.eval(chosen);
            }
            let full = std::mem::take(&mut self.sel);
            let r = self.eval(chosen);
            self.sel = full;
            return Ok(match r? {
                Val::S(x) => Val::S(x),
                Val::V(_) => Val::V(vec![0.0; n]),
            });
        }
        let (on, off): (Vec<usize>, Vec<usize>) = (0..n).partition(|&k| c.at(k) != 0.0);
        let full = std::mem::take(&mut self.sel);
        let lazy = std::mem::replace(&mut self.lazy, true);
        let branch = |this: &mut Self, node: &Node, part: &[usize]| -> Result<Val> {
            if part.is_empty() {
                return Ok(Val::V(Vec::new()));
            }
            this.sel = part.iter().map(|&k| full[k]).collect();
            this.eval(node)
        };
        let r = branch(self, a, &on).and_then(|va| Ok((va, branch(self, b, &off)?)));
        self.lazy = lazy;
        self.sel = full;
        let (va, vb) = r?;
        let mut out = vec![0.0; n];
        for (j, &k) in on.iter().enumerate() {
            out[k] = va.at(j);
        }
        for (j, &k) in off.iter().enumerate() {
            out[k] = vb.at(j);
        }
        Ok(Val::V(out))
    }

    fn args(&mut self, args: &[Node]) -> Result<Vec<Val>> {
        let mut v = Vec::with_capacity(args.len());
        for a in args {
            v.push(self.eval(a)?);
        }
        Ok(v)
    }

    fn math(&mut self, name: &str, args: &[Node]) -> Result<Val> {
        let bad = || ferr("Invalid math function in variable formula");
        let nargs = |n: usize| if args.len() == n { Ok(()) } else { Err(bad()) };
        let one = |f: fn(f64) -> Result<f64>, this: &mut Ctx| -> Result<Val> {
            let a = this.eval(&args[0])?;
            map1(a, f)
        };
        match name {
            "sqrt" => {
                nargs(1)?;
                one(
                    |x| {
                        if x < 0.0 {
                            Err(verr("Sqrt of negative value in variable formula"))
                        } else {
                            Ok(x.sqrt())
                        }
                    },
                    self,
                )
            }
            "exp" => {
                nargs(1)?;
                one(|x| Ok(x.exp()), self)
            }
            "ln" | "log" => {
                nargs(1)?;
                let ten = name == "log";
                let a = self.eval(&args[0])?;
                map1(a, |x| {
                    if x <= 0.0 {
                        Err(verr("Log of zero/negative value in variable formula"))
                    } else if ten {
                        Ok(x.log10())
                    } else {
                        Ok(x.ln())
                    }
                })
            }
            "abs" => {
                nargs(1)?;
                one(|x| Ok(x.abs()), self)
            }
            "sin" => {
                nargs(1)?;
                one(|x| Ok(x.sin()), self)
            }
            "cos" => {
                nargs(1)?;
                one(|x| Ok(x.cos()), self)
            }
            "tan" => {
                nargs(1)?;
                one(|x| Ok(x.tan()), self)
            }
            "asin" => {
                nargs(1)?;
                one(
                    |x| {
                        if !(-1.0..=1.0).contains(&x) {
                            Err(verr("Arcsin of invalid value in variable formula"))
                        } else {
                            Ok(x.asin())
                        }
                    },
                    self,
                )
            }
            "acos" => {
                nargs(1)?;
                one(
                    |x| {
                        if !(-1.0..=1.0).contains(&x) {
                            Err(verr("Arccos of invalid value in variable formula"))
                        } else {
                            Ok(x.acos())
                        }
                    },
                    self,
                )
            }
            "atan" => {
                nargs(1)?;
                one(|x| Ok(x.atan()), self)
            }
            "atan2" => {
                nargs(2)?;
                let v = self.args(args)?;
                let mut it = v.into_iter();
                let (a, b) = (
                    it.next().unwrap_or(Val::S(0.0)),
                    it.next().unwrap_or(Val::S(0.0)),
                );
                map2(a, b, |y, x| Ok(y.atan2(x)))
            }
            "ceil" => {
                nargs(1)?;
                one(|x| Ok(x.ceil()), self)
            }
            "floor" => {
                nargs(1)?;
                one(|x| Ok(x.floor()), self)
            }
            "round" => {
                nargs(1)?;
                one(|x| Ok(myround(x)), self)
            }
            "sign" => {
                nargs(1)?;
                one(|x| Ok(if x >= 0.0 { 1.0 } else { -1.0 }), self)
            }
            "ternary" => {
                nargs(3)?;
                if !self.atom {
                    // LAMMPS evaluates only the branch the condition picks
                    let c = self.eval(&args[0])?.scalar()?;
                    let chosen = if c != 0.0 { &args[1] } else { &args[2] };
                    return Ok(Val::S(self.eval(chosen)?.scalar()?));
                }
                self.ternary_atom(&args[0], &args[1], &args[2])
            }
            "random" | "normal" => {
                nargs(3)?;
                let v = self.args(args)?;
                let lo = v[0].clone();
                let hi = v[1].clone();
                let seed = v[2].scalar().map_err(|_| bad())? as i64;
                if name == "normal" {
                    if let Val::S(s) = hi {
                        if s < 0.0 {
                            return Err(bad());
                        }
                    }
                }
                let atom = self.atom;
                let n = self.nsel();
                if atom && n == 0 {
                    // LAMMPS draws (and seeds its generator) only for evaluated atoms
                    return Ok(Val::V(Vec::new()));
                }
                let vars = &mut self.sim.vars;
                let slot = if atom {
                    &mut vars.random_atom
                } else {
                    &mut vars.random_equal
                };
                if slot.is_none() {
                    if seed <= 0 {
                        return Err(bad());
                    }
                    *slot = Some(crate::system::random::RanMars::new(seed)?);
                }
                let rng = slot.as_mut().ok_or_else(bad)?;
                let mut draw = |i: usize| {
                    if name == "random" {
                        rng.uniform() * (hi.at(i) - lo.at(i)) + lo.at(i)
                    } else {
                        lo.at(i) + hi.at(i) * rng.gaussian()
                    }
                };
                if atom {
                    Ok(Val::V((0..n).map(&mut draw).collect()))
                } else {
                    Ok(Val::S(draw(0)))
                }
            }
            _ => self.time_function(name, args),
        }
    }

    /// Functions of the timestep: ramp, stagger, logfreq*, stride*, vdisplace, swiggle,
    /// cwiggle.
    fn time_function(&mut self, name: &str, args: &[Node]) -> Result<Val> {
        let bad = || ferr("Invalid math function in variable formula");
        let v = self.args(args)?;
        let u = &self.sim.update;
        let step = u.ntimestep;
        let need = |n: usize| if v.len() == n { Ok(()) } else { Err(bad()) };
        let s = |k: usize| v[k].scalar();
        let iv = |k: usize| -> Result<i64> { Ok(v[k].scalar()? as i64) };
        let maxbig = i64::MAX as f64;
        match name {
            "ramp" => {
                need(2)?;
                if !u.running {
                    return Ok(v[0].clone());
                }
                let mut delta = (step - u.beginstep) as f64;
                if delta != 0.0 && u.beginstep != u.endstep {
                    delta /= (u.endstep - u.beginstep) as f64;
                }
                map2(v[0].clone(), v[1].clone(), |a, b| Ok(a + delta * (b - a)))
            }
            "stagger" => {
                need(2)?;
                let (a, b) = (iv(0)?, iv(1)?);
                if a <= 0 || b <= 0 || a <= b {
                    return Err(bad());
                }
                let lower = step / a * a;
                let delta = step - lower;
                Ok(Val::S(if delta < b { lower + b } else { lower + a } as f64))
            }
            "logfreq" => {
                need(3)?;
                let (a, b, c) = (iv(0)?, iv(1)?, iv(2)?);
                if a <= 0 || b <= 0 || c <= 0 || b >= c {
                    return Err(bad());
                }
                if step < a {
                    return Ok(Val::S(a as f64));
                }
                let mut lower = a;
                while let Some(next) = c.checked_mul(lower).filter(|&n| step >= n) {
                    lower = next;
                }
                let multiple = step / lower;
                Ok(Val::S(if multiple < b {
                    ((multiple + 1) * lower) as f64
                } else {
                    (lower * c) as f64
                }))
            }
            "logfreq2" => {
                need(3)?;
                let (a, b, c) = (iv(0)?, iv(1)?, iv(2)?);
                if a <= 0 || b <= 0 || c <= 0 {
                    return Err(bad());
                }
                if step < a {
                    return Ok(Val::S(a as f64));
                }
                let mut value = a as f64;
                let mut delta = a as f64 * (c as f64 - 1.0) / b as f64;
                if delta <= 0.0 {
                    return Err(bad());
                }
                let mut count = 0i64;
                while step as f64 >= value {
                    value += delta;
                    count += 1;
                    if count % b == 0 {
                        delta *= c as f64;
                    }
                }
                Ok(Val::S(value.ceil()))
            }
            "logfreq3" => {
                need(3)?;
                let (a, b, c) = (iv(0)?, iv(1)?, iv(2)?);
                if a <= 0 || b <= 1 || c <= 0 || c - a + 1 < b {
                    return Err(bad());
                }
                let mut value = a as f64;
                if step >= a {
                    let mut logsp = a as f64;
                    let factor = (c as f64 / a as f64).powf(1.0 / (b - 1) as f64);
                    let mut linsp = a;
                    while step as f64 >= value {
                        logsp *= factor;
                        linsp += 1;
                        if linsp as f64 > logsp {
                            value = linsp as f64;
                        } else {
                            value = logsp.ceil() - ((logsp.ceil() as i64 - 1) / c) as f64;
                        }
                    }
                }
                if step > c {
                    return Err(Error::new("Calls to variable exceeded limit"));
                }
                Ok(Val::S(value))
            }
            "stride" => {
                need(3)?;
                let (a, b, c) = (iv(0)?, iv(1)?, iv(2)?);
                if a < 0 || b < 0 || c <= 0 || a > b {
                    return Err(bad());
                }
                let value = if step < a {
                    a as f64
                } else if step < b {
                    let v = a + ((step - a) / c) * c + c;
                    if v > b {
                        maxbig
                    } else {
                        v as f64
                    }
                } else {
                    maxbig
                };
                Ok(Val::S(value))
            }
            "stride2" => {
                need(6)?;
                let (a, b, c) = (iv(0)?, iv(1)?, iv(2)?);
                let (d, e, f) = (iv(3)?, iv(4)?, iv(5)?);
                if a < 0 || b < 0 || c <= 0 || a > b || d < 0 || e < 0 || f <= 0 || d > e {
                    return Err(bad());
                }
                if d < a || e > b {
                    return Err(bad());
                }
                let istep: f64 = if step < a {
                    a as f64
                } else if step < b {
                    if step < d || step > e {
                        let mut is = a + ((step - a) / c) * c + c;
                        if step < d && is > d {
                            is = d;
                        }
                        is as f64
                    } else {
                        let is = d + ((step - d) / f) * f + f;
                        if is > e {
                            let is2 = a + ((e - a) / c) * c + c;
                            if is2 > b {
                                maxbig
                            } else {
                                is2 as f64
                            }
                        } else {
                            is as f64
                        }
                    }
                } else {
                    maxbig
                };
                Ok(Val::S(istep))
            }
            "vdisplace" => {
                if v.len() != 2 {
                    return Err(ferr(
                        "Invalid vdisplace function in variable formula: must have 2 arguments",
                    ));
                }
                let delta = (step - u.beginstep) as f64 * u.dt;
                map2(v[0].clone(), v[1].clone(), |a, b| Ok(a + b * delta))
            }
            "swiggle" | "cwiggle" => {
                if v.len() != 3 {
                    return Err(ferr(format!(
                        "Invalid {name} function in variable formula: must have 3 arguments"
                    )));
                }
                let period = s(2)?;
                if period == 0.0 {
                    return Err(ferr(format!(
                        "Invalid {name}(x,y,z) function in variable formula: z must be > 0"
                    )));
                }
                let arg = 2.0 * std::f64::consts::PI / period * (step - u.beginstep) as f64 * u.dt;
                let sw = name == "swiggle";
                map2(v[0].clone(), v[1].clone(), |a, b| {
                    Ok(if sw {
                        a + b * arg.sin()
                    } else {
                        a + b * (1.0 - arg.cos())
                    })
                })
            }
            _ => Err(bad()),
        }
    }

    fn func(&mut self, name: &str, args: &[String]) -> Result<Val> {
        match name {
            "count" | "mass" | "charge" | "xcm" | "vcm" | "fcm" | "bound" | "gyration" | "ke"
            | "angmom" | "torque" | "inertia" | "omega" => self.group_function(name, args),
            "sum" | "min" | "max" | "ave" | "trap" | "slope" => self.special(name, args),
            "gmask" | "rmask" | "grmask" => self.mask_function(name, args),
            "is_defined" | "is_file" | "is_active" | "is_available" | "extract_setting" => {
                self.feature(name, args)
            }
            _ => Err(ferr(format!(
                "Invalid math/group/special/feature function '{name}()' in variable formula"
            ))),
        }
    }

    fn group_bit(&self, g: &str) -> Result<u32> {
        match self.sim.groups.find(g) {
            Some(k) => Ok(crate::system::Groups::bit(k)),
            None => Err(ferr(format!(
                "Group {g} in variable formula does not exist"
            ))),
        }
    }

    /// The region, its motion variables evaluated for this step (`Region::prematch`).
    fn region(&mut self, r: &str) -> Result<std::sync::Arc<dyn crate::styles::region::Region>> {
        let reg = self
            .sim
            .regions
            .find(r)
            .ok_or_else(|| ferr(format!("Region {r} in variable formula does not exist")))?;
        crate::styles::region::prematch(self.sim, &reg)?;
        Ok(reg)
    }

    /// Local atom indices in the group (and region, if given).
    fn members(&mut self, bit: u32, region: Option<&str>) -> Result<Vec<usize>> {
        let reg = match region {
            Some(r) => Some(self.region(r)?),
            None => None,
        };
        let a = &self.sim.atoms;
        Ok((0..a.len())
            .filter(|&i| a.mask[i] & bit != 0)
            .filter(|&i| reg.as_ref().map(|r| r.matches(&a.x[i])).unwrap_or(true))
            .collect())
    }

    fn check_mass(&self) -> Result<()> {
        let a = &self.sim.atoms;
        if (1..=a.ntypes).any(|t| !a.mass_set.get(t).copied().unwrap_or(false)) {
            return Err(Error::new("Not all per-type masses are set"));
        }
        Ok(())
    }

    fn group_function(&mut self, name: &str, args: &[String]) -> Result<Val> {
        let bit = self.group_bit(&args[0])?;
        let errm = || ferr(format!("Invalid {name}() function in variable formula"));
        // Number of leading non-region arguments.
        let fixed = match name {
            "count" | "mass" | "charge" | "gyration" | "ke" => 1,
            _ => 2,
        };
        if args.len() != fixed && args.len() != fixed + 1 {
            return Err(errm());
        }
        let region = if args.len() == fixed + 1 {
            Some(args[fixed].as_str())
        } else {
            None
        };
        let m = self.members(bit, region)?;
        let a = &self.sim.atoms;
        let dom = &self.sim.domain;
        let masstotal: f64 = m.iter().map(|&i| a.mass_of(i)).sum();
        let dim = |s: &str| match s {
            "x" => Ok(0),
            "y" => Ok(1),
            "z" => Ok(2),
            _ => Err(errm()),
        };
        let xcm = || -> Vec3 {
            let mut c = Vec3::zeros();
            for &i in &m {
                c += dom.unmap(&a.x[i], &a.image[i]) * a.mass_of(i);
            }
            if masstotal > 0.0 {
                c /= masstotal;
            }
            c
        };
        let value = match name {
            "count" => m.len() as f64,
            "mass" => masstotal,
            "charge" => 0.0,
            "xcm" => {
                self.check_mass()?;
                xcm()[dim(&args[1])?]
            }
            "vcm" => {
                self.check_mass()?;
                let d = dim(&args[1])?;
                let mut p: f64 = m.iter().map(|&i| a.v[i][d] * a.mass_of(i)).sum();
                if masstotal > 0.0 {
                    p /= masstotal;
                }
                p
            }
            "fcm" => {
                let d = dim(&args[1])?;
                m.iter().map(|&i| a.f[i][d]).sum()
            }
            "bound" => {
                let (d, upper) = match args[1].as_str() {
                    "xmin" => (0, false),
                    "xmax" => (0, true),
                    "ymin" => (1, false),
                    "ymax" => (1, true),
                    "zmin" => (2, false),
                    "zmax" => (2, true),
                    _ => return Err(errm()),
                };
                if upper {
                    m.iter().map(|&i| a.x[i][d]).fold(-BIG, f64::max)
                } else {
                    m.iter().map(|&i| a.x[i][d]).fold(BIG, f64::min)
                }
            }
            "gyration" => {
                self.check_mass()?;
                let c = xcm();
                let rg: f64 = m
                    .iter()
                    .map(|&i| (dom.unmap(&a.x[i], &a.image[i]) - c).norm_squared() * a.mass_of(i))
                    .sum();
                if masstotal > 0.0 {
                    (rg / masstotal).sqrt()
                } else {
                    0.0
                }
            }
            "ke" => {
                let s: f64 = m
                    .iter()
                    .map(|&i| a.v[i].norm_squared() * a.mass_of(i))
                    .sum();
                0.5 * self.sim.units.mvv2e * s
            }
            _ => {
                return Err(Error::new(format!(
                    "Group function {name}() in variable formula is not supported by rlmp"
                )))
            }
        };
        Ok(Val::S(value))
    }

    fn special(&mut self, name: &str, args: &[String]) -> Result<Val> {
        if args.len() != 1 {
            return Err(ferr(format!(
                "Invalid special function {name}() in variable formula"
            )));
        }
        let arg = args[0].as_str();
        let vec: Vec<f64> = if let Some(id) = arg.strip_prefix("c_") {
            if id.contains('[') {
                return Err(Error::new(format!(
                    "Special function {name}() of a compute array column is not supported by rlmp"
                )));
            }
            let k = match self.sim.modify.find_compute(id) {
                Some(k) => k,
                None => {
                    return Err(ferr(format!(
                        "Invalid compute ID '{id}' in variable formula"
                    )))
                }
            };
            let n = with_compute(self.sim, k, |c, _| Ok(c.size_vector()))?;
            if n == 0 {
                return Err(ferr("Mismatched compute in variable formula"));
            }
            let mut v = Vec::with_capacity(n);
            for i in 0..n {
                v.push(with_compute(self.sim, k, |c, s| c.vector(s, i))?);
            }
            v
        } else if let Some(id) = arg.strip_prefix("f_") {
            if id.contains('[') {
                return Err(Error::new(format!(
                    "Special function {name}() of a fix array column is not supported by rlmp"
                )));
            }
            let k = match self.sim.modify.find_fix(id) {
                Some(k) => k,
                None => return Err(ferr(format!("Invalid fix ID '{id}' in variable formula"))),
            };
            let n = with_fix(self.sim, k, |f, _| Ok(f.size_vector()))?;
            if n == 0 {
                return Err(ferr("Mismatched fix in variable formula"));
            }
            let mut v = Vec::with_capacity(n);
            for i in 0..n {
                v.push(with_fix(self.sim, k, |f, s| f.compute_vector(s, i))?);
            }
            v
        } else {
            return Err(ferr(format!(
                "Invalid special function {name}() in variable formula"
            )));
        };
        let n = vec.len();
        let value = match name {
            "sum" => vec.iter().sum(),
            "min" => vec.iter().copied().fold(BIG, f64::min),
            "max" => vec.iter().copied().fold(-BIG, f64::max),
            "ave" => vec.iter().sum::<f64>() / n as f64,
            "trap" => vec
                .iter()
                .enumerate()
                .map(|(i, &x)| if i == 0 || i == n - 1 { 0.5 * x } else { x })
                .sum(),
            _ => {
                // slope: least-squares slope against the index
                let nf = n as f64;
                let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
                for (i, &y) in vec.iter().enumerate() {
                    let x = i as f64;
                    sx += x;
                    sy += y;
                    sxx += x * x;
                    sxy += x * y;
                }
                let denom = nf * sxx - sx * sx;
                if denom == 0.0 {
                    0.0
                } else {
                    (nf * sxy - sx * sy) / denom
                }
            }
        };
        Ok(Val::S(value))
    }

    fn mask_function(&mut self, name: &str, args: &[String]) -> Result<Val> {
        if !self.atom {
            let cap = format!("{}{}", name[..1].to_uppercase(), &name[1..]);
            return Err(ferr(format!(
                "{cap} function in equal-style variable formula"
            )));
        }
        let want = if name == "grmask" { 2 } else { 1 };
        if args.len() != want {
            return Err(ferr("Invalid special function in variable formula"));
        }
        let (bit, reg) = match name {
            "gmask" => (Some(self.group_bit(&args[0])?), None),
            "rmask" => (None, Some(self.region(&args[0])?)),
            _ => (
                Some(self.group_bit(&args[0])?),
                Some(self.region(&args[1])?),
            ),
        };
        let a = &self.sim.atoms;
        Ok(Val::V(
            self.sel
                .iter()
                .map(|&i| {
                    let g = bit.map(|b| a.mask[i] & b != 0).unwrap_or(true);
                    let r = reg.as_ref().map(|r| r.matches(&a.x[i])).unwrap_or(true);
                    truth(g && r)
                })
                .collect(),
        ))
    }

    fn feature(&mut self, name: &str, args: &[String]) -> Result<Val> {
        match name {
            "is_file" => {
                if args.len() != 1 {
                    return Err(ferr("Invalid is_file() function in variable formula"));
                }
                Ok(Val::S(truth(std::fs::File::open(&args[0]).is_ok())))
            }
            "is_defined" => {
                if args.len() != 2 {
                    return Err(ferr("Invalid is_defined() function in variable formula"));
                }
                let id = args[1].as_str();
                let s = &*self.sim;
                let yes = match args[0].as_str() {
                    "compute" => s.modify.find_compute(id).is_some(),
                    "fix" => s.modify.find_fix(id).is_some(),
                    "group" => s.groups.find(id).is_some(),
                    "region" => s.regions.find(id).is_some(),
                    "variable" => s.vars.find(id).is_some(),
                    other => {
                        return Err(Error::new(format!(
                            "is_defined({other},...) in variable formula is not supported by rlmp"
                        )))
                    }
                };
                Ok(Val::S(truth(yes)))
            }
            _ => Err(Error::new(format!(
                "Feature function {name}() in variable formula is not supported by rlmp"
            ))),
        }
    }
}

/// How many `random()`/`normal()` draws one atom's evaluation of `node` can make, counting
/// the atom-style variables it references (LAMMPS inlines their trees), stopping at 2.
/// `seen` holds the variables being looked into (a circular reference counts no further).
pub(crate) fn random_draws(sim: &Sim, node: &Node, seen: &mut Vec<String>) -> usize {
    let sum = |nodes: &[&Node], seen: &mut Vec<String>| {
        nodes
            .iter()
            .fold(0, |n, c| (n + random_draws(sim, c, seen)).min(2))
    };
    match node {
        Node::Neg(a) | Node::Not(a) => random_draws(sim, a, seen),
        Node::Chain(a, rest) => {
            let nodes: Vec<&Node> = std::iter::once(&**a)
                .chain(rest.iter().map(|(_, n)| n))
                .collect();
            sum(&nodes, seen)
        }
        Node::Math(name, args) => {
            let own = usize::from(matches!(name.as_str(), "random" | "normal"));
            (own + sum(&args.iter().collect::<Vec<_>>(), seen)).min(2)
        }
        Node::Var { name, idx: None } => {
            let Some(k) = sim.vars.find(name) else {
                return 0;
            };
            let v = &sim.vars.list[k];
            if v.style != variable::Style::Atom || seen.contains(name) {
                return 0;
            }
            let inner = match v.parsed_formula() {
                Some(n) => n.clone(),
                None => match super::formula::parse(&v.data[0]) {
                    Ok(n) => std::sync::Arc::new(n),
                    Err(_) => return 0,
                },
            };
            seen.push(name.clone());
            let n = random_draws(sim, &inner, seen);
            seen.pop();
            n
        }
        _ => 0,
    }
}

/// Whether `node` evaluates to the same value whenever the simulation has not changed
/// (see [`variable::pure_var`]); `var` answers for the variables it references.
pub(crate) fn pure_node(sim: &Sim, node: &Node, var: &mut dyn FnMut(&Sim, &str) -> bool) -> bool {
    let index = |i: &Index, var: &mut dyn FnMut(&Sim, &str) -> bool| match i {
        Index::Num(_) => true,
        Index::Var(n) => var(sim, n),
    };
    match node {
        Node::Num(_) => true,
        // the timers change from one evaluation to the next
        Node::Word(w) => !matches!(w.as_str(), "cpu" | "cpuremain"),
        Node::Neg(a) | Node::Not(a) => pure_node(sim, a, var),
        Node::Chain(a, rest) => {
            pure_node(sim, a, var) && rest.iter().all(|(_, b)| pure_node(sim, b, var))
        }
        Node::Math(name, args) => {
            !matches!(name.as_str(), "random" | "normal")
                && args.iter().all(|a| pure_node(sim, a, var))
        }
        Node::Var { name, idx } => var(sim, name) && idx.as_ref().is_none_or(|i| index(i, var)),
        Node::AtomValue { id, .. } => index(id, var),
        Node::Compute { id, idx, .. } => {
            idx.iter().all(|i| index(i, var))
                && sim.modify.find_compute(id).is_some_and(|k| {
                    sim.modify.computes[k]
                        .compute
                        .as_ref()
                        .is_some_and(|c| c.pure(sim))
                })
        }
        Node::Fix { .. } | Node::Func(..) => false,
    }
}

/// Names usable as per-atom values (`x`, `vx[3]`, ...).
pub fn is_atom_vector(w: &str) -> bool {
    matches!(
        w,
        "id" | "mass"
            | "type"
            | "mol"
            | "radius"
            | "q"
            | "x"
            | "y"
            | "z"
            | "vx"
            | "vy"
            | "vz"
            | "fx"
            | "fy"
            | "fz"
    )
}

/// LAMMPS `utils::is_double`: an optional sign, digits with at most one dot, an optional
/// exponent (also accepts inf/nan as printed by `%g`).
pub fn is_double(s: &str) -> bool {
    let t = s.trim();
    if t.is_empty() {
        return false;
    }
    let lower = t.to_ascii_lowercase();
    let body = lower.trim_start_matches(['+', '-']);
    if body == "inf" || body == "nan" {
        return true;
    }
    t.parse::<f64>().is_ok()
        && t.chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '+' | '-' | '.' | 'e' | 'E'))
}
