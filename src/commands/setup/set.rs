//! `set atom|type|mol|group|region ID keyword value ...`: per-atom properties, keywords
//! applied in order, each reported as `  N settings made for KEYWORD`.

use crate::bail;
use crate::error::Result;
use crate::input::variable::{self, VarKind};
use crate::sim::Sim;
use crate::system::random::RanPark;
use crate::util::{bounds, inumeric, numeric};

const MAXTAG: i64 = i64::MAX / 4;

/// A keyword value: a constant or a per-atom variable (evaluated for all atoms).
enum Value {
    Const(f64),
    Atom(Vec<f64>),
}

impl Value {
    fn at(&self, i: usize) -> f64 {
        match self {
            Value::Const(v) => *v,
            Value::Atom(v) => v[i],
        }
    }
}

fn value(sim: &mut Sim, s: &str) -> Result<Value> {
    if let Some(name) = s.strip_prefix("v_") {
        match variable::kind(sim, name) {
            None => bail!("Variable name {name} for set command does not exist"),
            Some(VarKind::Atom) => Ok(Value::Atom(variable::evaluate_atom(sim, name, 1)?)),
            Some(VarKind::Equal) => Ok(Value::Const(variable::evaluate_equal(sim, name)?)),
            Some(VarKind::Text) => bail!("Variable {name} for set command is invalid style"),
        }
    } else {
        Ok(Value::Const(numeric(s)?))
    }
}

fn int_value(sim: &mut Sim, s: &str) -> Result<Value> {
    if s.starts_with("v_") {
        value(sim, s)
    } else {
        Ok(Value::Const(inumeric(s)? as f64))
    }
}

/// Atoms chosen by `style ID`.
fn selection(sim: &Sim, style: &str, id: &str) -> Result<Vec<bool>> {
    let a = &sim.atoms;
    Ok(match style {
        "atom" => {
            let (lo, hi) = bounds(id, 1, MAXTAG)?;
            a.tag.iter().map(|&t| t >= lo && t <= hi).collect()
        }
        "type" => {
            let (lo, hi) = bounds(id, 1, a.ntypes as i64)?;
            a.typ
                .iter()
                .map(|&t| t as i64 >= lo && t as i64 <= hi)
                .collect()
        }
        "mol" => {
            if !a.style.molecular {
                bail!("Cannot use set mol with no molecule IDs");
            }
            let (lo, hi) = bounds(id, 1, MAXTAG)?;
            a.molecule.iter().map(|&m| m >= lo && m <= hi).collect()
        }
        "group" => {
            let Some(g) = sim.groups.find(id) else {
                bail!("Could not find set group ID {id}");
            };
            let bit = crate::system::Groups::bit(g);
            a.mask.iter().map(|&m| m & bit != 0).collect()
        }
        "region" => {
            let Some(r) = sim.regions.find(id) else {
                bail!("Set region ID {id} does not exist");
            };
            a.x.iter().map(|x| r.matches(x)).collect()
        }
        _ => bail!("Unknown set command style: {style}"),
    })
}

