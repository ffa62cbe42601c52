//! `fix ID group move linear|wiggle|rotate|transrot|variable args [units box|lattice]`
//! (LAMMPS `FixMove`): prescribed motion. Positions follow from the unwrapped position
//! at fix creation (`xoriginal`) and the time since then; components given as `NULL`
//! are integrated like fix nve. Plain `fix move` leaves the SPH fields alone (vest
//! keeps its value, 0 after create_atoms, so SPH pair styles see a wall at rest).
//!
//! `fix ID group meso/move linear|wiggle|rotate|variable args [units box|lattice]`
//! (LAMMPS DPD-SMOOTH `FixMesoMove`) is the same motion for SPH particles: it also
//! sets `vest` (to the velocity of the next step: `v` for linear, the wiggle/rotate
//! velocity at `t + dt`, `2 v_new - v_old` for velocity variables, and fix sph's
//! `v + dt f/m` for `NULL` components), sets `vest = v` at run setup, and gives `rho`
//! and `esph` fix sph's two half-kicks per step, except that the variable style skips
//! the first one (as LAMMPS). It caches `dt` at init (no `reset_dt` error).

use super::common::{evaluate, remap_near, resolve_var, Arg, PerAtom, Value, VarErrors};
use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use crate::util;

const VAR_ERRORS: VarErrors = VarErrors {
    missing: "Variable name {} for fix move does not exist",
    invalid: "Variable name {} for fix move is invalid style",
};

/// The prescribed motion.
#[derive(Debug, Clone)]
enum Mode {
    /// Constant velocity per set component.
    Linear { vel: [Option<f64>; 3] },
    /// `x0 + A sin(omega t)` per set component.
    Wiggle { amp: [Option<f64>; 3], omega: f64 },
    /// Rotation about the axis `runit` through `point`, plus a translation `vel`
    /// (zero for `rotate`).
    Rotate {
        point: Vec3,
        runit: Vec3,
        omega: f64,
        vel: Option<Vec3>,
    },
    /// Displacement and velocity variables per component.
    Variable { disp: [Arg; 3], vel: [Arg; 3] },
}

/// Prescribed-motion integrator.
pub struct FixMove {
    groupbit: u32,
    mode: Mode,
    time_origin: i64,
    xoriginal: PerAtom<Vec3>,
    /// `fix meso/move`: also vest, rho and esph; `dt` cached at init.
    meso: bool,
    /// meso/move's `dt` as of the last init.
    dt: f64,
}

const MESO_VAR_ERRORS: VarErrors = VarErrors {
    missing: "Variable name for fix meso/move does not exist",
    invalid: "Variable for fix meso/move is invalid style",
};

/// Factory for `fix ID group meso/move MODE args [units box|lattice]` (SPH atoms).
pub fn create_meso(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if !sim.atoms.style.sph {
        bail!("fix meso/move command requires atom_style with both energy and density");
    }
    if args.is_empty() || args[0] == "transrot" {
        bail!("Illegal fix meso/move command");
    }
    create_style(sim, info, args, true)
}

fn opt_num(s: &str) -> Result<Option<f64>> {
    if s == "NULL" {
        Ok(None)
    } else {
        Ok(Some(util::numeric(s)?))
    }
}

fn var_or_null(s: &str) -> Result<Arg> {
    if s == "NULL" {
        Ok(Arg::Null)
    } else if let Some(name) = s.strip_prefix("v_") {
        Ok(Arg::Var(name.to_string()))
    } else {
        bail!("Argument must be either NULL or variable reference")
    }
}

fn need(args: &[String], n: usize, what: &str) -> Result<()> {
    if args.len() < n {
        bail!("Illegal fix move {what} command: missing argument(s)");
    }
    Ok(())
}

fn vec3(args: &[String]) -> Result<Vec3> {
    Ok(Vec3::new(
        util::numeric(&args[0])?,
        util::numeric(&args[1])?,
        util::numeric(&args[2])?,
    ))
}

