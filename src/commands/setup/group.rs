//! `group ID style ...`: static groups (type, id, molecule, region, variable, subtract,
//! union, intersect, include molecule, empty, clear, delete), dynamic groups
//! (`dynamic parent [region R] [var V] [every N]`, kept by the fix `GROUP_ID`) and
//! `static`. Prints `N atoms in group ID` (`dynamic group ID defined`) as LAMMPS does.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Groups;
use crate::util::inumeric;

/// Parse one `group type/id/molecule` argument: `N`, `N:M`, `N:M:S`, or a `*` range.
fn parse_range(s: &str, max: i64) -> Result<(i64, i64, i64)> {
    if s.contains(':') {
        let p: Vec<&str> = s.split(':').collect();
        if p.len() > 3 {
            bail!("Illegal range string {s}");
        }
        let lo = inumeric(p[0])?;
        let hi = inumeric(p[1])?;
        let st = if p.len() == 3 { inumeric(p[2])? } else { 1 };
        if st <= 0 {
            bail!("Illegal range increment value {st}");
        }
        Ok((lo, hi, st))
    } else if s.contains('*') {
        let (lo, hi) = crate::util::bounds(s, 1, max.max(1))?;
        Ok((lo, hi, 1))
    } else {
        let v = inumeric(s)?;
        Ok((v, v, 1))
    }
}

/// Per-atom attribute that `type`, `id` and `molecule` select on.
fn attribute(sim: &Sim, style: &str) -> Vec<i64> {
    let a = &sim.atoms;
    match style {
        "type" => a.typ.iter().map(|&t| t as i64).collect(),
        "id" => a.tag.clone(),
        _ => a.molecule.clone(),
    }
}

/// Membership test of `style` arguments (after the style word) for every atom.
fn select(sim: &mut Sim, style: &str, args: &[String]) -> Result<Vec<bool>> {
    let n = sim.atoms.len();
    match style {
        "type" | "id" | "molecule" => {
            if args.is_empty() {
                bail!("Illegal group command: missing argument(s)");
            }
            if style == "molecule" && !sim.atoms.style.molecular {
                bail!("Group command requires atom attribute molecule");
            }
            let attr = attribute(sim, style);
            let max = match style {
                "type" => sim.atoms.ntypes as i64,
                "id" => sim.atoms.max_tag(),
                _ => attr.iter().copied().max().unwrap_or(0),
            };
            let ops = ["<", ">", "<=", ">=", "==", "!=", "<>"];
            if args.len() >= 2 && ops.contains(&args[0].as_str()) {
                let op = args[0].as_str();
                let b1 = inumeric(&args[1])?;
                let b2 = if op == "<>" {
                    if args.len() != 3 {
                        bail!("Illegal group command: missing argument(s)");
                    }
                    inumeric(&args[2])?
                } else {
                    if args.len() != 2 {
                        bail!("Illegal group command: extra argument(s)");
                    }
                    0
                };
                return Ok(attr
                    .iter()
                    .map(|&v| match op {
                        "<" => v < b1,
                        ">" => v > b1,
                        "<=" => v <= b1,
                        ">=" => v >= b1,
                        "==" => v == b1,
                        "!=" => v != b1,
                        _ => v >= b1 && v <= b2,
                    })
                    .collect());
            }
            let mut sel = vec![false; n];
            for a in args {
                let (lo, hi, st) = parse_range(a, max)?;
                for (i, &v) in attr.iter().enumerate() {
                    if v >= lo && v <= hi && (v - lo) % st == 0 {
                        sel[i] = true;
                    }
                }
            }
            Ok(sel)
        }
        "region" => {
            if args.len() != 1 {
                bail!("Illegal group region command");
            }
            let Some(r) = sim.regions.find(&args[0]) else {
                bail!("Group region {} does not exist", args[0]);
            };
            crate::styles::region::prematch(sim, &r)?;
            Ok(sim.atoms.x.iter().map(|x| r.matches(x)).collect())
        }
        "variable" => {
            if args.len() != 1 {
                bail!("Illegal group variable command");
            }
            match crate::input::variable::kind(sim, &args[0]) {
                None => bail!("Variable name {} for group does not exist", args[0]),
                Some(crate::input::variable::VarKind::Atom) => {}
                Some(_) => bail!("Variable {} for group is invalid style", args[0]),
            }
            let v = crate::input::variable::evaluate_atom(sim, &args[0], 1)?;
            Ok(v.iter().map(|&x| x != 0.0).collect())
        }
        _ => bail!("Unknown group style {style}"),
    }
}

