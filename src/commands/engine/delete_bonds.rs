//! `delete_bonds GROUP multi|atom T|bond T|stats [any] [undo] [remove] [special]`:
//! turn bonds off (negative type), back on (`undo`), delete turned-off bonds
//! (`remove`), rebuild the special lists (`special`).

use crate::bail;
use crate::engine::{build, special};
use crate::error::Result;
use crate::sim::Sim;
use crate::util::bounds;

#[derive(Clone, Copy, PartialEq)]
enum Style {
    Multi,
    Atom(i64, i64),
    Bond(i64, i64),
    Stats,
}

/// The `delete_bonds` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Delete_bonds command before simulation box is defined");
    }
    if sim.atoms.is_empty() {
        bail!("Delete_bonds command with no atoms existing");
    }
    if !sim.atoms.style.molecular {
        bail!("Cannot use delete_bonds with non-molecular system");
    }
    if args.len() < 2 {
        bail!("Illegal delete_bonds command");
    }
    sim.message("System init for delete_bonds ...");
    build::init(sim)?;
    sim.message("Deleting bonds ...");
    let Some(g) = sim.groups.find(&args[0]) else {
        bail!(
            "Group ID {} requested by delete_bonds does not exist",
            args[0]
        );
    };
    let bit = 1u32 << g;
    let mut iarg = 2;
    let style = match args[1].as_str() {
        "multi" => Style::Multi,
        "stats" => Style::Stats,
        "atom" | "bond" => {
            let Some(v) = args.get(2) else {
                bail!("Illegal delete_bonds command");
            };
            iarg = 3;
            if args[1] == "atom" {
                let (lo, hi) = bounds(v, 1, sim.atoms.ntypes as i64)?;
                Style::Atom(lo, hi)
            } else {
                let (lo, hi) = bounds(v, 1, sim.atoms.nbondtypes as i64)?;
                Style::Bond(lo, hi)
            }
        }
        s @ ("angle" | "dihedral" | "improper") => {
            bail!("delete_bonds {s} is not supported by rlmp (no angle styles)")
        }
        _ => bail!("Illegal delete_bonds command"),
    };
    let (mut any, mut undo, mut remove, mut spec) = (false, false, false, false);
    for a in &args[iarg..] {
        match a.as_str() {
            "any" => any = true,
            "undo" => undo = true,
            "remove" => remove = true,
            "special" => spec = true,
            _ => bail!("Illegal delete_bonds command"),
        }
    }
    build::pbc(sim)?;
    build::reset_box(sim)?;
    build::comm_setup(sim, false);
    build::remove_lost(sim);

    let n = sim.atoms.len();
    // partner indices (error when a partner is missing)
    let mut partner: Vec<Vec<usize>> = Vec::with_capacity(n);
    for i in 0..n {
        let mut v = Vec::with_capacity(sim.atoms.bonds[i].len());
        for &(_, t) in &sim.atoms.bonds[i] {
            match sim.atoms.index_of(t) {
                Some(j) => v.push(j),
                None => bail!("Bond atom missing in delete_bonds"),
            }
        }
        partner.push(v);
    }
    let mask = sim.atoms.mask.clone();
    let typ = sim.atoms.typ.clone();
    let in_group = |i: usize, j: usize| {
        if any {
            mask[i] & bit != 0 || mask[j] & bit != 0
        } else {
            mask[i] & bit != 0 && mask[j] & bit != 0
        }
    };
    for i in 0..n {
        for m in 0..sim.atoms.bonds[i].len() {
            let j = partner[i][m];
            if !in_group(i, j) {
                continue;
            }
            let bt = sim.atoms.bonds[i][m].0;
            let flag = match style {
                Style::Multi => true,
                Style::Stats => false,
                Style::Atom(lo, hi) => {
                    let hit = |t: i32| (t as i64) >= lo && (t as i64) <= hi;
                    hit(typ[i]) || hit(typ[j])
                }
                Style::Bond(lo, hi) => (bt.abs() as i64) >= lo && (bt.abs() as i64) <= hi,
            };
            if flag {
                let b = &mut sim.atoms.bonds[i][m].0;
                if !undo && *b > 0 {
                    *b = -*b;
                }
                if undo && *b < 0 {
                    *b = -*b;
                }
            }
        }
    }
    if remove {
        for i in 0..n {
            let mut m = 0;
            while m < sim.atoms.bonds[i].len() {
                if sim.atoms.bonds[i][m].0 <= 0 && in_group(i, partner[i][m]) {
                    // LAMMPS moves the last bond into the hole
                    sim.atoms.bonds[i].swap_remove(m);
                    partner[i].swap_remove(m);
                } else {
                    m += 1;
                }
            }
        }
    }
    let (mut on, mut off) = (0usize, 0usize);
    for b in sim.atoms.bonds.iter().flatten() {
        if b.0 > 0 {
            on += 1;
        } else {
            off += 1;
        }
    }
    let mut total = sim.atoms.nbonds();
    if !sim.force.newton_bond {
        on /= 2;
        off /= 2;
        total /= 2;
    }
    sim.message(&format!(
        "  {total} total bonds, {on} turned on, {off} turned off"
    ));
    if spec {
        special::build(sim);
    }
    Ok(())
}
