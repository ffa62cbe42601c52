//! Dumps (`dump ID group atom|custom N file ...`, `dump_modify`, `undump`, `write_dump`).
//! One file per style: [`atom`] and [`custom`]; this module holds what they share: the
//! settings, the file handling, the header and the row selection/sorting.

pub mod atom;
pub mod custom;

use super::format::Format;
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Groups;
use crate::util::{inumeric, logical};
use std::fs::File;
use std::io::{BufWriter, Write};

/// The style-specific part of a dump.
#[derive(Debug, Clone)]
pub enum Style {
    Atom(atom::AtomStyle),
    Custom(custom::CustomStyle),
}

/// `dump_modify sort` setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sort {
    Off,
    Id,
    /// Column (0-based) and descending flag.
    Column(usize, bool),
}

/// One defined dump.
pub struct Dump {
    pub id: String,
    pub group: usize,
    pub groupbit: u32,
    pub style: Style,
    pub every: i64,
    pub file: String,
    /// File name contains `*` (one file per snapshot).
    pub multifile: bool,
    pub pad: usize,
    pub sort: Sort,
    pub first: bool,
    pub append: bool,
    pub flush: bool,
    pub units: bool,
    pub time: bool,
    pub region: Option<String>,
    /// Element names per type (`dump_modify element`), index 0 unused.
    pub elements: Vec<String>,
    pub format_line: Option<String>,
    pub format_int: Option<String>,
    pub format_float: Option<String>,
    pub format_column: Vec<Option<String>>,
    pub colname: Vec<Option<String>>,
    writer: Option<BufWriter<File>>,
    unit_count: usize,
    /// Step of the last snapshot, and the next one due in the current run.
    pub last_dump: Option<i64>,
    pub next_dump: i64,
}

