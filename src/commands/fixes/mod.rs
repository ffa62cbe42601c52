//! Commands of the fixes layer: `fix`, `unfix`, `fix_modify`. OWNER: fixes helper.

mod fix;
mod fix_modify;
mod unfix;

use crate::commands::CommandFn;

/// Commands registered by this module.
pub const COMMANDS: &[(&str, CommandFn)] = &[
    ("fix", fix::fix),
    ("fix_modify", fix_modify::fix_modify),
    ("unfix", unfix::unfix),
];

#[cfg(test)]
mod tests;
