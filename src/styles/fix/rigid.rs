//! `fix ID group rigid bodystyle [keywords]` (LAMMPS RIGID package, `FixRigid`):
//! constrain groups of atoms to move as rigid bodies.
//!
//! Body styles `single`, `molecule` and `group N g1 ... gN`; keywords `force M x y z`
//! and `torque M x y z` (on/off per body). The other keywords of LAMMPS (langevin,
//! infile, reinit, gravity, and the thermostat/barostat ones of rigid/nvt, npt, nph)
//! are refused with an ERROR naming them.
//!
//! The same code serves three integrators ([`Kind`]):
//! * `rigid`: LAMMPS's `FixRigid`, the Richardson quaternion update;
//! * `rigid/nve` ([`super::rigid_nve`]): `FixRigidNVE` = `FixRigidNH` without
//!   thermostat or barostat, Miller's symplectic NO_SQUISH rotation on the
//!   conjugate quaternion momentum;
//! * `rigid/meso` ([`super::rigid_meso`]): DPD-SMOOTH's `FixRigidMeso`, the
//!   rigid/nve integrator that also sets each atom's `vest` (2v − v_old) and advances
//!   its `rho` and `esph` by half steps, as fix sph does.
//!
//! At every run's init the bodies are set up again from the current atoms (LAMMPS's
//! default `reinit yes`): mass, centre of mass (unwrapped by the image flags),
//! inertia tensor, principal axes (`jacobi3`, moments sorted increasing as in LAMMPS
//! 2025), quaternion, body-frame displacements, then vcm and angular momentum from
//! the atom velocities. `setup` overwrites the atom velocities from vcm and ω.
//!
//! The virial of the constraint forces (LAMMPS `thermo_virial` on by default) is
//! tallied only on steps where the energy/virial is needed (thermo, dump and last
//! steps), and read by `compute pressure` through [`Fix::virial`].

// Index loops mirror LAMMPS's per-body and per-component loops (same operation order).
#![allow(clippy::needless_range_loop)]

use super::common::{dtf, PerAtom};
use super::rigid_math::{self as mx, Q4, V3};
use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util;
use std::cell::Cell;
use std::collections::BTreeMap;

/// LAMMPS's `TOLERANCE` of the principal-moment check.
const TOLERANCE: f64 = 1.0e-6;
/// LAMMPS's `EPSILON`: a principal moment below EPSILON·max is set to 0.
const EPSILON: f64 = 1.0e-7;

/// Which integrator the rigid-body fix uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `fix rigid`: Richardson iteration.
    Rigid,
    /// `fix rigid/nve`: NO_SQUISH (Miller et al. 2002).
    Nve,
    /// `fix rigid/meso`: NO_SQUISH plus the SPH fields vest, rho, esph.
    Meso,
}

/// One atom's body data: body index (−1 outside every body), image flags relative to
/// the body's (LAMMPS `xcmimage`) and body-frame displacement (`displace`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyAtom {
    pub body: i32,
    pub xcmimage: [i32; 3],
    pub displace: V3,
}

impl BodyAtom {
    const NONE: BodyAtom = BodyAtom {
        body: -1,
        xcmimage: [0; 3],
        displace: [0.0; 3],
    };
}

/// The rigid-body fix (all three integrators).
pub struct FixRigid {
    kind: Kind,
    /// The style name as given (for messages).
    style: String,
    nbody: usize,
    /// Atoms per body at creation.
    nrigid: Vec<usize>,
    atom: PerAtom<BodyAtom>,
    masstotal: Vec<f64>,
    xcm: Vec<V3>,
    vcm: Vec<V3>,
    fcm: Vec<V3>,
    torque: Vec<V3>,
    angmom: Vec<V3>,
    omega: Vec<V3>,
    inertia: Vec<V3>,
    ex: Vec<V3>,
    ey: Vec<V3>,
    ez: Vec<V3>,
    quat: Vec<Q4>,
    /// Conjugate quaternion momentum (rigid/nve, rigid/meso).
    conjqm: Vec<Q4>,
    imagebody: Vec<[i32; 3]>,
    fflag: Vec<V3>,
    tflag: Vec<V3>,
    /// Bodies have been set up once (LAMMPS `setupflag`).
    setupflag: bool,
    /// Bodies with a zero principal moment, as last counted by `dof` (LAMMPS counts
    /// them there, and `init` uses the count of the previous call).
    nlinear: Cell<usize>,
    tfactor: f64,
    dtv: f64,
    dtf: f64,
    dtq: f64,
    /// Tally the virial on this step (LAMMPS `evflag`).
    evflag: bool,
    virial: [f64; 6],
    /// `fix_modify virial` (LAMMPS `thermo_virial`, default on).
    thermo_virial: bool,
}

/// Factory of `fix rigid`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    Ok(Box::new(FixRigid::new(sim, info, args, Kind::Rigid)?))
}

fn on_off(s: &str, style: &str) -> Result<f64> {
    match s {
        "on" => Ok(1.0),
        "off" => Ok(0.0),
        _ => bail!("Illegal fix {style} command"),
    }
}

