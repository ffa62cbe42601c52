//! `region ID sphere xc yc zc R`: r <= R (R scaled by the x lattice spacing).

use super::{need, Options, Region};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use crate::util::numeric;
use std::sync::Arc;

/// A sphere.
pub struct Sphere {
    pub c: Vec3,
    pub radius: f64,
    pub opts: Options,
}

/// Build from `xc yc zc radius [options]`.
pub fn create(sim: &Sim, args: &[String]) -> Result<Arc<dyn Region>> {
    need(args, 4, "sphere")?;
    let opts = Options::parse(sim, &args[4..])?;
    if args[..4].iter().any(|a| a.starts_with("v_")) {
        bail!("Variable parameters in region sphere are not supported by rlmp");
    }
    let s = opts.scale;
    let c = Vec3::new(
        s.x * numeric(&args[0])?,
        s.y * numeric(&args[1])?,
        s.z * numeric(&args[2])?,
    );
    let radius = s.x * numeric(&args[3])?;
    if radius < 0.0 {
        bail!("Illegal radius {} in region sphere command", args[3]);
    }
    Ok(Arc::new(Sphere { c, radius, opts }))
}

impl Region for Sphere {
    fn matches(&self, x: &Vec3) -> bool {
        let Some(x) = self.opts.local(x) else {
            return true;
        };
        let x = &x;
        let dx = x.x - self.c.x;
        let dy = x.y - self.c.y;
        let dz = x.z - self.c.z;
        let r = (dx * dx + dy * dy + dz * dz).sqrt();
        self.opts.side(r <= self.radius)
    }
    fn bbox(&self) -> Option<(Vec3, Vec3)> {
        let r = Vec3::new(self.radius, self.radius, self.radius);
        self.opts.interior.then_some((self.c - r, self.c + r))
    }
    fn style(&self) -> &str {
        "sphere"
    }
    fn options(&self) -> Option<&Options> {
        Some(&self.opts)
    }
}
