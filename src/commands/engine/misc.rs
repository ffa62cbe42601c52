//! `newton`, `timestep`, `processors` and `reset_timestep`.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util::{inumeric, logical, numeric};

/// `newton on|off [on|off]`: pair and bond newton flags.
pub fn newton(sim: &mut Sim, args: &[String]) -> Result<()> {
    let (pair, bond) = match args {
        [a] => {
            let v = logical(a)?;
            (v, v)
        }
        [a, b] => (logical(a)?, logical(b)?),
        _ => bail!("Illegal newton command"),
    };
    if sim.domain.box_exist && bond != sim.force.newton_bond {
        bail!("Newton bond change after simulation box is defined");
    }
    sim.force.newton_pair = pair;
    sim.force.newton_bond = bond;
    Ok(())
}

/// `timestep dt`: brings the elapsed time up to date, sets dt, and (after the first
/// run) tells every fix (`Fix::reset_dt`).
pub fn timestep(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() != 1 {
        bail!("Illegal timestep command");
    }
    let dt = numeric(&args[0])?;
    let u = &mut sim.update;
    u.atime += (u.ntimestep - u.atimestep) as f64 * u.dt;
    u.atimestep = u.ntimestep;
    u.dt = dt;
    u.dt_default = false;
    if sim.update.setup_count > 0 {
        crate::styles::modify::call_fixes(sim, 0, |f, s| f.reset_dt(s))?;
    }
    Ok(())
}

/// `processors Px Py Pz`: only a 1x1x1 grid (`*` or `1`) is meaningful serially.
pub fn processors(sim: &mut Sim, args: &[String]) -> Result<()> {
    if sim.domain.box_exist {
        bail!("Processors command after simulation box is defined");
    }
    if args.len() < 3 {
        bail!("Illegal processors command");
    }
    for a in &args[..3] {
        if a != "*" && a != "1" {
            if crate::util::inumeric(a).is_ok() {
                bail!("Specified processors != physical processors");
            }
            bail!("Illegal processors command");
        }
    }
    if args.len() > 3 {
        bail!("processors keyword {} is not supported by rlmp", args[3]);
    }
    Ok(())
}

/// `reset_timestep N [time T]`.
pub fn reset_timestep(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal reset_timestep command");
    }
    let n = inumeric(&args[0])?;
    if n < 0 {
        bail!("Timestep must be >= 0");
    }
    let mut time = None;
    let mut i = 1;
    while i < args.len() {
        match args[i].as_str() {
            "time" => {
                let Some(v) = args.get(i + 1) else {
                    bail!("Illegal reset_timestep time command: missing argument");
                };
                time = Some(numeric(v)?);
                i += 2;
            }
            other => bail!("Unknown reset_timestep keyword: {other}"),
        }
    }
    let u = &mut sim.update;
    u.atime += (u.ntimestep - u.atimestep) as f64 * u.dt;
    if let Some(t) = time {
        u.atime = t;
    }
    u.ntimestep = n;
    u.atimestep = n;
    sim.neighbor.lastcall = -1;
    Ok(())
}
