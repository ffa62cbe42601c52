//! Variables (LAMMPS's `Variable` class): the `variable` command's styles, `next`,
//! `retrieve` (the text substituted for `${name}`), and equal/atom-style evaluation.
//!
//! The three functions [`kind`], [`evaluate_equal`] and [`evaluate_atom`] are shared API
//! used by fixes and other commands; keep their signatures.

use super::eval::{finish_error, random_draws, Ctx, Val};
use super::formula::{self, Node};
use crate::bail;
use crate::error::{Error, Result};
use crate::sim::Sim;
use crate::system::random::RanMars;
use std::collections::HashMap;
use std::sync::Arc;

/// Variable styles (data lives in [`Var`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Index,
    Loop,
    World,
    Universe,
    ULoop,
    String,
    Getenv,
    File,
    Format,
    Equal,
    Atom,
    Internal,
}

/// One variable.
#[derive(Debug, Clone)]
pub struct Var {
    pub name: String,
    pub style: Style,
    /// Strings: index/world/universe values, the string, the formula, the getenv name,
    /// the file's values, or (format) the variable name and the format.
    pub data: Vec<String>,
    /// Current value index (0-based) for index/loop/universe/uloop/file.
    pub which: usize,
    /// Number of values (for loop: the last value N).
    pub num: usize,
    /// Zero-padding width for loop/uloop with `pad`.
    pub pad: usize,
    /// Value of an internal-style variable.
    pub dvalue: f64,
    in_progress: bool,
    /// The parsed formula of an equal- or atom-style variable (`data[0]`), once it has
    /// been evaluated; cleared when the variable is redefined ([`Var::set_data`]).
    parsed: Option<Arc<Node>>,
    /// [`random_draws`] of the formula, with the [`Variables::generation`] it was found
    /// in (it depends on the definitions of the variables the formula references).
    draws: Option<(u64, usize)>,
}

impl Var {
    fn new(name: &str, style: Style, data: Vec<String>) -> Var {
        let num = data.len();
        Var {
            name: name.to_string(),
            style,
            data,
            which: 0,
            num,
            pad: 0,
            dvalue: 0.0,
            in_progress: false,
            parsed: None,
            draws: None,
        }
    }

    /// The parsed formula, once the variable has been evaluated.
    pub(crate) fn parsed_formula(&self) -> Option<&Arc<Node>> {
        self.parsed.as_ref()
    }

    /// Redefine the variable's strings (and forget its parsed formula).
    pub fn set_data(&mut self, data: Vec<String>) {
        self.data = data;
        self.parsed = None;
        self.draws = None;
    }
}

/// What the evaluations inside one [`with_scope`] share: nothing the simulation's state
/// decides changes while it is open, so a value read or computed once is valid for all.
#[derive(Default)]
pub(crate) struct Scope {
    /// Which scope this is: a number unique to each opening ([`scope_serial`]).
    serial: u64,
    /// The per-atom columns of the computes and fixes read (provider, column, values for
    /// every local atom), read once.
    pub(crate) peratom: Vec<(crate::styles::modify::Provider, usize, Vec<f64>)>,
    /// Values of atom-style variables already evaluated (name, lazy, selection, value):
    /// only those whose evaluation draws no random numbers and invokes only computes that
    /// draw none either ([`pure_var`]), so that evaluating them again could only give the
    /// same bits.
    memo: Vec<(String, bool, Vec<usize>, Val)>,
    /// Values of pure equal-style variables already evaluated (name, full-precision
    /// value).
    equal: Vec<(String, f64)>,
    /// [`pure_var`] of the variables asked about.
    pure: Vec<(String, bool)>,
    /// The local atoms of the groups asked about ([`group_members`]).
    members: Vec<(u32, Arc<[usize]>)>,
}

/// Run `f` with a [`Scope`] open (or inside the one already open): for a group of
/// evaluations between which the simulation does not change (the components of one
/// fix's force, the inputs of one sample), so that they share the per-atom columns of
/// computes and the atom-style variables they have in common.
pub fn with_scope<T>(sim: &mut Sim, f: impl FnOnce(&mut Sim) -> Result<T>) -> Result<T> {
    if sim.vars.scope.is_some() {
        return f(sim);
    }
    sim.vars.scopes += 1;
    sim.vars.scope = Some(Scope {
        serial: sim.vars.scopes,
        ..Default::default()
    });
    let r = f(sim);
    sim.vars.scope = None;
    r
}

