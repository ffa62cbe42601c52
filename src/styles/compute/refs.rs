//! References to other values by name: `c_ID`, `c_ID[i]`, `f_ID`, `f_ID[i]`, `v_name`
//! (LAMMPS's `ArgInfo`), and their per-atom or global evaluation.

use crate::bail;
use crate::error::Result;
use crate::input::variable;
use crate::sim::Sim;
use crate::styles::modify::Provider;

/// What a reference names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefKind {
    Compute,
    Fix,
    Variable,
}

/// A parsed `c_ID[i]`-style reference; `index` is 1-based, 0 when absent; `index2`
/// is the column of a global-array reference `c_ID[i][j]` (1-based, 0 when absent).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ref {
    pub kind: RefKind,
    pub id: String,
    pub index: usize,
    pub index2: usize,
}

impl Ref {
    /// Parse `word`; `Ok(None)` when it is not a `c_`/`f_`/`v_` reference.
    pub fn parse(word: &str) -> Result<Option<Ref>> {
        let kind = if let Some(r) = word.strip_prefix("c_") {
            (RefKind::Compute, r)
        } else if let Some(r) = word.strip_prefix("f_") {
            (RefKind::Fix, r)
        } else if let Some(r) = word.strip_prefix("v_") {
            (RefKind::Variable, r)
        } else {
            return Ok(None);
        };
        let (k, rest) = kind;
        let one = |inner: &str| -> Result<usize> {
            match inner.parse() {
                Ok(i) if i > 0 => Ok(i),
                _ => bail!("Illegal index in reference {word}"),
            }
        };
        let (id, index, index2) = match rest.find('[') {
            None => (rest.to_string(), 0, 0),
            Some(p) => {
                let Some(inner) = rest[p + 1..].strip_suffix(']') else {
                    bail!("Illegal reference {word}: missing ']'");
                };
                let (a, b) = match inner.split_once("][") {
                    Some((a, b)) => (a, Some(b)),
                    None => (inner, None),
                };
                let bad = |t: &str| t.contains('[') || t.contains(']');
                if bad(a) || b.is_some_and(bad) {
                    bail!("Illegal reference {word}");
                }
                let j = match b {
                    Some(b) => one(b)?,
                    None => 0,
                };
                (rest[..p].to_string(), one(a)?, j)
            }
        };
        if id.is_empty() {
            bail!("Illegal reference {word}: empty ID");
        }
        Ok(Some(Ref {
            kind: k,
            id,
            index,
            index2,
        }))
    }

    /// The compute or fix named (None for a variable); `what` prefixes the "Could not
    /// find" message when given, else LAMMPS's plain `Could not find compute ID` text.
    fn provider(&self, sim: &Sim, what: Option<&str>) -> Result<Option<Provider>> {
        let (found, kind) = match self.kind {
            RefKind::Compute => (
                sim.modify.find_compute(&self.id).map(Provider::Compute),
                "compute",
            ),
            RefKind::Fix => (sim.modify.find_fix(&self.id).map(Provider::Fix), "fix"),
            RefKind::Variable => return Ok(None),
        };
        match (found, what) {
            (Some(p), _) => Ok(Some(p)),
            (None, Some(w)) => bail!("Could not find {w} {kind} ID {}", self.id),
            (None, None) => bail!("Could not find {kind} ID {}", self.id),
        }
    }

    /// Whether evaluating the reference again while the simulation does not change can
    /// only give the same values (see [`crate::styles::compute::Compute::pure`]).
    pub fn pure(&self, sim: &Sim) -> bool {
        match self.kind {
            RefKind::Compute => sim.modify.find_compute(&self.id).is_some_and(|k| {
                sim.modify.computes[k]
                    .compute
                    .as_ref()
                    .is_some_and(|c| c.pure(sim))
            }),
            RefKind::Fix => false,
            RefKind::Variable => variable::pure_var(sim, &self.id),
        }
    }

    /// Check that a per-atom reference can be evaluated (the compute/fix/variable exists
    /// and has per-atom data of the right shape). `what` names the user for messages.
    pub fn check_peratom(&self, sim: &Sim, what: &str) -> Result<()> {
        if self.index2 != 0 {
            bail!("{what} reference {} cannot have two indices", self.id);
        }
        if let Some(p) = self.provider(sim, Some(what))? {
            // a provider that is running right now is checked when it is evaluated
            if let Ok(shape) = p.shape(sim) {
                check_cols(shape.ncols, self.index, what, p.kind(), &self.id)?;
            }
            return Ok(());
        }
        if self.index != 0 {
            bail!("{what} variable v_{} cannot be indexed", self.id);
        }
        match variable::kind(sim, &self.id) {
            None => bail!("Could not find {what} variable name {}", self.id),
            Some(variable::VarKind::Atom) => Ok(()),
            Some(_) => bail!("{what} variable {} is not atom-style variable", self.id),
        }
    }

