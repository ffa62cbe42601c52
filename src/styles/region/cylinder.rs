//! `region ID cylinder dim c1 c2 R lo hi`: distance from the axis <= R and
//! lo <= coordinate <= hi. c1, c2 are the other two coordinates in axis order.

use super::{axis, bound, need, Options, Region};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use crate::util::numeric;
use std::sync::Arc;

/// A cylinder along x, y or z.
pub struct Cylinder {
    pub axis: usize,
    pub c1: f64,
    pub c2: f64,
    pub radius: f64,
    pub lo: f64,
    pub hi: f64,
    pub opts: Options,
}

/// The two dimensions perpendicular to `axis`, in axis order.
pub fn others(axis: usize) -> (usize, usize) {
    match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// Build from `dim c1 c2 radius lo hi [options]`.
pub fn create(sim: &Sim, args: &[String]) -> Result<Arc<dyn Region>> {
    need(args, 6, "cylinder")?;
    let opts = Options::parse(sim, &args[6..])?;
    opts.check_open(3, "cylinder")?;
    if args[..6].iter().any(|a| a.starts_with("v_")) {
        bail!("Variable parameters in region cylinder are not supported by rlmp");
    }
    let ax = axis(&args[0], "cylinder")?;
    let (d1, d2) = others(ax);
    let s = opts.scale;
    let c1 = s[d1] * numeric(&args[1])?;
    let c2 = s[d2] * numeric(&args[2])?;
    let rscale = if ax == 0 { s.y } else { s.x };
    let radius = rscale * numeric(&args[3])?;
    let lo = bound(sim, &args[4], ax, false, s[ax], "cylinder")?;
    let hi = bound(sim, &args[5], ax, true, s[ax], "cylinder")?;
    if radius <= 0.0 {
        bail!("Illegal radius {} in region cylinder command", args[3]);
    }
    if lo > hi {
        bail!("Illegal region cylinder command: lo > hi");
    }
    Ok(Arc::new(Cylinder {
        axis: ax,
        c1,
        c2,
        radius,
        lo,
        hi,
        opts,
    }))
}

impl Region for Cylinder {
    fn matches(&self, x: &Vec3) -> bool {
        let Some(x) = self.opts.local(x) else {
            return true;
        };
        let x = &x;
        let (d1, d2) = others(self.axis);
        let del1 = x[d1] - self.c1;
        let del2 = x[d2] - self.c2;
        let dist = (del1 * del1 + del2 * del2).sqrt();
        let a = x[self.axis];
        self.opts
            .side(dist <= self.radius && a >= self.lo && a <= self.hi)
    }
    fn bbox(&self) -> Option<(Vec3, Vec3)> {
        if !self.opts.interior {
            return None;
        }
        let (d1, d2) = others(self.axis);
        let mut lo = Vec3::zeros();
        let mut hi = Vec3::zeros();
        lo[self.axis] = self.lo;
        hi[self.axis] = self.hi;
        lo[d1] = self.c1 - self.radius;
        hi[d1] = self.c1 + self.radius;
        lo[d2] = self.c2 - self.radius;
        hi[d2] = self.c2 + self.radius;
        Some((lo, hi))
    }
    fn style(&self) -> &str {
        "cylinder"
    }
    fn options(&self) -> Option<&Options> {
        Some(&self.opts)
    }
}
