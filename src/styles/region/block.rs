//! `region ID block xlo xhi ylo yhi zlo zhi`: inclusive box test; INF and EDGE allowed.

use super::{bound, need, Options, Region};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use std::sync::Arc;

/// An axis-aligned block.
pub struct Block {
    pub lo: Vec3,
    pub hi: Vec3,
    pub opts: Options,
}

/// Build from `xlo xhi ylo yhi zlo zhi [options]`.
pub fn create(sim: &Sim, args: &[String]) -> Result<Arc<dyn Region>> {
    need(args, 6, "block")?;
    let opts = Options::parse(sim, &args[6..])?;
    let mut lo = Vec3::zeros();
    let mut hi = Vec3::zeros();
    for d in 0..3 {
        lo[d] = bound(sim, &args[2 * d], d, false, opts.scale[d], "block")?;
        hi[d] = bound(sim, &args[2 * d + 1], d, true, opts.scale[d], "block")?;
    }
    if lo.x > hi.x || lo.y > hi.y || lo.z > hi.z {
        bail!("Illegal region block command: lo > hi");
    }
    Ok(Arc::new(Block { lo, hi, opts }))
}

impl Region for Block {
    fn matches(&self, x: &Vec3) -> bool {
        let Some(x) = self.opts.local(x) else {
            return true;
        };
        let x = &x;
        let inside = x.x >= self.lo.x
            && x.x <= self.hi.x
            && x.y >= self.lo.y
            && x.y <= self.hi.y
            && x.z >= self.lo.z
            && x.z <= self.hi.z;
        self.opts.side(inside)
    }
    fn bbox(&self) -> Option<(Vec3, Vec3)> {
        self.opts.interior.then_some((self.lo, self.hi))
    }
    fn style(&self) -> &str {
        "block"
    }
    fn options(&self) -> Option<&Options> {
        Some(&self.opts)
    }
}
