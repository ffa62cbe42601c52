//! Thermo output and thermo keywords (LAMMPS's `Thermo`). OWNER: output helper.
//!
//! Line format of LAMMPS 22 Jul 2025 (`thermo_style one` and `custom`): integers `%10d `,
//! floats `% -14.8g`, every field followed by one blank except the last; the header
//! centres each name in 11 (integer) or 14 (float) characters, one blank apart.

use super::format::{Arg, Format};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::styles::compute::ensure_defaults;
use crate::styles::compute::refs::{Ref, RefKind};
use crate::styles::modify::{compute_index, with_compute};

/// `thermo_modify lost` / `lost/bond` setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LostMode {
    Error,
    Warn,
    Ignore,
}

/// Integer or float thermo column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Int,
    Float,
}

/// A computed thermo value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Val {
    Int(i64),
    Float(f64),
}

impl Val {
    /// As a double (what a formula sees).
    pub fn as_f64(self) -> f64 {
        match self {
            Val::Int(i) => i as f64,
            Val::Float(f) => f,
        }
    }
}

/// Values of the thermo computes at the last thermo output, used between runs (LAMMPS
/// reads a compute's stored scalar there instead of recomputing it).
#[derive(Debug, Clone, Default)]
pub struct Cache {
    pub step: Option<i64>,
    pub temp: Option<(f64, f64)>,
    pub press: Option<f64>,
    pub pvec: Option<[f64; 6]>,
    pub pe: Option<f64>,
}

/// Thermo settings (`thermo`, `thermo_style`, `thermo_modify`) and output state.
#[derive(Debug, Clone)]
pub struct Thermo {
    /// `one` or `custom`.
    pub style: String,
    /// The keywords of the style, in order.
    pub keywords: Vec<String>,
    /// `thermo N` (0: only first and last step of a run).
    pub every: i64,
    /// `thermo v_name`.
    pub every_var: Option<String>,
    pub norm_user: Option<bool>,
    pub lost: LostMode,
    pub lost_bond: LostMode,
    pub flush: bool,
    pub format_line: Option<String>,
    pub format_int: Option<String>,
    pub format_float: Option<String>,
    pub format_column: Vec<Option<String>>,
    pub colname: Vec<Option<String>>,
    pub temp_id: String,
    pub press_id: String,
    pub pe_id: String,
    /// A thermo_modify was given since the last thermo_style.
    pub modified: bool,
    /// A run has initialized this thermo style (its computes are known).
    pub initialized: bool,
    /// Step of the last thermo line and the next one due.
    pub last_thermo: Option<i64>,
    pub next_thermo: i64,
    firststep: bool,
    last_tpcpu: f64,
    last_time: f64,
    last_spcpu: f64,
    last_step: i64,
    pub cache: Cache,
}

/// Keywords of `thermo_style one`.
pub const ONE: &str = "step temp epair emol etotal press";

const NEED_TEMP: u8 = 1;
const NEED_PRESS: u8 = 2;
const NEED_PE: u8 = 4;