/// The open [`with_scope`]'s number (unique to each opening), `None` outside one: a
/// compute may keep a value it computed inside a scope for the rest of that scope,
/// where nothing the simulation's state decides changes, as long as it is pure
/// ([`crate::styles::compute::Compute::pure`]).
pub fn scope_serial(sim: &Sim) -> Option<u64> {
    sim.vars.scope.as_ref().map(|s| s.serial)
}

/// Most formulas the parse cache holds before it starts over (immediate `$()` formulas
/// of a looping deck can have a new text each time).
const MAX_PARSED: usize = 4096;

/// The parsed formula `text`, from the cache when it was parsed before.
pub(crate) fn parsed(
    sim: &mut Sim,
    text: &str,
) -> std::result::Result<Arc<Node>, formula::ParseError> {
    if let Some(n) = sim.vars.parsed.get(text) {
        return Ok(n.clone());
    }
    let n = Arc::new(formula::parse(text)?);
    if sim.vars.parsed.len() >= MAX_PARSED {
        sim.vars.parsed.clear();
    }
    sim.vars.parsed.insert(text.to_string(), n.clone());
    Ok(n)
}

/// The parsed formula of the equal- or atom-style variable at index `k`.
fn var_node(sim: &mut Sim, k: usize) -> std::result::Result<Arc<Node>, formula::ParseError> {
    if let Some(n) = &sim.vars.list[k].parsed {
        return Ok(n.clone());
    }
    let text = sim.vars.list[k].data[0].clone();
    let n = parsed(sim, &text)?;
    sim.vars.list[k].parsed = Some(n.clone());
    Ok(n)
}

/// Whether evaluating variable `name` can only give the same value again while the
/// simulation does not change: no `random()`/`normal()` in its formula or in those of
/// the variables it references, no fix references and group/region functions, and
/// only computes that say they are pure ([`crate::styles::compute::Compute::pure`]).
pub fn pure_var(sim: &Sim, name: &str) -> bool {
    pure_var_in(sim, name, &mut Vec::new(), &mut Vec::new())
}

/// [`pure_var`]; `seen`: the variables being looked into (a circular reference is not
/// pure), `known`: the answers found so far.
fn pure_var_in(
    sim: &Sim,
    name: &str,
    seen: &mut Vec<String>,
    known: &mut Vec<(String, bool)>,
) -> bool {
    if let Some((_, p)) = known.iter().find(|(n, _)| n == name) {
        return *p;
    }
    let Some(v) = sim.vars.get(name) else {
        return false;
    };
    let p = match v.style {
        Style::Equal | Style::Atom => {
            if seen.iter().any(|s| s == name) {
                return false;
            }
            let node = match &v.parsed {
                Some(n) => n.clone(),
                None => match formula::parse(&v.data[0]) {
                    Ok(n) => Arc::new(n),
                    Err(_) => return false,
                },
            };
            seen.push(name.to_string());
            let p =
                super::eval::pure_node(sim, &node, &mut |sim, n| pure_var_in(sim, n, seen, known));
            seen.pop();
            p
        }
        Style::Format => match v.data.first() {
            Some(t) => pure_var_in(sim, t, seen, known),
            None => false,
        },
        _ => true,
    };
    known.push((name.to_string(), p));
    p
}

/// [`pure_var`], the answers remembered in the open scope.
fn pure_in_scope(sim: &mut Sim, name: &str) -> bool {
    let mut known = match &mut sim.vars.scope {
        Some(sc) => std::mem::take(&mut sc.pure),
        None => Vec::new(),
    };
    let p = pure_var_in(sim, name, &mut Vec::new(), &mut known);
    if let Some(sc) = &mut sim.vars.scope {
        sc.pure = known;
    }
    p
}

