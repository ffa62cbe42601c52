//! `fix ID group ave/time Nevery Nrepeat Nfreq value1 value2 ... keyword args`
//! (LAMMPS `FixAveTime`): time averages of global values. In `mode scalar` (the
//! default) the values are global scalars or vector elements (`c_ID`, `c_ID[i]`,
//! `f_ID`, `f_ID[i]`, `v_name` of an equal-style variable); in `mode vector` they are
//! whole global vectors (`c_ID`, `f_ID`) or array columns (`c_ID[i]`, `f_ID[i]`).
//! Keywords `ave one|running|window M`, `start`, `off`, `file`, `append`, `overwrite`,
//! `format`, `title1-3`. The result is the fix's global scalar (one value), vector
//! (several values, or one vector in mode vector) or array (several columns).

use super::ave_chunk::{
    check_schedule, fmt_value, nextvalid_from, open_file, parse_ave, parse_format, write_block,
    write_err, Ave,
};
use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::{Error, Result};
use crate::output::format::Format;
use crate::sim::Sim;
use crate::styles::compute::refs::{Ref, RefKind};
use crate::styles::modify::Provider;
use crate::util::inumeric;
use std::fs::File;
use std::io::{Seek, Write};

/// The `ave/time` fix.
pub struct FixAveTime {
    nevery: i64,
    nrepeat: i64,
    nfreq: i64,
    startstep: i64,
    values: Vec<Ref>,
    vector_mode: bool,
    offcol: Vec<bool>,
    ave: Ave,
    nwindow: usize,
    fp: Option<File>,
    filepos: u64,
    overwrite: bool,
    format: Option<Format>,
    /// Extensive flag of each value (LAMMPS `extlist`).
    extlist: Vec<bool>,
    /// True when every input has a variable length (compute reduce/chunk): LAMMPS
    /// then keeps `nrows = 1` for its global outputs, so rows past the first read 0.
    all_variable: bool,
    irepeat: i64,
    nvalid: i64,
    iwindow: usize,
    window_limit: bool,
    norm: usize,
    /// Rows (1 in scalar mode).
    nrows: usize,
    /// This epoch's sums, `nvalues` per row.
    array: Vec<f64>,
    array_total: Vec<f64>,
    array_list: Vec<Vec<f64>>,
}

/// The provider a reference names (None for a variable), or LAMMPS's error.
fn provider(sim: &Sim, r: &Ref) -> Result<Option<Provider>> {
    match r.kind {
        RefKind::Compute => match sim.modify.find_compute(&r.id) {
            Some(k) => Ok(Some(Provider::Compute(k))),
            None => bail!("Compute ID {} for fix ave/time does not exist", r.id),
        },
        RefKind::Fix => match sim.modify.find_fix(&r.id) {
            Some(k) => Ok(Some(Provider::Fix(k))),
            None => bail!("Fix ID {} for fix ave/time does not exist", r.id),
        },
        RefKind::Variable => Ok(None),
    }
}

