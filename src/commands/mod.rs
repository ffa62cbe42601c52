//! Input-script commands, one function each, registered by LAMMPS name.
//! Each layer owns one table; this module only concatenates them.

pub mod engine;
pub mod fixes;
pub mod output;
pub mod setup;

use crate::error::Result;
use crate::sim::Sim;

/// A command: gets the simulation and its (substituted, unquoted) arguments.
pub type CommandFn = fn(sim: &mut Sim, args: &[String]) -> Result<()>;

/// All command tables.
fn tables() -> [&'static [(&'static str, CommandFn)]; 5] {
    [
        crate::input::commands::COMMANDS,
        setup::COMMANDS,
        engine::COMMANDS,
        fixes::COMMANDS,
        output::COMMANDS,
    ]
}

/// Look up a command by name.
pub fn lookup(name: &str) -> Option<CommandFn> {
    tables()
        .iter()
        .flat_map(|t| t.iter())
        .find(|(n, _)| *n == name)
        .map(|(_, f)| *f)
}

/// Every command name, sorted, for `-help`.
pub fn names() -> Vec<&'static str> {
    let mut v: Vec<_> = tables()
        .iter()
        .flat_map(|t| t.iter())
        .map(|(n, _)| *n)
        .collect();
    v.sort();
    v
}