impl FixRigid {
    /// Parse `bodystyle [args] [keywords]` and assign the atoms to bodies (LAMMPS's
    /// constructor); prints "N rigid bodies with M atoms".
    pub fn new(sim: &mut Sim, info: &FixInfo, args: &[String], kind: Kind) -> Result<FixRigid> {
        let style = info.style.clone();
        if args.is_empty() {
            bail!("Illegal fix {style} command: missing argument(s)");
        }
        let a = &sim.atoms;
        let n = a.len();
        let groupbit = info.groupbit;
        let mut body = vec![-1i32; n];
        let nbody;
        let mut iarg;
        match args[0].as_str() {
            "single" => {
                nbody = 1;
                iarg = 1;
                for i in 0..n {
                    if a.mask[i] & groupbit != 0 {
                        body[i] = 0;
                    }
                }
            }
            "molecule" => {
                if !a.style.molecular {
                    bail!("Fix {style} molecule requires atom attribute molecule");
                }
                iarg = 1;
                // body index = rank of the molecule ID among those in the group
                let mut mol2body = BTreeMap::new();
                for i in 0..n {
                    if a.mask[i] & groupbit != 0 {
                        mol2body.insert(a.molecule[i], 0usize);
                    }
                }
                for (k, v) in mol2body.values_mut().enumerate() {
                    *v = k;
                }
                nbody = mol2body.len();
                for i in 0..n {
                    if a.mask[i] & groupbit != 0 {
                        body[i] = mol2body[&a.molecule[i]] as i32;
                    }
                }
            }
            "group" => {
                if args.len() < 2 {
                    bail!("Illegal fix {style} group command: missing argument(s)");
                }
                let ng = util::inumeric(&args[1])?;
                if ng <= 0 {
                    bail!("Illegal fix {style} number of groups {ng}");
                }
                if (args.len() as i64) < 2 + ng {
                    bail!("Illegal fix {style} group command: missing argument(s)");
                }
                nbody = ng as usize;
                iarg = 2 + nbody;
                let mut bits = Vec::with_capacity(nbody);
                for g in &args[2..2 + nbody] {
                    match sim.groups.find(g) {
                        Some(k) => bits.push(crate::system::Groups::bit(k)),
                        None => bail!("Could not find fix {style} group ID {g}"),
                    }
                }
                let mut multiple = false;
                for i in 0..n {
                    if a.mask[i] & groupbit == 0 {
                        continue;
                    }
                    for (ib, &b) in bits.iter().enumerate() {
                        if a.mask[i] & b != 0 {
                            if body[i] >= 0 {
                                multiple = true;
                            }
                            body[i] = ib as i32;
                        }
                    }
                }
                if multiple {
                    bail!("One or more atoms belong to multiple rigid bodies");
                }
            }
            "custom" => bail!("Fix {style} custom is not supported by rlmp"),
            _ => bail!("Illegal fix {style} command"),
        }
        if nbody == 0 {
            bail!("No rigid bodies defined");
        }
        let dim2 = sim.domain.dimension == 2;
        let mut fflag = vec![[1.0; 3]; nbody];
        let mut tflag = vec![[1.0; 3]; nbody];
        if dim2 {
            for k in 0..nbody {
                fflag[k][2] = 0.0;
                tflag[k][0] = 0.0;
                tflag[k][1] = 0.0;
            }
        }
        while iarg < args.len() {
            let kw = args[iarg].as_str();
            match kw {
                "force" | "torque" => {
                    if iarg + 5 > args.len() {
                        bail!("Illegal fix {style} command");
                    }
                    let (mlo, mhi) = util::bounds(&args[iarg + 1], 1, nbody as i64)?;
                    let x = on_off(&args[iarg + 2], &style)?;
                    let y = on_off(&args[iarg + 3], &style)?;
                    let z = on_off(&args[iarg + 4], &style)?;
                    if dim2 && kw == "force" && z == 1.0 {
                        bail!("Fix {style} z force cannot be on for 2d simulation");
                    }
                    if dim2 && kw == "torque" && (x == 1.0 || y == 1.0) {
                        bail!("Fix {style} xy torque cannot be on for 2d simulation");
                    }
                    let target = if kw == "force" {
                        &mut fflag
                    } else {
                        &mut tflag
                    };
                    for m in mlo..=mhi {
                        target[m as usize - 1] = [x, y, z];
                    }
                    iarg += 5;
                }
                "langevin" | "infile" | "reinit" | "gravity" => {
                    bail!("Fix {style} keyword {kw} is not supported by rlmp")
                }
                "temp" | "iso" | "aniso" | "x" | "y" | "z" | "couple" | "dilate" | "tparam"
                | "pchain" => bail!("Illegal fix {style} command"),
                _ => bail!("Illegal fix {style} command"),
            }
        }
        let mut nrigid = vec![0usize; nbody];
        for &b in &body {
            if b >= 0 {
                nrigid[b as usize] += 1;
            }
        }
        if nrigid.iter().any(|&c| c <= 1) {
            bail!("One or zero atoms in rigid body");
        }
        let nsum: usize = nrigid.iter().sum();
        let atom = PerAtom::new(a, |i| BodyAtom {
            body: body[i],
            ..BodyAtom::NONE
        });
        let sph = a.style.sph;
        sim.message(&format!("  {nbody} rigid bodies with {nsum} atoms"));
        if kind == Kind::Meso && !sph {
            bail!("fix rigid/meso command requires atom_style with both energy and density");
        }
        let z3 = vec![[0.0; 3]; nbody];
        Ok(FixRigid {
            kind,
            style,
            nbody,
            nrigid,
            atom,
            masstotal: vec![0.0; nbody],
            xcm: z3.clone(),
            vcm: z3.clone(),
            fcm: z3.clone(),
            torque: z3.clone(),
            angmom: z3.clone(),
            omega: z3.clone(),
            inertia: z3.clone(),
            ex: z3.clone(),
            ey: z3.clone(),
            ez: z3,
            quat: vec![[0.0; 4]; nbody],
            conjqm: vec![[0.0; 4]; nbody],
            imagebody: vec![[0; 3]; nbody],
            fflag,
            tflag,
            setupflag: false,
            nlinear: Cell::new(0),
            tfactor: 0.0,
            dtv: 0.0,
            dtf: 0.0,
            dtq: 0.0,
            evflag: false,
            virial: [0.0; 6],
            thermo_virial: true,
        })
    }

