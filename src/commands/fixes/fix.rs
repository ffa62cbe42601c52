//! `fix ID group-ID style args` (LAMMPS `Modify::add_fix`).

use crate::error::Result;
use crate::sim::Sim;
use crate::styles::fix::{self as fixstyles, FixInfo};
use crate::styles::modify::FixSlot;
use crate::system::Groups;
use crate::{bail, err};

/// Define a fix, or replace the fix with the same ID in place (same style required;
/// a different group only warns, as in LAMMPS). The replaced fix's `fix_modify`
/// settings are reset.
pub fn fix(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() < 3 {
        bail!("Illegal fix command: missing argument(s)");
    }
    let (id, gname, style) = (&args[0], &args[1], &args[2]);
    if !sim.domain.box_exist {
        bail!("Fix {style} command before simulation box is defined");
    }
    let group = match sim.groups.find(gname) {
        Some(g) => g,
        None => bail!("Could not find fix group ID {gname}"),
    };
    let existing = sim.modify.find_fix(id);
    if let Some(k) = existing {
        let old = &sim.modify.fixes[k].info;
        if old.style != *style {
            bail!("Replacing a fix, but new style != old style");
        }
        if old.group != group {
            sim.warning("Replacing a fix, but new group != old group");
        }
    }
    let factory =
        fixstyles::factory(style).ok_or_else(|| err!("Unrecognized fix style '{style}'"))?;
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        bail!("Fix ID must be alphanumeric or underscore characters");
    }
    let info = FixInfo {
        id: id.clone(),
        style: style.clone(),
        group,
        groupbit: Groups::bit(group),
    };
    let fix = factory(sim, &info, &args[3..])?;
    let slot = FixSlot {
        info,
        energy: false,
        virial: fix.thermo_virial(),
        fix: Some(fix),
    };
    let k = match existing {
        Some(k) => {
            sim.modify.fixes[k] = slot;
            k
        }
        None => {
            sim.modify.fixes.push(slot);
            sim.modify.fixes.len() - 1
        }
    };
    // state stored in a restart file under this ID and style
    crate::output::restart::restore_fix(sim, k)
}
