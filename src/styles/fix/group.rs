//! `fix GROUP_name parent GROUP [region R] [var V] [every N]` (LAMMPS `FixGroup`),
//! the fix that `group name dynamic parent ...` defines: at run setup and on every
//! step that is a multiple of `every` (at `post_integrate`), an atom is in the
//! dynamic group when it is in the parent group, inside the region (if given) and
//! its atom-style variable (if given, evaluated over the parent group) is non-zero.
//! `group name static` and `group name delete` remove the fix. The `property`
//! keyword (custom per-atom vectors) is left out: rlmp has no `fix property/atom`.

use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Groups;
use crate::util;

/// Keeps a dynamic group's membership up to date.
pub struct FixGroup {
    /// Bit of the parent group (the fix's own group).
    parentbit: u32,
    /// Bit of the dynamic group.
    gbit: u32,
    region: Option<String>,
    var: Option<String>,
    nevery: i64,
}

/// Factory for the `GROUP` fix (its ID is `GROUP_` + the dynamic group's name).
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    let Some(g) = info
        .id
        .strip_prefix("GROUP_")
        .and_then(|name| sim.groups.find(name))
    else {
        bail!(
            "Fix GROUP needs the ID GROUP_ followed by an existing group name (use group dynamic)"
        );
    };
    let mut f = FixGroup {
        parentbit: info.groupbit,
        gbit: Groups::bit(g),
        region: None,
        var: None,
        nevery: 1,
    };
    let mut i = 0;
    while i < args.len() {
        if i + 2 > args.len() {
            bail!("Illegal group command: missing argument(s)");
        }
        let v = &args[i + 1];
        match args[i].as_str() {
            "region" => {
                if sim.regions.find(v).is_none() {
                    bail!("Region {v} for group dynamic does not exist");
                }
                f.region = Some(v.clone());
            }
            "var" => {
                if crate::input::variable::kind(sim, v).is_none() {
                    bail!("Variable name {v} for group dynamic does not exist");
                }
                f.var = Some(v.clone());
            }
            "every" => {
                f.nevery = util::inumeric32(v)?;
                if f.nevery <= 0 {
                    bail!("Illegal group command: every value must be > 0");
                }
            }
            "property" => bail!("Group dynamic keyword property is not supported by rlmp"),
            kw => bail!("Unknown group dynamic keyword: {kw}"),
        }
        i += 2;
    }
    Ok(Box::new(f))
}

impl FixGroup {
    /// LAMMPS's `set_group()`.
    fn set_group(&self, sim: &mut Sim) -> Result<()> {
        let var = match &self.var {
            Some(v) => Some(crate::input::variable::evaluate_atom(
                sim,
                v,
                self.parentbit,
            )?),
            None => None,
        };
        let region = match &self.region {
            Some(r) => match sim.regions.find(r) {
                Some(r) => Some(r),
                None => bail!("Region {r} for group dynamic does not exist"),
            },
            None => None,
        };
        let a = &mut sim.atoms;
        for i in 0..a.len() {
            let mut inflag = a.mask[i] & self.parentbit != 0;
            if inflag {
                if let Some(r) = &region {
                    inflag = r.matches(&a.x[i]);
                }
            }
            if inflag {
                if let Some(v) = &var {
                    inflag = v[i] != 0.0;
                }
            }
            if inflag {
                a.mask[i] |= self.gbit;
            } else {
                a.mask[i] &= !self.gbit;
            }
        }
        Ok(())
    }
}

impl Fix for FixGroup {
    fn mask(&self) -> u32 {
        mask::POST_INTEGRATE
    }

    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        let parent = self.parentbit.trailing_zeros() as usize;
        if sim.groups.is_dynamic(parent) {
            bail!("Group dynamic parent group cannot be dynamic");
        }
        if let Some(v) = &self.var {
            match crate::input::variable::kind(sim, v) {
                None => bail!("Variable name {v} for group dynamic does not exist"),
                Some(crate::input::variable::VarKind::Atom) => {}
                Some(_) => bail!("Variable {v} for group dynamic is invalid style"),
            }
        }
        Ok(())
    }

    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        self.set_group(sim)
    }

    fn post_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        if sim.update.ntimestep % self.nevery == 0 {
            self.set_group(sim)?;
        }
        Ok(())
    }
}
