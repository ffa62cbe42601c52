//! `region ID prism xlo xhi ylo yhi zlo zhi xy xz yz`: a parallelepiped.

use super::{bound, need, Options, Region};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use crate::util::numeric;
use std::sync::Arc;

/// A tilted box (prism).
pub struct Prism {
    pub lo: Vec3,
    pub hi: Vec3,
    /// Tilt factors xy, xz, yz.
    pub tilt: Vec3,
    hinv: [[f64; 3]; 3],
    pub opts: Options,
}

/// Build from `xlo xhi ylo yhi zlo zhi xy xz yz [options]`.
pub fn create(sim: &Sim, args: &[String]) -> Result<Arc<dyn Region>> {
    need(args, 9, "prism")?;
    let opts = Options::parse(sim, &args[9..])?;
    let s = opts.scale;
    let mut lo = Vec3::zeros();
    let mut hi = Vec3::zeros();
    for d in 0..3 {
        lo[d] = bound(sim, &args[2 * d], d, false, s[d], "prism")?;
        hi[d] = bound(sim, &args[2 * d + 1], d, true, s[d], "prism")?;
    }
    let tilt = Vec3::new(
        s.x * numeric(&args[6])?,
        s.x * numeric(&args[7])?,
        s.y * numeric(&args[8])?,
    );
    if lo.x >= hi.x || lo.y >= hi.y || lo.z >= hi.z {
        bail!("Illegal region prism command: lo >= hi");
    }
    let h00 = hi.x - lo.x;
    let h11 = hi.y - lo.y;
    let h22 = hi.z - lo.z;
    let (h01, h02, h12) = (tilt.x, tilt.y, tilt.z);
    let mut hinv = [[0.0; 3]; 3];
    hinv[0][0] = 1.0 / h00;
    hinv[0][1] = -h01 / (h00 * h11);
    hinv[0][2] = (h01 * h12 - h02 * h11) / (h00 * h11 * h22);
    hinv[1][1] = 1.0 / h11;
    hinv[1][2] = -h12 / (h11 * h22);
    hinv[2][2] = 1.0 / h22;
    Ok(Arc::new(Prism {
        lo,
        hi,
        tilt,
        hinv,
        opts,
    }))
}

impl Region for Prism {
    fn matches(&self, x: &Vec3) -> bool {
        let Some(x) = self.opts.local(x) else {
            return true;
        };
        let x = &x;
        let h = &self.hinv;
        let (dx, dy, dz) = (x.x - self.lo.x, x.y - self.lo.y, x.z - self.lo.z);
        let a = h[0][0] * dx + h[0][1] * dy + h[0][2] * dz;
        let b = h[1][1] * dy + h[1][2] * dz;
        let c = h[2][2] * dz;
        let inside =
            (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b) && (0.0..=1.0).contains(&c);
        self.opts.side(inside)
    }
    fn bbox(&self) -> Option<(Vec3, Vec3)> {
        if !self.opts.interior {
            return None;
        }
        let (xy, xz, yz) = (self.tilt.x, self.tilt.y, self.tilt.z);
        let mut xlo = self.lo.x.min(self.lo.x + xy);
        xlo = xlo.min(xlo + xz);
        let mut xhi = self.hi.x.max(self.hi.x + xy);
        xhi = xhi.max(xhi + xz);
        let ylo = self.lo.y.min(self.lo.y + yz);
        let yhi = self.hi.y.max(self.hi.y + yz);
        Some((
            Vec3::new(xlo, ylo, self.lo.z),
            Vec3::new(xhi, yhi, self.hi.z),
        ))
    }
    fn style(&self) -> &str {
        "prism"
    }
    fn options(&self) -> Option<&Options> {
        Some(&self.opts)
    }
}
