//! `fix ID group dt/reset N Tmin Tmax Xmax [units box|lattice] [emax Emax]` (LAMMPS
//! `FixDtReset`): every N steps (and at run setup) the timestep becomes the largest
//! one for which no atom of the group moves more than Xmax in one step (from its
//! velocity and force), nor, with `emax`, changes its kinetic energy by more than
//! Emax; bounded by Tmin/Tmax (`NULL`: unbounded). When it changes, the elapsed time
//! is brought up to date first (`time` stays continuous) and every fix is told
//! (`Fix::reset_dt`, e.g. fix sph's cached factors; fix move refuses). Its global
//! scalar is the step of the last change (intensive).

use super::{mask, Fix, FixInfo};
use crate::error::Result;
use crate::sim::Sim;
use crate::util::{inumeric, numeric};

/// LAMMPS's `BIG`: the per-atom bound when a velocity or force is zero.
const BIG: f64 = 1.0e20;

/// Adaptive timestep.
pub struct FixDtReset {
    groupbit: u32,
    nevery: i64,
    tmin: Option<f64>,
    tmax: Option<f64>,
    /// Largest displacement per step, in box units.
    xmax: f64,
    /// Largest kinetic-energy change per step (`None`: not limited).
    emax: Option<f64>,
    /// Step of the last timestep change.
    laststep: i64,
}

fn illegal() -> crate::error::Error {
    crate::err!("Illegal fix dt/reset command")
}

/// Factory for `fix ID group dt/reset N Tmin Tmax Xmax [keyword value ...]`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.len() < 4 {
        return Err(illegal());
    }
    let nevery = inumeric(&args[0])?;
    if nevery <= 0 {
        return Err(illegal());
    }
    let bound = |s: &str| -> Result<Option<f64>> {
        if s == "NULL" {
            Ok(None)
        } else {
            Ok(Some(numeric(s)?))
        }
    };
    let tmin = bound(&args[1])?;
    let tmax = bound(&args[2])?;
    let mut xmax = numeric(&args[3])?;
    if tmin.is_some_and(|t| t < 0.0) || tmax.is_some_and(|t| t < 0.0) {
        return Err(illegal());
    }
    if let (Some(lo), Some(hi)) = (tmin, tmax) {
        if lo >= hi {
            return Err(illegal());
        }
    }
    if xmax <= 0.0 {
        return Err(illegal());
    }
    let mut lattice = true;
    let mut emax = None;
    let mut i = 4;
    while i < args.len() {
        let Some(v) = args.get(i + 1) else {
            return Err(illegal());
        };
        match args[i].as_str() {
            "units" => {
                lattice = match v.as_str() {
                    "box" => false,
                    "lattice" => true,
                    _ => return Err(illegal()),
                }
            }
            "emax" => {
                let e = numeric(v)?;
                if e <= 0.0 {
                    return Err(illegal());
                }
                emax = Some(e);
            }
            _ => return Err(illegal()),
        }
        i += 2;
    }
    if lattice {
        xmax *= sim.lattice.xlattice;
    }
    Ok(Box::new(FixDtReset {
        groupbit: info.groupbit,
        nevery,
        tmin,
        tmax,
        xmax,
        emax,
        laststep: sim.update.ntimestep,
    }))
}

impl FixDtReset {
    /// The new timestep from the current velocities and forces, with LAMMPS's
    /// per-atom arithmetic.
    fn new_dt(&self, sim: &Sim) -> f64 {
        let (ftm2v, mvv2e) = (sim.units.ftm2v, sim.units.mvv2e);
        let a = &sim.atoms;
        let xmax = self.xmax;
        let mut dtmin = BIG;
        for i in 0..a.len() {
            if a.mask[i] & self.groupbit == 0 {
                continue;
            }
            let massinv = 1.0 / a.mass_of(i);
            let (v, f) = (a.v[i], a.f[i]);
            let vsq = v.x * v.x + v.y * v.y + v.z * v.z;
            let fsq = f.x * f.x + f.y * f.y + f.z * f.z;
            let dtv = if vsq > 0.0 { xmax / vsq.sqrt() } else { BIG };
            let dtf = if fsq > 0.0 {
                (2.0 * xmax / (ftm2v * fsq.sqrt() * massinv)).sqrt()
            } else {
                BIG
            };
            let mut dt = dtv.min(dtf);
            if let Some(emax) = self.emax {
                if vsq > 0.0 && fsq > 0.0 {
                    let dte = emax / (fsq * vsq).sqrt() / (ftm2v * mvv2e).sqrt();
                    dt = dt.min(dte);
                }
            }
            let dtsq = dt * dt;
            let delx = dt * v.x + 0.5 * dtsq * massinv * f.x * ftm2v;
            let dely = dt * v.y + 0.5 * dtsq * massinv * f.y * ftm2v;
            let delz = dt * v.z + 0.5 * dtsq * massinv * f.z * ftm2v;
            let delr = (delx * delx + dely * dely + delz * delz).sqrt();
            if delr > xmax {
                dt *= xmax / delr;
            }
            dtmin = dtmin.min(dt);
        }
        let mut dt = dtmin;
        // C's MAX/MIN, as LAMMPS applies the bounds
        if let Some(lo) = self.tmin {
            dt = if dt > lo { dt } else { lo };
        }
        if let Some(hi) = self.tmax {
            dt = if dt < hi { dt } else { hi };
        }
        dt
    }
}