/// The variable table, in definition order.
#[derive(Default)]
pub struct Variables {
    pub list: Vec<Var>,
    /// RNG of `random()`/`normal()` in equal-style formulas (seeded on first use).
    pub random_equal: Option<RanMars>,
    /// RNG of `random()`/`normal()` in atom-style formulas.
    pub random_atom: Option<RanMars>,
    /// Parsed formulas by their text (a formula is parsed once; a redefined variable has
    /// a new text, so the cache never needs invalidating).
    pub(crate) parsed: HashMap<String, Arc<Node>>,
    /// While a group of evaluations runs in which the simulation's state cannot change
    /// (see [`with_scope`]): what they can share.
    pub(crate) scope: Option<Scope>,
    /// Scopes opened so far (the last one's [`scope_serial`]).
    scopes: u64,
    /// Next value index handed out to universe/uloop variables by `next`.
    pub uloop_next: usize,
    /// Counts the changes of the variable table (a variable defined, redefined, deleted
    /// or advanced), for what is remembered about formulas that reference others.
    pub generation: u64,
    /// Depth of formula evaluation, counted across variables that reference
    /// variables (bounded: see [`super::eval::MAX_EVAL_DEPTH`]).
    pub eval_depth: usize,
}

impl Variables {
    /// Index of variable `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.list.iter().position(|v| v.name == name)
    }

    /// The variable called `name`.
    pub fn get(&self, name: &str) -> Option<&Var> {
        self.list.iter().find(|v| v.name == name)
    }

    /// Add a universe/uloop variable: all of them must have the same number of values,
    /// and the shared "next available value" counter restarts (LAMMPS rewrites its
    /// `tmp.lammps.variable` file; one partition here, so the counter is kept in memory).
    fn add_universe(&mut self, v: Var) -> Result<()> {
        let same = self
            .list
            .iter()
            .filter(|o| matches!(o.style, Style::Universe | Style::ULoop))
            .all(|o| o.num == v.num);
        if !same {
            bail!("All universe/uloop variables must have same # of values");
        }
        self.uloop_next = 1;
        self.list.push(v);
        Ok(())
    }

    fn remove(&mut self, k: usize) {
        self.generation += 1;
        self.list.remove(k);
    }

    /// Define an index variable from the command line (`-var name v1 v2 ...`).
    pub fn set_index(&mut self, name: &str, values: &[String]) -> Result<()> {
        self.generation += 1;
        if values.is_empty() {
            bail!("Illegal variable index command: missing argument(s)");
        }
        check_name(name)?;
        if self.find(name).is_none() {
            self.list
                .push(Var::new(name, Style::Index, values.to_vec()));
        }
        Ok(())
    }
}

/// Style of a variable as other commands need to know it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarKind {
    /// equal, internal, and the string-like styles whose value is a number.
    Equal,
    /// atom style (per-atom values).
    Atom,
    /// index/loop/string/format/getenv... (text).
    Text,
}

/// Kind of variable `name`, or None when undefined.
pub fn kind(sim: &Sim, name: &str) -> Option<VarKind> {
    sim.vars.get(name).map(|v| match v.style {
        Style::Equal | Style::Internal => VarKind::Equal,
        Style::Atom => VarKind::Atom,
        _ => VarKind::Text,
    })
}

fn check_name(name: &str) -> Result<()> {
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        bail!("Variable name '{name}' must have only letters, numbers, or underscores");
    }
    Ok(())
}

fn expect_args(args: &[String], n: usize) -> Result<()> {
    if args.len() != n {
        bail!(
            "Illegal variable command: expected {n} arguments but found {}",
            args.len()
        );
    }
    Ok(())
}