    /// Unwrapped position of local atom `i` with its body-relative image flags.
    #[inline]
    fn unwrap(&self, sim: &Sim, i: usize) -> V3 {
        let u = sim
            .domain
            .unmap(&sim.atoms.x[i], &self.atom.vals[i].xcmimage);
        [u.x, u.y, u.z]
    }

    /// LAMMPS's `pre_neighbor`: remap each xcm into the box (updating the body image
    /// flags), then `image_shift`: xcmimage = atom image − body image.
    fn pre_neighbor_impl(&mut self, sim: &Sim) -> Result<()> {
        for ib in 0..self.nbody {
            let mut x = crate::system::Vec3::new(self.xcm[ib][0], self.xcm[ib][1], self.xcm[ib][2]);
            sim.domain.remap(&mut x, &mut self.imagebody[ib])?;
            self.xcm[ib] = [x.x, x.y, x.z];
        }
        self.atom.sync(&sim.atoms, |_| BodyAtom::NONE);
        let image = &sim.atoms.image;
        for (i, ba) in self.atom.vals.iter_mut().enumerate() {
            if ba.body < 0 {
                continue;
            }
            let bi = &self.imagebody[ba.body as usize];
            for d in 0..3 {
                ba.xcmimage[d] = image[i][d] - bi[d];
            }
        }
        Ok(())
    }