/// The `set` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Set command before simulation box is defined\nFor more information see https://docs.lammps.org/Errors_details.html");
    }
    if sim.atoms.is_empty() && sim.atoms.max_tag() == 0 && sim.atoms.ntypes == 0 {
        bail!("Set command on system without atoms");
    }
    if args.len() < 4 {
        bail!("Illegal set command: missing argument(s)");
    }
    if args[0] == "region" {
        if let Some(r) = sim.regions.find(&args[1]) {
            crate::styles::region::prematch(sim, &r)?;
        }
    }
    let sel = selection(sim, &args[0], &args[1])?;
    // Parse every keyword first (LAMMPS reports bad keywords before setting anything).
    let mut actions = Vec::new();
    let mut i = 2;
    while i < args.len() {
        let kw = args[i].as_str();
        let nargs = match kw {
            "type/fraction" => 3,
            "image" => 3,
            "type" | "mol" | "x" | "y" | "z" | "vx" | "vy" | "vz" => 1,
            "sph/rho" | "sph/e" | "sph/cv" | "meso/rho" | "meso/e" | "meso/cv" | "meso_rho"
            | "meso_e" | "meso_cv" => {
                if !sim.atoms.style.sph {
                    bail!(
                        "Cannot set attribute {kw} for atom style {}",
                        style_name(sim)
                    );
                }
                1
            }
            "mass" | "density" | "density/disc" | "diameter" | "charge" | "omega" | "angmom"
            | "quat" | "shape" | "length" | "tri" | "theta" | "dipole" | "spin" | "temperature"
            | "volume" => {
                bail!(
                    "Cannot set attribute {kw} for atom style {}",
                    style_name(sim)
                )
            }
            "type/ratio" | "type/subset" | "theta/random" | "quat/random" | "bond" | "angle"
            | "dihedral" | "improper" | "spin/atom" | "spin/atom/random" | "epsilon"
            | "edpd/temp" | "edpd/cv" | "cc" | "dpd/theta" | "smd/mass/density"
            | "smd/contact/radius" | "radius/electron" => {
                bail!("Set keyword {kw} is not supported by rlmp")
            }
            _ => bail!("Unrecognized set or fix set command keyword {kw}"),
        };
        if kw == "mol" && !sim.atoms.style.molecular {
            bail!(
                "Cannot set attribute {kw} for atom style {}",
                style_name(sim)
            );
        }
        if i + nargs >= args.len() {
            bail!("Illegal set {kw} command: missing argument(s)");
        }
        for a in &args[i + 1..i + 1 + nargs] {
            if let Some(name) = a.strip_prefix("v_") {
                match variable::kind(sim, name) {
                    None => bail!("Variable name {a} for set command does not exist"),
                    Some(VarKind::Atom) => {}
                    Some(_) => bail!("Variable {a} for set command is invalid style"),
                }
            }
        }
        if let Some(new) = sph_alias(kw) {
            sim.message(&crate::styles::fix::sph::alias_note("set keyword", kw, new));
        }
        actions.push((kw, &args[i + 1..i + 1 + nargs]));
        i += 1 + nargs;
    }
    sim.message("Setting atom values ...");
    for (kw, v) in actions {
        let count = apply(sim, &sel, kw, v)?;
        sim.message(&format!("  {count} settings made for {kw}"));
    }
    Ok(())
}

/// The current name of a pre-2020 SPH `set` keyword (`meso/rho`, `meso_rho` → `sph/rho`
/// ...), or `None` for any other keyword. rlmp accepts the old names with a NOTE (LAMMPS
/// 22 Jul 2025 rejects them; old DMP decks use them).
pub fn sph_alias(kw: &str) -> Option<&'static str> {
    Some(match kw {
        "meso/rho" | "meso_rho" => "sph/rho",
        "meso/e" | "meso_e" => "sph/e",
        "meso/cv" | "meso_cv" => "sph/cv",
        _ => return None,
    })
}

fn style_name(sim: &Sim) -> String {
    sim.atoms.style.name.clone()
}

/// Apply one keyword to the selected atoms; returns the number of settings made.
fn apply(sim: &mut Sim, sel: &[bool], kw: &str, v: &[String]) -> Result<usize> {
    let n = sim.atoms.len();
    let chosen: Vec<usize> = (0..n).filter(|&i| sel[i]).collect();
    let count = chosen.len();
    match kw {
        "type" => {
            let val = int_value(sim, &v[0])?;
            let nt = sim.atoms.ntypes as i64;
            for &i in &chosen {
                let t = val.at(i) as i64;
                if t <= 0 || t > nt {
                    bail!("Invalid value {t} in set type command");
                }
                sim.atoms.typ[i] = t as i32;
            }
        }
        "type/fraction" => {
            let newtype = inumeric(&v[0])?;
            let fraction = numeric(&v[1])?;
            let seed = inumeric(&v[2])?;
            if newtype <= 0 || newtype > sim.atoms.ntypes as i64 {
                bail!("Invalid type value {newtype} in set type/fraction command");
            }
            if !(0.0..=1.0).contains(&fraction) {
                bail!("Invalid fraction value {fraction} in set type/fraction command");
            }
            if seed <= 0 || seed > i32::MAX as i64 {
                bail!("Invalid random number seed {seed} in set type/fraction command");
            }
            let mut rng = RanPark::new(1)?;
            let mut made = 0;
            for &i in &chosen {
                let x = sim.atoms.x[i];
                rng.reset(seed as i32, &[x.x, x.y, x.z]);
                if rng.uniform() >= fraction {
                    continue;
                }
                sim.atoms.typ[i] = newtype as i32;
                made += 1;
            }
            return Ok(made);
        }
        "mol" => {
            if !sim.atoms.style.molecular {
                bail!(
                    "Cannot set attribute mol for atom style {}",
                    style_name(sim)
                );
            }
            let val = int_value(sim, &v[0])?;
            for &i in &chosen {
                let m = val.at(i) as i64;
                if m < 0 {
                    bail!("Invalid molecule ID {m} in set command");
                }
                sim.atoms.molecule[i] = m;
            }
        }
        "x" | "y" | "z" | "vx" | "vy" | "vz" => {
            let val = value(sim, &v[0])?;
            let d = match kw.trim_start_matches('v') {
                "x" => 0,
                "y" => 1,
                _ => 2,
            };
            let vel = kw.starts_with('v');
            for &i in &chosen {
                if vel {
                    sim.atoms.v[i][d] = val.at(i);
                } else {
                    sim.atoms.x[i][d] = val.at(i);
                }
            }
        }
        "image" => {
            let mut flags: [Option<Value>; 3] = [None, None, None];
            for d in 0..3 {
                if v[d] != "NULL" {
                    let f = int_value(sim, &v[d])?;
                    flags[d] = Some(f);
                }
            }
            for d in 0..3 {
                if let Some(f) = &flags[d] {
                    if !sim.domain.periodic(d) && chosen.iter().any(|&i| f.at(i) != 0.0) {
                        bail!("Cannot set non-zero image flag for non-periodic dimension");
                    }
                }
            }
            for &i in &chosen {
                for d in 0..3 {
                    if let Some(f) = &flags[d] {
                        sim.atoms.image[i][d] = f.at(i) as i32;
                    }
                }
            }
        }
        "sph/rho" | "sph/e" | "sph/cv" | "meso/rho" | "meso/e" | "meso/cv" | "meso_rho"
        | "meso_e" | "meso_cv" => {
            if !sim.atoms.style.sph {
                bail!(
                    "Cannot set attribute {kw} for atom style {}",
                    style_name(sim)
                );
            }
            let val = value(sim, &v[0])?;
            let a = &mut sim.atoms;
            let field = match sph_alias(kw).unwrap_or(kw) {
                "sph/rho" => &mut a.rho,
                "sph/e" => &mut a.esph,
                _ => &mut a.cv,
            };
            for &i in &chosen {
                field[i] = val.at(i);
            }
        }
        "mass" | "density" | "density/disc" | "diameter" => {
            bail!(
                "Cannot set attribute {kw} for atom style {}",
                style_name(sim)
            );
        }
        _ => bail!("Unrecognized set or fix set command keyword {kw}"),
    }
    Ok(count)
}