/// The `variable` command.
pub fn set(sim: &mut Sim, args: &[String]) -> Result<()> {
    sim.vars.generation += 1;
    if args.len() < 2 {
        bail!("Illegal variable command: missing argument(s)");
    }
    let name = args[0].as_str();
    let style = args[1].as_str();
    let existing = sim.vars.find(name);
    let styles: Vec<Style> = sim.vars.list.iter().map(|v| v.style).collect();
    let redefine = |want: Style| -> Result<Option<usize>> {
        match existing {
            Some(k) if styles[k] != want => {
                bail!("Cannot redefine variable {name} with a different style")
            }
            other => Ok(other),
        }
    };
    match style {
        "delete" => {
            if args.len() != 2 {
                bail!(
                    "Illegal variable delete command: expected 2 arguments but found {}",
                    args.len()
                );
            }
            if let Some(k) = existing {
                sim.vars.remove(k);
            }
            return Ok(());
        }
        "index" | "world" | "universe" => {
            if args.len() < 3 {
                bail!("Illegal variable {style} command: missing argument(s)");
            }
            if existing.is_some() {
                return Ok(());
            }
            check_name(name)?;
            if style == "world" && args.len() != 3 {
                bail!("World variable count doesn't match # of partitions");
            }
            let st = match style {
                "index" => Style::Index,
                "world" => Style::World,
                _ => Style::Universe,
            };
            let v = Var::new(name, st, args[2..].to_vec());
            if st == Style::Universe {
                sim.vars.add_universe(v)?;
            } else {
                sim.vars.list.push(v);
            }
        }
        "loop" | "uloop" => {
            if args.len() < 3 {
                bail!("Illegal variable {style} command: missing argument(s)");
            }
            if existing.is_some() {
                return Ok(());
            }
            check_name(name)?;
            let n = args.len();
            let has_pad = args[n - 1] == "pad";
            let nnum = if has_pad { n - 3 } else { n - 2 };
            let (first, last) = match (style, nnum) {
                (_, 1) => {
                    let last = crate::util::inumeric32(&args[2])?;
                    if last <= 0 {
                        bail!("Invalid variable {style} argument: {last}");
                    }
                    (1, last)
                }
                ("loop", 2) => {
                    let first = crate::util::inumeric32(&args[2])?;
                    let last = crate::util::inumeric32(&args[3])?;
                    if first > last || last < 0 {
                        bail!("Illegal variable loop command: {first} > {last}");
                    }
                    (first, last)
                }
                _ => bail!("Illegal variable {style} command: too many arguments"),
            };
            let mut v = Var::new(
                name,
                if style == "loop" {
                    Style::Loop
                } else {
                    Style::ULoop
                },
                vec![],
            );
            v.num = last as usize;
            v.which = (first - 1).max(0) as usize;
            v.pad = if has_pad { last.to_string().len() } else { 0 };
            if v.style == Style::ULoop {
                sim.vars.add_universe(v)?;
            } else {
                sim.vars.list.push(v);
            }
        }
        "string" => {
            expect_args(args, 3)?;
            let value = super::lexer::substitute(sim, &args[2], true)?;
            match redefine(Style::String)? {
                Some(k) => sim.vars.list[k].set_data(vec![value]),
                None => {
                    check_name(name)?;
                    sim.vars
                        .list
                        .push(Var::new(name, Style::String, vec![value]));
                }
            }
        }
        "getenv" => {
            expect_args(args, 3)?;
            match redefine(Style::Getenv)? {
                Some(k) => sim.vars.list[k].set_data(vec![args[2].clone()]),
                None => {
                    check_name(name)?;
                    sim.vars
                        .list
                        .push(Var::new(name, Style::Getenv, vec![args[2].clone()]));
                }
            }
        }
        "file" => {
            expect_args(args, 3)?;
            if existing.is_some() {
                return Ok(());
            }
            check_name(name)?;
            let text = std::fs::read(&args[2]).map_err(|e| {
                Error::new(format!(
                    "Cannot open file variable file {}: {}",
                    args[2],
                    super::io_reason(&e)
                ))
            })?;
            let values: Vec<String> = String::from_utf8_lossy(&text)
                .lines()
                .filter_map(|l| {
                    let l = l.split('#').next().unwrap_or("");
                    l.split_whitespace().next().map(|w| w.to_string())
                })
                .collect();
            if values.is_empty() {
                bail!("File variable could not read value");
            }
            sim.vars.list.push(Var::new(name, Style::File, values));
        }
        "format" => {
            expect_args(args, 4)?;
            let target = match sim.vars.get(&args[2]) {
                Some(v) => v.style,
                None => bail!(
                    "Variable {name}: format variable {} does not exist",
                    args[2]
                ),
            };
            if !matches!(target, Style::Equal | Style::Internal) {
                bail!(
                    "Variable {name}: format variable {} has incompatible style",
                    args[2]
                );
            }
            let re = regex::Regex::new(r"^% ?-?[0-9]*\.?[0-9]*[efgEFG]$").expect("valid regex");
            let k = redefine(Style::Format)?;
            if !re.is_match(&args[3]) {
                bail!("Incorrect conversion in format string");
            }
            let data = vec![args[2].clone(), args[3].clone()];
            match k {
                Some(k) => sim.vars.list[k].set_data(data),
                None => {
                    check_name(name)?;
                    sim.vars.list.push(Var::new(name, Style::Format, data));
                }
            }
        }
        "equal" | "atom" => {
            // LAMMPS 2025 joins extra words into one formula
            if args.len() < 3 {
                bail!("Illegal variable {style} command: missing argument(s)");
            }
            let text = args[2..].join(" ");
            let st = if style == "equal" {
                Style::Equal
            } else {
                Style::Atom
            };
            match redefine(st)? {
                Some(k) => sim.vars.list[k].set_data(vec![text]),
                None => {
                    check_name(name)?;
                    sim.vars.list.push(Var::new(name, st, vec![text]));
                }
            }
        }
        "internal" => {
            expect_args(args, 3)?;
            let k = redefine(Style::Internal)?;
            let value = crate::util::numeric(&args[2])?;
            match k {
                Some(k) => sim.vars.list[k].dvalue = value,
                None => {
                    check_name(name)?;
                    let mut v = Var::new(name, Style::Internal, vec![]);
                    v.dvalue = value;
                    sim.vars.list.push(v);
                }
            }
        }
        "atomfile" | "python" | "timer" | "vector" => {
            bail!("Variable style {style} is not supported by rlmp")
        }
        _ => bail!("Unknown variable style: {style}"),
    }
    Ok(())
}

