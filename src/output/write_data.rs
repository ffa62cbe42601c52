//! `write_data file [nocoeff] [nofix] [pair ii|ij] [nolabelmap] [types numeric]`:
//! the 22 Jul 2025 layout. OWNER: setup helper (it mirrors read_data's formats).
//!
//! Floats are written as {fmt}'s `{}` writes them (shortest round-trip digits,
//! exponent form below 1e-4 or from 1e16 up, e.g. `1e-05`); masses with `%.16g`.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use std::fmt::Write as _;

/// A double as {fmt}'s default `{}` prints it: shortest round-trip digits, fixed
/// notation for decimal exponents -4..=15, else `d.ddde±XX`.
pub fn fmt_shortest(v: f64) -> String {
    if v.is_nan() {
        return if v.is_sign_negative() { "-nan" } else { "nan" }.into();
    }
    if v.is_infinite() {
        return if v < 0.0 { "-inf" } else { "inf" }.into();
    }
    if v == 0.0 {
        return if v.is_sign_negative() { "-0" } else { "0" }.into();
    }
    let e = format!("{v:e}");
    let (mant, exp) = e.split_once('e').unwrap_or((&e, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if !(-4..16).contains(&exp) {
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{mant}e{sign}{:02}", exp.abs())
    } else {
        format!("{v}")
    }
}

/// The data-file text of the current system (after the caller's init/pbc steps).
pub fn data_text(sim: &Sim, coeffs: bool, pair_ij: bool) -> Result<String> {
    let a = &sim.atoms;
    let d = &sim.domain;
    let f = fmt_shortest;
    let version = crate::VERSION.split(" - ").next().unwrap_or(crate::VERSION);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "LAMMPS data file via write_data, version {version}, timestep = {}, units = {}\n",
        sim.update.ntimestep, sim.units.style
    );
    let _ = writeln!(s, "{} atoms\n{} atom types", a.len(), a.ntypes);
    let nbonds = a.nbonds();
    if a.style.molecular && (nbonds > 0 || a.nbondtypes > 0) {
        let _ = writeln!(s, "{nbonds} bonds\n{} bond types", a.nbondtypes);
    }
    let _ = writeln!(
        s,
        "\n{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi",
        f(d.boxlo.x),
        f(d.boxhi.x),
        f(d.boxlo.y),
        f(d.boxhi.y),
        f(d.boxlo.z),
        f(d.boxhi.z)
    );
    s.push_str("\nMasses\n\n");
    for t in 1..=a.ntypes {
        let _ = writeln!(
            s,
            "{t} {}",
            crate::output::format::format_g(a.mass[t], 16, false)
        );
    }
    if coeffs {
        if let Some(p) = sim.force.pair.as_ref() {
            if let Some(lines) = p.write_data(sim) {
                let (title, lines) = if pair_ij {
                    let Some(all) = p.write_data_all(sim) else {
                        bail!(
                            "write_data pair ij is not supported by rlmp for pair style {}",
                            sim.force.pair_style
                        );
                    };
                    ("PairIJ Coeffs", all)
                } else {
                    ("Pair Coeffs", lines)
                };
                let _ = writeln!(s, "\n{title} # {}\n", sim.force.pair_style);
                for l in lines {
                    let _ = writeln!(s, "{l}");
                }
            }
        }
        if let Some(b) = sim.force.bond.as_ref() {
            if let Some(lines) = b.write_data(a.nbondtypes) {
                let _ = writeln!(s, "\nBond Coeffs # {}\n", sim.force.bond_style);
                for l in lines {
                    let _ = writeln!(s, "{l}");
                }
            }
        }
    }
    if a.is_empty() {
        return Ok(s);
    }
    let cols = crate::commands::setup::read_data::atom_columns(&a.style);
    let _ = writeln!(s, "\nAtoms # {}\n", a.style.name);
    for i in 0..a.len() {
        let mut line = String::new();
        for (k, c) in cols.iter().enumerate() {
            if k > 0 {
                line.push(' ');
            }
            let v = match *c {
                "id" => a.tag[i].to_string(),
                "type" => a.typ[i].to_string(),
                "x" => f(a.x[i].x),
                "y" => f(a.x[i].y),
                "z" => f(a.x[i].z),
                "mol" => a.molecule[i].to_string(),
                "rho" => f(a.rho[i]),
                "esph" => f(a.esph[i]),
                _ => f(a.cv[i]),
            };
            line.push_str(&v);
        }
        let im = a.image[i];
        let _ = writeln!(s, "{line} {} {} {}", im[0], im[1], im[2]);
    }
    s.push_str("\nVelocities\n\n");
    for i in 0..a.len() {
        let v = a.v[i];
        let _ = writeln!(s, "{} {} {} {}", a.tag[i], f(v.x), f(v.y), f(v.z));
    }
    if a.style.molecular && nbonds > 0 {
        s.push_str("\nBonds\n\n");
        let mut n = 0;
        for i in 0..a.len() {
            for &(t, partner) in &a.bonds[i] {
                if !sim.force.newton_bond && a.tag[i] > partner {
                    continue;
                }
                n += 1;
                let _ = writeln!(s, "{n} {} {} {}", t.abs(), a.tag[i], partner);
            }
        }
    }
    Ok(s)
}

/// The `write_data` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal write_data command: missing argument(s)");
    }
    if !sim.domain.box_exist {
        bail!("Write_data command before simulation box is defined\nFor more information see https://docs.lammps.org/err0033");
    }
    let mut coeffs = true;
    let mut pair_ij = false;
    let mut i = 1;
    while i < args.len() {
        match args[i].as_str() {
            "nocoeff" => {
                coeffs = false;
                i += 1;
            }
            "nofix" | "nolabelmap" => i += 1,
            "pair" if i + 1 < args.len() => {
                pair_ij = match args[i + 1].as_str() {
                    "ii" => false,
                    "ij" => true,
                    o => bail!("Unknown write_data pair option: {o}"),
                };
                i += 2;
            }
            "types" if i + 1 < args.len() => {
                if args[i + 1] != "numeric" {
                    bail!("Write_data types {} is not supported by rlmp", args[i + 1]);
                }
                i += 2;
            }
            o => bail!("Unknown write_data keyword: {o}"),
        }
    }
    sim.message("System init for write_data ...");
    // lmp->init() without the integrator (LAMMPS skips update->init outside a run).
    crate::engine::build::init(sim)?;
    crate::styles::modify::call_fixes(sim, 0, |f, s| f.init(s))?;
    crate::engine::build::pbc(sim)?;
    let x = std::mem::take(&mut sim.atoms.x);
    let r = sim.domain.reset_box(&x);
    sim.atoms.x = x;
    r?;
    let skin = sim.neighbor.skin_used;
    let prd = sim.domain.prd();
    if prd.x < skin || prd.y < skin || (sim.domain.dimension == 3 && prd.z < skin) {
        sim.warning("Proc sub-domain size < neighbor skin, could lead to lost atoms");
    }
    crate::engine::build::comm_setup(sim, false);
    crate::engine::build::remove_lost(sim);
    if coeffs && !pair_ij {
        if let Some(mut pair) = sim.force.pair.take() {
            let writes = pair.write_data(sim).is_some();
            let mixed = if writes {
                pair.init(sim).ok().and_then(|pi| pi.mixed)
            } else {
                None
            };
            sim.force.pair = Some(pair);
            if matches!(mixed, Some((m, t)) if m < t) {
                sim.warning("Not all mixed pair coeffs generated from mixing. Use write_data with 'pair ij' option to store all pair coeffs.");
            }
        }
    }
    let text = data_text(sim, coeffs, pair_ij)?;
    let file = args[0].replace('*', &sim.update.ntimestep.to_string());
    // opening and writing fail differently (a missing directory, a full disk)
    let reason = |e: std::io::Error| {
        let msg = e.to_string();
        msg.split(" (os error").next().unwrap_or(&msg).to_string()
    };
    let mut f = match std::fs::File::create(&file) {
        Ok(f) => f,
        Err(e) => bail!("Cannot open data file {file}: {}", reason(e)),
    };
    use std::io::Write;
    if let Err(e) = f.write_all(text.as_bytes()).and_then(|_| f.flush()) {
        bail!("Error writing data file {file}: {}", reason(e));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::fmt_shortest;
    #[test]
    fn shortest_like_fmt() {
        assert_eq!(fmt_shortest(1e-5), "1e-05");
        assert_eq!(fmt_shortest(0.0005038788574147522), "0.0005038788574147522");
        assert_eq!(
            fmt_shortest(1.0000000000000002e-06),
            "1.0000000000000002e-06"
        );
        assert_eq!(fmt_shortest(1000.0), "1000");
        assert_eq!(fmt_shortest(-0.28194619660750303), "-0.28194619660750303");
        assert_eq!(fmt_shortest(1.5e17), "1.5e+17");
        assert_eq!(fmt_shortest(0.0), "0");
        assert_eq!(fmt_shortest(1e15), "1000000000000000");
    }
}

