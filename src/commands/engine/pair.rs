//! `pair_style` and `pair_coeff`.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::styles::pair;

/// `pair_style NAME args...`: a new style replaces the old one (and its
/// coefficients); re-issuing the same style only re-reads its settings.
pub fn pair_style(sim: &mut Sim, args: &[String]) -> Result<()> {
    let same = sim.force.pair.as_ref().map(|p| p.style().to_string());
    set_pair_style(sim, args)?;
    // the commands that made the style, replayed by read_restart
    let mut cmd = vec!["pair_style".to_string()];
    cmd.extend(args.iter().cloned());
    if same.as_deref() == args.first().map(String::as_str) {
        sim.force.pair_cmds.push(cmd);
    } else {
        sim.force.pair_cmds = vec![cmd];
    }
    sim.force.pair_restart = None;
    Ok(())
}

fn set_pair_style(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal pair_style command");
    }
    let style = args[0].as_str();
    if style == "none" {
        sim.force.pair = None;
        sim.force.pair_style = "none".into();
        return Ok(());
    }
    if let Some(mut p) = sim.force.pair.take() {
        if p.style() == style {
            let r = p.settings(sim, &args[1..]);
            sim.force.pair = Some(p);
            return r;
        }
    }
    let Some(factory) = pair::factory(style) else {
        sim.force.pair_style = "none".into();
        bail!("Unrecognized pair style '{style}'");
    };
    let mut p = factory();
    p.settings(sim, &args[1..])?;
    sim.force.pair = Some(p);
    sim.force.pair_style = style.to_string();
    Ok(())
}

/// `pair_coeff I J args...` (type wildcards allowed).
pub fn pair_coeff(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Pair_coeff command before simulation box is defined");
    }
    let Some(mut p) = sim.force.pair.take() else {
        bail!("Pair_coeff command without a pair style");
    };
    if args.len() < 2 {
        sim.force.pair = Some(p);
        bail!("Incorrect args for pair coefficients");
    }
    let r = p.coeff(sim, args);
    sim.force.pair = Some(p);
    r?;
    let mut cmd = vec!["pair_coeff".to_string()];
    cmd.extend(args.iter().cloned());
    sim.force.pair_cmds.push(cmd);
    Ok(())
}
