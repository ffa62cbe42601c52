//! `delete_atoms group ID | region ID | overlap cutoff group1 group2
//! [compress yes|no] [bond yes|no] [mol yes|no]`.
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

/// The `compress`, `bond` and `mol` keywords (defaults yes, no, no).
fn parse_options(args: &[String]) -> Result<(bool, bool, bool)> {
    let mut compress = true;
    let mut bond = false;
    let mut mol = false;
    let mut i = 0;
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
    Ok((compress, bond, mol))
}

/// `delete_atoms overlap cutoff group1 group2`: LAMMPS's `delete_overlap`. After a
/// full system init (the `delete_atoms` occasional full list), owned atom I of
/// group1 is deleted when a neighbour J of group2 lies closer than the cutoff, J
/// being an owned atom not already deleted, or a periodic image (then, when I and J
/// are each in both groups, only the one with the smaller ID goes). Pairs that the
/// special-bond weights exclude (both lj and coul 0) and pairs beyond the type
/// pair's neighbour cutoff are not neighbours. Atoms are visited in storage order.
fn overlap(sim: &mut Sim, args: &[String]) -> Result<Vec<bool>> {
    let cut = crate::util::numeric(&args[1])?;
    let cutsq = cut * cut;
    let (Some(g1), Some(g2)) = (sim.groups.find(&args[2]), sim.groups.find(&args[3])) else {
        bail!("Could not find delete_atoms group ID");
    };
    let (b1, b2) = (
        crate::system::Groups::bit(g1),
        crate::system::Groups::bit(g2),
    );
    sim.message("System init for delete_atoms ...");
    // each delete_atoms overlap requests a new occasional list: LAMMPS prints the
    // block again
    sim.neighbor.info_printed = None;
    crate::engine::build::init_with(sim, &["delete_atoms"])?;
    if sim.force.pair.is_none() {
        bail!("Delete_atoms requires a pair style be defined");
    }
    if cut > sim.neighbor.cutneighmax {
        bail!("Delete_atoms cutoff > minimum neighbor cutoff");
    }
    crate::engine::build::pbc(sim)?;
    crate::engine::build::reset_box(sim)?;
    crate::engine::build::comm_setup(sim, false);
    crate::engine::build::remove_lost(sim);
    let comm =
        crate::engine::comm::Comm::borders(&sim.atoms, &sim.domain, sim.neighbor.cutghost, false);
    let a = &sim.atoms;
    let nlocal = a.len();
    let nall = nlocal + comm.nghost();
    let pos = |k: usize| comm.pos(a, k);
    let owner = |k: usize| {
        if k < nlocal {
            k
        } else {
            comm.owner[k - nlocal]
        }
    };
    // bins of side `cut` over every atom and ghost
    let width = cut.max(1e-300);
    let mut lo = crate::system::Vec3::repeat(f64::INFINITY);
    for k in 0..nall {
        let p = pos(k);
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
        }
    }
    let cell = |p: crate::system::Vec3| -> [i64; 3] {
        let mut c = [0i64; 3];
        for d in 0..3 {
            let v = ((p[d] - lo[d]) / width).floor();
            c[d] = if v.is_finite() {
                v.clamp(-1e15, 1e15) as i64
            } else {
                0
            };
        }
        c
    };
    let mut bins: std::collections::HashMap<[i64; 3], Vec<usize>> = Default::default();
    for k in 0..nall {
        bins.entry(cell(pos(k))).or_default().push(k);
    }
    let lj = sim.force.special_lj;
    let coul = sim.force.special_coul;
    let excluded = |i: usize, tj: i64| -> bool {
        let ns = a.nspecial.get(i).copied().unwrap_or([0; 3]);
        let sl = a.special.get(i).map(|v| v.as_slice()).unwrap_or(&[]);
        match sl.iter().take(ns[2]).position(|&t| t == tj) {
            Some(m) => {
                let level = if m < ns[0] {
                    1
                } else if m < ns[1] {
                    2
                } else {
                    3
                };
                lj[level] == 0.0 && coul[level] == 0.0
            }
            None => false,
        }
    };
    let cutneighsq = &sim.neighbor.cutneighsq;
    let mut dlist = vec![false; nlocal];
    for i in 0..nlocal {
        if a.mask[i] & b1 == 0 {
            continue;
        }
        let xi = pos(i);
        let c = cell(xi);
        let ti = a.typ[i] as usize;
        let mut hit = false;
        'cells: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = bins.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                        continue;
                    };
                    for &j in list {
                        if j == i {
                            continue;
                        }
                        let oj = owner(j);
                        let rsq = (xi - pos(j)).norm_squared();
                        let tj = a.typ[oj] as usize;
                        let cn = crate::engine::neighbor::type_pair_cutsq(cutneighsq, ti, tj);
                        if rsq > cn || rsq >= cutsq {
                            continue;
                        }
                        if a.mask[oj] & b2 == 0 || excluded(i, a.tag[oj]) {
                            continue;
                        }
                        if j < nlocal {
                            if dlist[j] {
                                continue;
                            }
                        } else if a.mask[i] & b2 != 0
                            && a.mask[oj] & b1 != 0
                            && a.tag[i] > a.tag[oj]
                        {
                            continue;
                        }
                        hit = true;
                        break 'cells;
                    }
                }
            }
        }
        dlist[i] = hit;
    }
    Ok(dlist)
}

/// The `delete_atoms` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Delete_atoms command before simulation box is defined\nFor more information see https://docs.lammps.org/err0033");
    }
    if args.len() < 2 {
        bail!("Illegal delete_atoms command: missing argument(s)");
    }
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
        "overlap" => {
            if args.len() < 4 {
                bail!("Illegal delete_atoms overlap command: missing argument(s)");
            }
            // the keywords are checked first, as LAMMPS's options() does
            parse_options(&args[4..])?;
            overlap(sim, args)?
        }
        o => bail!("Delete_atoms style {o} is not supported by rlmp"),
    };
    let kw_start = if args[0] == "overlap" { 4 } else { 2 };
    let n = sim.atoms.len();
    let (compress, bond, mol) = parse_options(&args[kw_start..])?;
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