fn group_bit(sim: &Sim, name: &str) -> Result<u32> {
    match sim.groups.find(name) {
        Some(g) => Ok(Groups::bit(g)),
        None => bail!("Group ID {name} does not exist"),
    }
}

/// Print LAMMPS's `N atoms in group ID`.
fn report(sim: &mut Sim, g: usize) {
    let bit = Groups::bit(g);
    let n = sim.atoms.mask.iter().filter(|&&m| m & bit != 0).count();
    let name = sim.groups.names[g].clone().unwrap_or_default();
    if sim.groups.is_dynamic(g) {
        sim.message(&format!("dynamic group {name} defined"));
    } else {
        sim.message(&format!("{n} atoms in group {name}"));
    }
}

/// Delete the fix `GROUP_<id>` that keeps a dynamic group.
fn remove_group_fix(sim: &mut Sim, id: &str) {
    if let Some(k) = sim.modify.find_fix(&format!("GROUP_{id}")) {
        sim.modify.fixes.remove(k);
    }
}

/// `group ID dynamic parent [region R] [var V] [every N]`: define the fix
/// `GROUP_ID parent GROUP ...` (replacing an earlier one), as LAMMPS does.
fn dynamic(sim: &mut Sim, id: &str, args: &[String]) -> Result<()> {
    if args.len() < 2 {
        bail!("Illegal group dynamic command: missing argument(s)");
    }
    if id == args[0] {
        bail!("Group dynamic cannot reference itself");
    }
    if sim.groups.find(&args[0]).is_none() {
        bail!("Group dynamic parent group {} does not exist", args[0]);
    }
    if id == "all" {
        bail!("Group all cannot be made dynamic");
    }
    let g = sim.groups.find_or_create(id)?;
    if sim.groups.is_dynamic(g) {
        remove_group_fix(sim, id);
    }
    sim.groups.dynamic[g] = true;
    let mut fixargs = vec![format!("GROUP_{id}"), args[0].clone(), "GROUP".to_string()];
    fixargs.extend(args[1..].iter().cloned());
    let Some(fix) = crate::commands::lookup("fix") else {
        bail!("group dynamic needs the fix command");
    };
    if let Err(e) = fix(sim, &fixargs) {
        sim.groups.dynamic[g] = false;
        return Err(e);
    }
    report(sim, g);
    Ok(())
}

