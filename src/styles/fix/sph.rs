//! `fix ID group sph` (LAMMPS `FixSPH`): velocity-Verlet integration of x and v plus
//! trapezoidal half-kicks of the SPH density `rho` and internal energy `esph`, with the
//! extrapolated velocity `vest` that the SPH pair styles use.
//!
//! Also reachable as `fix ID group meso` (its pre-2020 name); see [`create_meso`].

use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// The `sph` integrator for the atoms of one group.
pub struct FixSph {
    groupbit: u32,
    /// `dt`, set at init and on timestep changes.
    dtv: f64,
    /// `0.5 * dt * ftm2v`, set at init and on timestep changes.
    dtf: f64,
}

/// LAMMPS's constructor checks: atom_style with rho, esph and vest; no arguments.
fn check(sim: &Sim, args: &[String]) -> Result<()> {
    if !sim.atoms.style.sph {
        bail!("Fix sph requires atom attributes energy, density, and velocity estimates, e.g. in atom_style sph");
    }
    if !args.is_empty() {
        bail!("Illegal number of arguments for fix sph command");
    }
    Ok(())
}

/// Factory: `fix ID group sph` takes no arguments.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    check(sim, args)?;
    Ok(Box::new(FixSph::new(sim, info.groupbit)))
}

/// Factory for the pre-2020 name `fix ID group meso`: prints a NOTE naming the new style,
/// then behaves exactly as `fix sph`. (LAMMPS 22 Jul 2025 rejects `meso`; rlmp accepts
/// it because old DMP decks use it.)
pub fn create_meso(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    check(sim, args)?;
    sim.message(&alias_note("fix style", &info.style, "sph"));
    Ok(Box::new(FixSph::new(sim, info.groupbit)))
}

/// The NOTE printed when a pre-2020 SPH name is used: `NOTE: <what> <old> is the
/// pre-2020 name of <new>; using <new>`.
pub fn alias_note(what: &str, old: &str, new: &str) -> String {
    format!("NOTE: {what} {old} is the pre-2020 name of {new}; using {new}")
}

impl FixSph {
    fn new(sim: &Sim, groupbit: u32) -> FixSph {
        let mut f = FixSph {
            groupbit,
            dtv: 0.0,
            dtf: 0.0,
        };
        f.set_dt(sim);
        f
    }

    fn set_dt(&mut self, sim: &Sim) {
        self.dtv = sim.update.dt;
        self.dtf = super::common::dtf(sim);
    }
}

impl Fix for FixSph {
    fn stability(&self, _sim: &Sim, _info: &FixInfo, out: &mut crate::engine::stability::Info) {
        out.integrated |= self.groupbit;
    }
    fn mask(&self) -> u32 {
        mask::INITIAL_INTEGRATE | mask::FINAL_INTEGRATE | mask::PRE_FORCE
    }