/// Header name, column kind and needed computes of a built-in keyword.
pub fn builtin(word: &str) -> Option<(&'static str, Kind, u8)> {
    use Kind::*;
    Some(match word {
        "step" => ("Step", Int, 0),
        "elapsed" => ("Elapsed", Int, 0),
        "elaplong" => ("Elaplong", Int, 0),
        "dt" => ("Dt", Float, 0),
        "time" => ("Time", Float, 0),
        "cpu" => ("CPU", Float, 0),
        "tpcpu" => ("T/CPU", Float, 0),
        "spcpu" => ("S/CPU", Float, 0),
        "cpuremain" => ("CPULeft", Float, 0),
        "part" => ("Part", Int, 0),
        "atoms" => ("Atoms", Int, 0),
        "temp" => ("Temp", Float, NEED_TEMP),
        "press" => ("Press", Float, NEED_PRESS),
        "pe" => ("PotEng", Float, NEED_PE),
        "ke" => ("KinEng", Float, NEED_TEMP),
        "etotal" => ("TotEng", Float, NEED_TEMP | NEED_PE),
        "evdwl" => ("E_vdwl", Float, NEED_PE),
        "ecoul" => ("E_coul", Float, NEED_PE),
        "epair" => ("E_pair", Float, NEED_PE),
        "ebond" => ("E_bond", Float, NEED_PE),
        "eangle" => ("E_angle", Float, NEED_PE),
        "edihed" => ("E_dihed", Float, NEED_PE),
        "eimp" => ("E_impro", Float, NEED_PE),
        "emol" => ("E_mol", Float, NEED_PE),
        "elong" => ("E_long", Float, NEED_PE),
        "etail" => ("E_tail", Float, NEED_PE),
        "enthalpy" => ("Enthalpy", Float, NEED_TEMP | NEED_PRESS | NEED_PE),
        "ecouple" => ("Ecouple", Float, NEED_PE),
        "econserve" => ("Econserve", Float, NEED_TEMP | NEED_PE),
        "vol" => ("Volume", Float, 0),
        "density" => ("Density", Float, 0),
        "lx" => ("Lx", Float, 0),
        "ly" => ("Ly", Float, 0),
        "lz" => ("Lz", Float, 0),
        "xlo" => ("Xlo", Float, 0),
        "xhi" => ("Xhi", Float, 0),
        "ylo" => ("Ylo", Float, 0),
        "yhi" => ("Yhi", Float, 0),
        "zlo" => ("Zlo", Float, 0),
        "zhi" => ("Zhi", Float, 0),
        "xy" => ("Xy", Float, 0),
        "xz" => ("Xz", Float, 0),
        "yz" => ("Yz", Float, 0),
        "xlat" => ("Xlat", Float, 0),
        "ylat" => ("Ylat", Float, 0),
        "zlat" => ("Zlat", Float, 0),
        "bonds" => ("Bonds", Int, 0),
        "angles" => ("Angles", Int, 0),
        "dihedrals" => ("Diheds", Int, 0),
        "impropers" => ("Impros", Int, 0),
        "pxx" => ("Pxx", Float, NEED_PRESS),
        "pyy" => ("Pyy", Float, NEED_PRESS),
        "pzz" => ("Pzz", Float, NEED_PRESS),
        "pxy" => ("Pxy", Float, NEED_PRESS),
        "pxz" => ("Pxz", Float, NEED_PRESS),
        "pyz" => ("Pyz", Float, NEED_PRESS),
        "fmax" => ("Fmax", Float, 0),
        "fnorm" => ("Fnorm", Float, 0),
        "nbuild" => ("Nbuild", Int, 0),
        "ndanger" => ("Ndanger", Int, 0),
        "cella" => ("Cella", Float, 0),
        "cellb" => ("Cellb", Float, 0),
        "cellc" => ("Cellc", Float, 0),
        "cellalpha" => ("CellAlpha", Float, 0),
        "cellbeta" => ("CellBeta", Float, 0),
        "cellgamma" => ("CellGamma", Float, 0),
        _ => return None,
    })
}

impl Default for Thermo {
    fn default() -> Self {
        Thermo::new("one", ONE.split_whitespace().map(String::from).collect())
    }
}

impl Thermo {
    /// A thermo style with default `thermo_modify` settings.
    pub fn new(style: &str, keywords: Vec<String>) -> Thermo {
        let n = keywords.len();
        Thermo {
            style: style.to_string(),
            keywords,
            every: 0,
            every_var: None,
            norm_user: None,
            lost: LostMode::Error,
            lost_bond: LostMode::Error,
            flush: false,
            format_line: None,
            format_int: None,
            format_float: None,
            format_column: vec![None; n],
            colname: vec![None; n],
            temp_id: "thermo_temp".into(),
            press_id: "thermo_press".into(),
            pe_id: "thermo_pe".into(),
            modified: false,
            initialized: false,
            last_thermo: None,
            next_thermo: 0,
            firststep: false,
            last_tpcpu: 0.0,
            last_time: 0.0,
            last_spcpu: 0.0,
            last_step: 0,
            cache: Cache::default(),
        }
    }

    /// Union of the computes the keywords need.
    fn needs(&self) -> u8 {
        self.keywords
            .iter()
            .filter_map(|w| builtin(w))
            .fold(0, |a, (_, _, n)| a | n)
    }