    /// Per-atom values for every local atom (variables give 0 outside `groupbit`).
    pub fn peratom(&self, sim: &mut Sim, groupbit: u32) -> Result<Vec<f64>> {
        let idx = self.index;
        let Some(p) = self.provider(sim, None)? else {
            return variable::evaluate_atom(sim, &self.id, groupbit);
        };
        check_cols(p.shape(sim)?.ncols, idx, "per-atom", p.kind(), &self.id)?;
        p.peratom(sim, idx.saturating_sub(1))
    }

    /// Global value: compute/fix scalar (index 0) or vector element, or an equal-style
    /// variable. Returns the value and whether it is extensive.
    pub fn global(&self, sim: &mut Sim) -> Result<(f64, bool)> {
        let idx = self.index;
        let Some(p) = self.provider(sim, None)? else {
            if idx != 0 {
                bail!(
                    "Vector-style variable v_{}[{idx}] is not supported by rlmp",
                    self.id
                );
            }
            return Ok((variable::evaluate_equal(sim, &self.id)?, false));
        };
        let shape = p.shape(sim)?;
        let kind = if matches!(p, Provider::Compute(_)) {
            "Compute"
        } else {
            "Fix"
        };
        let v = if self.index2 != 0 {
            let (rows, cols) = shape.array;
            if rows == 0 {
                bail!("{kind} {} does not compute an array", self.id);
            }
            let variable = match p {
                Provider::Compute(k) => sim.modify.computes[k]
                    .compute
                    .as_ref()
                    .is_some_and(|c| c.array_rows_variable()),
                Provider::Fix(k) => sim.modify.fixes[k]
                    .fix
                    .as_ref()
                    .is_some_and(|f| f.array_rows_variable()),
            };
            if (idx > rows && !variable) || self.index2 > cols {
                bail!("{kind} {} array is accessed out-of-range", self.id);
            }
            p.array(sim, idx - 1, self.index2 - 1)?
        } else if idx == 0 {
            if !shape.scalar {
                bail!("{kind} {} does not compute a scalar", self.id);
            }
            p.scalar(sim)?
        } else {
            if shape.nvec == 0 {
                bail!("{kind} {} does not compute a vector", self.id);
            }
            if idx > shape.nvec {
                bail!("{kind} {} vector is accessed out-of-range", self.id);
            }
            p.vector(sim, idx - 1)?
        };
        // a fix's vector elements may differ (fix ave/time's extlist)
        let ext = match p {
            Provider::Fix(k) if idx != 0 && self.index2 == 0 => sim.modify.fixes[k]
                .fix
                .as_ref()
                .map_or(shape.extensive, |f| f.extensive_vector(idx - 1)),
            _ => shape.extensive,
        };
        Ok((v, ext))
    }
}

fn check_cols(cols: usize, idx: usize, what: &str, kind: &str, id: &str) -> Result<()> {
    let mut w = what.to_string();
    if let Some(c) = w.get(0..1) {
        let up = c.to_uppercase();
        w.replace_range(0..1, &up);
    }
    let sep = if id.is_empty() { "" } else { " " };
    if cols == 0 {
        bail!("{w} {kind}{sep}{id} does not compute per-atom info");
    }
    if idx == 0 && cols > 1 {
        bail!("{w} {kind}{sep}{id} does not calculate per-atom vector");
    }
    if idx > 0 && cols == 1 {
        bail!("{w} {kind}{sep}{id} does not calculate per-atom array");
    }
    if idx > cols {
        bail!("{w} {kind}{sep}{id} vector is accessed out-of-range");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn parse_refs() {
        let r = Ref::parse("c_ke[2]").unwrap().unwrap();
        assert_eq!(r.kind, RefKind::Compute);
        assert_eq!(r.id, "ke");
        assert_eq!(r.index, 2);
        let r = Ref::parse("v_a").unwrap().unwrap();
        assert_eq!((r.kind, r.index), (RefKind::Variable, 0));
        assert!(Ref::parse("temp").unwrap().is_none());
        assert!(Ref::parse("c_x[0]").is_err());
        let r = Ref::parse("f_rb[2][3]").unwrap().unwrap();
        assert_eq!((r.kind, r.index, r.index2), (RefKind::Fix, 2, 3));
        assert!(Ref::parse("f_rb[2][0]").is_err());
        assert!(Ref::parse("f_rb[2][3][4]").is_err());
        assert!(Ref::parse("c_x[1").is_err());
    }
}
