//! Input-language commands (variable, print, if, jump, label, next, include, log, echo,
//! quit, clear...). OWNER: input helper.

use crate::commands::CommandFn;

/// Commands registered by this module.
pub const COMMANDS: &[(&str, CommandFn)] = &[];