fn period(s: &str, what: &str) -> Result<f64> {
    let p = util::numeric(s)?;
    if p <= 0.0 {
        bail!("Illegal fix move {what} period {}", util::fmt_g(p, 6));
    }
    Ok(p)
}

/// Factory for `fix ID group move MODE args [units box|lattice]`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.is_empty() {
        bail!("Illegal fix move command: missing argument(s)");
    }
    create_style(sim, info, args, false)
}

/// Parse `MODE args [units box|lattice]` for fix move (`meso` false) or fix meso/move,
/// whose argument errors are all LAMMPS's plain "Illegal fix meso/move command".
fn create_style(
    sim: &mut Sim,
    info: &FixInfo,
    args: &[String],
    meso: bool,
) -> Result<Box<dyn Fix>> {
    let r = parse(sim, info, args, meso);
    if meso {
        if let Err(e) = &r {
            let keep = e.msg.starts_with("Fix meso/move") || e.msg.starts_with("Zero length");
            if !keep {
                bail!("Illegal fix meso/move command");
            }
        }
    }
    r
}

fn parse(sim: &mut Sim, info: &FixInfo, args: &[String], meso: bool) -> Result<Box<dyn Fix>> {
    let name = if meso { "meso/move" } else { "move" };
    let two_pi = 2.0 * std::f64::consts::PI;
    let (mut mode, mut i) = match args[0].as_str() {
        "linear" => {
            need(args, 4, "linear")?;
            let vel = [opt_num(&args[1])?, opt_num(&args[2])?, opt_num(&args[3])?];
            (Mode::Linear { vel }, 4)
        }
        "wiggle" => {
            need(args, 5, "wiggle")?;
            let amp = [opt_num(&args[1])?, opt_num(&args[2])?, opt_num(&args[3])?];
            let omega = two_pi / period(&args[4], "wiggle")?;
            (Mode::Wiggle { amp, omega }, 5)
        }
        "rotate" => {
            need(args, 8, "rotate")?;
            let point = vec3(&args[1..4])?;
            let axis = vec3(&args[4..7])?;
            let omega = two_pi / period(&args[7], "rotate")?;
            (
                Mode::Rotate {
                    point,
                    runit: axis,
                    omega,
                    vel: None,
                },
                8,
            )
        }
        "transrot" => {
            // LAMMPS checks for 8 words but reads 11
            need(args, 8, "transrot")?;
            if args.len() < 11 {
                bail!(
                    "Expected floating point parameter instead of NULL or empty string in \
                     input script or data file"
                );
            }
            let vel = vec3(&args[1..4])?;
            let point = vec3(&args[4..7])?;
            let axis = vec3(&args[7..10])?;
            let omega = two_pi / period(&args[10], "rotate")?;
            (
                Mode::Rotate {
                    point,
                    runit: axis,
                    omega,
                    vel: Some(vel),
                },
                11,
            )
        }
        "variable" => {
            need(args, 7, "variable")?;
            let mut v = Vec::with_capacity(6);
            for a in &args[1..7] {
                v.push(var_or_null(a)?);
            }
            let disp = [v[0].clone(), v[1].clone(), v[2].clone()];
            let vel = [v[3].clone(), v[4].clone(), v[5].clone()];
            (Mode::Variable { disp, vel }, 7)
        }
        m => bail!("Unknown fix move mode {m}"),
    };
    let mut scale = true;
    while i < args.len() {
        match args[i].as_str() {
            "units" => {
                need(&args[i..], 2, "units")?;
                scale = match args[i + 1].as_str() {
                    "box" => false,
                    "lattice" => true,
                    u => bail!("Unknown fix move units setting {u}"),
                };
                i += 2;
            }
            "update" if !meso => bail!("Fix move keyword update is not supported by rlmp"),
            kw => bail!("Unknown fix move keyword {kw}"),
        }
    }
    if sim.domain.dimension == 2 {
        match &mode {
            Mode::Linear { vel } if vel[2].is_some_and(|v| v != 0.0) => {
                bail!("Fix {name} cannot set linear z motion for 2d problem")
            }
            Mode::Rotate { vel: Some(v), .. } if v.z != 0.0 => {
                bail!("Fix {name} cannot set linear z motion for 2d problem")
            }
            Mode::Wiggle { amp, .. } if amp[2].is_some_and(|a| a != 0.0) => {
                bail!("Fix {name} cannot set wiggle z motion for 2d problem")
            }
            Mode::Rotate { runit, .. } if runit.x != 0.0 || runit.y != 0.0 => {
                bail!(
                    "Fix {name} cannot {} non z-axis for 2d problem",
                    if meso {
                        "rotate aroung"
                    } else {
                        "rotate around"
                    }
                )
            }
            Mode::Variable { disp, vel } if !disp[2].is_null() || !vel[2].is_null() => {
                bail!("Fix {name} cannot define z or vz variable for 2d problem")
            }
            _ => {}
        }
    }
    if scale {
        let s = sim.lattice.spacing();
        match &mut mode {
            Mode::Linear { vel } => {
                for d in 0..3 {
                    if let Some(v) = vel[d].as_mut() {
                        *v *= s[d];
                    }
                }
            }
            Mode::Wiggle { amp, .. } => {
                for d in 0..3 {
                    if let Some(a) = amp[d].as_mut() {
                        *a *= s[d];
                    }
                }
            }
            Mode::Rotate { point, vel, .. } => {
                if let Some(v) = vel.as_mut() {
                    for d in 0..3 {
                        v[d] *= s[d];
                    }
                }
                for d in 0..3 {
                    point[d] *= s[d];
                }
            }
            Mode::Variable { .. } => {}
        }
    }
    if let Mode::Rotate { runit, .. } = &mut mode {
        let len = (runit.x * runit.x + runit.y * runit.y + runit.z * runit.z).sqrt();
        if len == 0.0 {
            bail!("Zero length rotation vector with fix {name}");
        }
        *runit = Vec3::new(runit.x / len, runit.y / len, runit.z / len);
    }
    let groupbit = info.groupbit;
    let (atoms, domain) = (&sim.atoms, &sim.domain);
    let xoriginal = PerAtom::new(atoms, |i| {
        if atoms.mask[i] & groupbit != 0 {
            domain.unmap(&atoms.x[i], &atoms.image[i])
        } else {
            Vec3::zeros()
        }
    });
    Ok(Box::new(FixMove {
        groupbit,
        mode,
        time_origin: sim.update.ntimestep,
        xoriginal,
        meso,
        dt: sim.update.dt,
    }))
}