/// LAMMPS's name of a style.
pub fn style_name(s: Style) -> &'static str {
    match s {
        Style::Index => "index",
        Style::Loop => "loop",
        Style::World => "world",
        Style::Universe => "universe",
        Style::ULoop => "uloop",
        Style::String => "string",
        Style::Getenv => "getenv",
        Style::File => "file",
        Style::Format => "format",
        Style::Equal => "equal",
        Style::Atom => "atom",
        Style::Internal => "internal",
    }
}

/// The `next` command: advance the listed variables. Returns true when any of them was
/// exhausted (it is then deleted, and the next `jump` is skipped).
pub fn next(sim: &mut Sim, args: &[String]) -> Result<bool> {
    sim.vars.generation += 1;
    if args.is_empty() {
        bail!("Illegal next command");
    }
    let mut first_style = None;
    for a in args {
        let st = match sim.vars.get(a) {
            Some(v) => v.style,
            None => bail!("Invalid variable '{a}' in next command"),
        };
        let f = *first_style.get_or_insert(st);
        let uni = |s: Style| matches!(s, Style::Universe | Style::ULoop);
        if st != f && !(uni(st) && uni(f)) {
            bail!("All variables in next command must have same style");
        }
    }
    let st = first_style.unwrap_or(Style::Index);
    if !matches!(
        st,
        Style::Index | Style::Loop | Style::File | Style::Universe | Style::ULoop
    ) {
        bail!(
            "Variable {} has invalid style {} for next command",
            args[0],
            style_name(st)
        );
    }
    if matches!(st, Style::Universe | Style::ULoop) {
        let listed = sim
            .vars
            .list
            .iter()
            .filter(|v| matches!(v.style, Style::Universe | Style::ULoop))
            .all(|v| args.contains(&v.name));
        if !listed {
            bail!("Next command must list all universe and uloop variables");
        }
        let next = sim.vars.uloop_next;
        sim.vars.uloop_next += 1;
        sim.message(&format!(
            "Increment via next: value {} on partition 0",
            next + 1
        ));
        let mut flag = false;
        for a in args {
            if let Some(k) = sim.vars.find(a) {
                sim.vars.list[k].which = next;
                if next >= sim.vars.list[k].num {
                    flag = true;
                    sim.vars.remove(k);
                }
            }
        }
        return Ok(flag);
    }
    let mut flag = false;
    for a in args {
        if let Some(k) = sim.vars.find(a) {
            let v = &mut sim.vars.list[k];
            v.which += 1;
            if v.which >= v.num {
                flag = true;
                sim.vars.remove(k);
            }
        }
    }
    Ok(flag)
}

