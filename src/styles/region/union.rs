//! `region ID union N r1 ... rN`: inside any sub-region (their own `side` applies).

use super::{Options, Region};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use crate::util::unumeric;
use std::sync::Arc;

/// Union of regions.
pub struct Union {
    pub subs: Vec<Arc<dyn Region>>,
    pub opts: Options,
}

/// Resolve `N r1 ... rN` for union/intersect and the trailing options.
pub fn subregions(
    sim: &Sim,
    args: &[String],
    style: &str,
) -> Result<(Vec<Arc<dyn Region>>, Options)> {
    if args.is_empty() {
        bail!("Illegal region {style} command: missing argument(s)");
    }
    let n = unumeric(&args[0])?;
    if n < 2 {
        bail!("Illegal region {style} {n} command: must have at least 2 sub-regions");
    }
    if args.len() < n + 1 {
        bail!("Illegal region {style} command: missing argument(s)");
    }
    let mut subs = Vec::with_capacity(n);
    for id in &args[1..=n] {
        match sim.regions.find(id) {
            Some(r) => subs.push(r),
            None => bail!("Region {style} region ID {id} does not exist"),
        }
    }
    let opts = Options::parse(sim, &args[n + 1..])?;
    if opts.motion.is_some() {
        bail!("Region union or intersect cannot be dynamic");
    }
    Ok((subs, opts))
}

/// Build from `N r1 ... rN [options]`.
pub fn create(sim: &Sim, args: &[String]) -> Result<Arc<dyn Region>> {
    let (subs, opts) = subregions(sim, args, "union")?;
    Ok(Arc::new(Union { subs, opts }))
}

impl Region for Union {
    fn matches(&self, x: &Vec3) -> bool {
        let Some(x) = self.opts.local(x) else {
            return true;
        };
        let x = &x;
        self.opts.side(self.subs.iter().any(|r| r.matches(x)))
    }
    fn bbox(&self) -> Option<(Vec3, Vec3)> {
        if !self.opts.interior {
            return None;
        }
        let mut lo = Vec3::new(f64::MAX, f64::MAX, f64::MAX);
        let mut hi = Vec3::new(f64::MIN, f64::MIN, f64::MIN);
        for r in &self.subs {
            let (l, h) = r.bbox()?;
            lo = lo.inf(&l);
            hi = hi.sup(&h);
        }
        Some((lo, hi))
    }
    fn style(&self) -> &str {
        "union"
    }
    fn options(&self) -> Option<&Options> {
        Some(&self.opts)
    }
    fn subregions(&self) -> &[Arc<dyn Region>] {
        &self.subs
    }
}
