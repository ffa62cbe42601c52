//! `create_box N region-ID [bond/types N] [extra/bond/per/atom N] ...`: the box from a
//! region's bounding box, N atom types.

use crate::bail;
use crate::error::Result;
use crate::output::format::format_g;
use crate::sim::Sim;
use crate::util::unumeric;

/// LAMMPS's `Domain::print_box(prefix)` text for an orthogonal box.
pub fn box_text(sim: &Sim, prefix: &str) -> String {
    let d = &sim.domain;
    let g = |v: f64| format_g(v, 8, false);
    format!(
        "{prefix}orthogonal box = ({} {} {}) to ({} {} {})",
        g(d.boxlo.x),
        g(d.boxlo.y),
        g(d.boxlo.z),
        g(d.boxhi.x),
        g(d.boxhi.y),
        g(d.boxhi.z)
    )
}

/// Checks shared by create_box and read_data before the box is set.
pub fn check_2d(sim: &Sim, who: &str) -> Result<()> {
    if sim.domain.dimension == 2 {
        if !sim.domain.periodic(2) {
            bail!("Cannot run 2d simulation with nonperiodic Z dimension");
        }
        if sim.domain.boxlo.z >= 0.0 || sim.domain.boxhi.z <= 0.0 {
            bail!("{who} zlo/zhi for 2d simulation must straddle 0.0");
        }
    }
    Ok(())
}

/// The `create_box` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() < 2 {
        bail!("Illegal create_box command: missing argument(s)");
    }
    if sim.domain.box_exist {
        bail!("Cannot create_box after simulation box is defined\nFor more information see https://docs.lammps.org/err0034");
    }
    let ntypes = crate::system::atoms::check_types(unumeric(&args[0])?, "atom")?;
    let Some(region) = sim.regions.find(&args[1]) else {
        bail!("Create_box region {} does not exist", args[1]);
    };
    if region.style() == "prism" {
        bail!("Triclinic boxes (create_box with a prism region) are not supported by rlmp");
    }
    let Some((lo, hi)) = region.bbox() else {
        bail!("Create_box region does not support a bounding box");
    };
    let molecular = sim.atoms.style.molecular;
    let mut nbondtypes = 0;
    let mut extra_bond = 0;
    let mut extra_special = 0;
    let mut i = 2;
    while i < args.len() {
        let kw = args[i].as_str();
        if i + 1 >= args.len() {
            bail!("Illegal create_box {kw} command: missing argument(s)");
        }
        let n = unumeric(&args[i + 1])?;
        match kw {
            "bond/types" | "extra/bond/per/atom" => {
                if !molecular {
                    bail!("No bonds allowed with atom style {}", sim.atoms.style.name);
                }
                if kw == "bond/types" {
                    nbondtypes = crate::system::atoms::check_types(n, "bond")?;
                } else {
                    extra_bond = n;
                }
            }
            "angle/types"
            | "dihedral/types"
            | "improper/types"
            | "extra/angle/per/atom"
            | "extra/dihedral/per/atom"
            | "extra/improper/per/atom" => {
                let what = if kw.contains("angle") {
                    "angles"
                } else if kw.contains("dihedral") {
                    "dihedrals"
                } else {
                    "impropers"
                };
                bail!("No {what} allowed with atom style {}", sim.atoms.style.name);
            }
            "extra/special/per/atom" => {
                if !molecular {
                    bail!("No bonds allowed with atom style {}", sim.atoms.style.name);
                }
                extra_special = n;
            }
            _ => bail!("Unknown create_box keyword: {kw}"),
        }
        i += 2;
    }
    sim.domain.boxlo = lo;
    sim.domain.boxhi = hi;
    check_2d(sim, "Create_box region")?;
    let msg = box_text(sim, "Created ");
    sim.message(&msg);
    sim.domain.set_initial_box(true)?;
    sim.domain.box_exist = true;
    sim.message("  1 by 1 by 1 MPI processor grid");
    sim.atoms.set_ntypes(ntypes);
    sim.atoms.nbondtypes = nbondtypes;
    sim.atoms.extra_bond_per_atom = extra_bond;
    sim.atoms.extra_special_per_atom = extra_special;
    // LAMMPS's default computes exist once there is a box to compute on.
    crate::styles::compute::ensure_defaults(sim)?;
    Ok(())
}