impl Dump {
    /// Parse `dump ID group style N file args...`.
    pub fn create(sim: &mut Sim, args: &[String]) -> Result<Dump> {
        if args.len() < 5 {
            bail!("Illegal dump command: missing argument(s)");
        }
        let id = args[0].clone();
        if !id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            bail!("Dump ID {id} must only have alphanumeric or underscore characters");
        }
        let Some(group) = sim.groups.find(&args[1]) else {
            bail!("Could not find dump group ID {}", args[1]);
        };
        let every = inumeric(&args[3])?;
        if every <= 0 {
            bail!("Invalid dump frequency {every}");
        }
        let file = args[4].clone();
        if file.ends_with(".gz") || file.ends_with(".zst") || file.ends_with(".bin") {
            bail!("Compressed or binary dump file {file} is not supported by rlmp");
        }
        if file.contains('%') {
            bail!("Multi-processor dump file {file} is not supported by rlmp");
        }
        let style = match args[2].as_str() {
            "atom" => {
                if args.len() != 5 {
                    bail!("Illegal dump atom command");
                }
                Style::Atom(atom::AtomStyle::default())
            }
            "custom" => {
                if args.len() == 5 {
                    bail!("No dump custom arguments specified");
                }
                Style::Custom(custom::CustomStyle::parse(sim, &args[5..])?)
            }
            s => bail!("Unrecognized dump style '{s}'"),
        };
        let ncol = match &style {
            Style::Atom(_) => 8,
            Style::Custom(c) => c.columns.len(),
        };
        Ok(Dump {
            id,
            group,
            groupbit: Groups::bit(group),
            style,
            every,
            multifile: file.contains('*'),
            file,
            pad: 0,
            sort: Sort::Off,
            first: false,
            append: false,
            flush: true,
            units: false,
            time: false,
            region: None,
            elements: Vec::new(),
            format_line: None,
            format_int: None,
            format_float: None,
            format_column: vec![None; ncol],
            colname: vec![None; ncol],
            writer: None,
            unit_count: 0,
            last_dump: None,
            next_dump: 0,
        })
    }

    /// Number of columns.
    fn ncol(&self) -> usize {
        match &self.style {
            Style::Atom(a) => {
                if a.image {
                    8
                } else {
                    5
                }
            }
            Style::Custom(c) => c.columns.len(),
        }
    }

    /// Column index from a 1-based number or a column keyword.
    fn column_of(&self, key: &str, what: &str) -> Result<usize> {
        let n = self.ncol() as i64;
        let names: Vec<String> = match &self.style {
            Style::Atom(a) => a.default_columns(),
            Style::Custom(c) => c.columns.iter().map(|c| c.name.clone()).collect(),
        };
        let icol = if let Ok(i) = key.parse::<i64>() {
            (if i < 0 { n + i + 1 } else { i }) - 1
        } else {
            names
                .iter()
                .position(|w| w == key)
                .map(|p| p as i64)
                .unwrap_or(-1)
        };
        if icol < 0 || icol >= n {
            bail!("Incorrect dump_modify {what} argument: {key}");
        }
        Ok(icol as usize)
    }

    /// `dump_modify` keywords (also the `modify` part of `write_dump`).
    pub fn modify_params(&mut self, sim: &Sim, args: &[String]) -> Result<()> {
        let mut i = 0;
        while i < args.len() {
            let key = args[i].as_str();
            let need = |n: usize| -> Result<()> {
                if i + n > args.len() {
                    bail!("Illegal dump_modify {key} command: missing argument(s)");
                }
                Ok(())
            };
            need(2)?;
            let val = args[i + 1].as_str();
            match key {
                "append" => self.append = logical(val)?,
                "buffer" => {
                    logical(val)?;
                }
                "first" => self.first = logical(val)?,
                "flush" => self.flush = logical(val)?,
                "units" => self.units = logical(val)?,
                "time" => self.time = logical(val)?,
                "every" => {
                    if val.starts_with("v_") {
                        bail!("dump_modify every v_name is not supported by rlmp");
                    }
                    let n = inumeric(val)?;
                    if n <= 0 {
                        bail!("Illegal dump_modify every value: {n}");
                    }
                    self.every = n;
                }
                "pad" => {
                    let n = crate::util::inumeric32(val)?;
                    if n < 0 {
                        bail!("Illegal dump_modify pad value: {n}");
                    }
                    self.pad = n as usize;
                }
                "region" => {
                    if val == "none" {
                        self.region = None;
                    } else {
                        if sim.regions.find(val).is_none() {
                            bail!("Dump_modify region ID {val} does not exist");
                        }
                        self.region = Some(val.to_string());
                    }
                }
                "sort" => {
                    self.sort = match val {
                        "off" => Sort::Off,
                        "id" => Sort::Id,
                        _ => {
                            let c = inumeric(val)?;
                            if c == 0 {
                                Sort::Id
                            } else {
                                Sort::Column(c.unsigned_abs() as usize - 1, c < 0)
                            }
                        }
                    }
                }
                "element" => {
                    let nt = sim.atoms.ntypes;
                    if i + 1 + nt > args.len() {
                        bail!("Dump modify element names do not match atom types");
                    }
                    self.elements = std::iter::once(String::new())
                        .chain(args[i + 1..i + 1 + nt].iter().cloned())
                        .collect();
                    i += 1 + nt;
                    continue;
                }
                "scale" | "image" => match &mut self.style {
                    Style::Atom(a) => {
                        let on = logical(val)?;
                        if key == "scale" {
                            a.scale = on;
                        } else {
                            a.image = on;
                        }
                        self.colname.iter_mut().for_each(|c| *c = None);
                    }
                    Style::Custom(_) => bail!("Illegal dump_modify command: {key}"),
                },
                "colname" => {
                    if val == "default" {
                        self.colname.iter_mut().for_each(|c| *c = None);
                    } else {
                        need(3)?;
                        let c = self.column_of(val, "colname")?;
                        self.colname[c] = Some(args[i + 2].clone());
                        i += 3;
                        continue;
                    }
                }
                "format" => {
                    if val == "none" {
                        self.format_line = None;
                        self.format_int = None;
                        self.format_float = None;
                        self.format_column.iter_mut().for_each(|c| *c = None);
                    } else {
                        need(3)?;
                        let f = args[i + 2].clone();
                        Format::parse(&f)?;
                        match val {
                            "line" => self.format_line = Some(f),
                            "int" | "float" if matches!(self.style, Style::Atom(_)) => {
                                bail!("Unknown dump_modify format keyword: {val}")
                            }
                            "int" => self.format_int = Some(f),
                            "float" => self.format_float = Some(f),
                            k => {
                                if matches!(self.style, Style::Atom(_)) {
                                    bail!("Unknown dump_modify format keyword: {k}");
                                }
                                let c = self.column_of(k, "format")?;
                                self.format_column[c] = Some(f);
                            }
                        }
                        i += 3;
                        continue;
                    }
                }
                _ => bail!("Dump_modify keyword {key} is not supported by rlmp"),
            }
            i += 2;
        }
        Ok(())
    }

    /// Check that everything the dump refers to exists (LAMMPS's `Dump::init`).
    pub fn init(&mut self, sim: &Sim) -> Result<()> {
        if let Style::Custom(c) = &self.style {
            c.check(sim)?;
        }
        if let Some(r) = &self.region {
            if sim.regions.find(r).is_none() {
                bail!("Region ID {r} for dump custom does not exist");
            }
        }
        Ok(())
    }

    fn filename(&self, step: i64) -> String {
        if !self.multifile {
            return self.file.clone();
        }
        let s = if self.pad > 0 {
            // zero-padded by hand: a width beyond 65535 would stop Rust's formatter
            let digits = step.to_string();
            // (past PATH_MAX the file cannot be opened however long the name is)
            let zeros = self.pad.saturating_sub(digits.len()).min(4097);
            let (sign, digits) = match digits.strip_prefix('-') {
                Some(d) => ("-", d.to_string()),
                None => ("", digits),
            };
            format!("{sign}{}{digits}", "0".repeat(zeros))
        } else {
            step.to_string()
        };
        self.file.replacen('*', &s, 1)
    }

    fn open(&mut self, step: i64) -> Result<()> {
        if self.writer.is_some() && !self.multifile {
            return Ok(());
        }
        let name = self.filename(step);
        let f = if self.append && !self.multifile {
            std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&name)
        } else {
            File::create(&name)
        };
        match f {
            Ok(f) => self.writer = Some(BufWriter::new(f)),
            Err(e) => {
                let msg = e.to_string();
                let msg = msg.split(" (os error").next().unwrap_or("");
                bail!("Cannot open dump file {name}:{msg}")
            }
        }
        Ok(())
    }

    /// Open the single file at the first run after creation (as LAMMPS's init_style).
    pub fn open_single(&mut self, step: i64) -> Result<()> {
        if !self.multifile && self.writer.is_none() {
            self.open(step)?;
        }
        Ok(())
    }

    /// Indices of the atoms to write, in output order.
    fn select(&self, sim: &Sim, values: Option<&[Vec<f64>]>) -> Result<Vec<usize>> {
        let region = match &self.region {
            Some(r) => match sim.regions.find(r) {
                Some(reg) => Some(reg),
                None => bail!("Region ID {r} for dump custom does not exist"),
            },
            None => None,
        };
        let a = &sim.atoms;
        let mut idx: Vec<usize> = (0..a.len())
            .filter(|&i| a.mask[i] & self.groupbit != 0)
            .filter(|&i| region.as_ref().map(|r| r.matches(&a.x[i])).unwrap_or(true))
            .collect();
        match self.sort {
            Sort::Off => {}
            Sort::Id => idx.sort_by_key(|&i| a.tag[i]),
            Sort::Column(c, desc) => {
                let col: Vec<f64> = match values.and_then(|v| v.get(c)) {
                    Some(v) => v.clone(),
                    None => bail!("Dump sort column is invalid"),
                };
                idx.sort_by(|&p, &q| {
                    let o = col[p]
                        .partial_cmp(&col[q])
                        .unwrap_or(std::cmp::Ordering::Equal);
                    if desc {
                        o.reverse()
                    } else {
                        o
                    }
                });
            }
        }
        Ok(idx)
    }

    /// Write one snapshot at the current step.
    pub fn write(&mut self, sim: &mut Sim) -> Result<()> {
        let step = sim.update.ntimestep;
        // Per-atom values for every local atom, one vector per column.
        let (values, formats, columns) = match &self.style {
            Style::Atom(a) => {
                let v = a.values(sim);
                let f = a.line_format(self.format_line.as_deref())?;
                let c = a.header_columns(&self.colname);
                (v, f, c)
            }
            Style::Custom(c) => {
                let v = c.values(sim, self.groupbit)?;
                let f = c.formats(self)?;
                let h = c.header_columns(&self.colname);
                (v, f, h)
            }
        };
        if let Some(r) = self.region.as_ref().and_then(|r| sim.regions.find(r)) {
            crate::styles::region::prematch(sim, &r)?;
        }
        let idx = self.select(sim, Some(&values))?;
        let mut out = String::new();
        if self.units && self.unit_count == 0 {
            self.unit_count += 1;
            out.push_str(&format!("ITEM: UNITS\n{}\n", sim.units.style));
        }
        if self.time {
            out.push_str(&format!(
                "ITEM: TIME\n{}\n",
                super::format::format_g(sim.update.time(), 16, false)
            ));
        }
        let d = &sim.domain;
        let e = |v: f64| super::format::format_e(v, 16);
        out.push_str(&format!(
            "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS {}\n{} {}\n{} {}\n{} {}\nITEM: ATOMS {}\n",
            idx.len(),
            d.boundary_string(),
            e(d.boxlo.x),
            e(d.boxhi.x),
            e(d.boxlo.y),
            e(d.boxhi.y),
            e(d.boxlo.z),
            e(d.boxhi.z),
            columns
        ));
        // the rows, formatted in parallel blocks and joined in order
        let elements = &self.elements;
        let typ = &sim.atoms.typ[..];
        let style = &self.style;
        let rows = |s: &mut String, ids: &[usize]| -> Result<()> {
            s.reserve(ids.len() * 16 * formats.len().max(1));
            for &i in ids {
                match style {
                    Style::Atom(_) => atom::AtomStyle::row_into(s, &values, i, &formats)?,
                    Style::Custom(c) => c.row_into(s, typ, &values, i, &formats, elements)?,
                }
                s.push('\n');
            }
            Ok(())
        };
        {
            use rayon::prelude::*;
            const ROWS: usize = 2048;
            if idx.len() <= ROWS || rayon::current_num_threads() <= 1 {
                rows(&mut out, &idx)?;
            } else {
                let parts: Vec<String> = idx
                    .par_chunks(ROWS)
                    .map(|ids| {
                        let mut s = String::new();
                        rows(&mut s, ids).map(|_| s)
                    })
                    .collect::<Result<Vec<String>>>()?;
                for p in &parts {
                    out.push_str(p);
                }
            }
        }
        self.open(step)?;
        if let Some(w) = self.writer.as_mut() {
            w.write_all(out.as_bytes())?;
            if self.flush || self.multifile {
                w.flush()?;
            }
        }
        if self.multifile {
            self.writer = None;
        }
        Ok(())
    }

    /// Flush the open file, if any.
    pub fn flush_file(&mut self) {
        if let Some(w) = self.writer.as_mut() {
            let _ = w.flush();
        }
    }

    /// Flush and close the file.
    pub fn close(&mut self) {
        if let Some(w) = self.writer.as_mut() {
            let _ = w.flush();
        }
        self.writer = None;
    }
}

impl Drop for Dump {
    fn drop(&mut self) {
        self.close();
    }
}