    /// Column index of `key` (1-based integer, negative from the end, or a keyword).
    fn column_of(&self, key: &str, what: &str) -> Result<usize> {
        let n = self.keywords.len() as i64;
        let icol = if let Ok(i) = key.parse::<i64>() {
            let i = if i < 0 { n + i + 1 } else { i };
            i - 1
        } else {
            self.keywords
                .iter()
                .position(|w| w == key)
                .map(|p| p as i64)
                .unwrap_or(-1)
        };
        if icol < 0 || icol >= n {
            bail!("Invalid thermo_modify {what} argument: {key}");
        }
        Ok(icol as usize)
    }
}

/// Parse and check the keywords of `thermo_style custom` (LAMMPS's `parse_fields`).
pub fn check_keywords(sim: &Sim, keywords: &[String]) -> Result<()> {
    for w in keywords {
        if builtin(w).is_some() {
            continue;
        }
        let r = match Ref::parse(w) {
            Ok(Some(r)) => r,
            _ => bail!("Unknown keyword '{w}' in thermo_style custom command"),
        };
        match r.kind {
            RefKind::Compute => {
                let Some(k) = sim.modify.find_compute(&r.id) else {
                    bail!("Could not find thermo custom compute ID: {}", r.id);
                };
                if let Some(c) = sim.modify.computes[k].compute.as_ref() {
                    if r.index2 > 0 {
                        let (rows, cols) = c.size_array();
                        if rows == 0 {
                            bail!("Thermo custom compute {} does not compute an array", r.id);
                        }
                        if r.index > rows || r.index2 > cols {
                            bail!(
                                "Thermo custom compute {} array is accessed out-of-range",
                                r.id
                            );
                        }
                        continue;
                    }
                    if r.index == 0 && !c.has_scalar() {
                        bail!("Thermo custom compute {} does not compute a scalar", r.id);
                    }
                    if r.index > 0 && c.size_vector() == 0 {
                        bail!("Thermo custom compute {} does not compute a vector", r.id);
                    }
                    if r.index > c.size_vector() && r.index > 0 {
                        bail!(
                            "Thermo custom compute {} vector is accessed out-of-range",
                            r.id
                        );
                    }
                }
            }
            RefKind::Fix => {
                let Some(k) = sim.modify.find_fix(&r.id) else {
                    bail!("Could not find thermo custom fix ID: {}", r.id);
                };
                if let Some(f) = sim.modify.fixes[k].fix.as_ref() {
                    if r.index2 > 0 {
                        let (rows, cols) = f.size_array();
                        if rows == 0 {
                            bail!("Thermo custom fix {} does not compute an array", r.id);
                        }
                        if (r.index > rows && !f.array_rows_variable()) || r.index2 > cols {
                            bail!("Thermo custom fix {} array is accessed out-of-range", r.id);
                        }
                        continue;
                    }
                    if r.index == 0 && !f.has_scalar() {
                        bail!("Thermo custom fix {} does not compute a scalar", r.id);
                    }
                    if r.index > 0 && f.size_vector() == 0 {
                        bail!("Thermo custom fix {} does not compute a vector", r.id);
                    }
                    if r.index > f.size_vector() && r.index > 0 {
                        bail!("Thermo custom fix {} vector is accessed out-of-range", r.id);
                    }
                }
            }
            RefKind::Variable => match crate::input::variable::kind(sim, &r.id) {
                None => bail!("Could not find thermo custom variable name: {}", r.id),
                Some(crate::input::variable::VarKind::Equal) if r.index == 0 => {}
                Some(_) if r.index > 0 => {
                    bail!("Thermo custom variable is not vector-style variable")
                }
                Some(_) => bail!("Thermo custom variable is not equal-style variable"),
            },
        }
    }
    Ok(())
}