    /// LAMMPS's `setup_bodies_static`.
    fn setup_bodies_static(&mut self, sim: &Sim) -> Result<()> {
        let nb = self.nbody;
        self.atom.sync(&sim.atoms, |_| BodyAtom::NONE);
        let a = &sim.atoms;
        for (i, ba) in self.atom.vals.iter_mut().enumerate() {
            ba.xcmimage = if ba.body >= 0 { a.image[i] } else { [0; 3] };
        }
        let mut sum = vec![[0.0f64; 6]; nb];
        for i in 0..a.len() {
            let ba = self.atom.vals[i];
            if ba.body < 0 {
                continue;
            }
            let ib = ba.body as usize;
            if (0..3).any(|d| ba.xcmimage[d] != 0 && !sim.domain.periodic(d)) {
                bail!("Fix rigid atom has non-zero image flag in a non-periodic dimension");
            }
            let m = a.mass_of(i);
            let u = self.unwrap(sim, i);
            sum[ib][0] += u[0] * m;
            sum[ib][1] += u[1] * m;
            sum[ib][2] += u[2] * m;
            sum[ib][3] += m;
        }
        for ib in 0..nb {
            self.masstotal[ib] = sum[ib][3];
            for d in 0..3 {
                self.xcm[ib][d] = sum[ib][d] / self.masstotal[ib];
            }
            self.vcm[ib] = [0.0; 3];
            self.angmom[ib] = [0.0; 3];
            self.imagebody[ib] = [0; 3];
        }
        self.pre_neighbor_impl(sim)?;
        // inertia tensor about xcm, Voigt order
        let mut sum = vec![[0.0f64; 6]; nb];
        for i in 0..a.len() {
            let ba = self.atom.vals[i];
            if ba.body < 0 {
                continue;
            }
            let ib = ba.body as usize;
            let u = self.unwrap(sim, i);
            let dx = u[0] - self.xcm[ib][0];
            let dy = u[1] - self.xcm[ib][1];
            let dz = u[2] - self.xcm[ib][2];
            let m = a.mass_of(i);
            sum[ib][0] += m * (dy * dy + dz * dz);
            sum[ib][1] += m * (dx * dx + dz * dz);
            sum[ib][2] += m * (dx * dx + dy * dy);
            sum[ib][3] -= m * dy * dz;
            sum[ib][4] -= m * dx * dz;
            sum[ib][5] -= m * dx * dy;
        }
        for ib in 0..nb {
            let s = &sum[ib];
            let tensor = [[s[0], s[5], s[4]], [s[5], s[1], s[3]], [s[4], s[3], s[2]]];
            let Some((ev, vecs)) = mx::jacobi3(&tensor, true) else {
                bail!("Insufficient Jacobi rotations for rigid body");
            };
            self.inertia[ib] = ev;
            self.ex[ib] = [vecs[0][0], vecs[1][0], vecs[2][0]];
            self.ey[ib] = [vecs[0][1], vecs[1][1], vecs[2][1]];
            self.ez[ib] = [vecs[0][2], vecs[1][2], vecs[2][2]];
            let max = ev[0].max(ev[1]).max(ev[2]);
            for k in 0..3 {
                if self.inertia[ib][k] < EPSILON * max {
                    self.inertia[ib][k] = 0.0;
                }
            }
            let (ex, ey) = (self.ex[ib], self.ey[ib]);
            let cross = [
                ex[1] * ey[2] - ex[2] * ey[1],
                ex[2] * ey[0] - ex[0] * ey[2],
                ex[0] * ey[1] - ex[1] * ey[0],
            ];
            let ez = &mut self.ez[ib];
            if cross[0] * ez[0] + cross[1] * ez[1] + cross[2] * ez[2] < 0.0 {
                for c in ez.iter_mut() {
                    *c = -*c;
                }
            }
            self.quat[ib] = mx::exyz_to_q(&self.ex[ib], &self.ey[ib], &self.ez[ib]);
        }
        // body-frame displacements
        for i in 0..a.len() {
            let ba = self.atom.vals[i];
            if ba.body < 0 {
                self.atom.vals[i].displace = [0.0; 3];
                continue;
            }
            let ib = ba.body as usize;
            let u = self.unwrap(sim, i);
            let delta = [
                u[0] - self.xcm[ib][0],
                u[1] - self.xcm[ib][1],
                u[2] - self.xcm[ib][2],
            ];
            self.atom.vals[i].displace =
                mx::transpose_matvec_cols(&self.ex[ib], &self.ey[ib], &self.ez[ib], &delta);
        }
        // check: the inertia recomputed from displace is diagonal with the moments
        let mut sum = vec![[0.0f64; 6]; nb];
        for i in 0..a.len() {
            let ba = self.atom.vals[i];
            if ba.body < 0 {
                continue;
            }
            let ib = ba.body as usize;
            let d = ba.displace;
            let m = a.mass_of(i);
            sum[ib][0] += m * (d[1] * d[1] + d[2] * d[2]);
            sum[ib][1] += m * (d[0] * d[0] + d[2] * d[2]);
            sum[ib][2] += m * (d[0] * d[0] + d[1] * d[1]);
            sum[ib][3] -= m * d[1] * d[2];
            sum[ib][4] -= m * d[0] * d[2];
            sum[ib][5] -= m * d[0] * d[1];
        }
        for ib in 0..nb {
            let inr = &self.inertia[ib];
            let s = &sum[ib];
            for k in 0..3 {
                let bad = if inr[k] == 0.0 {
                    s[k].abs() > TOLERANCE
                } else {
                    ((s[k] - inr[k]) / inr[k]).abs() > TOLERANCE
                };
                if bad {
                    bail!("Fix rigid: Bad principal moments");
                }
            }
            let norm = (inr[0] + inr[1] + inr[2]) / 3.0;
            if (s[3] / norm).abs() > TOLERANCE
                || (s[4] / norm).abs() > TOLERANCE
                || (s[5] / norm).abs() > TOLERANCE
            {
                bail!("Fix rigid: Bad principal moments");
            }
        }
        Ok(())
    }

    /// Per body: Σ w·q and Σ d × (w·q) over its atoms, d the atom's unwrapped offset
    /// from xcm, q = `vec[i]`, w the atom's mass with `massweighted`, else 1 (exact,
    /// so the force sums keep LAMMPS's operations: `dy*f[2]`, and `dy*m*v[2]`).
    fn moment_sums(
        &self,
        sim: &Sim,
        vec: &[crate::system::Vec3],
        massweighted: bool,
    ) -> Vec<[f64; 6]> {
        let a = &sim.atoms;
        let mut sum = vec![[0.0f64; 6]; self.nbody];
        for i in 0..a.len() {
            let ba = self.atom.vals[i];
            if ba.body < 0 {
                continue;
            }
            let ib = ba.body as usize;
            let m = if massweighted { a.mass_of(i) } else { 1.0 };
            let q = &vec[i];
            sum[ib][0] += q[0] * m;
            sum[ib][1] += q[1] * m;
            sum[ib][2] += q[2] * m;
            let u = self.unwrap(sim, i);
            let dx = u[0] - self.xcm[ib][0];
            let dy = u[1] - self.xcm[ib][1];
            let dz = u[2] - self.xcm[ib][2];
            sum[ib][3] += dy * m * q[2] - dz * m * q[1];
            sum[ib][4] += dz * m * q[0] - dx * m * q[2];
            sum[ib][5] += dx * m * q[1] - dy * m * q[0];
        }
        sum
    }

    /// LAMMPS's `setup_bodies_dynamic`: vcm and angular momentum from the atoms.
    fn setup_bodies_dynamic(&mut self, sim: &Sim) {
        let sum = self.moment_sums(sim, &sim.atoms.v, true);
        for (ib, s) in sum.iter().enumerate() {
            for d in 0..3 {
                self.vcm[ib][d] = s[d] / self.masstotal[ib];
                self.angmom[ib][d] = s[3 + d];
            }
        }
    }

