//! `region ID intersect N r1 ... rN`: inside all sub-regions (their own `side` applies).

use super::union::subregions;
use super::{Options, Region};
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use std::sync::Arc;

/// Intersection of regions.
pub struct Intersect {
    pub subs: Vec<Arc<dyn Region>>,
    pub opts: Options,
}

/// Build from `N r1 ... rN [options]`.
pub fn create(sim: &Sim, args: &[String]) -> Result<Arc<dyn Region>> {
    let (subs, opts) = subregions(sim, args, "intersect")?;
    Ok(Arc::new(Intersect { subs, opts }))
}

impl Region for Intersect {
    fn matches(&self, x: &Vec3) -> bool {
        let Some(x) = self.opts.local(x) else {
            return true;
        };
        let x = &x;
        self.opts.side(self.subs.iter().all(|r| r.matches(x)))
    }
    fn bbox(&self) -> Option<(Vec3, Vec3)> {
        if !self.opts.interior {
            return None;
        }
        let mut lo = Vec3::new(f64::MIN, f64::MIN, f64::MIN);
        let mut hi = Vec3::new(f64::MAX, f64::MAX, f64::MAX);
        let mut any = false;
        for r in &self.subs {
            if let Some((l, h)) = r.bbox() {
                any = true;
                lo = lo.sup(&l);
                hi = hi.inf(&h);
            }
        }
        any.then_some((lo, hi))
    }
    fn style(&self) -> &str {
        "intersect"
    }
    fn options(&self) -> Option<&Options> {
        Some(&self.opts)
    }
    fn subregions(&self) -> &[Arc<dyn Region>] {
        &self.subs
    }
}
