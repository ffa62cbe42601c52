//! `fix ID group dt/reset N Tmin Tmax Xmax [units lattice|box] [emax Emax]` (LAMMPS
//! `FixDtReset`): every N steps (and at run setup) choose the largest timestep with
//! which no atom of the group moves farther than Xmax (nor, with emax, gains more
//! energy than Emax), clamp it to [Tmin, Tmax] (`NULL` = no bound), and when it
//! differs from the current one bring the elapsed time up to date, set it and tell
//! every fix (`Fix::reset_dt`). Its scalar is the last step at which dt changed.

use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util;

/// The adaptive timestep.
pub struct FixDtReset {
    groupbit: u32,
    nevery: i64,
    tmin: Option<f64>,
    tmax: Option<f64>,
    /// Largest displacement per step, in box units.
    xmax: f64,
    /// Largest energy change per step (`emax`), if given.
    emax: Option<f64>,
    /// Step of the last change of dt.
    laststep: i64,
}

const ILLEGAL: &str = "Illegal fix dt/reset command";

/// Factory for `fix ID group dt/reset ...`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.len() < 4 {
        bail!("{ILLEGAL}");
    }
    let nevery = util::inumeric(&args[0])?;
    if nevery <= 0 {
        bail!("{ILLEGAL}");
    }
    let bound = |s: &str| -> Result<Option<f64>> {
        if s == "NULL" {
            return Ok(None);
        }
        let v = util::numeric(s)?;
        if v < 0.0 {
            bail!("{ILLEGAL}");
        }
        Ok(Some(v))
    };
    let (tmin, tmax) = (bound(&args[1])?, bound(&args[2])?);
    if let (Some(lo), Some(hi)) = (tmin, tmax) {
        if lo >= hi {
            bail!("{ILLEGAL}");
        }
    }
    let mut xmax = util::numeric(&args[3])?;
    if xmax <= 0.0 {
        bail!("{ILLEGAL}");
    }
    let mut lattice_units = true;
    let mut emax = None;
    let mut k = 4;
    while k < args.len() {
        let Some(val) = args.get(k + 1) else {
            bail!("{ILLEGAL}");
        };
        match args[k].as_str() {
            "units" => {
                lattice_units = match val.as_str() {
                    "box" => false,
                    "lattice" => true,
                    _ => bail!("{ILLEGAL}"),
                }
            }
            "emax" => {
                let e = util::numeric(val)?;
                if e <= 0.0 {
                    bail!("{ILLEGAL}");
                }
                emax = Some(e);
            }
            _ => bail!("{ILLEGAL}"),
        }
        k += 2;
    }
    if lattice_units {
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
    /// The new timestep from the group's velocities and forces (LAMMPS's order).
    fn choose(&self, sim: &Sim) -> f64 {
        const BIG: f64 = 1.0e20;
        let a = &sim.atoms;
        let (ftm2v, mvv2e) = (sim.units.ftm2v, sim.units.mvv2e);
        let xmax = self.xmax;
        let mut dtmin = BIG;
        for i in 0..a.len() {
            if a.mask[i] & self.groupbit == 0 {
                continue;
            }
            let m = a.mass.get(a.typ[i] as usize).copied().unwrap_or(f64::NAN);
            let massinv = 1.0 / m;
            let (v, f) = (a.v[i], a.f[i]);
            let vsq = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
            let fsq = f[0] * f[0] + f[1] * f[1] + f[2] * f[2];
            let dtv = if vsq > 0.0 { xmax / vsq.sqrt() } else { BIG };
            let dtf = if fsq > 0.0 {
                (2.0 * xmax / (ftm2v * fsq.sqrt() * massinv)).sqrt()
            } else {
                BIG
            };
            let mut dt = dtv.min(dtf);
            if let Some(e) = self.emax {
                if vsq > 0.0 && fsq > 0.0 {
                    let dte = e / (fsq * vsq).sqrt() / (ftm2v * mvv2e).sqrt();
                    dt = dt.min(dte);
                }
            }
            let dtsq = dt * dt;
            let del = |d: usize| dt * v[d] + 0.5 * dtsq * massinv * f[d] * ftm2v;
            let (dx, dy, dz) = (del(0), del(1), del(2));
            let delr = (dx * dx + dy * dy + dz * dz).sqrt();
            if delr > xmax {
                dt *= xmax / delr;
            }
            dtmin = dtmin.min(dt);
        }
        let mut dt = dtmin;
        if let Some(lo) = self.tmin {
            dt = dt.max(lo);
        }
        if let Some(hi) = self.tmax {
            dt = dt.min(hi);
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
    /// Choose dt; when it changed, bring the time up to date, set it, tell the fixes.
    fn reset(&mut self, sim: &mut Sim) -> Result<()> {
        let dt = self.choose(sim);
        if dt == sim.update.dt {
            return Ok(());
        }
        self.laststep = sim.update.ntimestep;
        let u = &mut sim.update;
        u.atime += (u.ntimestep - u.atimestep) as f64 * u.dt;
        u.atimestep = u.ntimestep;
        u.dt = dt;
        u.dt_default = false;
        // this fix is out of the list while it runs, so it is not called itself
        crate::styles::modify::call_fixes(sim, 0, |f, s| f.reset_dt(s))
    }
}

#[cfg(test)]
mod tests {
    use super::super::common::testutil::*;
    use super::*;

    #[test]
    fn bad_arguments_are_errors() {
        let mut sim = sim_with(&[(1, [1.0, 1.0, 1.0])]);
        let info = FixInfo {
            id: "dt".into(),
            style: "dt/reset".into(),
            group: 0,
            groupbit: 1,
        };
        let a = |s: &str| s.split_whitespace().map(String::from).collect::<Vec<_>>();
        for bad in [
            "1 NULL 0.1",
            "0 NULL 0.1 0.5",
            "1 0.2 0.1 0.5",
            "1 NULL 0.1 0",
            "1 NULL 0.1 0.5 units foo",
            "1 NULL 0.1 0.5 emax",
            "1 NULL 0.1 0.5 bogus 1",
        ] {
            assert!(create(&mut sim, &info, &a(bad)).is_err(), "{bad}");
        }
        assert!(create(&mut sim, &info, &a("1 NULL 0.1 0.5 units box emax 2")).is_ok());
    }
}
