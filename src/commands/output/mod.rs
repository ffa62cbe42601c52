//! Commands of the output layer: thermo, thermo_style, thermo_modify, compute,
//! uncompute, compute_modify, dump, dump_modify, undump, write_dump. OWNER: output helper.

use crate::bail;
use crate::commands::CommandFn;
use crate::error::Result;
use crate::output::dump::Dump;
use crate::output::thermo::{self, Thermo};
use crate::sim::Sim;
use crate::styles::compute::refs::{Ref, RefKind};
use crate::styles::compute::{add_compute, ensure_defaults};
use crate::util::inumeric;

/// Commands registered by this module.
pub const COMMANDS: &[(&str, CommandFn)] = &[
    ("compute", compute),
    ("compute_modify", compute_modify),
    ("dump", dump),
    ("dump_modify", dump_modify),
    ("read_restart", crate::output::restart::read_restart),
    ("restart", crate::output::restart::restart_cmd),
    ("thermo", thermo_cmd),
    ("thermo_modify", thermo_modify),
    ("thermo_style", thermo_style),
    ("uncompute", uncompute),
    ("undump", undump),
    ("write_dump", write_dump),
    ("write_restart", crate::output::restart::write_restart),
];

/// Expand `c_ID[*]` / `f_ID[*]` wildcards (LAMMPS's `utils::expand_args`): `peratom`
/// selects per-atom columns (dumps) instead of global vector length (thermo).
pub fn expand_args(sim: &Sim, args: &[String], peratom: bool) -> Result<Vec<String>> {
    let mut out = Vec::new();
    for a in args {
        let star = a.ends_with("[*]") && (a.starts_with("c_") || a.starts_with("f_"));
        if !star {
            out.push(a.clone());
            continue;
        }
        let base = &a[..a.len() - 3];
        let r = Ref::parse(base)?;
        let Some(r) = r else {
            out.push(a.clone());
            continue;
        };
        let n = match r.kind {
            RefKind::Compute => {
                let Some(k) = sim.modify.find_compute(&r.id) else {
                    bail!("Could not find compute ID {} for wildcard expansion", r.id);
                };
                match sim.modify.computes[k].compute.as_ref() {
                    Some(c) if peratom => c.peratom_cols(),
                    Some(c) => c.size_vector(),
                    None => 0,
                }
            }
            RefKind::Fix => {
                let Some(k) = sim.modify.find_fix(&r.id) else {
                    bail!("Could not find fix ID {} for wildcard expansion", r.id);
                };
                match sim.modify.fixes[k].fix.as_ref() {
                    Some(f) if peratom => f.peratom_cols(),
                    Some(f) => f.size_vector(),
                    None => 0,
                }
            }
            RefKind::Variable => 0,
        };
        if n == 0 {
            bail!("Wildcard reference {a} does not refer to a vector or array");
        }
        for i in 1..=n {
            out.push(format!("{base}[{i}]"));
        }
    }
    Ok(out)
}

/// `thermo N` or `thermo v_name`.
fn thermo_cmd(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() != 1 {
        bail!(
            "Illegal thermo command: expected 1 argument but found {}",
            args.len()
        );
    }
    if let Some(v) = args[0].strip_prefix("v_") {
        sim.output.thermo.every_var = Some(v.to_string());
        sim.output.thermo.every = 0;
        return Ok(());
    }
    let n = inumeric(&args[0])?;
    if n < 0 {
        bail!("Illegal thermo output frequency {n}");
    }
    sim.output.thermo.every = n;
    sim.output.thermo.every_var = None;
    Ok(())
}

/// `thermo_style one | custom keywords...`.
fn thermo_style(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal thermo_style command: missing argument(s)");
    }
    ensure_defaults(sim)?;
    let keywords: Vec<String> = match args[0].as_str() {
        "one" => {
            if args.len() > 1 {
                bail!("Illegal thermo_style one command");
            }
            thermo::ONE.split_whitespace().map(String::from).collect()
        }
        "custom" => {
            if args.len() == 1 {
                bail!("Illegal thermo style custom command");
            }
            expand_args(sim, &args[1..], false)?
        }
        "multi" | "yaml" => bail!("Thermo style {} is not supported by rlmp", args[0]),
        _ => bail!("Illegal thermo_style command"),
    };
    thermo::check_keywords(sim, &keywords)?;
    if sim.output.thermo.modified {
        sim.warning("New thermo_style command, previous thermo_modify settings will be lost");
    }
    let old = std::mem::take(&mut sim.output.thermo);
    let mut th = Thermo::new(&args[0], keywords);
    th.every = old.every;
    th.every_var = old.every_var;
    th.last_thermo = old.last_thermo;
    th.next_thermo = old.next_thermo;
    th.cache = old.cache;
    sim.output.thermo = th;
    sim.neighbor.lost_policy = thermo::lost_policy(thermo::LostMode::Error);
    sim.neighbor.lostbond_policy = thermo::lost_policy(thermo::LostMode::Error);
    Ok(())
}

/// `thermo_modify keyword value ...`.
fn thermo_modify(sim: &mut Sim, args: &[String]) -> Result<()> {
    ensure_defaults(sim)?;
    thermo::modify_params(sim, args)
}

/// `compute ID group style args...`.
fn compute(sim: &mut Sim, args: &[String]) -> Result<()> {
    ensure_defaults(sim)?;
    add_compute(sim, args)
}