impl Fix for FixDtReset {
    fn mask(&self) -> u32 {
        mask::END_OF_STEP
    }

    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        self.reset(sim)
    }

    fn end_of_step(&mut self, sim: &mut Sim) -> Result<()> {
        if sim.update.ntimestep % self.nevery != 0 {
            return Ok(());
        }
        self.reset(sim)
    }

    fn has_scalar(&self) -> bool {
        true
    }

    fn compute_scalar(&mut self, _sim: &mut Sim) -> Result<f64> {
        Ok(self.laststep as f64)
    }

    fn extensive(&self) -> bool {
        false
    }
}

impl FixDtReset {
    /// `end_of_step()`: set the new timestep when it differs from the current one.
    fn reset(&mut self, sim: &mut Sim) -> Result<()> {
        let dt = self.new_dt(sim);
        if dt == sim.update.dt {
            return Ok(());
        }
        self.laststep = sim.update.ntimestep;
        let u = &mut sim.update;
        u.atime += (u.ntimestep - u.atimestep) as f64 * u.dt;
        u.atimestep = u.ntimestep;
        u.dt = dt;
        u.dt_default = false;
        // every other fix (this one is out of its slot while it runs)
        crate::styles::modify::call_fixes(sim, 0, |f, s| f.reset_dt(s))
    }
}

#[cfg(test)]
mod tests {
    use super::super::common::testutil::*;
    use super::*;
    use crate::system::Vec3;

    fn info() -> FixInfo {
        FixInfo {
            id: "dt".into(),
            style: "dt/reset".into(),
            group: 0,
            groupbit: 1,
        }
    }

    #[test]
    fn bounds_and_time_bookkeeping() {
        let mut sim = sim_with(&[(1, [1.0, 1.0, 1.0]), (1, [2.0, 2.0, 2.0])]);
        sim.update.dt = 0.1;
        sim.update.ntimestep = 10;
        let mut f = create(&mut sim, &info(), &words("2 NULL 0.5 0.01 units box")).unwrap();
        sim.atoms.v[0] = Vec3::new(2.0, 0.0, 0.0);
        // dt = Xmax / |v| = 0.005 (no force)
        f.setup(&mut sim).unwrap();
        assert_eq!(sim.update.dt, 0.01 / 2.0);
        assert_eq!(sim.update.atimestep, 10);
        assert_eq!(f.compute_scalar(&mut sim).unwrap(), 10.0);
        // an odd step is skipped (Nevery = 2)
        sim.update.ntimestep = 13;
        sim.atoms.v[0] = Vec3::new(4.0, 0.0, 0.0);
        f.end_of_step(&mut sim).unwrap();
        assert_eq!(sim.update.dt, 0.005);
        sim.update.ntimestep = 14;
        f.end_of_step(&mut sim).unwrap();
        assert_eq!(sim.update.dt, 0.0025);
        assert_eq!(sim.update.atime, 1.0 + 4.0 * 0.005);
        assert_eq!(f.compute_scalar(&mut sim).unwrap(), 14.0);
        // Tmin bounds it from below
        let mut g = create(&mut sim, &info(), &words("1 0.004 NULL 0.01 units box")).unwrap();
        g.setup(&mut sim).unwrap();
        assert_eq!(sim.update.dt, 0.004);
        for bad in [
            "1 NULL 0.1",
            "0 NULL 0.1 0.1",
            "1 0.2 0.1 0.1",
            "1 -1 NULL 0.1",
            "1 NULL NULL 0",
            "1 NULL NULL 0.1 units foo",
            "1 NULL NULL 0.1 emax 0",
            "1 NULL NULL 0.1 emax",
            "1 NULL NULL 0.1 bogus 1",
        ] {
            let e = create(&mut sim, &info(), &words(bad)).err().expect(bad);
            assert_eq!(e.msg, "Illegal fix dt/reset command", "{bad}");
        }
    }
}
