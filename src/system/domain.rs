//! The simulation box: bounds, boundary conditions, periodic wrapping and images
//! (LAMMPS's `Domain`). Orthogonal boxes only.

use super::Vec3;

/// How many box lengths outside a periodic box `Domain::remap` still wraps a
/// coordinate (one period per step, as LAMMPS does); farther is an error.
pub const MAX_REMAP_PERIODS: f64 = 1.0e6;

/// Boundary condition of one face: p (periodic), f (fixed), s (shrink-wrap), m (shrink
/// with minimum).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    Periodic,
    Fixed,
    Shrink,
    ShrinkMin,
}

impl Bound {
    pub fn letter(self) -> char {
        match self {
            Bound::Periodic => 'p',
            Bound::Fixed => 'f',
            Bound::Shrink => 's',
            Bound::ShrinkMin => 'm',
        }
    }
}

/// The box.
#[derive(Debug, Clone)]
pub struct Domain {
    pub dimension: usize,
    pub box_exist: bool,
    pub boxlo: Vec3,
    pub boxhi: Vec3,
    /// `boundary[dim][0]` lower face, `[1]` upper face.
    pub boundary: [[Bound; 2]; 3],
    /// Lower bounds at box creation, used by `m` boundaries as the minimum extent.
    pub minlo: Vec3,
    pub minhi: Vec3,
    /// `small` = 1e-4 * box length at box creation: the margin shrink-wrapped faces keep
    /// beyond the atoms (LAMMPS's `Domain::small`).
    pub small: Vec3,
}

impl Default for Domain {
    fn default() -> Self {
        Domain {
            dimension: 3,
            box_exist: false,
            boxlo: Vec3::new(-0.5, -0.5, -0.5),
            boxhi: Vec3::new(0.5, 0.5, 0.5),
            boundary: [[Bound::Periodic; 2]; 3],
            minlo: Vec3::zeros(),
            minhi: Vec3::zeros(),
            small: Vec3::zeros(),
        }
    }
}

impl Domain {
    /// Box lengths.
    pub fn prd(&self) -> Vec3 {
        self.boxhi - self.boxlo
    }

    /// True when dimension `d` is periodic.
    pub fn periodic(&self, d: usize) -> bool {
        self.boundary[d][0] == Bound::Periodic
    }

    /// True when any face shrink-wraps.
    pub fn nonperiodic_shrink(&self) -> bool {
        self.boundary
            .iter()
            .flatten()
            .any(|b| matches!(b, Bound::Shrink | Bound::ShrinkMin))
    }

    /// Box volume (area in 2D).
    pub fn volume(&self) -> f64 {
        let p = self.prd();
        if self.dimension == 2 {
            p.x * p.y
        } else {
            p.x * p.y * p.z
        }
    }