/// The text of variable `name` as `${name}` substitutes it (LAMMPS `retrieve`): stored
/// strings, the loop counter, equal-style values printed with `%.15g`, ... `Ok(None)`
/// when there is no such variable, or it cannot be retrieved (atom style, exhausted).
pub fn retrieve(sim: &mut Sim, name: &str) -> Result<Option<String>> {
    let k = match sim.vars.find(name) {
        Some(k) => k,
        None => return Ok(None),
    };
    let v = &sim.vars.list[k];
    if matches!(
        v.style,
        Style::Index | Style::Loop | Style::File | Style::ULoop | Style::Universe
    ) && v.which >= v.num
    {
        return Ok(None);
    }
    if v.in_progress {
        bail!("Variable {name}: has a circular dependency");
    }
    let out = match v.style {
        Style::Index | Style::World | Style::Universe | Style::String | Style::File => {
            let idx = if v.style == Style::World || v.style == Style::String {
                0
            } else {
                v.which
            };
            v.data.get(idx).cloned()
        }
        Style::Loop | Style::ULoop => {
            let n = v.which + 1;
            Some(if v.pad > 0 {
                format!("{:0width$}", n, width = v.pad)
            } else {
                n.to_string()
            })
        }
        Style::Getenv => Some(std::env::var(&v.data[0]).unwrap_or_default()),
        Style::Internal => Some(crate::util::fmt_g15(v.dvalue)),
        Style::Atom => None,
        Style::Equal => {
            let value = compute_equal(sim, k)?;
            Some(crate::util::fmt_g15(value))
        }
        Style::Format => {
            let target = v.data[0].clone();
            let fmt = v.data[1].clone();
            let j = match sim.vars.find(&target) {
                Some(j) => j,
                None => bail!("Variable {name}: format variable {target} does not exist"),
            };
            if !matches!(sim.vars.list[j].style, Style::Equal | Style::Internal) {
                bail!("Variable {name}: format variable {target} has incompatible style");
            }
            let value = compute_equal(sim, j)?;
            Some(super::printf::cformat(&fmt, value)?)
        }
    };
    Ok(out)
}

/// Evaluate the equal-style (or internal) variable at index `k` at full precision.
pub(crate) fn compute_equal(sim: &mut Sim, k: usize) -> Result<f64> {
    let v = &sim.vars.list[k];
    let name = v.name.clone();
    if v.in_progress {
        bail!("Variable {name}: has a circular dependency");
    }
    match v.style {
        Style::Internal => return Ok(v.dvalue),
        Style::Equal => {}
        _ => bail!("Variable {name} is not an equal-style variable"),
    }
    // inside a scope, a pure variable evaluated before has its value
    if let Some(sc) = &sim.vars.scope {
        if let Some((_, x)) = sc.equal.iter().find(|(n, _)| *n == name) {
            return Ok(*x);
        }
    }
    sim.vars.list[k].in_progress = true;
    let r = eval_var(sim, k, None, Some(&name));
    if let Some(k) = sim.vars.find(&name) {
        sim.vars.list[k].in_progress = false;
    }
    let x = match r? {
        Val::S(x) => x,
        Val::V(_) => {
            return Err(Error::new(format!(
                "Variable {name}: Atom-style value in equal-style variable formula"
            )))
        }
    };
    if sim.vars.scope.is_some() && pure_in_scope(sim, &name) {
        if let Some(sc) = &mut sim.vars.scope {
            sc.equal.push((name, x));
        }
    }
    Ok(x)
}

