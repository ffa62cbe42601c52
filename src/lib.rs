//! rlmp: a Rust re-implementation of the LAMMPS subset used by Discrete Multiphysics decks.
//!
//! Layers, top to bottom:
//! * [`input`]: the LAMMPS input language (lines, quotes, `$` substitution, variables,
//!   formulas, control flow);
//! * [`commands`]: one function per input-script command, registered by its LAMMPS name;
//! * [`system`]: the state (box, atoms as structure of arrays, types, groups, topology,
//!   lattice);
//! * [`styles`]: pair, bond, fix, compute and region styles, each registered by name;
//! * [`engine`]: neighbour lists and the run loop in LAMMPS's order;
//! * [`output`]: screen/log, thermo, dumps, data files.

pub mod cli;
pub mod commands;
pub mod engine;
pub mod error;
pub mod input;
pub mod output;
pub mod sim;
pub mod styles;
pub mod system;
pub mod util;

pub use error::{Error, Result};
pub use sim::Sim;

/// The version string rlmp reports (it follows the reference LAMMPS it matches).
pub const VERSION: &str = "22 Jul 2025 - Update 4";
