//! `displace_atoms group move dx dy dz [units box|lattice]`; atoms are then remapped
//! into the periodic box.

use crate::bail;
use crate::error::Result;
use crate::input::variable::{self, VarKind};
use crate::sim::Sim;
use crate::system::Vec3;

/// The `displace_atoms` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Displace_atoms command before simulation box is defined\nFor more information see https://docs.lammps.org/err0033");
    }
    if args.len() < 2 {
        bail!("Illegal displace_atoms command: missing argument(s)");
    }
    let Some(g) = sim.groups.find(&args[0]) else {
        bail!("Could not find displace_atoms group ID {}", args[0]);
    };
    let bit = crate::system::Groups::bit(g);
    if args[1] != "move" {
        bail!("Displace_atoms style {} is not supported by rlmp", args[1]);
    }
    if args.len() < 5 {
        bail!("Illegal displace_atoms move command: missing argument(s)");
    }
    let mut lattice = true;
    let mut i = 5;
    while i < args.len() {
        match args[i].as_str() {
            "units" if i + 1 < args.len() => {
                lattice = match args[i + 1].as_str() {
                    "box" => false,
                    "lattice" => true,
                    o => bail!("Illegal displace_atoms units value: {o}"),
                };
                i += 2;
            }
            o => bail!("Illegal displace_atoms command: unknown keyword {o}"),
        }
    }
    sim.message("Displacing atoms ...");
    let scale = if lattice {
        sim.lattice.spacing()
    } else {
        Vec3::new(1.0, 1.0, 1.0)
    };
    let n = sim.atoms.len();
    let mut delta: Vec<Vec<f64>> = Vec::with_capacity(3);
    for d in 0..3 {
        let s = &args[2 + d];
        if let Some(name) = s.strip_prefix("v_") {
            match variable::kind(sim, name) {
                None => bail!("Variable name {name} for displace_atoms does not exist"),
                Some(VarKind::Equal) => {
                    let v = variable::evaluate_equal(sim, name)?;
                    delta.push(vec![scale[d] * v; n]);
                }
                Some(VarKind::Atom) => {
                    let v = variable::evaluate_atom(sim, name, bit)?;
                    delta.push(v.iter().map(|x| scale[d] * x).collect());
                }
                Some(VarKind::Text) => {
                    bail!("Variable {name} for displace_atoms is invalid style")
                }
            }
        } else {
            delta.push(vec![scale[d] * crate::util::numeric(s)?; n]);
        }
    }
    for i in 0..n {
        if sim.atoms.mask[i] & bit != 0 {
            for d in 0..3 {
                sim.atoms.x[i][d] += delta[d][i];
            }
        }
    }
    for i in 0..n {
        let (x, img) = (&mut sim.atoms.x[i], &mut sim.atoms.image[i]);
        sim.domain.remap(x, img)?;
    }
    Ok(())
}
