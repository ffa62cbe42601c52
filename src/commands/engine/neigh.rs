//! `neighbor`, `neigh_modify` and `comm_modify`.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util::{inumeric, logical, numeric};

/// `neighbor SKIN bin|nsq`.
pub fn neighbor(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() != 2 {
        bail!(
            "Illegal neighbor command: expected 2 arguments but found {}",
            args.len()
        );
    }
    let skin = numeric(&args[0])?;
    if skin < 0.0 {
        bail!("Invalid neighbor argument: {}", args[0]);
    }
    match args[1].as_str() {
        "bin" | "nsq" => {}
        "multi" | "multi/old" => bail!("neighbor style {} is not supported by rlmp", args[1]),
        other => bail!("Unknown neighbor {} argument: {}", args[0], other),
    }
    sim.neighbor.skin = Some(skin);
    sim.neighbor.style = args[1].clone();
    Ok(())
}

/// `neigh_modify every/delay/check/once/one/page/binsize ...`.
pub fn neigh_modify(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal neigh_modify command");
    }
    let mut i = 0;
    let val = |i: usize| -> Result<&String> {
        args.get(i + 1).ok_or_else(|| {
            crate::err!("Illegal neigh_modify {} command: missing argument", args[i])
        })
    };
    while i < args.len() {
        let kw = args[i].as_str();
        match kw {
            "every" => {
                let v = inumeric(val(i)?)?;
                if v <= 0 {
                    bail!("Invalid neigh_modify every argument: {v}");
                }
                sim.neighbor.every = v;
            }
            "delay" => {
                let v = inumeric(val(i)?)?;
                if v < 0 {
                    bail!("Invalid neigh_modify delay argument: {v}");
                }
                sim.neighbor.delay = v;
            }
            "check" => sim.neighbor.check = logical(val(i)?)?,
            "once" => sim.neighbor.once = logical(val(i)?)?,
            "page" => sim.neighbor.page = inumeric(val(i)?)?,
            "one" => sim.neighbor.one = inumeric(val(i)?)?,
            "binsize" => {
                // only changes the bin layout of the lists, not which pairs they hold
                let v = numeric(val(i)?)?;
                if v < 0.0 {
                    bail!("Invalid neigh_modify binsize argument: {v}");
                }
                sim.neighbor.binsize_user = v;
            }
            "cluster" => {
                if logical(val(i)?)? {
                    bail!("neigh_modify cluster yes is not supported by rlmp");
                }
            }
            "exclude" => {
                i += exclude(sim, &args[i + 1..])?;
                continue;
            }
            "include" | "collection/type" | "collection/interval" => {
                bail!("neigh_modify {kw} is not supported by rlmp");
            }
            other => bail!("Unknown neigh_modify keyword: {other}"),
        }
        i += 2;
    }
    Ok(())
}

/// One `exclude` keyword of neigh_modify (`args` are the words after it); returns the
/// number of words used including `exclude` itself (LAMMPS's `Neighbor::modify_params`).
fn exclude(sim: &mut Sim, args: &[String]) -> Result<usize> {
    let Some(what) = args.first() else {
        bail!("Illegal neigh_modify exclude command: missing argument(s)");
    };
    let group_bit = |sim: &Sim, name: &str, msg: &str| -> Result<u32> {
        match sim.groups.find(name) {
            Some(g) => Ok(crate::system::Groups::bit(g)),
            None => bail!("{msg}group {name} not found"),
        }
    };
    let ex = &sim.neighbor.exclude;
    let mut ex = ex.clone();
    let used = match what.as_str() {
        "type" => {
            if args.len() < 3 {
                bail!("Illegal neigh_modify exclude type command: missing argument(s)");
            }
            ex.types.push((inumeric(&args[1])?, inumeric(&args[2])?));
            4
        }
        "group" => {
            if args.len() < 3 {
                bail!("Illegal neigh_modify exclude group command: missing argument(s)");
            }
            let g1 = group_bit(sim, &args[1], "Invalid exclude group keyword: ")?;
            let g2 = group_bit(sim, &args[2], "Invalid exclude group keyword: ")?;
            ex.groups.push((g1, g2));
            4
        }
        "molecule/intra" | "molecule/inter" => {
            if args.len() < 2 {
                bail!("Illegal neigh_modify exclude molecule command: missing argument(s)");
            }
            if !sim.atoms.style.molecular {
                bail!("Neigh_modify exclude molecule requires atom attribute molecule");
            }
            let g = group_bit(sim, &args[1], "Invalid exclude keyword:")?;
            ex.molecules.push((g, what == "molecule/intra"));
            3
        }
        "none" => {
            ex = Default::default();
            2
        }
        o => bail!("Unknown neigh_modify exclude keyword: {o}"),
    };
    sim.neighbor.exclude = ex;
    Ok(used)
}

/// `comm_modify mode single | cutoff X | vel yes/no`.
pub fn comm_modify(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal comm_modify command");
    }
    let mut i = 0;
    while i < args.len() {
        let kw = args[i].as_str();
        let Some(v) = args.get(i + 1) else {
            bail!("Illegal comm_modify {kw} command: missing argument");
        };
        match kw {
            "mode" => {
                if v != "single" {
                    bail!("comm_modify mode {v} is not supported by rlmp");
                }
            }
            "cutoff" => {
                let c = numeric(v)?;
                if c < 0.0 {
                    bail!("Invalid cutoff {c} in comm_modify command");
                }
                sim.neighbor.comm_cutoff = c;
            }
            "vel" => sim.neighbor.comm_vel = logical(v)?,
            "group" | "cutoff/multi" | "reduce/multi" => {
                bail!("comm_modify {kw} is not supported by rlmp")
            }
            other => bail!("Unknown comm_modify keyword: {other}"),
        }
        i += 2;
    }
    Ok(())
}
