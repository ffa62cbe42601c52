//! `special_bonds`: weights of 1-2, 1-3, 1-4 pairs (LAMMPS's `Force::set_special`).

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util::{logical, numeric};

/// Parse the keywords into (lj, coul) weights; every call starts from the defaults
/// (all 0), as LAMMPS does.
pub fn parse(args: &[String]) -> Result<([f64; 4], [f64; 4])> {
    if args.is_empty() {
        bail!("Illegal special_bonds command");
    }
    let mut lj = [1.0, 0.0, 0.0, 0.0];
    let mut coul = [1.0, 0.0, 0.0, 0.0];
    let mut i = 0;
    let three = |i: usize| -> Result<[f64; 3]> {
        Ok([
            numeric(&args[i + 1])?,
            numeric(&args[i + 2])?,
            numeric(&args[i + 3])?,
        ])
    };
    while i < args.len() {
        match args[i].as_str() {
            "amber" => {
                lj = [1.0, 0.0, 0.0, 0.5];
                coul = [1.0, 0.0, 0.0, 5.0 / 6.0];
                i += 1;
            }
            "charmm" => {
                lj = [1.0, 0.0, 0.0, 0.0];
                coul = [1.0, 0.0, 0.0, 0.0];
                i += 1;
            }
            "dreiding" => {
                lj = [1.0, 0.0, 0.0, 1.0];
                coul = [1.0, 0.0, 0.0, 1.0];
                i += 1;
            }
            "fene" => {
                lj = [1.0, 0.0, 1.0, 1.0];
                coul = [1.0, 0.0, 1.0, 1.0];
                i += 1;
            }
            "lj/coul" | "lj" | "coul" => {
                if i + 3 >= args.len() {
                    bail!("Illegal special_bonds command");
                }
                let w = three(i)?;
                if args[i] != "coul" {
                    lj[1..].copy_from_slice(&w);
                }
                if args[i] != "lj" {
                    coul[1..].copy_from_slice(&w);
                }
                i += 4;
            }
            kw @ ("angle" | "dihedral" | "one/five") => {
                if i + 1 >= args.len() {
                    bail!("Illegal special_bonds command");
                }
                if logical(&args[i + 1])? {
                    bail!("special_bonds {kw} yes is not supported by rlmp");
                }
                i += 2;
            }
            _ => bail!("Illegal special_bonds command"),
        }
    }
    for m in 1..4 {
        if !(0.0..=1.0).contains(&lj[m]) || !(0.0..=1.0).contains(&coul[m]) {
            bail!("Illegal special_bonds command");
        }
    }
    Ok((lj, coul))
}

/// `special_bonds ...`: set the weights; rebuild the special lists when the 1-3 or
/// 1-4 weights changed and the system has bonds.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    let (lj, coul) = parse(args)?;
    let old = (sim.force.special_lj, sim.force.special_coul);
    sim.force.special_lj = lj;
    sim.force.special_coul = coul;
    let changed =
        old.0[2] != lj[2] || old.0[3] != lj[3] || old.1[2] != coul[2] || old.1[3] != coul[3];
    if sim.domain.box_exist && sim.atoms.style.molecular && changed {
        crate::engine::special::build(sim);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }
    #[test]
    fn keywords() {
        let (lj, coul) = parse(&s(&["lj", "1", "1", "1"])).unwrap();
        assert_eq!(lj, [1.0, 1.0, 1.0, 1.0]);
        assert_eq!(coul, [1.0, 0.0, 0.0, 0.0]);
        let (lj, coul) = parse(&s(&["lj/coul", "0", "0.5", "1", "coul", "0", "0", "1"])).unwrap();
        assert_eq!(lj, [1.0, 0.0, 0.5, 1.0]);
        assert_eq!(coul, [1.0, 0.0, 0.0, 1.0]);
        assert!(parse(&s(&["lj", "1", "1"])).is_err());
        assert!(parse(&s(&["lj", "2", "1", "1"])).is_err());
        assert!(parse(&s(&["angle", "yes"])).is_err());
        assert!(parse(&s(&["angle", "no"])).is_ok());
        assert!(parse(&s(&["extra", "2"])).is_err());
    }
}