    /// Σf and Σ d×f per body (LAMMPS `compute_forces_and_torques` without langevin
    /// or gravity, and the sums of `setup`).
    fn forces_and_torques(&mut self, sim: &Sim) {
        let sum = self.moment_sums(sim, &sim.atoms.f, false);
        for (ib, s) in sum.iter().enumerate() {
            self.fcm[ib] = [s[0], s[1], s[2]];
            self.torque[ib] = [s[3], s[4], s[5]];
        }
    }

    /// Virial tally of one atom's constraint force (LAMMPS's `v_tally` of set_xv and
    /// set_v): ½ x_unwrapped ⊗ (m Δv/dtf − f).
    #[inline]
    fn tally(&mut self, x: &V3, m: f64, dv: &V3, f: &crate::system::Vec3) {
        let fc0 = m * dv[0] / self.dtf - f[0];
        let fc1 = m * dv[1] / self.dtf - f[1];
        let fc2 = m * dv[2] / self.dtf - f[2];
        self.virial[0] += 0.5 * x[0] * fc0;
        self.virial[1] += 0.5 * x[1] * fc1;
        self.virial[2] += 0.5 * x[2] * fc2;
        self.virial[3] += 0.5 * x[0] * fc1;
        self.virial[4] += 0.5 * x[0] * fc2;
        self.virial[5] += 0.5 * x[1] * fc2;
    }

    /// LAMMPS's `set_xv`: atom positions and velocities from the body state (plus,
    /// for rigid/meso, vest = 2v − v_old and half steps of esph and rho).
    fn set_xv(&mut self, sim: &mut Sim) {
        let meso = self.kind == Kind::Meso;
        self.set_atoms(sim, true, meso);
    }

    /// LAMMPS's `set_v`: atom velocities from the body state. With `meso`
    /// (rigid/meso's own `set_v`, called from its final_integrate) it also advances
    /// esph and rho half a step; `FixRigid::setup` calls the base class's set_v
    /// (not virtual in LAMMPS), so rigid/meso's setup leaves them alone.
    fn set_v(&mut self, sim: &mut Sim, meso: bool) {
        self.set_atoms(sim, false, meso);
    }

    /// The body atoms from the body state: v = vcm + ω × d always, x = xcm + d with
    /// `positions` (set_xv; rigid/meso's vest then too), and the half steps of esph and
    /// rho with `meso`; the constraint virial is tallied from the unwrapped x before the
    /// move, as LAMMPS's set_xv and set_v both do.
    fn set_atoms(&mut self, sim: &mut Sim, positions: bool, meso: bool) {
        self.atom.sync(&sim.atoms, |_| BodyAtom::NONE);
        let prd = sim.domain.prd();
        let dtf = self.dtf;
        for i in 0..sim.atoms.len() {
            let ba = self.atom.vals[i];
            if ba.body < 0 {
                continue;
            }
            let ib = ba.body as usize;
            let a = &mut sim.atoms;
            if meso {
                a.esph[i] += dtf * a.desph[i];
                a.rho[i] += dtf * a.drho[i];
            }
            let img = ba.xcmimage;
            let x0 = [
                a.x[i][0] + img[0] as f64 * prd.x,
                a.x[i][1] + img[1] as f64 * prd.y,
                a.x[i][2] + img[2] as f64 * prd.z,
            ];
            let v0 = [a.v[i][0], a.v[i][1], a.v[i][2]];
            let d = mx::matvec_cols(&self.ex[ib], &self.ey[ib], &self.ez[ib], &ba.displace);
            let w = &self.omega[ib];
            let vc = &self.vcm[ib];
            let v = [
                w[1] * d[2] - w[2] * d[1] + vc[0],
                w[2] * d[0] - w[0] * d[2] + vc[1],
                w[0] * d[1] - w[1] * d[0] + vc[2],
            ];
            a.v[i] = crate::system::Vec3::new(v[0], v[1], v[2]);
            if positions {
                if meso {
                    a.vest[i] = crate::system::Vec3::new(
                        2.0 * v[0] - v0[0],
                        2.0 * v[1] - v0[1],
                        2.0 * v[2] - v0[2],
                    );
                }
                let xc = &self.xcm[ib];
                a.x[i] = crate::system::Vec3::new(
                    d[0] + (xc[0] - img[0] as f64 * prd.x),
                    d[1] + (xc[1] - img[1] as f64 * prd.y),
                    d[2] + (xc[2] - img[2] as f64 * prd.z),
                );
            }
            if self.evflag {
                let m = a.mass_of(i);
                let f = a.f[i];
                let dv = [v[0] - v0[0], v[1] - v0[1], v[2] - v0[2]];
                self.tally(&x0, m, &dv, &f);
            }
        }
    }

    /// The torque, masked by tflag, applied to the conjugate quaternion momentum
    /// (rigid/nve and rigid/meso, steps 1.3 and 2).
    fn kick_conjqm(&mut self, ib: usize) {
        for d in 0..3 {
            self.torque[ib][d] *= self.tflag[ib][d];
        }
        let tbody =
            mx::transpose_matvec_cols(&self.ex[ib], &self.ey[ib], &self.ez[ib], &self.torque[ib]);
        let fquat = mx::quatvec(&self.quat[ib], &tbody);
        let dtf2 = self.dtf * 2.0;
        for k in 0..4 {
            self.conjqm[ib][k] += dtf2 * fquat[k];
        }
    }

