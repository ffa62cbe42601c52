//! `create_bonds many G1 G2 BTYPE RMIN RMAX [special yes|no]` and
//! `create_bonds single/bond BTYPE A1 A2 [special yes|no]`.

use crate::bail;
use crate::engine::{build, lmplist, special};
use crate::error::Result;
use crate::sim::Sim;
use crate::util::{inumeric, logical, numeric};

/// The most bonds one atom may own (LAMMPS's `atom->bond_per_atom`).
fn bond_per_atom(sim: &Sim) -> usize {
    let cur = sim.atoms.bonds.iter().map(|b| b.len()).max().unwrap_or(0);
    sim.atoms.extra_bond_per_atom.max(cur)
}

/// Parse the trailing `special yes|no`.
fn special_flag(args: &[String]) -> Result<bool> {
    let mut flag = true;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "special" => {
                let Some(v) = args.get(i + 1) else {
                    bail!("Illegal create_bonds special command: missing argument");
                };
                flag = logical(v)?;
                i += 2;
            }
            other => bail!("Unknown create_bonds keyword: {other}"),
        }
    }
    Ok(flag)
}

/// The `create_bonds` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Create_bonds command before simulation box is defined");
    }
    if !sim.atoms.style.molecular {
        bail!("Cannot use create_bonds with non-molecular system");
    }
    if args.is_empty() {
        bail!("Illegal create_bonds command");
    }
    match args[0].as_str() {
        "many" => many(sim, &args[1..]),
        "single/bond" => single(sim, &args[1..]),
        s @ ("single/angle" | "single/dihedral" | "single/improper") => {
            bail!("create_bonds {s} is not supported by rlmp (no angle styles)")
        }
        other => bail!("Illegal create_bonds command: unknown style {other}"),
    }
}

fn btype_of(sim: &Sim, s: &str) -> Result<i32> {
    let t = inumeric(s)?;
    if t <= 0 || t > sim.atoms.nbondtypes as i64 {
        bail!("Invalid bond type in create_bonds command");
    }
    Ok(t as i32)
}

fn many(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() < 5 {
        bail!("Illegal create_bonds command");
    }
    let g1 = sim.groups.find_or_err(&args[0], "create_bonds")?;
    let g2 = sim.groups.find_or_err(&args[1], "create_bonds")?;
    let btype = btype_of(sim, &args[2])?;
    let rmin = numeric(&args[3])?;
    let rmax = numeric(&args[4])?;
    if rmin > rmax {
        bail!("Illegal create_bonds command");
    }
    let do_special = special_flag(&args[5..])?;
    let (bit1, bit2) = (1u32 << g1, 1u32 << g2);

    // each create_bonds requests a new occasional list: LAMMPS prints the block again
    sim.neighbor.info_printed = None;
    build::init_with(sim, &["create_bonds"])?;
    if sim.force.pair.is_none() {
        bail!("Create_bonds requires a pair style be defined");
    }
    if rmax > sim.neighbor.cutneighmax {
        bail!("Create_bonds max distance > neighbor cutoff");
    }
    if rmax > sim.neighbor.cutneighmin {
        sim.warning("Create_bonds max distance > minimum neighbor cutoff");
    }
    if sim.force.special_lj[1] != 0.0 || sim.force.special_coul[1] != 0.0 {
        bail!("Create_bonds command requires special_bonds 1-2 weights be 0.0");
    }
    build::pbc(sim)?;
    build::reset_box(sim)?;
    // comm->setup() and the standard list build: LAMMPS warns twice here
    build::comm_setup(sim, false);
    build::comm_cutoff(sim, false);
    crate::engine::neighbor::check_bins(sim)?;
    build::remove_lost(sim);
    crate::engine::comm::check_ghosts(&sim.domain, sim.neighbor.cutghost, sim.atoms.len())?;
    let list = lmplist::full_list(
        &sim.atoms,
        &sim.domain,
        &sim.force,
        &sim.neighbor.cutneighsq,
        sim.neighbor.cutneighmax,
        sim.neighbor.cutghost,
        sim.neighbor.one.max(0) as usize,
        |i| sim.atoms.mask[i] & (bit1 | bit2) != 0,
    )?;
    let (rminsq, rmaxsq) = (rmin * rmin, rmax * rmax);
    let newton = sim.force.newton_bond;
    let limit = bond_per_atom(sim);
    let mut added = 0usize;
    for (i, neighbors) in list.iter().enumerate() {
        let ti = sim.atoms.tag[i];
        for e in neighbors {
            let j = e.j;
            let tj = sim.atoms.tag[j];
            let del = if ti < tj {
                sim.atoms.x[i] - e.x
            } else {
                e.x - sim.atoms.x[i]
            };
            let rsq = del.norm_squared();
            if rsq < rminsq || rsq > rmaxsq || ti == tj {
                continue;
            }
            let (mi, mj) = (sim.atoms.mask[i], sim.atoms.mask[j]);
            if !((mi & bit1 != 0 && mj & bit2 != 0) || (mi & bit2 != 0 && mj & bit1 != 0)) {
                continue;
            }
            if !newton || ti < tj {
                if sim.atoms.bonds[i].len() >= limit {
                    bail!("New bond exceeded bonds per atom limit of {limit} in create_bonds");
                }
                sim.atoms.bonds[i].push((btype, tj));
                added += 1;
            }
        }
    }
    if !newton {
        added /= 2;
    }
    let total = if newton {
        sim.atoms.nbonds()
    } else {
        sim.atoms.nbonds() / 2
    };
    sim.message(&format!("Added {added} bonds, new total = {total}"));
    if do_special {
        special::build(sim);
    }
    Ok(())
}

fn single(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() < 3 {
        bail!("Illegal create_bonds command");
    }
    let btype = btype_of(sim, &args[0])?;
    let (a1, a2) = (inumeric(&args[1])?, inumeric(&args[2])?);
    let do_special = special_flag(&args[3..])?;
    let (Some(i1), Some(i2)) = (sim.atoms.index_of(a1), sim.atoms.index_of(a2)) else {
        bail!("Create_bonds single/bond atoms do not exist");
    };
    if sim.atoms.bonds[i1].len() >= bond_per_atom(sim) {
        bail!("New bond exceeded bonds per atom in create_bonds");
    }
    sim.atoms.bonds[i1].push((btype, a2));
    if !sim.force.newton_bond {
        sim.atoms.bonds[i2].push((btype, a1));
    }
    if do_special {
        special::build(sim);
    }
    Ok(())
}
