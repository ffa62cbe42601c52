//! References to other values by name: `c_ID`, `c_ID[i]`, `f_ID`, `f_ID[i]`, `v_name`
//! (LAMMPS's `ArgInfo`), and their per-atom or global evaluation.

use crate::bail;
use crate::error::Result;
use crate::input::variable;
use crate::sim::Sim;
use crate::styles::modify::{compute_index, fix_index, with_compute, with_fix};

/// What a reference names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefKind {
    Compute,
    Fix,
    Variable,
}

/// A parsed `c_ID[i]`-style reference; `index` is 1-based, 0 when absent.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ref {
    pub kind: RefKind,
    pub id: String,
    pub index: usize,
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
        let (id, index) = match rest.find('[') {
            None => (rest.to_string(), 0),
            Some(p) => {
                let Some(inner) = rest[p + 1..].strip_suffix(']') else {
                    bail!("Illegal reference {word}: missing ']'");
                };
                if inner.contains('[') || inner.contains(']') {
                    bail!("Two-index references such as {word} are not supported by rlmp");
                }
                let idx: usize = match inner.parse() {
                    Ok(i) if i > 0 => i,
                    _ => bail!("Illegal index in reference {word}"),
                };
                (rest[..p].to_string(), idx)
            }
        };
        if id.is_empty() {
            bail!("Illegal reference {word}: empty ID");
        }
        Ok(Some(Ref { kind: k, id, index }))
    }

    /// Check that a per-atom reference can be evaluated (the compute/fix/variable exists
    /// and has per-atom data of the right shape). `what` names the user for messages.
    pub fn check_peratom(&self, sim: &Sim, what: &str) -> Result<()> {
        match self.kind {
            RefKind::Compute => {
                let Some(k) = sim.modify.find_compute(&self.id) else {
                    bail!("Could not find {what} compute ID {}", self.id);
                };
                if let Some(c) = sim.modify.computes[k].compute.as_ref() {
                    check_cols(c.peratom_cols(), self.index, what, "compute", &self.id)?;
                }
            }
            RefKind::Fix => {
                let Some(k) = sim.modify.find_fix(&self.id) else {
                    bail!("Could not find {what} fix ID {}", self.id);
                };
                if let Some(f) = sim.modify.fixes[k].fix.as_ref() {
                    check_cols(f.peratom_cols(), self.index, what, "fix", &self.id)?;
                }
            }
            RefKind::Variable => {
                if self.index != 0 {
                    bail!("{what} variable v_{} cannot be indexed", self.id);
                }
                match variable::kind(sim, &self.id) {
                    None => bail!("Could not find {what} variable name {}", self.id),
                    Some(variable::VarKind::Atom) => {}
                    Some(_) => bail!("{what} variable {} is not atom-style variable", self.id),
                }
            }
        }
        Ok(())
    }

    /// Per-atom values for every local atom (variables give 0 outside `groupbit`).
    pub fn peratom(&self, sim: &mut Sim, groupbit: u32) -> Result<Vec<f64>> {
        let idx = self.index;
        match self.kind {
            RefKind::Compute => {
                let k = compute_index(sim, &self.id)?;
                with_compute(sim, k, |c, s| {
                    check_cols(c.peratom_cols(), idx, "per-atom", "compute", &self.id)?;
                    c.peratom(s, idx.saturating_sub(1))
                })
            }
            RefKind::Fix => {
                let k = fix_index(sim, &self.id)?;
                with_fix(sim, k, |f, s| {
                    check_cols(f.peratom_cols(), idx, "per-atom", "fix", &self.id)?;
                    f.peratom(s, idx.saturating_sub(1))
                })
            }
            RefKind::Variable => variable::evaluate_atom(sim, &self.id, groupbit),
        }
    }

    /// Global value: compute/fix scalar (index 0) or vector element, or an equal-style
    /// variable. Returns the value and whether it is extensive.
    pub fn global(&self, sim: &mut Sim) -> Result<(f64, bool)> {
        let idx = self.index;
        match self.kind {
            RefKind::Compute => {
                let k = compute_index(sim, &self.id)?;
                with_compute(sim, k, |c, s| {
                    let v = if idx == 0 {
                        if !c.has_scalar() {
                            bail!("Compute {} does not compute a scalar", self.id);
                        }
                        c.scalar(s)?
                    } else {
                        if c.size_vector() == 0 {
                            bail!("Compute {} does not compute a vector", self.id);
                        }
                        if idx > c.size_vector() {
                            bail!("Compute {} vector is accessed out-of-range", self.id);
                        }
                        c.vector(s, idx - 1)?
                    };
                    Ok((v, c.extensive()))
                })
            }
            RefKind::Fix => {
                let k = fix_index(sim, &self.id)?;
                with_fix(sim, k, |f, s| {
                    let v = if idx == 0 {
                        if !f.has_scalar() {
                            bail!("Fix {} does not compute a scalar", self.id);
                        }
                        f.compute_scalar(s)?
                    } else {
                        if f.size_vector() == 0 {
                            bail!("Fix {} does not compute a vector", self.id);
                        }
                        if idx > f.size_vector() {
                            bail!("Fix {} vector is accessed out-of-range", self.id);
                        }
                        f.compute_vector(s, idx - 1)?
                    };
                    Ok((v, f.extensive()))
                })
            }
            RefKind::Variable => {
                if idx != 0 {
                    bail!(
                        "Vector-style variable v_{}[{idx}] is not supported by rlmp",
                        self.id
                    );
                }
                Ok((variable::evaluate_equal(sim, &self.id)?, false))
            }
        }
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
        assert!(Ref::parse("c_x[1").is_err());
    }
}
