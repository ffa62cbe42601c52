//! Commands of the fixes layer. OWNER: fixes helper.

use crate::commands::CommandFn;

/// Commands registered by this module.
pub const COMMANDS: &[(&str, CommandFn)] = &[];
