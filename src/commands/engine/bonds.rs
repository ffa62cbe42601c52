//! `bond_style` and `bond_coeff`.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::styles::bond;

/// `bond_style NAME args...`.
pub fn bond_style(sim: &mut Sim, args: &[String]) -> Result<()> {
    let same = sim.force.bond.as_ref().map(|b| b.style().to_string());
    set_bond_style(sim, args)?;
    // the commands that made the style, replayed by read_restart
    let mut cmd = vec!["bond_style".to_string()];
    cmd.extend(args.iter().cloned());
    if same.as_deref() == args.first().map(String::as_str) {
        sim.force.bond_cmds.push(cmd);
    } else {
        sim.force.bond_cmds = vec![cmd];
    }
    Ok(())
}

fn set_bond_style(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal bond_style command");
    }
    if !sim.atoms.style.molecular {
        bail!("Bond_style command when no bonds allowed");
    }
    let style = args[0].as_str();
    if style == "none" {
        sim.force.bond = None;
        sim.force.bond_style = "none".into();
        return Ok(());
    }
    if let Some(b) = sim.force.bond.as_mut() {
        if b.style() == style {
            return b.settings(&args[1..]);
        }
    }
    let Some(factory) = bond::factory(style) else {
        bail!("Unrecognized bond style '{style}'");
    };
    let mut b = factory();
    b.settings(&args[1..])?;
    sim.force.bond = Some(b);
    sim.force.bond_style = style.to_string();
    Ok(())
}

/// `bond_coeff T args...` (type wildcards allowed).
pub fn bond_coeff(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Bond_coeff command before simulation box is defined");
    }
    let n = sim.atoms.nbondtypes;
    let Some(b) = sim.force.bond.as_mut() else {
        bail!("Bond_coeff command before bond_style is defined");
    };
    if !sim.atoms.style.molecular {
        bail!("Bond_coeff command when no bonds allowed");
    }
    if args.is_empty() {
        bail!("Incorrect args for bond coefficients");
    }
    b.coeff(n, args)?;
    let mut cmd = vec!["bond_coeff".to_string()];
    cmd.extend(args.iter().cloned());
    sim.force.bond_cmds.push(cmd);
    Ok(())
}
