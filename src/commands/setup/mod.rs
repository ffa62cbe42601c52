//! Commands of the setup layer (LAMMPS's system-setup commands). OWNER: setup helper.
//! One command per file.

pub mod atom_modify;
pub mod atom_style;
pub mod boundary;
pub mod create_atoms;
pub mod create_box;
pub mod delete_atoms;
pub mod dimension;
pub mod displace_atoms;
pub mod group;
pub mod lattice;
pub mod mass;
pub mod read_data;
pub mod region;
pub mod set;
pub mod units;
pub mod velocity;

use crate::commands::CommandFn;

/// Commands registered by this module.
pub const COMMANDS: &[(&str, CommandFn)] = &[
    ("atom_modify", atom_modify::command),
    ("atom_style", atom_style::command),
    ("boundary", boundary::command),
    ("create_atoms", create_atoms::command),
    ("create_box", create_box::command),
    ("delete_atoms", delete_atoms::command),
    ("dimension", dimension::command),
    ("displace_atoms", displace_atoms::command),
    ("group", group::command),
    ("lattice", lattice::command),
    ("mass", mass::command),
    ("read_data", read_data::command),
    ("region", region::command),
    ("set", set::command),
    ("units", units::command),
    ("velocity", velocity::command),
    ("write_data", crate::output::write_data::command),
];

/// Tell every fix that atoms were appended (LAMMPS grows per-atom fix arrays).
pub fn grow_fixes(sim: &mut crate::sim::Sim) -> crate::error::Result<()> {
    crate::styles::modify::call_fixes(sim, 0, |f, s| {
        f.grow(s);
        Ok(())
    })
}
