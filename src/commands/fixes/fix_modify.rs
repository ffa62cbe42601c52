//! `fix_modify ID keyword value ...` (LAMMPS `Fix::modify_params`): the generic
//! keywords energy, virial, respa and dynamic/dof, then the fix's own keywords through
//! `Fix::modify_param`.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util;

/// Change settings of a defined fix.
pub fn fix_modify(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() < 2 {
        bail!("Illegal fix_modify command: missing argument(s)");
    }
    let k = match sim.modify.find_fix(&args[0]) {
        Some(k) => k,
        None => bail!("Could not find fix_modify ID {}", args[0]),
    };
    let (id, style) = {
        let info = &sim.modify.fixes[k].info;
        (info.id.clone(), info.style.clone())
    };
    let unsupported =
        |kw: &str| format!("Fix {id} {style} does not support fix_modify {kw} command");
    let mut i = 1;
    while i < args.len() {
        let kw = args[i].as_str();
        let value = |n: usize| -> Result<&String> {
            match args.get(i + n) {
                Some(v) => Ok(v),
                None => bail!("Illegal fix_modify {kw} command: missing argument(s)"),
            }
        };
        let slot = &mut sim.modify.fixes[k];
        let Some(fix) = slot.fix.as_mut() else {
            bail!("Fix {id} is in use and cannot be modified now");
        };
        match kw {
            "energy" => {
                let on = util::logical(value(1)?)?;
                if on && !fix.energy_global() {
                    bail!("{}", unsupported(kw));
                }
                slot.energy = on;
                i += 2;
            }
            "virial" => {
                let on = util::logical(value(1)?)?;
                if on && !fix.virial_global() {
                    bail!("{}", unsupported(kw));
                }
                fix.set_thermo_virial(on);
                slot.virial = on;
                i += 2;
            }
            "respa" => {
                let level = util::inumeric(value(1)?)?;
                if !fix.respa_support() || level < 0 {
                    bail!("Illegal fix_modify respa command");
                }
                i += 2;
            }
            "dynamic/dof" => {
                util::logical(value(1)?)?;
                i += 2;
            }
            _ => {
                let n = fix.modify_param(&args[i..])?;
                if n == 0 {
                    bail!("{}", unsupported(kw));
                }
                i += n;
            }
        }
    }
    Ok(())
}