    fn time_integrate(&self) -> bool {
        true
    }

    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        self.set_dt(sim);
        Ok(())
    }

    fn reset_dt(&mut self, sim: &mut Sim) -> Result<()> {
        self.set_dt(sim);
        Ok(())
    }

    /// `vest = v` for the local atoms of the group (ghost copies are not refreshed:
    /// the setup force evaluation sees the ghosts' previous vest, as in LAMMPS).
    fn setup_pre_force(&mut self, sim: &mut Sim) -> Result<()> {
        let a = &mut sim.atoms;
        for i in 0..a.len().min(a.vest.len()) {
            if a.mask[i] & self.groupbit != 0 {
                a.vest[i] = a.v[i];
            }
        }
        Ok(())
    }

    /// In this order: `esph += dtf desph`, `rho += dtf drho`, `vest = v + 2 dtfm f`,
    /// `v += dtfm f`, `x += dtv v`, with `dtfm = dtf / mass[type]`.
    fn initial_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        use rayon::prelude::*;
        let (dtf, dtv, groupbit) = (self.dtf, self.dtv, self.groupbit);
        let a = &mut sim.atoms;
        let n = a.len().min(a.rho.len());
        let dtfm = per_type_dtfm(dtf, &a.mass);
        let (mask, typ, f) = (&a.mask[..n], &a.typ[..n], &a.f[..n]);
        let (drho, desph) = (&a.drho[..n], &a.desph[..n]);
        a.x[..n]
            .par_chunks_mut(CHUNK)
            .zip(a.v[..n].par_chunks_mut(CHUNK))
            .zip(a.vest[..n].par_chunks_mut(CHUNK))
            .zip(a.rho[..n].par_chunks_mut(CHUNK))
            .zip(a.esph[..n].par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, ((((x, v), vest), rho), esph))| {
                let r = c * CHUNK..c * CHUNK + x.len();
                let (mask, typ, f) = (&mask[r.clone()], &typ[r.clone()], &f[r.clone()]);
                let (drho, desph) = (&drho[r.clone()], &desph[r]);
                for k in 0..x.len() {
                    if mask[k] & groupbit == 0 {
                        continue;
                    }
                    let dtfm = dtfm.get(typ[k] as usize).copied().unwrap_or(f64::NAN);
                    esph[k] += dtf * desph[k];
                    rho[k] += dtf * drho[k];
                    let fk = f[k];
                    vest[k] = v[k] + fk * (2.0 * dtfm);
                    v[k] += fk * dtfm;
                    x[k] += v[k] * dtv;
                }
            });
        Ok(())
    }

    /// `v += dtfm f`, `esph += dtf desph`, `rho += dtf drho`.
    fn final_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        use rayon::prelude::*;
        let (dtf, groupbit) = (self.dtf, self.groupbit);
        let a = &mut sim.atoms;
        let n = a.len().min(a.rho.len());
        let dtfm = per_type_dtfm(dtf, &a.mass);
        let (mask, typ, f) = (&a.mask[..n], &a.typ[..n], &a.f[..n]);
        let (drho, desph) = (&a.drho[..n], &a.desph[..n]);
        a.v[..n]
            .par_chunks_mut(CHUNK)
            .zip(a.rho[..n].par_chunks_mut(CHUNK))
            .zip(a.esph[..n].par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, ((v, rho), esph))| {
                let r = c * CHUNK..c * CHUNK + v.len();
                let (mask, typ, f) = (&mask[r.clone()], &typ[r.clone()], &f[r.clone()]);
                let (drho, desph) = (&drho[r.clone()], &desph[r]);
                for k in 0..v.len() {
                    if mask[k] & groupbit == 0 {
                        continue;
                    }
                    let dtfm = dtfm.get(typ[k] as usize).copied().unwrap_or(f64::NAN);
                    v[k] += f[k] * dtfm;
                    esph[k] += dtf * desph[k];
                    rho[k] += dtf * drho[k];
                }
            });
        Ok(())
    }
}

/// `dtf / mass[type]` for every type (LAMMPS's per-atom `dtfm`, computed once per
/// type: the same division, so the same value).
fn per_type_dtfm(dtf: f64, mass: &[f64]) -> Vec<f64> {
    mass.iter().map(|m| dtf / m).collect()
}

/// Atoms per parallel chunk of the integration loops (some 5 ns an atom: half of
/// [`crate::system::PAR_STREAM`], so that a chunk outweighs waking a thread for it).
const CHUNK: usize = crate::system::PAR_STREAM / 2;

#[cfg(test)]
pub(crate) mod tests {
    use super::super::common::testutil::*;
    use super::*;
    use crate::system::{AtomStyle, Vec3};

    /// Two sph atoms (types 1 and 2, masses 1 and 2) with forces and rates set.
    pub(crate) fn sph_sim() -> Sim {
        let mut sim = sim_with(&[]);
        sim.atoms.style = AtomStyle::from_args(&words("sph")).unwrap();
        for (k, t) in [1, 2].into_iter().enumerate() {
            sim.atoms.push(crate::system::atoms::NewAtom {
                tag: k as i64 + 1,
                typ: t,
                x: Vec3::new(1.0 + k as f64, 1.0, 1.0),
                v: Vec3::new(0.5, 0.0, -1.0),
                rho: 1000.0,
                esph: 2.0,
                cv: 1.0,
                ..Default::default()
            });
            sim.atoms.f[k] = Vec3::new(2.0, -4.0, 0.0);
            sim.atoms.drho[k] = 10.0;
            sim.atoms.desph[k] = -1.0;
        }
        sim.update.dt = 0.1;
        sim
    }

    fn info(style: &str, groupbit: u32) -> FixInfo {
        FixInfo {
            id: "1".into(),
            style: style.into(),
            group: 0,
            groupbit,
        }
    }

