//! Thermo output and thermo keywords. OWNER: output helper.

use crate::error::Result;
use crate::sim::Sim;

/// Value of a thermo keyword used as a bare word in a formula (`step`, `temp`, `pe`,
/// `lx`, ...); `Ok(None)` when `word` is not a thermo keyword.
pub fn evaluate_keyword(_sim: &mut Sim, _word: &str) -> Result<Option<f64>> {
    Ok(None)
}