/// `thermo_modify` keywords.
pub fn modify_params(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal thermo_modify command: missing argument(s)");
    }
    let mut i = 0;
    let need = |i: usize, n: usize, what: &str| -> Result<()> {
        if i + n > args.len() {
            bail!("Illegal thermo_modify {what} command: missing argument(s)");
        }
        Ok(())
    };
    let mut th = sim.output.thermo.clone();
    th.modified = true;
    let lost_mode = |s: &str, what: &str| -> Result<LostMode> {
        Ok(match s {
            "ignore" => LostMode::Ignore,
            "warn" => LostMode::Warn,
            "error" => LostMode::Error,
            _ => bail!("Unknown thermo_modify {what} argument: {s}"),
        })
    };
    while i < args.len() {
        let key = args[i].as_str();
        match key {
            "lost" => {
                need(i, 2, key)?;
                th.lost = lost_mode(&args[i + 1], key)?;
                i += 2;
            }
            "lost/bond" => {
                need(i, 2, key)?;
                th.lost_bond = lost_mode(&args[i + 1], key)?;
                i += 2;
            }
            "norm" => {
                need(i, 2, key)?;
                th.norm_user = Some(crate::util::logical(&args[i + 1])?);
                i += 2;
            }
            "flush" => {
                need(i, 2, key)?;
                th.flush = crate::util::logical(&args[i + 1])?;
                i += 2;
            }
            "warn" => {
                need(i, 2, key)?;
                bail!("thermo_modify warn is not supported by rlmp");
            }
            "line" => {
                need(i, 2, key)?;
                if args[i + 1] != "one" {
                    bail!(
                        "thermo_modify line {} is not supported by rlmp",
                        args[i + 1]
                    );
                }
                i += 2;
            }
            "temp" => {
                need(i, 2, key)?;
                if th.needs() & NEED_TEMP == 0 {
                    bail!("Thermo style does not use temp");
                }
                let id = &args[i + 1];
                let Some(k) = sim.modify.find_compute(id) else {
                    bail!("Could not find thermo_modify temperature compute {id}");
                };
                let (is_t, group) = match sim.modify.computes[k].compute.as_ref() {
                    Some(c) => (c.is_temperature(), sim.modify.computes[k].info.group),
                    None => (false, 0),
                };
                if !is_t {
                    bail!("Thermo_modify compute {id} does not compute temperature");
                }
                if group != 0 {
                    sim.warning("Temperature for thermo pressure is not for group all");
                }
                th.temp_id = id.clone();
                let pid = th.press_id.clone();
                if let Some(pk) = sim.modify.find_compute(&pid) {
                    let idc = id.clone();
                    with_compute(sim, pk, |c, _| c.reset_extra_compute(&idc))?;
                }
                i += 2;
            }
            "press" => {
                need(i, 2, key)?;
                if th.needs() & NEED_PRESS == 0 {
                    bail!("Thermo style does not use press");
                }
                let id = &args[i + 1];
                let Some(k) = sim.modify.find_compute(id) else {
                    bail!("Could not find thermo_modify pressure compute {id}");
                };
                let is_p = sim.modify.computes[k]
                    .compute
                    .as_ref()
                    .map(|c| c.is_pressure())
                    .unwrap_or(false);
                if !is_p {
                    bail!("Thermo_modify compute {id} does not compute pressure");
                }
                th.press_id = id.clone();
                i += 2;
            }
            "colname" => {
                need(i, 2, key)?;
                if args[i + 1] == "default" {
                    th.colname.iter_mut().for_each(|c| *c = None);
                    i += 2;
                } else {
                    need(i, 3, key)?;
                    let c = th.column_of(&args[i + 1], "colname")?;
                    th.colname[c] = Some(args[i + 2].clone());
                    i += 3;
                }
            }
            "format" => {
                need(i, 2, key)?;
                if args[i + 1] == "none" {
                    th.format_line = None;
                    th.format_int = None;
                    th.format_float = None;
                    th.format_column.iter_mut().for_each(|c| *c = None);
                    i += 2;
                    continue;
                }
                need(i, 3, key)?;
                let f = args[i + 2].clone();
                Format::parse(&f)?;
                match args[i + 1].as_str() {
                    "line" => th.format_line = Some(f),
                    "int" => {
                        if !f.contains('d') {
                            bail!("Thermo_modify int format does not contain a d conversion character");
                        }
                        th.format_int = Some(f)
                    }
                    "float" => th.format_float = Some(f),
                    k => {
                        let c = th.column_of(k, "format")?;
                        th.format_column[c] = Some(f);
                    }
                }
                i += 3;
            }
            _ => bail!("Unknown thermo_modify keyword: {key}"),
        }
    }
    sim.neighbor.lost_policy = lost_policy(th.lost);
    sim.neighbor.lostbond_policy = lost_policy(th.lost_bond);
    sim.output.thermo = th;
    Ok(())
}

