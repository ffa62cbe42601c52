//! Commands of the engine layer: force field, neighbour settings, topology edits and
//! `run`. OWNER: engine helper. One command (or a small family) per file.

pub mod bonds;
pub mod create_bonds;
pub mod delete_bonds;
pub mod misc;
pub mod neigh;
pub mod pair;
pub mod run;
pub mod special_bonds;

use crate::commands::CommandFn;

/// Commands registered by this module.
pub const COMMANDS: &[(&str, CommandFn)] = &[
    ("bond_coeff", bonds::bond_coeff),
    ("bond_style", bonds::bond_style),
    ("comm_modify", neigh::comm_modify),
    ("create_bonds", create_bonds::command),
    ("delete_bonds", delete_bonds::command),
    ("neigh_modify", neigh::neigh_modify),
    ("neighbor", neigh::neighbor),
    ("newton", misc::newton),
    ("pair_coeff", pair::pair_coeff),
    ("pair_style", pair::pair_style),
    ("processors", misc::processors),
    ("reset_timestep", misc::reset_timestep),
    ("run", run::command),
    ("special_bonds", special_bonds::command),
    ("timestep", misc::timestep),
];