#[cfg(test)]
mod tests {
    use super::sph_alias;
    use crate::output::{console::Console, Output};
    use crate::sim::Sim;

    fn deck(lines: &[&str]) -> Sim {
        let mut sim = Sim::new(Output::new(Console::silent()));
        for l in lines {
            crate::input::execute(&mut sim, l).unwrap();
        }
        sim
    }

    #[test]
    fn sph_keywords_and_old_names() {
        let mut sim = deck(&[
            "atom_style sph",
            "lattice sc 1",
            "region b block 0 2 0 2 0 1",
            "create_box 1 b",
            "create_atoms 1 box",
            "variable r atom 1000+id",
        ]);
        assert_eq!(sim.atoms.cv, vec![1.0; 4]);
        assert_eq!(sim.atoms.rho, vec![0.0; 4]);
        for l in [
            "set group all sph/rho v_r",
            "set atom 1 meso/e 2.5 meso_cv 3",
            "set atom 2 meso_rho 7 sph/e 1.5 sph/cv 4",
        ] {
            crate::input::execute(&mut sim, l).unwrap();
        }
        let a = &sim.atoms;
        let i1 = a.index_of(1).unwrap();
        let i2 = a.index_of(2).unwrap();
        let i3 = a.index_of(3).unwrap();
        assert_eq!(a.rho[i1], 1001.0);
        assert_eq!(a.rho[i2], 7.0);
        assert_eq!(a.rho[i3], 1003.0);
        assert_eq!((a.esph[i1], a.cv[i1]), (2.5, 3.0));
        assert_eq!((a.esph[i2], a.cv[i2]), (1.5, 4.0));
        assert_eq!(a.cv[i3], 1.0);
        // an unknown sph keyword fails before anything is set
        assert!(crate::input::execute(&mut sim, "set atom 1 sph/rho 5 sph/bogus 1").is_err());
        assert_eq!(sim.atoms.rho[i1], 1001.0);
        assert_eq!(sph_alias("meso/cv"), Some("sph/cv"));
        assert_eq!(sph_alias("sph/cv"), None);
    }

    #[test]
    fn sph_keywords_need_sph_style() {
        let mut sim = deck(&[
            "lattice sc 1",
            "region b block 0 1 0 1 0 1",
            "create_box 1 b",
            "create_atoms 1 box",
        ]);
        let e = crate::input::execute(&mut sim, "set group all sph/rho 1")
            .err()
            .unwrap();
        assert!(e
            .to_string()
            .contains("Cannot set attribute sph/rho for atom style atomic"));
    }
}