/// Whether thermo values are divided by the atom count (`norm`, default yes in lj).
pub fn norm_flag(sim: &Sim) -> bool {
    let th = &sim.output.thermo;
    let n = th.norm_user.unwrap_or(sim.units.style == "lj");
    n && !sim.atoms.is_empty()
}

/// The printed fields: the style's keywords, plus `vol` for non-custom styles when the
/// box can change (shrink-wrapped boundaries), as LAMMPS's `Thermo::init` adds Volume.
pub fn fields(sim: &Sim) -> Vec<String> {
    let th = &sim.output.thermo;
    let mut f = th.keywords.clone();
    if th.style != "custom" && sim.domain.nonperiodic_shrink() {
        f.push("vol".into());
    }
    f
}

/// The header line (no trailing newline).
pub fn header(sim: &Sim) -> String {
    let th = &sim.output.thermo;
    let mut hdr = String::new();
    for (k, w) in fields(sim).iter().enumerate() {
        let (name, kind) = match builtin(w) {
            Some((n, k, _)) => (n.to_string(), k),
            None => (w.clone(), Kind::Float),
        };
        let name = th.colname.get(k).cloned().flatten().unwrap_or(name);
        let width = if kind == Kind::Float { 14 } else { 11 };
        hdr.push_str(&center(&name, width));
        hdr.push(' ');
    }
    hdr.pop();
    hdr
}

/// fmt's `{:^W}`: centre, extra blank on the right.
fn center(s: &str, width: usize) -> String {
    let n = s.chars().count();
    if n >= width {
        return s.to_string();
    }
    let left = (width - n) / 2;
    let right = width - n - left;
    format!("{}{s}{}", " ".repeat(left), " ".repeat(right))
}

/// Per-field format strings (LAMMPS's `Thermo::init` rules).
fn field_formats(sim: &Sim) -> Result<Vec<Format>> {
    let th = &sim.output.thermo;
    let line: Vec<String> = th
        .format_line
        .as_deref()
        .map(|l| l.split_whitespace().map(String::from).collect())
        .unwrap_or_default();
    let fields = fields(sim);
    let n = fields.len();
    let mut out = Vec::with_capacity(n);
    for (k, w) in fields.iter().enumerate() {
        let kind = builtin(w).map(|b| b.1).unwrap_or(Kind::Float);
        let line_def = line.get(k).cloned();
        let this = if let Some(c) = th.format_column.get(k).cloned().flatten() {
            c.clone()
        } else if kind == Kind::Float {
            th.format_float
                .clone()
                .or(line_def)
                .unwrap_or_else(|| "% -14.8g".into())
        } else {
            th.format_int
                .clone()
                .or(line_def)
                .unwrap_or_else(|| "%10d ".into())
        };
        let s = if k + 1 < n { format!("{this} ") } else { this };
        out.push(Format::parse(&s)?);
    }
    Ok(out)
}

/// Map the thermo setting to the engine's lost-atom policy.
pub fn lost_policy(m: LostMode) -> crate::engine::neighbor::LostPolicy {
    use crate::engine::neighbor::LostPolicy;
    match m {
        LostMode::Error => LostPolicy::Error,
        LostMode::Warn => LostPolicy::Warn,
        LostMode::Ignore => LostPolicy::Ignore,
    }
}

/// Compute and print one thermo line (`firststep` false at run setup).
pub fn compute_line(sim: &mut Sim, firststep: bool) -> Result<()> {
    ensure_defaults(sim)?;
    crate::engine::neighbor::check_lost(sim)?;
    sim.output.thermo.firststep = firststep;
    let formats = field_formats(sim)?;
    let norm = norm_flag(sim);
    let keywords = fields(sim);
    sim.output.thermo.cache = Cache {
        step: Some(sim.update.ntimestep),
        ..Cache::default()
    };
    let mut line = String::new();
    for (w, f) in keywords.iter().zip(formats.iter()) {
        let v = value(sim, w, norm, true)?;
        let arg = match v {
            Val::Int(i) => Arg::Int(i),
            Val::Float(x) => Arg::Float(x),
        };
        line.push_str(&f.apply(&[arg])?);
    }
    sim.output.thermo.firststep = true;
    sim.output.thermo.last_thermo = Some(sim.update.ntimestep);
    sim.message(&line);
    if sim.output.thermo.flush {
        sim.output.console.flush_all();
    }
    Ok(())
}