/// Factory.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.len() < 4 {
        bail!("Illegal fix ave/time command: missing argument(s)");
    }
    let nevery = inumeric(&args[0])?;
    let nrepeat = inumeric(&args[1])?;
    let nfreq = inumeric(&args[2])?;
    let mut values = Vec::new();
    let mut names = Vec::new();
    let mut iarg = 3;
    while iarg < args.len() {
        let a = args[iarg].as_str();
        match Ref::parse(a) {
            Ok(Some(r)) => {
                if r.index2 != 0 || a.contains('*') {
                    bail!("Unknown fix ave/time data value: {a}");
                }
                values.push(r);
                names.push(a.to_string());
            }
            Ok(None) => break,
            Err(_) => bail!("Unknown fix ave/time data value: {a}"),
        }
        iarg += 1;
    }
    if values.is_empty() {
        bail!("No values in fix ave/time command");
    }
    let mut f = FixAveTime {
        nevery,
        nrepeat,
        nfreq,
        startstep: 0,
        offcol: vec![false; values.len()],
        values,
        vector_mode: false,
        ave: Ave::One,
        nwindow: 0,
        fp: None,
        filepos: 0,
        overwrite: false,
        format: None,
        extlist: Vec::new(),
        all_variable: false,
        irepeat: 0,
        nvalid: 0,
        iwindow: 0,
        window_limit: false,
        norm: 0,
        nrows: 1,
        array: Vec::new(),
        array_total: Vec::new(),
        array_list: Vec::new(),
    };
    let mut titles: [Option<String>; 3] = [None, None, None];
    let mut file: Option<File> = None;
    while iarg < args.len() {
        let key = args[iarg].as_str();
        let need = |n: usize| -> Result<()> {
            if iarg + n >= args.len() {
                bail!("Illegal fix ave/time {key} command: missing argument(s)");
            }
            Ok(())
        };
        match key {
            "file" | "append" => {
                need(1)?;
                // opened here, as LAMMPS does (a later error leaves it empty)
                file = Some(open_file(&args[iarg + 1], key == "append", "ave/time")?);
                iarg += 2;
            }
            "ave" => {
                need(1)?;
                iarg += 1;
                let (ave, n) = parse_ave(
                    args,
                    &mut iarg,
                    "ave/time",
                    |m| format!("Unknown fix ave/time ave keyword {m}"),
                    |n| format!("Illegal fix ave/time ave window argument {n}; must be > 0"),
                )?;
                f.ave = ave;
                if ave == Ave::Window {
                    f.nwindow = n;
                }
            }
            "start" => {
                need(1)?;
                f.startstep = inumeric(&args[iarg + 1])?;
                iarg += 2;
            }
            "mode" => {
                need(1)?;
                f.vector_mode = match args[iarg + 1].as_str() {
                    "scalar" => false,
                    "vector" => true,
                    m => bail!("Unknown fix ave/time mode {m}"),
                };
                iarg += 2;
            }
            "off" => {
                need(1)?;
                let c = inumeric(&args[iarg + 1])?;
                if c < 1 || c as usize > f.values.len() {
                    bail!("Invalid fix ave/time off column {c}");
                }
                f.offcol[c as usize - 1] = true;
                iarg += 2;
            }
            "overwrite" => {
                f.overwrite = true;
                iarg += 1;
            }
            "format" => {
                need(1)?;
                f.format = Some(parse_format(&args[iarg + 1], "ave/time")?);
                iarg += 2;
            }
            "title1" | "title2" | "title3" => {
                need(1)?;
                let k = (key.as_bytes()[5] - b'1') as usize;
                titles[k] = Some(args[iarg + 1].clone());
                iarg += 2;
            }
            "yaml" | "colname" => bail!("Fix ave/time keyword {key} is not supported by rlmp"),
            _ => bail!("Unknown fix ave/time keyword {key}"),
        }
    }
    check_schedule("ave/time", (nevery, nrepeat, nfreq), f.ave, f.overwrite)?;
    f.check(sim)?;
    f.nrows = f.rows(sim)?;
    // extensive flags: those of the inputs (variables are intensive)
    let mut all_variable = f.vector_mode;
    for r in &f.values {
        let mut ext = false;
        let mut varlen = false;
        if let Some(p) = provider(sim, r)? {
            varlen = f.variable_length(sim, p);
            ext = match p {
                Provider::Fix(k) if r.index != 0 && !f.vector_mode => sim.modify.fixes[k]
                    .fix
                    .as_ref()
                    .is_some_and(|x| x.extensive_vector(r.index - 1)),
                _ => p.shape(sim).map(|s| s.extensive).unwrap_or(false),
            };
        }
        all_variable &= varlen;
        f.extlist.push(ext);
    }
    f.all_variable = all_variable;
    if let Some(mut fp) = file {
        let mut h = String::new();
        match &titles[0] {
            Some(t) => h.push_str(&format!("{t}\n")),
            None => h.push_str(&format!("# Time-averaged data for fix {}\n", info.id)),
        }
        match &titles[1] {
            Some(t) => h.push_str(&format!("{t}\n")),
            None if f.vector_mode => h.push_str("# TimeStep Number-of-rows\n"),
            None => {
                h.push_str("# TimeStep");
                for n in &names {
                    h.push_str(&format!(" {n}"));
                }
                h.push('\n');
            }
        }
        if f.vector_mode {
            match &titles[2] {
                Some(t) => h.push_str(&format!("{t}\n")),
                None => {
                    h.push_str("# Row");
                    for n in &names {
                        h.push_str(&format!(" {n}"));
                    }
                    h.push('\n');
                }
            }
        }
        fp.write_all(h.as_bytes())
            .map_err(|e| write_err("Error writing file header", e))?;
        f.filepos = fp.stream_position().unwrap_or(0);
        f.fp = Some(fp);
    }
    f.allocate()?;
    f.nvalid = f.nextvalid(sim.update.ntimestep);
    // LAMMPS's constructor: every compute that stores invocation times is told the
    // first sampling step (addstep_compute_all), since which ones the values invoke
    // (through variables, say) is not known yet
    sim.modify.addstep(f.nvalid, true);
    Ok(Box::new(f))
}