/// The `group` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Group command before simulation box is defined\nFor more information see https://docs.lammps.org/err0033");
    }
    if args.len() < 2 {
        bail!("Illegal group command: missing argument(s)");
    }
    let id = args[0].as_str();
    let style = args[1].as_str();
    if style == "delete" {
        let Some(g) = sim.groups.find(id) else {
            bail!("Could not find group delete group ID {id}");
        };
        if g == 0 {
            bail!("Cannot delete group all");
        }
        for slot in &sim.modify.fixes {
            if slot.info.group == g {
                bail!(
                    "Cannot delete group {id} currently used by fix ID {}",
                    slot.info.id
                );
            }
        }
        for slot in &sim.modify.computes {
            if slot.info.group == g {
                bail!(
                    "Cannot delete group {id} currently used by compute ID {}",
                    slot.info.id
                );
            }
        }
        let bit = Groups::bit(g);
        for m in sim.atoms.mask.iter_mut() {
            *m &= !bit;
        }
        if sim.groups.is_dynamic(g) {
            remove_group_fix(sim, id);
        }
        sim.groups.names[g] = None;
        sim.groups.dynamic[g] = false;
        return Ok(());
    }
    if style == "clear" {
        if id == "all" {
            bail!("Cannot clear group all");
        }
        let g = sim.groups.find_or_create(id)?;
        let bit = Groups::bit(g);
        for m in sim.atoms.mask.iter_mut() {
            *m &= !bit;
        }
        return Ok(());
    }
    if !id.chars().all(|c| c.is_alphanumeric() || c == '_') {
        bail!("Group ID {id} must be alphanumeric or underscore characters");
    }
    if style == "dynamic" {
        return dynamic(sim, id, &args[2..]);
    }
    if style == "static" {
        if args.len() != 2 {
            bail!("Illegal group static command: extra argument(s)");
        }
        let g = sim.groups.find_or_create(id)?;
        if sim.groups.is_dynamic(g) {
            remove_group_fix(sim, id);
        }
        sim.groups.dynamic[g] = false;
        report(sim, g);
        return Ok(());
    }
    let n = sim.atoms.len();
    let rest = &args[2..];
    let sel: Vec<bool> = match style {
        "empty" => vec![false; n],
        "subtract" | "union" | "intersect" => {
            if rest.is_empty() || (style != "union" && rest.len() < 2) {
                bail!("Illegal group {style} command: missing argument(s)");
            }
            let bits = rest
                .iter()
                .map(|g| group_bit(sim, g))
                .collect::<Result<Vec<_>>>()?;
            if bits
                .iter()
                .any(|b| sim.groups.is_dynamic(b.trailing_zeros() as usize))
            {
                bail!("Cannot {style} groups using a dynamic group");
            }
            if style == "subtract" {
                // LAMMPS: add the atoms of the first group, then take every atom of
                // the other groups out of the target (so `group A subtract A B`
                // removes B's atoms from A)
                let g = sim.groups.find_or_create(id)?;
                let bit = Groups::bit(g);
                for m in sim.atoms.mask.iter_mut() {
                    if *m & bits[0] != 0 {
                        *m |= bit;
                    }
                    if bits[1..].iter().any(|&b| *m & b != 0) {
                        *m &= !bit;
                    }
                }
                report(sim, g);
                return Ok(());
            }
            // union and intersect only add atoms to the target, as in LAMMPS
            let m = &sim.atoms.mask;
            (0..n)
                .map(|i| match style {
                    "union" => bits.iter().any(|&b| m[i] & b != 0),
                    _ => bits.iter().all(|&b| m[i] & b != 0),
                })
                .collect()
        }
        "include" => {
            if rest.len() != 1 || rest[0] != "molecule" {
                bail!("Illegal group include command");
            }
            if !sim.atoms.style.molecular {
                bail!("Group include molecule requires atom attribute molecule");
            }
            let g = sim.groups.find_or_create(id)?;
            let bit = Groups::bit(g);
            let mols: std::collections::HashSet<i64> = (0..n)
                .filter(|&i| sim.atoms.mask[i] & bit != 0)
                .map(|i| sim.atoms.molecule[i])
                .filter(|&m| m != 0)
                .collect();
            (0..n)
                .map(|i| sim.atoms.mask[i] & bit != 0 || mols.contains(&sim.atoms.molecule[i]))
                .collect()
        }
        _ => select(sim, style, rest)?,
    };
    let g = sim.groups.find_or_create(id)?;
    let bit = Groups::bit(g);
    for (i, &s) in sel.iter().enumerate() {
        if s {
            sim.atoms.mask[i] |= bit;
        }
    }
    report(sim, g);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::parse_range;
    #[test]
    fn ranges() {
        assert_eq!(parse_range("3", 10).unwrap(), (3, 3, 1));
        assert_eq!(parse_range("2:8:2", 10).unwrap(), (2, 8, 2));
        assert_eq!(parse_range("*4", 10).unwrap(), (1, 4, 1));
        assert!(parse_range("1:2:0", 10).is_err());
    }
}