    /// angmom and ω from the conjugate quaternion momentum.
    fn conjqm_to_omega(&mut self, ib: usize) {
        let mbody = mx::invquatvec(&self.quat[ib], &self.conjqm[ib]);
        let mut am = mx::matvec_cols(&self.ex[ib], &self.ey[ib], &self.ez[ib], &mbody);
        for c in am.iter_mut() {
            *c *= 0.5;
        }
        self.angmom[ib] = am;
        self.omega[ib] = mx::angmom_to_omega(
            &self.angmom[ib],
            &self.ex[ib],
            &self.ey[ib],
            &self.ez[ib],
            &self.inertia[ib],
        );
    }

    fn omega_of(&self, ib: usize) -> V3 {
        mx::angmom_to_omega(
            &self.angmom[ib],
            &self.ex[ib],
            &self.ey[ib],
            &self.ez[ib],
            &self.inertia[ib],
        )
    }
}

impl Fix for FixRigid {
    fn mask(&self) -> u32 {
        mask::INITIAL_INTEGRATE | mask::FINAL_INTEGRATE | mask::PRE_NEIGHBOR
    }

    fn time_integrate(&self) -> bool {
        true
    }

    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        let count = sim
            .modify
            .fixes
            .iter()
            .filter(|s| s.info.style.starts_with("rigid"))
            .count();
        if count > 1 {
            sim.warning("More than one fix rigid");
        }
        self.reset_dt(sim)?;
        self.setup_bodies_static(sim)?;
        self.setup_bodies_dynamic(sim);
        self.setupflag = true;
        let mut ndof = 0.0;
        for ib in 0..self.nbody {
            ndof += self.fflag[ib][0] + self.fflag[ib][1] + self.fflag[ib][2];
            ndof += self.tflag[ib][0] + self.tflag[ib][1] + self.tflag[ib][2];
        }
        ndof -= self.nlinear.get() as f64;
        self.tfactor = if ndof > 0.0 {
            sim.units.mvv2e / (ndof * sim.units.boltz)
        } else {
            0.0
        };
        Ok(())
    }

    fn reset_dt(&mut self, sim: &mut Sim) -> Result<()> {
        self.dtv = sim.update.dt;
        self.dtf = dtf(sim);
        self.dtq = 0.5 * sim.update.dt;
        Ok(())
    }

    fn setup_pre_neighbor(&mut self, sim: &mut Sim) -> Result<()> {
        self.pre_neighbor_impl(sim)
    }

    fn pre_neighbor(&mut self, sim: &mut Sim) -> Result<()> {
        self.pre_neighbor_impl(sim)
    }

    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        self.atom.sync(&sim.atoms, |_| BodyAtom::NONE);
        self.forces_and_torques(sim);
        // the setup virial: twice the set_v contribution
        self.evflag = true;
        self.virial = [0.0; 6];
        for ib in 0..self.nbody {
            self.omega[ib] = self.omega_of(ib);
        }
        self.set_v(sim, false);
        for v in self.virial.iter_mut() {
            *v *= 2.0;
        }
        if self.kind != Kind::Rigid {
            for ib in 0..self.nbody {
                let mbody = mx::transpose_matvec_cols(
                    &self.ex[ib],
                    &self.ey[ib],
                    &self.ez[ib],
                    &self.angmom[ib],
                );
                let mut c = mx::quatvec(&self.quat[ib], &mbody);
                for x in c.iter_mut() {
                    *x *= 2.0;
                }
                self.conjqm[ib] = c;
            }
        }
        Ok(())
    }

    fn initial_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        let (dtv, dtf, dtq) = (self.dtv, self.dtf, self.dtq);
        for ib in 0..self.nbody {
            let dtfm = dtf / self.masstotal[ib];
            for d in 0..3 {
                self.vcm[ib][d] += dtfm * self.fcm[ib][d] * self.fflag[ib][d];
            }
            for d in 0..3 {
                self.xcm[ib][d] += dtv * self.vcm[ib][d];
            }
            match self.kind {
                Kind::Rigid => {
                    for d in 0..3 {
                        self.angmom[ib][d] += dtf * self.torque[ib][d] * self.tflag[ib][d];
                    }
                    self.omega[ib] = self.omega_of(ib);
                    let (am, inr) = (self.angmom[ib], self.inertia[ib]);
                    mx::richardson(&mut self.quat[ib], &am, &mut self.omega[ib], &inr, dtq);
                    let (ex, ey, ez) = mx::q_to_exyz(&self.quat[ib]);
                    self.ex[ib] = ex;
                    self.ey[ib] = ey;
                    self.ez[ib] = ez;
                }
                Kind::Nve | Kind::Meso => {
                    self.kick_conjqm(ib);
                    let inr = self.inertia[ib];
                    let (p, q) = (&mut self.conjqm[ib], &mut self.quat[ib]);
                    mx::no_squish_rotate(3, p, q, &inr, dtq);
                    mx::no_squish_rotate(2, p, q, &inr, dtq);
                    mx::no_squish_rotate(1, p, q, &inr, dtv);
                    mx::no_squish_rotate(2, p, q, &inr, dtq);
                    mx::no_squish_rotate(3, p, q, &inr, dtq);
                    let (ex, ey, ez) = mx::q_to_exyz(&self.quat[ib]);
                    self.ex[ib] = ex;
                    self.ey[ib] = ey;
                    self.ez[ib] = ez;
                    self.conjqm_to_omega(ib);
                }
            }
        }
        self.evflag = self.thermo_virial && crate::engine::run::needs_ev(sim);
        if self.evflag {
            self.virial = [0.0; 6];
        }
        self.set_xv(sim);
        Ok(())
    }

    fn final_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        self.atom.sync(&sim.atoms, |_| BodyAtom::NONE);
        self.forces_and_torques(sim);
        let dtf = self.dtf;
        for ib in 0..self.nbody {
            let dtfm = dtf / self.masstotal[ib];
            for d in 0..3 {
                self.vcm[ib][d] += dtfm * self.fcm[ib][d] * self.fflag[ib][d];
            }
            match self.kind {
                Kind::Rigid => {
                    for d in 0..3 {
                        self.angmom[ib][d] += dtf * self.torque[ib][d] * self.tflag[ib][d];
                    }
                    self.omega[ib] = self.omega_of(ib);
                }
                Kind::Nve | Kind::Meso => {
                    self.kick_conjqm(ib);
                    self.conjqm_to_omega(ib);
                }
            }
        }
        self.set_v(sim, self.kind == Kind::Meso);
        Ok(())
    }

    /// Degrees of freedom removed from `groupbit` (LAMMPS `FixRigid::dof`): a body
    /// wholly in the group keeps 6 (5 if linear) of its 3N.
    fn dof(&self, sim: &Sim, groupbit: u32) -> f64 {
        if !self.setupflag {
            return 0.0;
        }
        let mut nall = vec![0usize; self.nbody];
        let a = &sim.atoms;
        for i in 0..a.len().min(self.atom.vals.len()) {
            let b = self.atom.vals[i].body;
            if b >= 0 && a.mask[i] & groupbit != 0 {
                nall[b as usize] += 1;
            }
        }
        let mut n = 0i64;
        let mut nlinear = 0;
        if sim.domain.dimension == 2 {
            for ib in 0..self.nbody {
                if nall[ib] == self.nrigid[ib] {
                    n += 2 * nall[ib] as i64 - 3;
                }
            }
            return n as f64;
        }
        for ib in 0..self.nbody {
            if nall[ib] == self.nrigid[ib] {
                n += 3 * nall[ib] as i64 - 6;
                let inr = &self.inertia[ib];
                if inr[0] == 0.0 || inr[1] == 0.0 || inr[2] == 0.0 {
                    n += 1;
                    nlinear += 1;
                }
            }
        }
        self.nlinear.set(nlinear);
        n as f64
    }

    fn dof_warning(&self) -> Option<&'static str> {
        if self.setupflag {
            None
        } else {
            Some("Cannot count rigid body degrees-of-freedom before bodies are fully initialized")
        }
    }

    fn has_scalar(&self) -> bool {
        self.kind != Kind::Meso
    }

    /// Temperature of the bodies' translational and rotational motion (LAMMPS
    /// `FixRigid::compute_scalar`; rigid/nve's `FixRigidNH::compute_scalar` is the
    /// same without thermostat or barostat). rigid/meso has no scalar.
    fn compute_scalar(&mut self, _sim: &mut Sim) -> Result<f64> {
        if self.kind == Kind::Meso {
            bail!("Fix {} does not compute a scalar", self.style);
        }
        let mut t = 0.0;
        for i in 0..self.nbody {
            let (f, v) = (&self.fflag[i], &self.vcm[i]);
            t += self.masstotal[i] * (f[0] * v[0] * v[0] + f[1] * v[1] * v[1] + f[2] * v[2] * v[2]);
            let rot = mx::quat_to_mat(&self.quat[i]);
            let mut wbody = mx::transpose_matvec(&rot, &self.angmom[i]);
            let inr = &self.inertia[i];
            for k in 0..3 {
                if inr[k] == 0.0 {
                    wbody[k] = 0.0;
                } else {
                    wbody[k] /= inr[k];
                }
            }
            let tf = &self.tflag[i];
            t += tf[0] * inr[0] * wbody[0] * wbody[0]
                + tf[1] * inr[1] * wbody[1] * wbody[1]
                + tf[2] * inr[2] * wbody[2] * wbody[2];
        }
        Ok(t * self.tfactor)
    }

    fn extensive(&self) -> bool {
        false
    }

    fn size_array(&self) -> (usize, usize) {
        match self.kind {
            Kind::Meso => (self.nbody, 28),
            _ => (self.nbody, 15),
        }
    }

    /// Per body: xcm, vcm, fcm, torque, image (15 columns); rigid/meso: xcm, vcm,
    /// fcm, quat, omega, torque, inertia, angmom, image (28).
    fn compute_array(&mut self, _sim: &mut Sim, i: usize, j: usize) -> Result<f64> {
        if i >= self.nbody {
            bail!("Fix {} array is accessed out-of-range", self.style);
        }
        let img = &self.imagebody[i];
        Ok(match self.kind {
            Kind::Meso => match j {
                0..=2 => self.xcm[i][j],
                3..=5 => self.vcm[i][j - 3],
                6..=8 => self.fcm[i][j - 6],
                9..=12 => self.quat[i][j - 9],
                13..=15 => self.omega[i][j - 13],
                16..=18 => self.torque[i][j - 16],
                19..=21 => self.inertia[i][j - 19],
                22..=24 => self.angmom[i][j - 22],
                25..=27 => img[j - 25] as f64,
                _ => bail!("Fix {} array is accessed out-of-range", self.style),
            },
            _ => match j {
                0..=2 => self.xcm[i][j],
                3..=5 => self.vcm[i][j - 3],
                6..=8 => self.fcm[i][j - 6],
                9..=11 => self.torque[i][j - 9],
                12..=14 => img[j - 12] as f64,
                _ => bail!("Fix {} array is accessed out-of-range", self.style),
            },
        })
    }

    fn has_enforce2d(&self) -> bool {
        true
    }

    /// Called by fix enforce2d after its post_force: zero the body values that
    /// must be zero in 2d (LAMMPS `FixRigid::enforce2d`).
    fn enforce2d(&mut self) {
        for ib in 0..self.nbody {
            self.xcm[ib][2] = 0.0;
            self.vcm[ib][2] = 0.0;
            self.fcm[ib][2] = 0.0;
            self.torque[ib][0] = 0.0;
            self.torque[ib][1] = 0.0;
            self.angmom[ib][0] = 0.0;
            self.angmom[ib][1] = 0.0;
            self.omega[ib][0] = 0.0;
            self.omega[ib][1] = 0.0;
        }
    }

    fn virial_global(&self) -> bool {
        true
    }

    fn thermo_virial(&self) -> bool {
        self.thermo_virial
    }

    fn set_thermo_virial(&mut self, on: bool) {
        self.thermo_virial = on;
    }

    fn virial(&self) -> Option<[f64; 6]> {
        if self.thermo_virial {
            Some(self.virial)
        } else {
            None
        }
    }

    fn reorder(&mut self, order: &[usize]) {
        self.atom.reorder(order);
    }

    fn grow(&mut self, sim: &Sim) {
        self.atom.sync(&sim.atoms, |_| BodyAtom::NONE);
    }

    // No restart state (as LAMMPS's FixRigid, which prints no "Resetting ... fix
    // info" line): the body of each atom comes from the constructor (molecule IDs
    // and groups are in the restart file), and xcmimage, displace and the bodies
    // are set up again from x, v and the image flags at every run's init (reinit
    // yes), exactly as at the second run of one process.
}