/// Parse and evaluate a formula, equal style (`atoms` None) or atom style for the local
/// atoms `(sel, lazy)` (see [`Ctx`]); errors are prefixed with the variable's name (see
/// [`finish_error`]).
fn eval_formula(
    sim: &mut Sim,
    text: &str,
    atoms: Option<(Vec<usize>, bool)>,
    name: Option<&str>,
) -> Result<Val> {
    let node = parsed(sim, text);
    eval_parsed(sim, node, None, atoms, name)
}

/// [`eval_formula`] of the formula of the variable at index `k`.
fn eval_var(
    sim: &mut Sim,
    k: usize,
    atoms: Option<(Vec<usize>, bool)>,
    name: Option<&str>,
) -> Result<Val> {
    let node = var_node(sim, k);
    eval_parsed(sim, node, Some(k), atoms, name)
}

/// [`eval_node`] of a parsed formula, or its parse error; `var`: the variable whose
/// formula it is, which remembers its number of random draws per atom.
fn eval_parsed(
    sim: &mut Sim,
    node: std::result::Result<Arc<Node>, formula::ParseError>,
    var: Option<usize>,
    atoms: Option<(Vec<usize>, bool)>,
    name: Option<&str>,
) -> Result<Val> {
    let atom = atoms.is_some();
    let node = node.map_err(|e| finish_error(super::eval::ferr(e.0), name, atom))?;
    let many = atoms.as_ref().is_some_and(|(sel, _)| sel.len() > 1);
    let gen = sim.vars.generation;
    let draws = match var.map(|k| (k, sim.vars.list[k].draws)) {
        _ if !many => 0,
        Some((_, Some((g, d)))) if g == gen => d,
        v => {
            let d = random_draws(sim, &node, &mut Vec::new());
            if let Some((k, _)) = v {
                sim.vars.list[k].draws = Some((gen, d));
            }
            d
        }
    };
    eval_node(sim, &node, atoms, name, draws)
}

/// Evaluate a parsed formula (see [`eval_formula`]) that makes `draws` random draws
/// per atom ([`random_draws`], needed only for several atoms).
fn eval_node(
    sim: &mut Sim,
    node: &Node,
    atoms: Option<(Vec<usize>, bool)>,
    name: Option<&str>,
    draws: usize,
) -> Result<Val> {
    let atom = atoms.is_some();
    let (sel, lazy) = atoms.unwrap_or_default();
    // LAMMPS walks the formula atom by atom: with two or more random()/normal() draws
    // per atom, only an evaluation atom by atom keeps the order of the draws
    let one_by_one = sel.len() > 1 && draws >= 2;
    if !one_by_one {
        let mut ctx = Ctx {
            sim,
            atom,
            sel,
            lazy,
        };
        return ctx.eval(node).map_err(|e| finish_error(e, name, atom));
    }
    // the per-atom columns of computes and fixes are read once for all atoms
    with_scope(sim, |sim| {
        let mut ctx = Ctx {
            sim,
            atom,
            sel: Vec::new(),
            lazy,
        };
        let mut out = Vec::with_capacity(sel.len());
        for i in sel {
            ctx.sel.clear();
            ctx.sel.push(i);
            match ctx.eval(node) {
                Ok(v) => out.push(v.at(0)),
                Err(e) => return Err(finish_error(e, name, atom)),
            }
        }
        Ok(Val::V(out))
    })
}

/// Evaluate an immediate `$(expr)` formula.
pub fn compute_equal_str(sim: &mut Sim, expr: &str) -> Result<f64> {
    match eval_formula(sim, expr, None, None)? {
        Val::S(x) => Ok(x),
        Val::V(_) => bail!("Atom-style value in equal-style variable formula"),
    }
}

/// Evaluate an equal-style (or numeric) variable at full precision.
pub fn evaluate_equal(sim: &mut Sim, name: &str) -> Result<f64> {
    let k = match sim.vars.find(name) {
        Some(k) => k,
        None => bail!("Variable {name} not found"),
    };
    match sim.vars.list[k].style {
        Style::Equal | Style::Internal => compute_equal(sim, k),
        Style::Atom => bail!("Variable {name} is atom-style, not equal-style"),
        _ => match retrieve(sim, name)? {
            Some(s) if super::eval::is_double(&s) => Ok(formula::atof(&s)),
            _ => bail!("Variable {name} is not an equal-style variable"),
        },
    }
}