fn temp_of(sim: &mut Sim, fresh: bool) -> Result<(f64, f64)> {
    if !fresh {
        if let Some(t) = sim.output.thermo.cache.temp {
            return Ok(t);
        }
    }
    let id = sim.output.thermo.temp_id.clone();
    let k = compute_index(sim, &id)?;
    let t = with_compute(sim, k, |c, s| {
        let t = c.scalar(s)?;
        Ok((t, c.dof()))
    })?;
    sim.output.thermo.cache.temp = Some(t);
    Ok(t)
}

fn press_of(sim: &mut Sim, fresh: bool) -> Result<f64> {
    if !fresh {
        if let Some(p) = sim.output.thermo.cache.press {
            return Ok(p);
        }
    }
    let id = sim.output.thermo.press_id.clone();
    let k = compute_index(sim, &id)?;
    let p = with_compute(sim, k, |c, s| c.scalar(s))?;
    sim.output.thermo.cache.press = Some(p);
    Ok(p)
}

fn pvec_of(sim: &mut Sim, fresh: bool, i: usize) -> Result<f64> {
    if !fresh {
        if let Some(p) = sim.output.thermo.cache.pvec {
            return Ok(p[i]);
        }
    }
    let id = sim.output.thermo.press_id.clone();
    let k = compute_index(sim, &id)?;
    let mut p = [0.0; 6];
    for (j, pj) in p.iter_mut().enumerate() {
        *pj = with_compute(sim, k, |c, s| c.vector(s, j))?;
    }
    sim.output.thermo.cache.pvec = Some(p);
    Ok(p[i])
}

fn pe_of(sim: &mut Sim, fresh: bool) -> Result<f64> {
    if !fresh {
        if let Some(p) = sim.output.thermo.cache.pe {
            return Ok(p);
        }
    }
    let id = sim.output.thermo.pe_id.clone();
    let k = compute_index(sim, &id)?;
    let p = with_compute(sim, k, |c, s| c.scalar(s))?;
    sim.output.thermo.cache.pe = Some(p);
    Ok(p)
}

/// Mass-to-density factor of the unit style (LAMMPS's `force->mv2d`).
fn mv2d(units: &str) -> f64 {
    match units {
        "real" | "metal" | "electron" => 1.0 / 0.602214129,
        _ => 1.0,
    }
}

fn elapsed_secs(sim: &Sim) -> f64 {
    sim.output
        .run_start
        .map(|t| t.elapsed().as_secs_f64())
        .unwrap_or(0.0)
}

