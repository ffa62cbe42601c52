//! Commands of the engine layer. OWNER: engine helper.

use crate::commands::CommandFn;

/// Commands registered by this module.
pub const COMMANDS: &[(&str, CommandFn)] = &[];
