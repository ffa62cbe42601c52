//! `region ID plane px py pz nx ny nz`: the half-space on the normal's side
//! ((x - p)·n >= 0). Unbounded.

use super::{need, Options, Region};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use crate::util::numeric;
use std::sync::Arc;

/// A half-space.
pub struct Plane {
    pub p: Vec3,
    pub n: Vec3,
    pub opts: Options,
}

/// Build from `px py pz nx ny nz [options]`.
pub fn create(sim: &Sim, args: &[String]) -> Result<Arc<dyn Region>> {
    need(args, 6, "plane")?;
    let opts = Options::parse(sim, &args[6..])?;
    let s = opts.scale;
    let p = Vec3::new(
        s.x * numeric(&args[0])?,
        s.y * numeric(&args[1])?,
        s.z * numeric(&args[2])?,
    );
    let mut n = Vec3::new(
        s.x * numeric(&args[3])?,
        s.y * numeric(&args[4])?,
        s.z * numeric(&args[5])?,
    );
    let len = (n.x * n.x + n.y * n.y + n.z * n.z).sqrt();
    if len == 0.0 {
        bail!("Illegal region plane normal vector");
    }
    n.x /= len;
    n.y /= len;
    n.z /= len;
    Ok(Arc::new(Plane { p, n, opts }))
}

impl Region for Plane {
    fn matches(&self, x: &Vec3) -> bool {
        let Some(x) = self.opts.local(x) else {
            return true;
        };
        let x = &x;
        let dot =
            (x.x - self.p.x) * self.n.x + (x.y - self.p.y) * self.n.y + (x.z - self.p.z) * self.n.z;
        self.opts.side(dot >= 0.0)
    }
    fn bbox(&self) -> Option<(Vec3, Vec3)> {
        None
    }
    fn style(&self) -> &str {
        "plane"
    }
    fn options(&self) -> Option<&Options> {
        Some(&self.opts)
    }
}