    #[test]
    fn initial_and_final_integrate() {
        let mut sim = sph_sim();
        let mut f = create(&mut sim, &info("sph", 1), &[]).unwrap();
        f.init(&mut sim).unwrap();
        f.setup_pre_force(&mut sim).unwrap();
        assert_eq!(sim.atoms.vest[0], Vec3::new(0.5, 0.0, -1.0));
        f.initial_integrate(&mut sim).unwrap();
        let a = &sim.atoms;
        // dtf = 0.05; type 1: dtfm = 0.05, type 2: dtfm = 0.025
        assert!((a.esph[0] - (2.0 - 0.05)).abs() < 1e-15);
        assert!((a.rho[0] - 1000.5).abs() < 1e-12);
        assert!((a.vest[0].x - (0.5 + 0.2)).abs() < 1e-15);
        assert!((a.vest[1].y - (-0.2)).abs() < 1e-15);
        assert!((a.v[0].x - 0.6).abs() < 1e-15);
        assert!((a.v[1].x - 0.55).abs() < 1e-15);
        assert!((a.x[0].x - (1.0 + 0.1 * 0.6)).abs() < 1e-15);
        assert!((a.x[1].z - (1.0 - 0.1)).abs() < 1e-15);
        sim.atoms.drho[0] = 20.0;
        f.final_integrate(&mut sim).unwrap();
        let a = &sim.atoms;
        assert!((a.v[0].x - 0.7).abs() < 1e-15);
        assert!((a.rho[0] - 1001.5).abs() < 1e-12);
        assert!((a.esph[1] - 1.9).abs() < 1e-15);
        // rho and esph kicks do not use the mass
        assert!((a.rho[1] - 1001.0).abs() < 1e-12);
    }

    #[test]
    fn group_and_checks() {
        let mut sim = sph_sim();
        sim.atoms.mask[1] = 1 | 2;
        let mut f = create(&mut sim, &info("sph", 2), &[]).unwrap();
        f.init(&mut sim).unwrap();
        f.initial_integrate(&mut sim).unwrap();
        assert_eq!(sim.atoms.x[0], Vec3::new(1.0, 1.0, 1.0));
        assert_eq!(sim.atoms.vest[0], Vec3::zeros());
        assert!(sim.atoms.x[1] != Vec3::new(2.0, 1.0, 1.0));
        assert!(f.time_integrate());
        assert!(create(&mut sim, &info("sph", 1), &words("x")).is_err());
        let mut plain = sim_with(&[(1, [0.0; 3])]);
        let e = create(&mut plain, &info("sph", 1), &[]).err().unwrap();
        assert!(e.to_string().contains("Fix sph requires atom attributes"));
        assert!(create_meso(&mut sim, &info("meso", 1), &[]).is_ok());
        assert_eq!(
            alias_note("fix style", "meso", "sph"),
            "NOTE: fix style meso is the pre-2020 name of sph; using sph"
        );
    }
}

#[cfg(test)]
mod run_tests {
    use crate::output::{console::Console, Output};
    use crate::sim::Sim;

    /// Constant force: velocity Verlet is exact up to round-off, rho and esph do not
    /// change without pair rates, and vest ends as v(t) + dt f/m of the last step.
    #[test]
    fn free_fall_with_fix_sph() {
        let mut sim = Sim::new(Output::new(Console::silent()));
        for l in [
            "atom_style sph",
            "region b block 0 10 0 10 0 10",
            "create_box 1 b",
            "create_atoms 1 single 5 5 8",
            "mass 1 2.0",
            "set atom 1 sph/rho 1000 sph/e 3",
            "velocity all set 0.5 0 0",
            "timestep 0.01",
            "fix g all gravity 1.5 vector 0 0 -1",
            "fix 1 all meso",
            "thermo 0",
            "run 100",
        ] {
            crate::input::execute(&mut sim, l).unwrap();
        }
        let a = &sim.atoms;
        let t = 1.0;
        assert!((a.x[0].x - (5.0 + 0.5 * t)).abs() < 1e-12);
        assert!((a.x[0].z - (8.0 - 0.5 * 1.5 * t * t)).abs() < 1e-12);
        assert!((a.v[0].z + 1.5 * t).abs() < 1e-12);
        assert_eq!((a.rho[0], a.esph[0]), (1000.0, 3.0));
        // vest from the last initial_integrate: v(t - dt) + dt * g
        assert!((a.vest[0].z - a.v[0].z).abs() < 1e-12);
        assert_eq!(a.vest[0].x, 0.5);
    }
}