impl FixAveTime {
    /// The shape checks of LAMMPS's constructor.
    fn check(&self, sim: &Sim) -> Result<()> {
        for r in &self.values {
            let Some(p) = provider(sim, r)? else {
                match crate::input::variable::kind(sim, &r.id) {
                    None => bail!("Variable name {} for fix ave/time does not exist", r.id),
                    Some(crate::input::variable::VarKind::Atom) => {
                        bail!("Fix ave/time variable {} is not equal-style variable", r.id)
                    }
                    Some(_) => {}
                }
                if self.vector_mode || r.index != 0 {
                    bail!(
                        "Fix ave/time: vector-style variable v_{} is not supported by rlmp",
                        r.id
                    );
                }
                continue;
            };
            let kind = match p {
                Provider::Compute(_) => "compute",
                Provider::Fix(_) => "fix",
            };
            // a provider that is running right now is checked when evaluated
            let Ok(s) = p.shape(sim) else { continue };
            let id = &r.id;
            if !self.vector_mode {
                if r.index == 0 && !s.scalar {
                    bail!("Fix ave/time {kind} {id} does not calculate a scalar");
                }
                if r.index != 0 && s.nvec == 0 && !self.variable_length(sim, p) {
                    bail!("Fix ave/time {kind} {id} does not calculate a vector");
                }
                if r.index != 0 && s.nvec != 0 && r.index > s.nvec {
                    bail!("Fix ave/time {kind} {id} vector is accessed out-of-range");
                }
            } else {
                if r.index == 0 && s.nvec == 0 && !self.variable_length(sim, p) {
                    bail!("Fix ave/time {kind} {id} does not calculate a vector");
                }
                if r.index != 0 {
                    if let Provider::Fix(k) = p {
                        if sim.modify.fixes[k].info.style == "ave/chunk" {
                            bail!("Fix ave/time fix {id} array cannot have variable row length");
                        }
                    }
                    if s.array.0 == 0 {
                        bail!("Fix ave/time {kind} {id} does not calculate an array");
                    }
                    if r.index > s.array.1 {
                        bail!("Fix ave/time {kind} {id} array is accessed out-of-range");
                    }
                }
            }
        }
        Ok(())
    }

    /// Whether a provider's vector length varies (compute reduce/chunk).
    fn variable_length(&self, sim: &Sim, p: Provider) -> bool {
        match p {
            Provider::Compute(k) => sim.modify.computes[k].info.style == "reduce/chunk",
            Provider::Fix(_) => false,
        }
    }

    /// The number of rows (vector mode: the length of the first column).
    fn rows(&self, sim: &mut Sim) -> Result<usize> {
        if !self.vector_mode {
            return Ok(1);
        }
        let mut nrows = None;
        for r in &self.values {
            let Some(p) = provider(sim, r)? else { continue };
            if self.variable_length(sim, p) {
                // evaluate once so that the length is current
                if let Provider::Compute(k) = p {
                    crate::styles::modify::with_compute(sim, k, |c, s| c.vector(s, 0).map(|_| ()))
                        .ok();
                }
            }
            let s = p.shape(sim)?;
            let len = if r.index == 0 { s.nvec } else { s.array.0 };
            match nrows {
                None => nrows = Some(len),
                Some(n) if n != len => bail!("Fix ave/time columns have inconsistent lengths"),
                _ => {}
            }
        }
        Ok(nrows.unwrap_or(0))
    }

    fn allocate(&mut self) -> Result<()> {
        let n = self.nrows * self.values.len();
        self.array = vec![0.0; n];
        if self.array_total.len() != n {
            self.array_total = vec![0.0; n];
            if self.ave == Ave::Window {
                if self.nwindow.saturating_mul(n) > 200_000_000 {
                    bail!(
                        "Fix ave/time window of {} x {n} values is too large for rlmp",
                        self.nwindow
                    );
                }
                self.array_list = vec![vec![0.0; n]; self.nwindow];
            }
        }
        Ok(())
    }