/// Value of one thermo keyword or `c_`/`f_`/`v_` reference. `fresh` = recompute the
/// thermo computes (during a run) instead of reading their last values.
pub fn value(sim: &mut Sim, word: &str, norm: bool, fresh: bool) -> Result<Val> {
    let natoms = sim.atoms.len() as f64;
    let nrm = |v: f64| if norm { v / natoms } else { v };
    let u = &sim.update;
    let d = &sim.domain;
    let prd = d.prd();
    let f = |x: f64| Ok(Val::Float(x));
    match word {
        "step" => return Ok(Val::Int(u.ntimestep)),
        "elapsed" => return Ok(Val::Int(u.ntimestep - u.firststep)),
        "elaplong" => return Ok(Val::Int(u.ntimestep - u.beginstep)),
        "dt" => return f(u.dt),
        "time" => return f(u.time()),
        "part" => return Ok(Val::Int(0)),
        "atoms" => return Ok(Val::Int(sim.atoms.len() as i64)),
        "bonds" => {
            // LAMMPS's atom->nbonds: with newton_bond off each bond is stored twice
            let n = sim.atoms.nbonds() as i64;
            return Ok(Val::Int(if sim.force.newton_bond { n } else { n / 2 }));
        }
        "angles" | "dihedrals" | "impropers" => return Ok(Val::Int(0)),
        "vol" => return f(d.volume()),
        "density" => {
            let mass: f64 = (0..sim.atoms.len()).map(|i| sim.atoms.mass_of(i)).sum();
            return f(mv2d(&sim.units.style) * mass / d.volume());
        }
        "lx" => return f(prd.x),
        "ly" => return f(prd.y),
        "lz" => return f(prd.z),
        "xlo" => return f(d.boxlo.x),
        "xhi" => return f(d.boxhi.x),
        "ylo" => return f(d.boxlo.y),
        "yhi" => return f(d.boxhi.y),
        "zlo" => return f(d.boxlo.z),
        "zhi" => return f(d.boxhi.z),
        "xy" | "xz" | "yz" => return f(0.0),
        "cella" => return f(prd.x),
        "cellb" => return f(prd.y),
        "cellc" => return f(prd.z),
        "cellalpha" | "cellbeta" | "cellgamma" => return f(90.0),
        "xlat" => return f(sim.lattice.xlattice),
        "ylat" => return f(sim.lattice.ylattice),
        "zlat" => return f(sim.lattice.zlattice),
        "evdwl" => return f(nrm(sim.force.eng_vdwl)),
        "ecoul" => return f(nrm(sim.force.eng_coul)),
        "epair" => return f(nrm(sim.force.eng_vdwl + sim.force.eng_coul)),
        "ebond" => {
            return f(if sim.force.bond.is_some() {
                nrm(sim.force.eng_bond)
            } else {
                0.0
            })
        }
        "emol" => {
            return f(if sim.atoms.style.molecular {
                let mut t = 0.0;
                if sim.force.bond.is_some() {
                    t += sim.force.eng_bond;
                }
                nrm(t)
            } else {
                0.0
            })
        }
        "eangle" | "edihed" | "eimp" | "elong" | "etail" | "ecouple" => return f(0.0),
        "fmax" => {
            let m = sim
                .atoms
                .f
                .iter()
                .flat_map(|v| [v.x.abs(), v.y.abs(), v.z.abs()])
                .fold(0.0, f64::max);
            return f(m);
        }
        "fnorm" => {
            let s: f64 = sim
                .atoms
                .f
                .iter()
                .map(|v| v.x * v.x + v.y * v.y + v.z * v.z)
                .sum();
            return f(s.sqrt());
        }
        "nbuild" => return Ok(Val::Int(sim.neighbor.nbuild)),
        "ndanger" => return Ok(Val::Int(sim.neighbor.ndanger)),
        "cpu" => {
            let th = &sim.output.thermo;
            return f(if th.firststep { elapsed_secs(sim) } else { 0.0 });
        }
        "tpcpu" | "spcpu" | "cpuremain" => {
            let first = sim.output.thermo.firststep;
            let new_cpu = if first { elapsed_secs(sim) } else { 0.0 };
            let step = sim.update.ntimestep;
            let new_time = step as f64 * sim.update.dt;
            let th = &mut sim.output.thermo;
            let v = match word {
                "tpcpu" => {
                    let v = if first {
                        let cd = new_cpu - th.last_tpcpu;
                        let td = new_time - th.last_time;
                        if td > 0.0 && cd > 0.0 {
                            td / cd
                        } else {
                            0.0
                        }
                    } else {
                        0.0
                    };
                    th.last_time = new_time;
                    th.last_tpcpu = new_cpu;
                    v
                }
                "spcpu" => {
                    let v = if first {
                        let cd = new_cpu - th.last_spcpu;
                        if cd > 0.0 {
                            (step - th.last_step) as f64 / cd
                        } else {
                            0.0
                        }
                    } else {
                        0.0
                    };
                    th.last_step = step;
                    th.last_spcpu = new_cpu;
                    v
                }
                _ => {
                    let u = &sim.update;
                    if first && u.ntimestep > u.firststep {
                        new_cpu * (u.laststep - u.ntimestep) as f64
                            / (u.ntimestep - u.firststep) as f64
                    } else {
                        0.0
                    }
                }
            };
            return f(v);
        }
        _ => {}
    }
    match word {
        "temp" => return f(temp_of(sim, fresh)?.0),
        "press" => return f(press_of(sim, fresh)?),
        "pe" => return f(nrm(pe_of(sim, fresh)?)),
        "ke" | "etotal" | "econserve" | "enthalpy" => {
            let (t, dof) = temp_of(sim, fresh)?;
            let ke = nrm(t * (0.5 * dof * sim.units.boltz));
            if word == "ke" {
                return f(ke);
            }
            let pe = nrm(pe_of(sim, fresh)?);
            let etotal = ke + pe;
            if word == "enthalpy" {
                let vol = nrm(sim.domain.volume());
                let p = press_of(sim, fresh)?;
                return f(etotal + p * vol / sim.units.nktv2p);
            }
            return f(etotal);
        }
        "pxx" => return f(pvec_of(sim, fresh, 0)?),
        "pyy" => return f(pvec_of(sim, fresh, 1)?),
        "pzz" => return f(pvec_of(sim, fresh, 2)?),
        "pxy" => return f(pvec_of(sim, fresh, 3)?),
        "pxz" => return f(pvec_of(sim, fresh, 4)?),
        "pyz" => return f(pvec_of(sim, fresh, 5)?),
        _ => {}
    }
    match Ref::parse(word)? {
        Some(r) => {
            let (v, ext) = r.global(sim)?;
            let v = if r.kind != RefKind::Variable && ext {
                nrm(v)
            } else {
                v
            };
            Ok(Val::Float(v))
        }
        None => bail!("Unknown keyword '{word}' in thermo_style custom command"),
    }
}