#[cfg(test)]
mod roundtrip {
    use crate::output::{console::Console, Output};
    use crate::sim::Sim;

    fn run(sim: &mut Sim, line: &str) {
        let w: Vec<String> = line.split_whitespace().map(String::from).collect();
        let f = crate::commands::lookup(&w[0]).unwrap();
        f(sim, &w[1..]).unwrap();
    }

    #[test]
    fn hybrid_sph_bond_round_trip() {
        let dir = std::env::temp_dir().join(format!("rlmp_wd_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.data").to_string_lossy().into_owned();
        let mut sim = Sim::new(Output::new(Console::silent()));
        for l in [
            "units si",
            "atom_style hybrid sph bond",
            "lattice sc 1e-5",
            "region b block 0 3 0 3 0 3",
            "create_box 2 b",
            "create_atoms 1 box",
            "mass * 1e-12",
            "set atom 2*4 mol 3 sph/rho 1000",
            "set atom 5 image 1 -1 0",
            "displace_atoms all move 0.1 0 0",
        ] {
            run(&mut sim, l);
        }
        let text = super::data_text(&sim, true, false).unwrap();
        std::fs::write(&a, &text).unwrap();
        let mut sim2 = Sim::new(Output::new(Console::silent()));
        run(&mut sim2, "units si");
        run(&mut sim2, "atom_style hybrid sph bond");
        run(&mut sim2, &format!("read_data {a}"));
        let text2 = super::data_text(&sim2, true, false).unwrap();
        assert_eq!(text, text2);
        assert!(text.contains("\nAtoms # hybrid\n\n1 1 1.0000000000000002e-06 0 0 0 0 1 0 0 0 0\n"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