    fn nextvalid(&self, step: i64) -> i64 {
        nextvalid_from(step, self.nevery, self.nrepeat, self.nfreq, self.startstep)
    }

    /// One value of this sample: row `i` of value `j`.
    fn one(&self, sim: &mut Sim, j: usize, i: usize) -> Result<f64> {
        let r = &self.values[j];
        if !self.vector_mode {
            return Ok(r.global(sim)?.0);
        }
        let Some(p) = provider(sim, r)? else {
            return Ok(0.0);
        };
        if r.index == 0 {
            p.vector(sim, i)
        } else {
            p.array(sim, i, r.index - 1)
        }
    }

    fn sample(&mut self, sim: &mut Sim) -> Result<()> {
        let step = sim.update.ntimestep;
        let nv = self.values.len();
        if self.irepeat == 0 {
            if self.vector_mode {
                let n = self.rows(sim)?;
                if n != self.nrows {
                    self.nrows = n;
                }
            }
            self.allocate()?;
        }
        for j in 0..nv {
            for i in 0..self.nrows {
                let v = self.one(sim, j, i)?;
                let a = &mut self.array[i * nv + j];
                if self.offcol[j] {
                    *a = v;
                } else {
                    *a += v;
                }
            }
        }
        self.irepeat += 1;
        if self.irepeat < self.nrepeat {
            self.nvalid += self.nevery;
            return Ok(());
        }
        self.irepeat = 0;
        self.nvalid = step + self.nfreq - (self.nrepeat - 1) * self.nevery;
        let repeat = self.nrepeat as f64;
        let n = self.nrows * nv;
        for k in 0..n {
            if !self.offcol[k % nv] {
                self.array[k] /= repeat;
            }
        }
        match self.ave {
            Ave::One => {
                self.array_total.copy_from_slice(&self.array);
                self.norm = 1;
            }
            Ave::Running => {
                for k in 0..n {
                    self.array_total[k] += self.array[k];
                }
                self.norm += 1;
            }
            Ave::Window => {
                let w = self.iwindow;
                for k in 0..n {
                    self.array_total[k] += self.array[k];
                    if self.window_limit {
                        self.array_total[k] -= self.array_list[w][k];
                    }
                    self.array_list[w][k] = self.array[k];
                }
                self.iwindow += 1;
                if self.iwindow == self.nwindow {
                    self.iwindow = 0;
                    self.window_limit = true;
                }
                self.norm = if self.window_limit {
                    self.nwindow
                } else {
                    self.iwindow
                };
            }
        }
        let norm = self.norm as f64;
        for k in 0..n {
            if self.offcol[k % nv] {
                self.array_total[k] = norm * self.array[k];
            }
        }
        self.write(step)
    }

    fn write(&mut self, step: i64) -> Result<()> {
        let Some(fp) = self.fp.as_mut() else {
            return Ok(());
        };
        let nv = self.values.len();
        let norm = self.norm as f64;
        let mut s = String::new();
        if self.vector_mode {
            s.push_str(&format!("{step} {}\n", self.nrows));
            for i in 0..self.nrows {
                s.push_str(&format!("{}", i + 1));
                for j in 0..nv {
                    s.push_str(&fmt_value(
                        &self.format,
                        self.array_total[i * nv + j] / norm,
                    ));
                }
                s.push('\n');
            }
        } else {
            s.push_str(&format!("{step}"));
            for j in 0..nv {
                s.push_str(&fmt_value(&self.format, self.array_total[j] / norm));
            }
            s.push('\n');
        }
        write_block(
            fp,
            &s,
            self.overwrite,
            self.filepos,
            "Error writing out time averaged data",
        )
    }

    fn total(&self, i: usize, j: usize) -> f64 {
        if self.norm == 0 || (self.all_variable && i > 0) {
            return 0.0;
        }
        self.array_total
            .get(i * self.values.len() + j)
            .map(|v| v / self.norm as f64)
            .unwrap_or(0.0)
    }
}

