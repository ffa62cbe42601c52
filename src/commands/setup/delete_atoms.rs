//! `delete_atoms group ID | region ID [compress yes|no] [bond yes|no] [mol yes|no]`.
//! Deleted slots are refilled from the end of storage, as LAMMPS's `avec->copy` does.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use std::collections::HashSet;

/// Delete the atoms flagged in `dlist` with LAMMPS's copy-last-into-hole order, tell
/// fixes and the pair style; returns the storage permutation applied.
pub fn delete_flagged(sim: &mut Sim, dlist: &[bool]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..dlist.len()).collect();
    let mut flags = dlist.to_vec();
    let mut nlocal = order.len();
    let mut i = 0;
    while i < nlocal {
        if flags[i] {
            order[i] = order[nlocal - 1];
            flags[i] = flags[nlocal - 1];
            nlocal -= 1;
        } else {
            i += 1;
        }
    }
    order.truncate(nlocal);
    sim.atoms.permute(&order);
    sim.modify.reorder(&order);
    if let Some(p) = sim.force.pair.as_mut() {
        p.reorder(&order);
    }
    order
}

/// The `delete_atoms` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Delete_atoms command before simulation box is defined\nFor more information see https://docs.lammps.org/err0033");
    }
    if args.len() < 2 {
        bail!("Illegal delete_atoms command: missing argument(s)");
    }
    let n = sim.atoms.len();
    let mut dlist: Vec<bool> = match args[0].as_str() {
        "group" => {
            let Some(g) = sim.groups.find(&args[1]) else {
                bail!(
                    "Group ID {} requested by delete_atoms does not exist",
                    args[1]
                );
            };
            let bit = crate::system::Groups::bit(g);
            sim.atoms.mask.iter().map(|&m| m & bit != 0).collect()
        }
        "region" => {
            let Some(r) = sim.regions.find(&args[1]) else {
                bail!("Could not find delete_atoms region ID {}", args[1]);
            };
            crate::styles::region::prematch(sim, &r)?;
            sim.atoms.x.iter().map(|x| r.matches(x)).collect()
        }
        o => bail!("Delete_atoms style {o} is not supported by rlmp"),
    };
    let mut compress = true;
    let mut bond = false;
    let mut mol = false;
    let mut i = 2;
    while i < args.len() {
        let kw = args[i].as_str();
        if i + 1 >= args.len() {
            bail!("Illegal delete_atoms {kw} command: missing argument(s)");
        }
        let v = crate::util::logical(&args[i + 1])?;
        match kw {
            "compress" => compress = v,
            "bond" => bond = v,
            "mol" => mol = v,
            _ => bail!("Illegal delete_atoms command: unknown keyword {kw}"),
        }
        i += 2;
    }
    let molecular = sim.atoms.style.molecular;
    if (bond || mol) && !molecular {
        bail!("Cannot delete_atoms bond yes for non-molecular systems");
    }
    if mol {
        let mols: HashSet<i64> = (0..n)
            .filter(|&i| dlist[i])
            .map(|i| sim.atoms.molecule[i])
            .filter(|&m| m != 0)
            .collect();
        for i in 0..n {
            if mols.contains(&sim.atoms.molecule[i]) {
                dlist[i] = true;
            }
        }
    }
    let natoms_prev = n;
    let nbonds_prev = sim.atoms.nbonds();
    let deleted: HashSet<i64> = (0..n)
        .filter(|&i| dlist[i])
        .map(|i| sim.atoms.tag[i])
        .collect();
    delete_flagged(sim, &dlist);
    if bond {
        for list in sim.atoms.bonds.iter_mut() {
            let mut m = 0;
            while m < list.len() {
                if deleted.contains(&list[m].1) {
                    list.swap_remove(m);
                } else {
                    m += 1;
                }
            }
        }
    }
    if compress {
        if !molecular {
            let na = sim.atoms.len();
            for (k, t) in sim.atoms.tag.iter_mut().enumerate() {
                *t = k as i64 + 1;
            }
            debug_assert_eq!(na, sim.atoms.tag.len());
            sim.atoms.map_rebuild();
        } else {
            sim.warning("Ignoring 'compress yes' for molecular system");
        }
    }
    let mut msg = format!(
        "Deleted {} atoms, new total = {}",
        natoms_prev - sim.atoms.len(),
        sim.atoms.len()
    );
    if (bond || mol) && nbonds_prev > 0 {
        let nb = sim.atoms.nbonds();
        msg += &format!("\nDeleted {} bonds, new total = {}", nbonds_prev - nb, nb);
    }
    sim.message(&msg);
    Ok(())
}
