//! Commands of the setup layer. OWNER: setup helper.

use crate::commands::CommandFn;

/// Commands registered by this module.
pub const COMMANDS: &[(&str, CommandFn)] = &[];
