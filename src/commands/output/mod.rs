//! Commands of the output layer. OWNER: output helper.

use crate::commands::CommandFn;

/// Commands registered by this module.
pub const COMMANDS: &[(&str, CommandFn)] = &[];