    /// The `pp pp ff` string used by dump headers.
    pub fn boundary_string(&self) -> String {
        (0..3)
            .map(|d| {
                format!(
                    "{}{}",
                    self.boundary[d][0].letter(),
                    self.boundary[d][1].letter()
                )
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Wrap one position into the periodic box and update its image flags, exactly as
    /// LAMMPS's `Domain::pbc` does for an orthogonal box.
    pub fn pbc_one(&self, x: &mut Vec3, image: &mut [i32; 3]) {
        for d in 0..3 {
            if !self.periodic(d) {
                continue;
            }
            let lo = self.boxlo[d];
            let hi = self.boxhi[d];
            let prd = hi - lo;
            if x[d] < lo {
                x[d] += prd;
                image[d] -= 1;
            }
            if x[d] >= hi {
                x[d] -= prd;
                image[d] += 1;
                x[d] = x[d].max(lo);
            }
        }
    }

    /// Remap a point into the periodic box (no image bookkeeping beyond the return value).
    ///
    /// LAMMPS loops one period at a time and never ends for a coordinate that is
    /// infinite or so far out that adding a period does not change it; rlmp leaves a
    /// non-finite coordinate to the non-numeric check and refuses coordinates more than
    /// [`MAX_REMAP_PERIODS`] periods outside the box.
    pub fn remap(&self, x: &mut Vec3, image: &mut [i32; 3]) -> crate::error::Result<()> {
        for d in 0..3 {
            if !self.periodic(d) {
                continue;
            }
            let lo = self.boxlo[d];
            let hi = self.boxhi[d];
            let prd = hi - lo;
            if !x[d].is_finite() || !(prd > 0.0) {
                // LAMMPS would loop forever on an infinite coordinate; a non-finite one is
                // reported (with its step, atom and likely cause) by the non-numeric check
                continue;
            }
            let periods = ((x[d] - lo) / prd).abs();
            if !(periods <= MAX_REMAP_PERIODS) {
                crate::bail!(
                    "Atom coordinate {} is too far outside the periodic box to remap it ({} to {})",
                    x[d],
                    lo,
                    hi
                );
            }
            while x[d] < lo {
                x[d] += prd;
                image[d] -= 1;
            }
            while x[d] >= hi {
                x[d] -= prd;
                image[d] += 1;
            }
            x[d] = x[d].max(lo);
        }
        Ok(())
    }

    /// Unwrapped coordinate `x + image*L`.
    pub fn unmap(&self, x: &Vec3, image: &[i32; 3]) -> Vec3 {
        let p = self.prd();
        Vec3::new(
            x.x + image[0] as f64 * p.x,
            x.y + image[1] as f64 * p.y,
            x.z + image[2] as f64 * p.z,
        )
    }

    /// Minimum-image convention applied to a separation vector (LAMMPS `minimum_image`).
    pub fn minimum_image(&self, dx: &mut Vec3) {
        let p = self.prd();
        for d in 0..3 {
            // LAMMPS refuses a separation of more than 16 periods ("Atoms have moved
            // too far apart"); rlmp leaves it as it is rather than loop on it
            if self.periodic(d) && dx[d].abs() > 0.5 * p[d] && dx[d].abs() <= 16.0 * p[d] {
                if dx[d] < 0.0 {
                    while dx[d] < 0.0 {
                        dx[d] += p[d];
                    }
                    if dx[d] > 0.5 * p[d] {
                        dx[d] -= p[d];
                    }
                } else {
                    while dx[d] > 0.0 {
                        dx[d] -= p[d];
                    }
                    if dx[d] < -0.5 * p[d] {
                        dx[d] += p[d];
                    }
                }
            }
        }
    }

    /// True when `x` lies inside the box, half-open `[lo, hi)`.
    pub fn inside(&self, x: &Vec3) -> bool {
        (0..self.dimension.max(3)).all(|d| x[d] >= self.boxlo[d] && x[d] < self.boxhi[d])
    }

    /// LAMMPS's `Domain::set_initial_box(expandflag)`: set `small` from the box size and,
    /// when `expand`, widen `s` faces by `small` and record `m` faces' minimum extent.
    pub fn set_initial_box(&mut self, expand: bool) -> crate::error::Result<()> {
        if (0..3).any(|d| self.boxlo[d] >= self.boxhi[d]) {
            crate::bail!("Box bounds are invalid or missing");
        }
        self.small = (self.boxhi - self.boxlo) * 1.0e-4;
        if !expand {
            return Ok(());
        }
        for d in 0..3 {
            match self.boundary[d][0] {
                Bound::Shrink => self.boxlo[d] -= self.small[d],
                Bound::ShrinkMin => self.minlo[d] = self.boxlo[d],
                _ => {}
            }
            match self.boundary[d][1] {
                Bound::Shrink => self.boxhi[d] += self.small[d],
                Bound::ShrinkMin => self.minhi[d] = self.boxhi[d],
                _ => {}
            }
        }
        Ok(())
    }

    /// LAMMPS's `Domain::reset_box`: shrink-wrap `s`/`m` faces around the atom
    /// positions `x` (margin `small`; `m` faces never move inside their minimum).
    pub fn reset_box(&mut self, x: &[Vec3]) -> crate::error::Result<()> {
        if x.is_empty() || !self.nonperiodic_shrink() {
            return Ok(());
        }
        let mut lo = Vec3::new(1.0e20, 1.0e20, 1.0e20);
        let mut hi = Vec3::new(-1.0e20, -1.0e20, -1.0e20);
        for p in x {
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        for d in 0..3 {
            if self.periodic(d) {
                continue;
            }
            match self.boundary[d][0] {
                Bound::Shrink => self.boxlo[d] = lo[d] - self.small[d],
                Bound::ShrinkMin => self.boxlo[d] = (lo[d] - self.small[d]).min(self.minlo[d]),
                _ => {}
            }
            match self.boundary[d][1] {
                Bound::Shrink => self.boxhi[d] = hi[d] + self.small[d],
                Bound::ShrinkMin => self.boxhi[d] = (hi[d] + self.small[d]).max(self.minhi[d]),
                _ => {}
            }
            if self.boxlo[d] > self.boxhi[d] {
                crate::bail!("Illegal simulation box");
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// remap() wraps as LAMMPS does, refuses coordinates more than
    /// [`MAX_REMAP_PERIODS`] periods away (LAMMPS loops on them for as long as the
    /// distance is large), and leaves non-finite ones for the non-numeric check (LAMMPS
    /// would loop forever on an infinite one).
    #[test]
    fn remap_far_and_non_finite() {
        let mut d = Domain::default();
        d.boxlo = Vec3::zeros();
        d.boxhi = Vec3::new(4.0, 4.0, 4.0);
        let mut img = [0; 3];
        let mut x = Vec3::new(9.0, -1.0, 2.0);
        d.remap(&mut x, &mut img).unwrap();
        assert_eq!((x, img), (Vec3::new(1.0, 3.0, 2.0), [2, -1, 0]));
        for far in [1e300, -1e300, 1e12] {
            let mut img = [0; 3];
            let mut x = Vec3::new(far, 0.0, 0.0);
            let e = d.remap(&mut x, &mut img).unwrap_err();
            assert!(e.to_string().contains("too far outside"), "{far}: {e}");
        }
        let mut x = Vec3::new(f64::INFINITY, f64::NAN, 1.0);
        d.remap(&mut x, &mut img).unwrap();
        assert!(x.x.is_infinite() && x.y.is_nan());
    }
}