/// Per-component rule of one step.
#[derive(Clone, Copy)]
enum Comp {
    /// Integrate like nve.
    Nve,
    /// `x = x0 + dx`, `v = vx`.
    Both(f64, f64),
    /// `x = x0 + dx`, v unchanged.
    Disp(f64),
    /// `v = vx`, `x += dt v`.
    Vel(f64),
}

impl FixMove {
    /// Components that final_integrate still integrates (the NULL ones).
    fn nve_flags(&self) -> [bool; 3] {
        match &self.mode {
            Mode::Linear { vel } => [vel[0].is_none(), vel[1].is_none(), vel[2].is_none()],
            Mode::Wiggle { amp, .. } => [amp[0].is_none(), amp[1].is_none(), amp[2].is_none()],
            Mode::Rotate { .. } => [false; 3],
            Mode::Variable { disp, vel } => {
                [0, 1, 2].map(|d| disp[d].is_null() && vel[d].is_null())
            }
        }
    }

    /// Unwrapped position at the time origin for an atom added later (LAMMPS
    /// `set_arrays`), for modes where the motion can be backed up.
    fn origin_of(&self, sim: &Sim, i: usize) -> Vec3 {
        let a = &sim.atoms;
        if a.mask[i] & self.groupbit == 0 {
            return Vec3::zeros();
        }
        let mut x0 = sim.domain.unmap(&a.x[i], &a.image[i]);
        let delta = (sim.update.ntimestep - self.time_origin) as f64 * sim.update.dt;
        match &self.mode {
            Mode::Linear { vel } => {
                for d in 0..3 {
                    if let Some(v) = vel[d] {
                        x0[d] -= v * delta;
                    }
                }
            }
            Mode::Wiggle { amp, omega } => {
                let sine = (omega * delta).sin();
                for d in 0..3 {
                    if let Some(am) = amp[d] {
                        x0[d] -= am * sine;
                    }
                }
            }
            // meso/move backs a rotated atom up from its stored (wrapped) x
            Mode::Rotate {
                point,
                runit,
                omega,
                ..
            } if self.meso && delta != 0.0 => {
                let arg = -omega * delta;
                let (c, disp) = crate::util::rotate_about_axis(
                    [a.x[i][0], a.x[i][1], a.x[i][2]],
                    [point[0], point[1], point[2]],
                    [runit[0], runit[1], runit[2]],
                    arg.cos(),
                    arg.sin(),
                );
                for d in 0..3 {
                    x0[d] = point[d] + c[d] + disp[d];
                }
            }
            _ => {}
        }
        x0
    }
}

