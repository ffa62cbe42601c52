//! `region ID style args [side in|out] [units box|lattice] [move ...] [rotate ...]
//! [open N]` and `region ID delete`.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::styles::region;

/// The `region` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() < 2 {
        bail!("Illegal region command: missing argument(s)");
    }
    let id = &args[0];
    if args[1] == "delete" {
        return sim.regions.delete(id);
    }
    if sim.regions.find(id).is_some() {
        bail!("Reuse of region ID {id}");
    }
    if !id.chars().all(|c| c.is_alphanumeric() || c == '_') {
        bail!("Region ID {id} must be alphanumeric or underscore characters");
    }
    let style = args[1].as_str();
    let Some(f) = region::factory(style) else {
        bail!("Unrecognized region style '{style}'");
    };
    let r = f(sim, &args[2..])?;
    if let Some(m) = r.options().and_then(|o| o.motion.as_ref()) {
        let _ = m.label.set(format!("{style} {id}"));
    }
    sim.regions.add(id, r)
}
