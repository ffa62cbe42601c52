//! `dump ID group custom N file col1 col2 ...`: any per-atom attribute (see
//! [`crate::output::peratom::Attr`]), `element`, and `c_ID`, `c_ID[i]`, `f_ID`,
//! `f_ID[i]`, `v_name` (the SPH fields need `compute property/atom`, as in LAMMPS).
//! Default formats `%d` for integers and `%g` for floats, one blank
//! apart, no trailing blank.

use super::Dump;
use crate::bail;
use crate::error::Result;
use crate::output::format::{Arg, Format};
use crate::output::peratom::Attr;
use crate::sim::Sim;
use crate::styles::compute::refs::Ref;

/// What a column holds.
#[derive(Debug, Clone, PartialEq)]
pub enum ColKind {
    Attr(Attr),
    Ref(Ref),
    Element,
}

/// One dump column.
#[derive(Debug, Clone)]
pub struct Column {
    pub name: String,
    pub kind: ColKind,
}

impl Column {
    fn is_int(&self) -> bool {
        matches!(self.kind, ColKind::Attr(a) if a.is_int())
    }
}

/// Settings of a `dump custom`.
#[derive(Debug, Clone)]
pub struct CustomStyle {
    pub columns: Vec<Column>,
}

impl CustomStyle {
    /// Parse the column keywords.
    pub fn parse(sim: &Sim, args: &[String]) -> Result<CustomStyle> {
        let mut columns = Vec::new();
        for a in args {
            let kind = if a == "element" {
                ColKind::Element
            } else if let Some(attr) = Attr::parse(a).filter(|t| !t.is_sph()) {
                attr.check(sim)?;
                ColKind::Attr(attr)
            } else if let Some(r) = Ref::parse(a)? {
                r.check_peratom(sim, "dump custom")?;
                ColKind::Ref(r)
            } else {
                bail!("Invalid attribute {a} in dump custom command");
            };
            columns.push(Column {
                name: a.clone(),
                kind,
            });
        }
        Ok(CustomStyle { columns })
    }

    /// Check references again (at run init: computes may have been deleted).
    pub fn check(&self, sim: &Sim) -> Result<()> {
        for c in &self.columns {
            if let ColKind::Ref(r) = &c.kind {
                r.check_peratom(sim, "dump custom")?;
            }
        }
        Ok(())
    }

    /// The `ITEM: ATOMS` column string.
    pub fn header_columns(&self, colname: &[Option<String>]) -> String {
        self.columns
            .iter()
            .enumerate()
            .map(|(k, c)| colname.get(k).cloned().flatten().unwrap_or(c.name.clone()))
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Column values for every local atom.
    pub fn values(&self, sim: &mut Sim, groupbit: u32) -> Result<Vec<Vec<f64>>> {
        let mut out = Vec::with_capacity(self.columns.len());
        for c in &self.columns {
            out.push(match &c.kind {
                ColKind::Attr(a) => a.column(sim),
                ColKind::Element => Attr::Type.column(sim),
                ColKind::Ref(r) => {
                    let v = r.peratom(sim, groupbit)?;
                    if v.len() < sim.atoms.len() {
                        bail!("Dump custom column {} has too few values", c.name);
                    }
                    v
                }
            });
        }
        Ok(out)
    }

    /// Per-column formats (line < int/float < column priority), each followed by a blank
    /// except the last.
    pub fn formats(&self, d: &Dump) -> Result<Vec<Format>> {
        let default: Vec<String> = self
            .columns
            .iter()
            .map(|c| match c.kind {
                ColKind::Element => "%s".to_string(),
                _ if c.is_int() => "%d".to_string(),
                _ => "%g".to_string(),
            })
            .collect();
        let words: Vec<String> = match &d.format_line {
            Some(l) => l.split_whitespace().map(String::from).collect(),
            None => default,
        };
        let n = self.columns.len();
        if words.len() < n {
            bail!("Dump_modify format line is too short");
        }
        let mut out = Vec::with_capacity(n);
        for (k, c) in self.columns.iter().enumerate() {
            let f = if let Some(f) = d.format_column.get(k).cloned().flatten() {
                f
            } else if c.is_int() && d.format_int.is_some() {
                d.format_int.clone().unwrap_or_default()
            } else if !c.is_int() && c.kind != ColKind::Element && d.format_float.is_some() {
                d.format_float.clone().unwrap_or_default()
            } else {
                words[k].clone()
            };
            let f = if k + 1 < n { format!("{f} ") } else { f };
            out.push(Format::parse(&f)?);
        }
        Ok(out)
    }

    /// One row (no newline) for atom `i` (of types `typ`), appended to `out`.
    pub fn row_into(
        &self,
        out: &mut String,
        typ: &[i32],
        values: &[Vec<f64>],
        i: usize,
        formats: &[Format],
        elements: &[String],
    ) -> Result<()> {
        for (k, c) in self.columns.iter().enumerate() {
            let v = values[k][i];
            match &c.kind {
                ColKind::Element => {
                    let t = typ[i] as usize;
                    let name = elements.get(t).map(|s| s.as_str()).unwrap_or("C");
                    formats[k].apply_into(out, &[Arg::Str(name)])?
                }
                _ if c.is_int() => formats[k].apply_into(out, &[Arg::Int(v as i64)])?,
                _ => formats[k].apply_into(out, &[Arg::Float(v)])?,
            }
        }
        Ok(())
    }
}