impl Fix for FixAveTime {
    fn mask(&self) -> u32 {
        mask::END_OF_STEP
    }
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        for r in &self.values {
            provider(sim, r)?;
            if r.kind == RefKind::Variable && crate::input::variable::kind(sim, &r.id).is_none() {
                bail!("Variable name {} for fix ave/time does not exist", r.id);
            }
        }
        if self.nvalid < sim.update.ntimestep {
            self.irepeat = 0;
            self.nvalid = self.nextvalid(sim.update.ntimestep);
            sim.modify.addstep(self.nvalid, true);
        }
        Ok(())
    }
    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        self.end_of_step(sim)
    }
    fn needs_ev(&self, step: i64) -> bool {
        step == self.nvalid
    }
    fn end_of_step(&mut self, sim: &mut Sim) -> Result<()> {
        let step = sim.update.ntimestep;
        if step < self.startstep || step != self.nvalid {
            return Ok(());
        }
        // computes invoked while sampling are invoked again at the next sample
        // (LAMMPS's clearstep_compute / addstep_compute(nvalid))
        sim.modify.clearstep();
        // nothing changes while the values of one sample are read: they share the
        // per-atom columns and atom-style variables they have in common
        let r = crate::input::variable::with_scope(sim, |sim| self.sample(sim));
        sim.modify.addstep(self.nvalid, false);
        r
    }
    fn has_scalar(&self) -> bool {
        !self.vector_mode && self.values.len() == 1
    }
    fn compute_scalar(&mut self, _sim: &mut Sim) -> Result<f64> {
        Ok(self.total(0, 0))
    }
    fn size_vector(&self) -> usize {
        match (self.vector_mode, self.values.len()) {
            (false, 1) => 0,
            (false, n) => n,
            (true, 1) => self.nrows,
            (true, _) => 0,
        }
    }
    fn compute_vector(&mut self, _sim: &mut Sim, i: usize) -> Result<f64> {
        if self.vector_mode {
            if i >= self.nrows {
                return Ok(0.0);
            }
            return Ok(self.total(i, 0));
        }
        if i >= self.values.len() {
            return Ok(0.0);
        }
        Ok(self.total(0, i))
    }
    fn size_array(&self) -> (usize, usize) {
        if self.vector_mode && self.values.len() > 1 {
            (self.nrows, self.values.len())
        } else {
            (0, 0)
        }
    }
    fn compute_array(&mut self, _sim: &mut Sim, i: usize, j: usize) -> Result<f64> {
        if i >= self.nrows || j >= self.values.len() {
            return Ok(0.0);
        }
        Ok(self.total(i, j))
    }
    fn extensive(&self) -> bool {
        self.extlist.first().copied().unwrap_or(false)
    }
    fn extensive_vector(&self, i: usize) -> bool {
        if self.vector_mode {
            return self.extensive();
        }
        self.extlist.get(i).copied().unwrap_or(false)
    }
    fn pack_global(&self, _sim: &Sim) -> Vec<f64> {
        let mut out = vec![
            self.irepeat as f64,
            self.nvalid as f64,
            self.iwindow as f64,
            self.window_limit as u8 as f64,
            self.norm as f64,
            self.nrows as f64,
            self.array_list.len() as f64,
        ];
        out.extend(&self.array);
        out.extend(&self.array_total);
        for l in &self.array_list {
            out.extend(l);
        }
        out
    }
    fn unpack_global(&mut self, _sim: &mut Sim, data: &[f64]) -> Result<()> {
        let bad = || Error::new("Invalid fix ave/time restart data".to_string());
        if data.len() < 7 {
            return Err(bad());
        }
        let u = |k: usize| -> Result<usize> {
            let v = data[k];
            if !(v >= 0.0 && v < 1.0e9) {
                return Err(bad());
            }
            Ok(v as usize)
        };
        let (nrows, nl) = (u(5)?, u(6)?);
        let n = nrows.checked_mul(self.values.len()).ok_or_else(bad)?;
        let window_ok = if self.ave == Ave::Window {
            nl == self.nwindow && u(2)? < self.nwindow.max(1)
        } else {
            nl == 0
        };
        if !window_ok || data.len() != 7 + n * (2 + nl) {
            return Err(bad());
        }
        self.irepeat = data[0] as i64;
        self.nvalid = data[1] as i64;
        self.iwindow = u(2)?;
        self.window_limit = data[3] != 0.0;
        self.norm = u(4)?;
        self.nrows = nrows;
        let mut p = 7;
        self.array = data[p..p + n].to_vec();
        p += n;
        self.array_total = data[p..p + n].to_vec();
        p += n;
        self.array_list = (0..nl)
            .map(|k| data[p + k * n..p + (k + 1) * n].to_vec())
            .collect();
        Ok(())
    }
}
