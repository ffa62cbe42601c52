//! Variables. OWNER: input helper. The three functions below are shared API used by fixes
//! and other commands; keep their signatures.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// The variable table.
#[derive(Default)]
pub struct Variables {}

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
pub fn kind(_sim: &Sim, _name: &str) -> Option<VarKind> {
    None
}

/// Evaluate an equal-style (or numeric) variable at full precision.
pub fn evaluate_equal(_sim: &mut Sim, name: &str) -> Result<f64> {
    bail!("Variable {name} not found")
}

/// Evaluate an atom-style variable for every local atom; atoms outside `groupbit` get 0.
pub fn evaluate_atom(_sim: &mut Sim, name: &str, _groupbit: u32) -> Result<Vec<f64>> {
    bail!("Variable {name} not found")
}