/// Value of a thermo keyword used as a bare word in a formula (`step`, `temp`, `pe`,
/// `lx`, ...); `Ok(None)` when `word` is not a thermo keyword.
pub fn evaluate_keyword(sim: &mut Sim, word: &str) -> Result<Option<f64>> {
    let Some((_, _, need)) = builtin(word) else {
        return Ok(None);
    };
    ensure_defaults(sim)?;
    let running = sim.update.running;
    if !running
        && matches!(
            word,
            "elapsed" | "elaplong" | "cpu" | "tpcpu" | "spcpu" | "cpuremain"
        )
    {
        bail!("The variable thermo keyword {word} cannot be used between runs");
    }
    let th_needs = sim.output.thermo.needs();
    let step = sim.update.ntimestep;
    let current = sim.output.thermo.cache.step == Some(step);
    let checks: [(u8, &str, &str); 3] = [
        (NEED_PE, "potential energy", "pe"),
        (NEED_TEMP, "temperature", "temp"),
        (NEED_PRESS, "press", "press"),
    ];
    for (bit, what, short) in checks {
        if need & bit == 0 {
            continue;
        }
        if matches!(
            word,
            "evdwl" | "ecoul" | "epair" | "ebond" | "emol" | "eangle" | "edihed"
        ) || matches!(word, "eimp" | "elong" | "etail" | "ecouple")
        {
            continue;
        }
        if th_needs & bit == 0 || !sim.output.thermo.initialized {
            bail!("Thermo keyword {word} in variable requires thermo to use/init {what}");
        }
        if !running && !current {
            let id = match short {
                "pe" => sim.output.thermo.pe_id.clone(),
                "temp" => sim.output.thermo.temp_id.clone(),
                _ => sim.output.thermo.press_id.clone(),
            };
            let style = sim
                .modify
                .find_compute(&id)
                .map(|k| sim.modify.computes[k].info.style.clone())
                .unwrap_or_default();
            bail!(
                "Compute {style} {id} used in variable thermo keyword between runs is not current"
            );
        }
    }
    let norm = norm_flag(sim);
    let saved = sim.output.thermo.cache.clone();
    let v = value(sim, word, norm, running)?;
    if running {
        sim.output.thermo.cache = saved;
    }
    Ok(Some(v.as_f64()))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn centering() {
        assert_eq!(center("Step", 11), "   Step    ");
        assert_eq!(center("Temp", 14), "     Temp     ");
        assert_eq!(center("PotEng", 14), "    PotEng    ");
        assert_eq!(center("c_verylongname_xx", 14), "c_verylongname_xx");
    }
    #[test]
    fn keywords() {
        assert_eq!(builtin("pe").unwrap().0, "PotEng");
        assert_eq!(builtin("step").unwrap().1, Kind::Int);
        assert!(builtin("c_x").is_none());
    }
}
