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
            "exclude" | "include" | "collection/type" | "collection/interval" => {
                if kw == "exclude" && args.get(i + 1).map(|s| s.as_str()) == Some("none") {
                    i += 2;
                    continue;
                }
                bail!("neigh_modify {kw} is not supported by rlmp");
            }
            other => bail!("Unknown neigh_modify keyword: {other}"),
        }
        i += 2;
    }
    Ok(())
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
