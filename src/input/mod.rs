//! The LAMMPS input language. OWNER: input helper.

pub mod commands;
pub mod variable;

use crate::error::Result;
use crate::sim::Sim;

/// The input reader's state: file stack, labels, jump requests, echo settings.
#[derive(Default)]
pub struct InputState {}

/// Execute one command line (as if it were read from the deck): substitution, word
/// splitting, dispatch. Used by `if`, `run every`, and `-var`-driven code paths.
pub fn execute(_sim: &mut Sim, _line: &str) -> Result<()> {
    Ok(())
}