/// Evaluate an atom-style variable for every local atom, as LAMMPS's
/// `compute_atom(ivar, igroup, ...)`: the formula is evaluated only for the atoms of
/// `groupbit` (the asking command's group; 1 = all), so only they can raise a formula
/// error such as a division by zero; atoms outside the group get 0.
pub fn evaluate_atom(sim: &mut Sim, name: &str, groupbit: u32) -> Result<Vec<f64>> {
    let sel = group_members(sim, groupbit);
    let vals = with_scope(sim, |sim| evaluate_atom_on(sim, name, &sel, false))?;
    let mut out = vec![0.0; sim.atoms.len()];
    for (k, &i) in sel.iter().enumerate() {
        out[i] = vals.at(k);
    }
    Ok(out)
}

/// The local atoms (ascending) whose mask has `groupbit`; inside a [`with_scope`] found
/// once per group (the masks do not change there).
pub fn group_members(sim: &mut Sim, groupbit: u32) -> Arc<[usize]> {
    if let Some(sc) = &sim.vars.scope {
        if let Some((_, m)) = sc.members.iter().find(|(g, _)| *g == groupbit) {
            return Arc::clone(m);
        }
    }
    let mask = &sim.atoms.mask;
    let sel: Arc<[usize]> = (0..mask.len())
        .filter(|&i| mask[i] & groupbit != 0)
        .collect();
    if let Some(sc) = &mut sim.vars.scope {
        sc.members.push((groupbit, Arc::clone(&sel)));
    }
    sel
}

/// Evaluate an atom-style variable for the local atoms `sel` (ascending): a constant or
/// one value per element of `sel`. The one evaluation path behind [`evaluate_atom`] and
/// `v_name` references inside atom-style formulas (evaluated for the same atoms as the
/// outer one, `lazy` as it is: see [`Ctx::lazy`]).
pub(crate) fn evaluate_atom_on(
    sim: &mut Sim,
    name: &str,
    sel: &[usize],
    lazy: bool,
) -> Result<Val> {
    let k = match sim.vars.find(name) {
        Some(k) => k,
        None => bail!("Variable {name} not found"),
    };
    let v = &sim.vars.list[k];
    if v.style != Style::Atom {
        bail!("Variable {name} is not atom-style");
    }
    if v.in_progress {
        bail!("Variable {name}: has a circular dependency");
    }
    // inside a scope, a pure variable evaluated before for the same atoms has its value
    let memo = sel.len() > 1 && sim.vars.scope.is_some();
    if memo {
        if let Some(sc) = &sim.vars.scope {
            if let Some(m) = sc
                .memo
                .iter()
                .find(|m| m.0 == name && m.1 == lazy && m.2 == sel)
            {
                return Ok(m.3.clone());
            }
        }
    }
    sim.vars.list[k].in_progress = true;
    let r = eval_var(sim, k, Some((sel.to_vec(), lazy)), Some(name));
    if let Some(k) = sim.vars.find(name) {
        sim.vars.list[k].in_progress = false;
    }
    if let (true, Ok(v)) = (memo, &r) {
        if pure_in_scope(sim, name) {
            if let Some(sc) = &mut sim.vars.scope {
                sc.memo
                    .push((name.to_string(), lazy, sel.to_vec(), v.clone()));
            }
        }
    }
    r
}

/// Set the value of an internal-style variable (commands that publish a number).
pub fn set_internal(sim: &mut Sim, name: &str, value: f64) -> Result<()> {
    match sim.vars.find(name) {
        Some(k) if sim.vars.list[k].style == Style::Internal => {
            sim.vars.list[k].dvalue = value;
            Ok(())
        }
        Some(_) => bail!("Variable {name} is not internal-style"),
        None => bail!("Variable {name} not found"),
    }
}

/// Evaluate the condition of an `if` command (LAMMPS `evaluate_boolean`): numbers and
/// strings (letters, digits, underscores) with `== != < <= > >= && || |^ !` and parens.
pub fn evaluate_boolean(s: &str) -> Result<f64> {
    super::boolean::evaluate(s)
}
