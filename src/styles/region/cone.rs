//! `region ID cone dim c1 c2 radlo radhi lo hi`: a truncated cone along an axis.

use super::cylinder::others;
use super::{axis, bound, need, Options, Region};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use crate::util::numeric;
use std::sync::Arc;

/// A (truncated) cone.
pub struct Cone {
    pub axis: usize,
    pub c1: f64,
    pub c2: f64,
    pub radiuslo: f64,
    pub radiushi: f64,
    pub lo: f64,
    pub hi: f64,
    pub opts: Options,
}

/// Build from `dim c1 c2 radlo radhi lo hi [options]`.
pub fn create(sim: &Sim, args: &[String]) -> Result<Arc<dyn Region>> {
    need(args, 7, "cone")?;
    let opts = Options::parse(sim, &args[7..])?;
    opts.check_open(3, "cone")?;
    let ax = axis(&args[0], "cone")?;
    let (d1, d2) = others(ax);
    let s = opts.scale;
    let c1 = s[d1] * numeric(&args[1])?;
    let c2 = s[d2] * numeric(&args[2])?;
    let rscale = if ax == 0 { s.y } else { s.x };
    let radiuslo = rscale * numeric(&args[3])?;
    let radiushi = rscale * numeric(&args[4])?;
    let lo = bound(sim, &args[5], ax, false, s[ax], "cone")?;
    let hi = bound(sim, &args[6], ax, true, s[ax], "cone")?;
    if radiuslo < 0.0 || radiushi < 0.0 || (radiuslo == 0.0 && radiushi == 0.0) {
        bail!("Illegal radius in region cone command");
    }
    if lo >= hi {
        bail!("Illegal cone length in region cone command");
    }
    Ok(Arc::new(Cone {
        axis: ax,
        c1,
        c2,
        radiuslo,
        radiushi,
        lo,
        hi,
        opts,
    }))
}

impl Region for Cone {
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
        let current =
            self.radiuslo + (a - self.lo) * (self.radiushi - self.radiuslo) / (self.hi - self.lo);
        self.opts
            .side(dist <= current && a >= self.lo && a <= self.hi)
    }
    fn bbox(&self) -> Option<(Vec3, Vec3)> {
        if !self.opts.interior {
            return None;
        }
        let (d1, d2) = others(self.axis);
        let r = self.radiuslo.max(self.radiushi);
        let mut lo = Vec3::zeros();
        let mut hi = Vec3::zeros();
        lo[self.axis] = self.lo;
        hi[self.axis] = self.hi;
        lo[d1] = self.c1 - r;
        hi[d1] = self.c1 + r;
        lo[d2] = self.c2 - r;
        hi[d2] = self.c2 + r;
        Some((lo, hi))
    }
    fn style(&self) -> &str {
        "cone"
    }
    fn options(&self) -> Option<&Options> {
        Some(&self.opts)
    }
}
