//! `dump ID group atom N file`: columns `id type xs ys zs` (scaled by default), or
//! `id type x y z` with `dump_modify scale no`, plus `ix iy iz` with `image yes`; the
//! line format is `%d %d %g %g %g` unless `dump_modify format line` replaces it.

use crate::error::Result;
use crate::output::format::{Arg, Format};
use crate::output::peratom::Attr;
use crate::sim::Sim;

/// Settings of a `dump atom`.
#[derive(Debug, Clone)]
pub struct AtomStyle {
    pub scale: bool,
    pub image: bool,
}

impl Default for AtomStyle {
    fn default() -> Self {
        AtomStyle {
            scale: true,
            image: false,
        }
    }
}

impl AtomStyle {
    /// The column names without user renames.
    pub fn default_columns(&self) -> Vec<String> {
        let mut c = vec!["id", "type"];
        if self.scale {
            c.extend(["xs", "ys", "zs"]);
        } else {
            c.extend(["x", "y", "z"]);
        }
        if self.image {
            c.extend(["ix", "iy", "iz"]);
        }
        c.into_iter().map(String::from).collect()
    }

    /// The `ITEM: ATOMS` column string.
    pub fn header_columns(&self, colname: &[Option<String>]) -> String {
        self.default_columns()
            .into_iter()
            .enumerate()
            .map(|(k, n)| colname.get(k).cloned().flatten().unwrap_or(n))
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Column values for every local atom.
    pub fn values(&self, sim: &Sim) -> Vec<Vec<f64>> {
        let mut attrs = vec![Attr::Id, Attr::Type];
        if self.scale {
            attrs.extend([Attr::Xs, Attr::Ys, Attr::Zs]);
        } else {
            attrs.extend([Attr::X, Attr::Y, Attr::Z]);
        }
        if self.image {
            attrs.extend([Attr::Ix, Attr::Iy, Attr::Iz]);
        }
        attrs.iter().map(|a| a.column(sim)).collect()
    }

    /// The whole-line format (one entry).
    pub fn line_format(&self, user: Option<&str>) -> Result<Vec<Format>> {
        let f = match user {
            Some(u) => u.to_string(),
            None if self.image => "%d %d %g %g %g %d %d %d".to_string(),
            None => "%d %d %g %g %g".to_string(),
        };
        Ok(vec![Format::parse(&f)?])
    }

    /// One row (no newline) for atom `i`, appended to `out`.
    pub fn row_into(
        out: &mut String,
        values: &[Vec<f64>],
        i: usize,
        formats: &[Format],
    ) -> Result<()> {
        let mut args = [Arg::Int(0); 8];
        let n = values.len().min(args.len());
        for (k, col) in values.iter().take(n).enumerate() {
            args[k] = if !(2..5).contains(&k) {
                Arg::Int(col[i] as i64)
            } else {
                Arg::Float(col[i])
            };
        }
        formats[0].apply_into(out, &args[..n])
    }
}