#[cfg(test)]
mod tests {
    use super::super::common::testutil::*;
    use super::*;
    use crate::system::Vec3;

    fn info(style: &str) -> FixInfo {
        FixInfo {
            id: "1".into(),
            style: style.into(),
            group: 0,
            groupbit: 1,
        }
    }

    fn block() -> Sim {
        let mut pts = Vec::new();
        for i in 0..2 {
            for j in 0..2 {
                for k in 0..3 {
                    pts.push((1, [4.0 + i as f64, 4.0 + j as f64, 4.0 + k as f64]));
                }
            }
        }
        let mut sim = sim_with(&pts);
        sim.atoms.mask = vec![1; pts.len()];
        sim.update.dt = 0.01;
        sim
    }

    #[test]
    fn free_body_moves_without_deforming() {
        for kind in [Kind::Rigid, Kind::Nve] {
            let mut sim = block();
            for i in 0..sim.atoms.len() {
                let x = sim.atoms.x[i];
                // spin about z through (4.5, 4.5) plus a drift
                sim.atoms.v[i] = Vec3::new(-(x.y - 4.5) + 0.1, x.x - 4.5, 0.0);
            }
            let mut f = FixRigid::new(&mut sim, &info("rigid"), &words("single"), kind).unwrap();
            f.init(&mut sim).unwrap();
            f.setup_pre_neighbor(&mut sim).unwrap();
            f.setup(&mut sim).unwrap();
            let d01 = (sim.atoms.x[0] - sim.atoms.x[11]).norm();
            for _ in 0..100 {
                f.initial_integrate(&mut sim).unwrap();
                f.final_integrate(&mut sim).unwrap();
            }
            assert!(((sim.atoms.x[0] - sim.atoms.x[11]).norm() - d01).abs() < 1e-12);
            let xcm = f.compute_array(&mut sim, 0, 0).unwrap();
            assert!((xcm - 4.6).abs() < 1e-12, "{xcm}");
            // 12 atoms: 36 - 6 removed
            assert_eq!(f.dof(&sim, 1), 30.0);
        }
    }

    #[test]
    fn bad_arguments() {
        let mut sim = block();
        let msg = |s: &str, sim: &mut Sim| {
            FixRigid::new(sim, &info("rigid"), &words(s), Kind::Rigid)
                .err()
                .unwrap()
                .msg
        };
        assert_eq!(msg("single foo", &mut sim), "Illegal fix rigid command");
        assert_eq!(
            msg("single langevin 1 1 1 1", &mut sim),
            "Fix rigid keyword langevin is not supported by rlmp"
        );
        assert_eq!(
            msg("single force 2 off off off", &mut sim),
            "Numeric index 2 is out of bounds (1-1)"
        );
        assert_eq!(
            msg("molecule", &mut sim),
            "Fix rigid molecule requires atom attribute molecule"
        );
        assert_eq!(
            msg("group 1 nogroup", &mut sim),
            "Could not find fix rigid group ID nogroup"
        );
    }
}