/// `uncompute ID`.
fn uncompute(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() != 1 {
        bail!(
            "Illegal uncompute command: expected 1 argument but found {}",
            args.len()
        );
    }
    ensure_defaults(sim)?;
    match sim.modify.find_compute(&args[0]) {
        Some(k) => {
            sim.modify.computes.remove(k);
            // LAMMPS's destructors delete the fix STORE a compute made (displace/atom)
            let store = format!("{}_COMPUTE_STORE", args[0]);
            if let Some(f) = sim.modify.find_fix(&store) {
                sim.modify.fixes.remove(f);
            }
            Ok(())
        }
        None => bail!("Could not find compute ID {} to delete", args[0]),
    }
}

/// `compute_modify ID keyword value ...`.
fn compute_modify(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() < 2 {
        bail!("Illegal compute_modify command: missing argument(s)");
    }
    ensure_defaults(sim)?;
    let Some(k) = sim.modify.find_compute(&args[0]) else {
        bail!("Could not find compute_modify ID {}", args[0]);
    };
    let rest = &args[1..];
    crate::styles::modify::with_compute(sim, k, |c, _| {
        let mut i = 0;
        while i < rest.len() {
            let n = c.modify_param(&rest[i..])?;
            if n == 0 {
                bail!(
                    "Illegal compute_modify command: unknown keyword {}",
                    rest[i]
                );
            }
            i += n;
        }
        Ok(())
    })
}

/// `dump ID group style N file args...`.
fn dump(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal dump command: missing argument(s)");
    }
    ensure_defaults(sim)?;
    if sim.output.find_dump(&args[0]).is_some() {
        bail!("Reuse of dump ID: {}", args[0]);
    }
    if args.len() > 1 && sim.groups.find(&args[1]).is_none() {
        bail!("Could not find dump group ID: {}", args[1]);
    }
    let mut a = args.to_vec();
    if a.len() > 5 {
        let tail = expand_args(sim, &a[5..], true)?;
        a.truncate(5);
        a.extend(tail);
    }
    let d = Dump::create(sim, &a)?;
    sim.output.dumps.push(d);
    Ok(())
}

/// `dump_modify ID keyword value ...`.
fn dump_modify(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() < 2 {
        bail!("Illegal dump_modify command: missing argument(s)");
    }
    let Some(k) = sim.output.find_dump(&args[0]) else {
        bail!("Could not find dump_modify ID: {}", args[0]);
    };
    let mut d = sim.output.dumps.remove(k);
    let r = d.modify_params(sim, &args[1..]);
    sim.output.dumps.insert(k, d);
    r
}

/// `undump ID`.
fn undump(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() != 1 {
        bail!(
            "Illegal undump command: expected 1 argument but found {}",
            args.len()
        );
    }
    match sim.output.find_dump(&args[0]) {
        Some(k) => {
            let mut d = sim.output.dumps.remove(k);
            d.close();
            Ok(())
        }
        None => bail!("Could not find undump ID: {}", args[0]),
    }
}

/// `write_dump group style file cols... [modify keyword value ...]`: one snapshot now.
fn write_dump(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() < 3 {
        bail!("Illegal write_dump command: missing argument(s)");
    }
    ensure_defaults(sim)?;
    let modindex = args
        .iter()
        .position(|a| a == "modify")
        .unwrap_or(args.len());
    let mut dargs = vec![
        "WRITE_DUMP".to_string(),
        args[0].clone(),
        args[1].clone(),
        "1".to_string(),
        args[2].clone(),
    ];
    if modindex > 3 {
        dargs.extend(expand_args(sim, &args[3..modindex], true)?);
    }
    if sim.groups.find(&args[0]).is_none() {
        bail!("Could not find dump group ID: {}", args[0]);
    }
    if sim.update.setup_count == 0 {
        sim.warning("Calling write_dump before a full system init");
    }
    let mut d = Dump::create(sim, &dargs)?;
    if modindex < args.len() {
        d.modify_params(sim, &args[modindex + 1..])?;
    }
    d.init(sim)?;
    d.write(sim)?;
    d.close();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::console::Console;
    use crate::output::Output;

    fn w(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn thermo_style_and_modify() {
        let mut sim = Sim::new(Output::new(Console::silent()));
        thermo_cmd(&mut sim, &w("10")).unwrap();
        thermo_style(&mut sim, &w("custom step temp pe")).unwrap();
        assert_eq!(sim.output.thermo.every, 10);
        assert_eq!(sim.output.thermo.keywords, w("step temp pe"));
        assert!(thermo_style(&mut sim, &w("custom step bogus")).is_err());
        thermo_modify(&mut sim, &w("norm no format float %15.10f format 1 %5d")).unwrap();
        assert_eq!(sim.output.thermo.norm_user, Some(false));
        assert!(thermo_modify(&mut sim, &w("format 9 %d")).is_err());
        assert!(thermo_cmd(&mut sim, &w("-1")).is_err());
        let hdr = thermo::header(&sim);
        assert_eq!(hdr, "   Step          Temp          PotEng    ");
    }

    #[test]
    fn compute_lifecycle() {
        let mut sim = Sim::new(Output::new(Console::silent()));
        compute(&mut sim, &w("k all ke")).unwrap();
        assert!(compute(&mut sim, &w("k all ke")).is_err());
        assert!(compute(&mut sim, &w("x all nosuch")).is_err());
        assert!(sim.modify.find_compute("thermo_temp").is_some());
        uncompute(&mut sim, &w("k")).unwrap();
        assert!(uncompute(&mut sim, &w("k")).is_err());
        compute_modify(&mut sim, &w("thermo_temp extra/dof 0")).unwrap();
        assert!(compute_modify(&mut sim, &w("thermo_temp bogus 1")).is_err());
    }
}