impl Fix for FixMove {
    fn mask(&self) -> u32 {
        let m = mask::INITIAL_INTEGRATE | mask::FINAL_INTEGRATE;
        if self.meso {
            m | mask::PRE_FORCE
        } else {
            m
        }
    }

    fn time_integrate(&self) -> bool {
        true
    }

    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        self.dt = sim.update.dt;
        let errors = if self.meso {
            &MESO_VAR_ERRORS
        } else {
            &VAR_ERRORS
        };
        if let Mode::Variable { disp, vel } = &self.mode {
            for a in disp.iter().chain(vel.iter()) {
                if let Arg::Var(name) = a {
                    resolve_var(sim, name, true, errors)?;
                }
            }
        }
        Ok(())
    }

    fn initial_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        let meso = self.meso;
        let dt = if meso { self.dt } else { sim.update.dt };
        let dtv = dt;
        let dtf = 0.5 * dt * sim.units.ftm2v;
        let delta = (sim.update.ntimestep - self.time_origin) as f64 * dt;
        let delta_next = (sim.update.ntimestep - self.time_origin + 1) as f64 * dt;
        let groupbit = self.groupbit;
        {
            let atoms = &sim.atoms;
            let domain = &sim.domain;
            self.xoriginal.sync(atoms, |i| {
                if atoms.mask[i] & groupbit != 0 {
                    domain.unmap(&atoms.x[i], &atoms.image[i])
                } else {
                    Vec3::zeros()
                }
            });
        }
        // variable mode: evaluate the six variables once for this step
        let errors = if meso { &MESO_VAR_ERRORS } else { &VAR_ERRORS };
        let varvals: Option<[Value; 6]> = match &self.mode {
            Mode::Variable { disp, vel } => {
                let mut v: Vec<Value> = Vec::with_capacity(6);
                for a in disp.iter().chain(vel.iter()) {
                    v.push(evaluate(sim, a, true, groupbit, errors)?);
                }
                let mut it = v.into_iter();
                Some([(); 6].map(|_| it.next().unwrap_or(Value::Null)))
            }
            _ => None,
        };
        // meso/move's first half-kick of rho and esph (not in the variable style)
        let kick_sph = meso && !matches!(self.mode, Mode::Variable { .. });
        let xorig = &self.xoriginal.vals;
        let domain = &sim.domain;
        let a = &mut sim.atoms;
        let sph = meso && a.vest.len() == a.len() && a.rho.len() == a.len();
        for i in 0..a.len() {
            if a.mask[i] & groupbit == 0 {
                continue;
            }
            let xold = a.x[i];
            let vold = a.v[i];
            let dtfm = dtf / a.mass[a.typ[i] as usize];
            if kick_sph && sph {
                a.esph[i] += dtf * a.desph[i];
                a.rho[i] += dtf * a.drho[i];
            }
            let x0 = xorig[i];
            let mut comps = [Comp::Nve; 3];
            // meso/move: vest per component (None: left as it is)
            let mut vnext: [Option<f64>; 3] = [None; 3];
            match &self.mode {
                Mode::Linear { vel } => {
                    for d in 0..3 {
                        if let Some(v) = vel[d] {
                            comps[d] = Comp::Both(v * delta, v);
                            vnext[d] = Some(v);
                        }
                    }
                }
                Mode::Wiggle { amp, omega } => {
                    let arg = omega * delta;
                    let (sine, cosine) = (arg.sin(), arg.cos());
                    let cosine_next = (omega * delta_next).cos();
                    for d in 0..3 {
                        if let Some(am) = amp[d] {
                            comps[d] = Comp::Both(am * sine, am * omega * cosine);
                            vnext[d] = Some(am * omega * cosine_next);
                        }
                    }
                }
                Mode::Rotate {
                    point,
                    runit,
                    omega,
                    vel,
                } => {
                    let arg = omega * delta;
                    let (cosine, sine) = (arg.cos(), arg.sin());
                    let r = runit;
                    let (c, disp) = crate::util::rotate_about_axis(
                        [x0[0], x0[1], x0[2]],
                        [point[0], point[1], point[2]],
                        [r[0], r[1], r[2]],
                        cosine,
                        sine,
                    );
                    a.x[i][0] = point[0] + c[0] + disp[0];
                    a.x[i][1] = point[1] + c[1] + disp[1];
                    a.x[i][2] = point[2] + c[2] + disp[2];
                    a.v[i][0] = omega * (r[1] * disp[2] - r[2] * disp[1]);
                    a.v[i][1] = omega * (r[2] * disp[0] - r[0] * disp[2]);
                    a.v[i][2] = omega * (r[0] * disp[1] - r[1] * disp[0]);
                    if sph {
                        let arg = omega * delta_next;
                        let (_, dn) = crate::util::rotate_about_axis(
                            [x0[0], x0[1], x0[2]],
                            [point[0], point[1], point[2]],
                            [r[0], r[1], r[2]],
                            arg.cos(),
                            arg.sin(),
                        );
                        a.vest[i][0] = omega * (r[1] * dn[2] - r[2] * dn[1]);
                        a.vest[i][1] = omega * (r[2] * dn[0] - r[0] * dn[2]);
                        a.vest[i][2] = omega * (r[0] * dn[1] - r[1] * dn[0]);
                    }
                    if let Some(vt) = vel {
                        for k in 0..3 {
                            a.v[i][k] += vt[k];
                            a.x[i][k] += vt[k] * delta;
                        }
                    }
                    let mut xnew = a.x[i];
                    remap_near(domain, &mut xnew, &xold);
                    a.x[i] = xnew;
                    continue;
                }
                Mode::Variable { disp, vel } => {
                    let vv = varvals.as_ref();
                    for d in 0..3 {
                        let dv = vv.map(|v| &v[d]);
                        let vvv = vv.map(|v| &v[d + 3]);
                        let has_d = !disp[d].is_null();
                        let has_v = !vel[d].is_null();
                        let dx = dv.map(|v| v.at(i)).unwrap_or(0.0);
                        let vx = vvv.map(|v| v.at(i)).unwrap_or(0.0);
                        comps[d] = match (has_d, has_v) {
                            (true, true) => Comp::Both(dx, vx),
                            (true, false) => Comp::Disp(dx),
                            (false, true) => Comp::Vel(vx),
                            (false, false) => Comp::Nve,
                        };
                        if has_v {
                            vnext[d] = Some(2.0 * vx - vold[d]);
                        }
                    }
                }
            }
            for d in 0..3 {
                match comps[d] {
                    Comp::Nve => {
                        vnext[d] = Some(a.v[i][d] + 2.0 * dtfm * a.f[i][d]);
                        a.v[i][d] += dtfm * a.f[i][d];
                        a.x[i][d] += dtv * a.v[i][d];
                    }
                    Comp::Both(dx, vx) => {
                        a.v[i][d] = vx;
                        a.x[i][d] = x0[d] + dx;
                    }
                    Comp::Disp(dx) => a.x[i][d] = x0[d] + dx,
                    Comp::Vel(vx) => {
                        a.v[i][d] = vx;
                        a.x[i][d] += dtv * a.v[i][d];
                    }
                }
            }
            if sph {
                for d in 0..3 {
                    if let Some(ve) = vnext[d] {
                        a.vest[i][d] = ve;
                    }
                }
            }
            let mut xnew = a.x[i];
            remap_near(domain, &mut xnew, &xold);
            a.x[i] = xnew;
        }
        Ok(())
    }

    fn final_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        let flags = self.nve_flags();
        if !flags.iter().any(|&f| f) && !self.meso {
            return Ok(());
        }
        let dt = if self.meso { self.dt } else { sim.update.dt };
        let dtf = 0.5 * dt * sim.units.ftm2v;
        let a = &mut sim.atoms;
        let sph = self.meso && a.rho.len() == a.len();
        for i in 0..a.len() {
            if a.mask[i] & self.groupbit != 0 {
                if sph {
                    a.esph[i] += dtf * a.desph[i];
                    a.rho[i] += dtf * a.drho[i];
                }
                let dtfm = dtf / a.mass[a.typ[i] as usize];
                for d in 0..3 {
                    if flags[d] {
                        a.v[i][d] += dtfm * a.f[i][d];
                    }
                }
            }
        }
        Ok(())
    }

    /// fix move refuses a new timestep; fix meso/move keeps the `dt` of its last
    /// init (LAMMPS's FixMesoMove has no `reset_dt`).
    fn reset_dt(&mut self, _sim: &mut Sim) -> Result<()> {
        if self.meso {
            return Ok(());
        }
        bail!("Resetting timestep size is not allowed with fix move")
    }

    /// meso/move: `vest = v` for the atoms of the group (LAMMPS's setup_pre_force).
    fn setup_pre_force(&mut self, sim: &mut Sim) -> Result<()> {
        let a = &mut sim.atoms;
        if self.meso && a.vest.len() == a.len() {
            for i in 0..a.len() {
                if a.mask[i] & self.groupbit != 0 {
                    a.vest[i] = a.v[i];
                }
            }
        }
        Ok(())
    }

    fn stability(&self, _sim: &Sim, _info: &FixInfo, out: &mut crate::engine::stability::Info) {
        if self.meso {
            out.integrated |= self.groupbit;
        }
    }

    fn peratom_cols(&self) -> usize {
        3
    }

    /// Columns 0..3: `xoriginal`.
    fn peratom(&mut self, sim: &mut Sim, col: usize) -> Result<Vec<f64>> {
        if col >= 3 {
            bail!("Fix move per-atom column {} is out of range", col + 1);
        }
        self.grow(sim);
        Ok(self.xoriginal.vals.iter().map(|x| x[col]).collect())
    }

    fn reorder(&mut self, order: &[usize]) {
        self.xoriginal.reorder(order);
    }

    fn grow(&mut self, sim: &Sim) {
        let mut p = std::mem::take(&mut self.xoriginal);
        p.sync(&sim.atoms, |i| self.origin_of(sim, i));
        self.xoriginal = p;
    }

    /// Restart (LAMMPS's `restart_global` of fix move and meso/move): the step of the
    /// time origin.
    fn pack_global(&self, _sim: &Sim) -> Vec<f64> {
        vec![self.time_origin as f64]
    }

    fn unpack_global(&mut self, _sim: &mut Sim, data: &[f64]) -> Result<()> {
        match data {
            [t] if t.fract() == 0.0 && t.abs() < 9.0e15 => self.time_origin = *t as i64,
            _ => crate::bail!("Invalid fix move state in restart file"),
        }
        Ok(())
    }

    /// Restart (LAMMPS's `restart_peratom`): each atom's `xoriginal`.
    fn pack_atom(&self, i: usize, out: &mut Vec<f64>) {
        if let Some(x) = self.xoriginal.vals.get(i) {
            out.extend_from_slice(&[x.x, x.y, x.z]);
        }
    }

    fn unpack_atom(&mut self, i: usize, data: &[f64]) {
        if let (Some(x), [a, b, c]) = (self.xoriginal.vals.get_mut(i), data) {
            *x = Vec3::new(*a, *b, *c);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::common::testutil::*;
    use super::*;

    fn info() -> FixInfo {
        FixInfo {
            id: "1".into(),
            style: "move".into(),
            group: 0,
            groupbit: 1,
        }
    }

    fn step(sim: &mut Sim, f: &mut Box<dyn Fix>) {
        sim.update.ntimestep += 1;
        f.initial_integrate(sim).unwrap();
        f.final_integrate(sim).unwrap();
    }

    #[test]
    fn linear_lattice_units_and_null() {
        let mut sim = sim_with(&[(1, [1.0, 1.0, 1.0])]);
        sim.lattice.xlattice = 0.5;
        sim.update.dt = 0.1;
        let mut f = create(&mut sim, &info(), &words("linear 1 NULL 0")).unwrap();
        sim.atoms.f[0] = Vec3::new(0.0, 1.0, 0.0);
        step(&mut sim, &mut f);
        assert!((sim.atoms.v[0].x - 0.5).abs() < 1e-15);
        assert!((sim.atoms.x[0].x - 1.05).abs() < 1e-15);
        // y integrated like nve: v = 0.1 after two half kicks, x += 0.005
        assert!((sim.atoms.v[0].y - 0.1).abs() < 1e-15);
        assert!((sim.atoms.x[0].y - 1.005).abs() < 1e-15);
        let mut g = create(&mut sim, &info(), &words("linear 1 0 0 units box")).unwrap();
        sim.atoms.f[0] = Vec3::zeros();
        step(&mut sim, &mut g);
        assert!((sim.atoms.v[0].x - 1.0).abs() < 1e-15);
    }

    #[test]
    fn wiggle_and_periodic_remap() {
        let mut sim = sim_with(&[(1, [9.95, 5.0, 5.0])]);
        sim.update.dt = 0.25;
        let mut f = create(&mut sim, &info(), &words("wiggle 0.2 0 NULL 1.0")).unwrap();
        step(&mut sim, &mut f);
        // quarter period: x = x0 + A, beyond the box face, kept near the old x
        assert!((sim.atoms.x[0].x - 10.15).abs() < 1e-12);
        assert!(sim.atoms.v[0].x.abs() < 1e-12);
    }

    #[test]
    fn rotate_quarter_turn() {
        let mut sim = sim_with(&[(1, [6.0, 5.0, 5.0])]);
        sim.update.dt = 1.0;
        let mut f = create(&mut sim, &info(), &words("rotate 5 5 5 0 0 1 4 units box")).unwrap();
        step(&mut sim, &mut f);
        let x = sim.atoms.x[0];
        assert!((x - Vec3::new(5.0, 6.0, 5.0)).norm() < 1e-12);
        let w = 2.0 * std::f64::consts::PI / 4.0;
        assert!((sim.atoms.v[0] - Vec3::new(-w, 0.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn meso_move_sets_vest_and_rho() {
        let mut sim = sim_with(&[(1, [6.0, 5.0, 5.0])]);
        let e = create_meso(&mut sim, &info(), &words("linear 1 0 0"))
            .err()
            .unwrap();
        assert_eq!(
            e.msg,
            "fix meso/move command requires atom_style with both energy and density"
        );
        sim.atoms.style = crate::system::atoms::AtomStyle::from_args(&words("sph")).unwrap();
        sim.atoms.rho = vec![1.0];
        sim.atoms.drho = vec![2.0];
        sim.atoms.esph = vec![0.0];
        sim.atoms.desph = vec![0.0];
        sim.atoms.cv = vec![1.0];
        sim.atoms.vest = vec![Vec3::zeros()];
        sim.update.dt = 1.0;
        let msg = |s: &str, sim: &mut Sim| create_meso(sim, &info(), &words(s)).err().unwrap().msg;
        assert_eq!(
            msg("transrot 0 0 0 0 0 0 0 0 1 1", &mut sim),
            "Illegal fix meso/move command"
        );
        assert_eq!(msg("linear 1 1", &mut sim), "Illegal fix meso/move command");
        let mut f =
            create_meso(&mut sim, &info(), &words("rotate 5 5 5 0 0 1 4 units box")).unwrap();
        f.init(&mut sim).unwrap();
        step(&mut sim, &mut f);
        // x at a quarter turn, vest at half a turn (the next step's velocity)
        assert!((sim.atoms.x[0] - Vec3::new(5.0, 6.0, 5.0)).norm() < 1e-12);
        let w = 2.0 * std::f64::consts::PI / 4.0;
        assert!((sim.atoms.vest[0] - Vec3::new(0.0, -w, 0.0)).norm() < 1e-12);
        // two half-kicks of rho: 1 + 2 * 0.5 * 2
        assert!((sim.atoms.rho[0] - 3.0).abs() < 1e-12);
        // restart state round-trips
        let (g, mut a) = (f.pack_global(&sim), Vec::new());
        f.pack_atom(0, &mut a);
        assert_eq!(a, vec![6.0, 5.0, 5.0]);
        let mut h = create_meso(&mut sim, &info(), &words("linear 0 0 0")).unwrap();
        h.unpack_global(&mut sim, &g).unwrap();
        h.unpack_atom(0, &a);
        assert_eq!(h.pack_global(&sim), vec![0.0]);
        let mut b = Vec::new();
        h.pack_atom(0, &mut b);
        assert_eq!(b, a);
    }

    #[test]
    fn bad_arguments() {
        let mut sim = sim_with(&[]);
        let msg = |s: &str, sim: &mut Sim| create(sim, &info(), &words(s)).err().unwrap().msg;
        assert_eq!(msg("foo", &mut sim), "Unknown fix move mode foo");
        assert_eq!(
            msg("linear 1 1", &mut sim),
            "Illegal fix move linear command: missing argument(s)"
        );
        assert_eq!(
            msg("linear 1 1 1 units foo", &mut sim),
            "Unknown fix move units setting foo"
        );
        assert_eq!(
            msg("linear 1 1 1 foo", &mut sim),
            "Unknown fix move keyword foo"
        );
        assert_eq!(
            msg("wiggle 1 1 1 0", &mut sim),
            "Illegal fix move wiggle period 0"
        );
        assert_eq!(
            msg("rotate 0 0 0 0 0 0 1", &mut sim),
            "Zero length rotation vector with fix move"
        );
        assert_eq!(
            msg("variable a NULL NULL NULL NULL NULL", &mut sim),
            "Argument must be either NULL or variable reference"
        );
        let mut f = create(&mut sim, &info(), &words("linear 0 0 0")).unwrap();
        assert!(f.reset_dt(&mut sim).is_err());
    }
}
