//! `velocity group create|set|scale|ramp|zero ...` with LAMMPS's RanPark streams
//! (loop all/local/geom), momentum/rotation zeroing and temperature rescaling.

use crate::bail;
use crate::error::Result;
use crate::input::variable::{self, VarKind};
use crate::sim::Sim;
use crate::system::random::RanPark;
use crate::system::{Groups, Vec3};
use crate::util::{inumeric, numeric};

#[derive(Clone, Copy, PartialEq)]
enum Loop {
    All,
    Local,
    Geom,
}

struct Opts {
    gaussian: bool,
    sum: bool,
    mom: bool,
    rot: bool,
    looping: Loop,
    lattice: bool,
    temp: Option<String>,
}

fn options(sim: &Sim, args: &[String]) -> Result<Opts> {
    let mut o = Opts {
        gaussian: false,
        sum: false,
        mom: true,
        rot: false,
        looping: Loop::All,
        lattice: true,
        temp: None,
    };
    let mut i = 0;
    while i < args.len() {
        let kw = args[i].as_str();
        if i + 1 >= args.len() {
            bail!("Illegal velocity {kw} command: missing argument(s)");
        }
        let v = args[i + 1].as_str();
        match kw {
            "dist" => {
                o.gaussian = match v {
                    "uniform" => false,
                    "gaussian" => true,
                    _ => bail!("Unknown velocity dist argument: {v}"),
                }
            }
            "sum" => o.sum = crate::util::logical(v)?,
            "mom" => o.mom = crate::util::logical(v)?,
            "rot" => o.rot = crate::util::logical(v)?,
            "loop" => {
                o.looping = match v {
                    "all" => Loop::All,
                    "local" => Loop::Local,
                    "geom" => Loop::Geom,
                    _ => bail!("Unknown velocity loop argument: {v}"),
                }
            }
            "units" => {
                o.lattice = match v {
                    "box" => false,
                    "lattice" => true,
                    _ => bail!("Unknown velocity units argument: {v}"),
                }
            }
            "temp" => {
                if sim.modify.find_compute(v).is_none() {
                    bail!("Could not find velocity temperature compute ID {v}");
                }
                o.temp = Some(v.to_string());
            }
            "bias" => {
                if crate::util::logical(v)? {
                    bail!("Velocity keyword bias yes is not supported by rlmp");
                }
            }
            "rigid" => bail!("Velocity keyword rigid is not supported by rlmp"),
            _ => bail!("Illegal velocity command: unknown keyword {kw}"),
        }
        i += 2;
    }
    Ok(o)
}

/// The `velocity` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() < 2 {
        bail!("Illegal velocity command: missing argument(s)");
    }
    if !sim.domain.box_exist {
        bail!("Velocity command before simulation box is defined\nFor more information see https://docs.lammps.org/err0033");
    }
    if sim.atoms.is_empty() {
        bail!("Velocity command with no atoms existing");
    }
    sim.atoms.check_mass()?;
    let Some(g) = sim.groups.find(&args[0]) else {
        bail!("Could not find velocity group ID {}", args[0]);
    };
    let bit = Groups::bit(g);
    let style = args[1].as_str();
    let nfixed = match style {
        "create" => 4,
        "set" => 5,
        "scale" => 3,
        "ramp" => 8,
        "zero" => 3,
        _ => bail!("Unknown velocity style {style}"),
    };
    if args.len() < nfixed {
        bail!("Illegal velocity {style} command: missing argument(s)");
    }
    let o = options(sim, &args[nfixed..])?;
    match style {
        "create" => {
            let t = numeric(&args[2])?;
            let seed = inumeric(&args[3])?;
            create(sim, g, bit, t, seed, &o)
        }
        "set" => set(sim, bit, &args[2..5], &o),
        "scale" => {
            let t = numeric(&args[2])?;
            let told = temperature(sim, g, bit, &o)?;
            rescale(sim, bit, told, t)
        }
        "ramp" => ramp(sim, bit, &args[2..8], &o),
        _ => match args[2].as_str() {
            "linear" => zero_momentum(sim, bit),
            "angular" => zero_rotation(sim, bit),
            z => bail!("Unknown velocity zero argument: {z}"),
        },
    }
}

fn create(sim: &mut Sim, g: usize, bit: u32, t_desired: f64, seed: i64, o: &Opts) -> Result<()> {
    if seed <= 0 || seed > i32::MAX as i64 {
        bail!("Illegal velocity create seed argument: {seed}");
    }
    let vhold = if o.sum {
        Some(sim.atoms.v.clone())
    } else {
        None
    };
    let dim3 = sim.domain.dimension == 3;
    let draw = |r: &mut RanPark| -> [f64; 3] {
        if o.gaussian {
            [r.gaussian(), r.gaussian(), r.gaussian()]
        } else {
            [r.uniform() - 0.5, r.uniform() - 0.5, r.uniform() - 0.5]
        }
    };
    let n = sim.atoms.len();
    let assign = |sim: &mut Sim, i: usize, v: [f64; 3]| {
        let factor = 1.0 / sim.atoms.mass_of(i).sqrt();
        sim.atoms.v[i].x = v[0] * factor;
        sim.atoms.v[i].y = v[1] * factor;
        sim.atoms.v[i].z = if dim3 { v[2] * factor } else { 0.0 };
    };
    match o.looping {
        Loop::All => {
            let natoms = n as i64;
            let mut tags: Vec<i64> = sim.atoms.tag.clone();
            tags.sort_unstable();
            if tags.first() != Some(&1) || tags.last() != Some(&natoms) {
                bail!("Atom IDs must be consecutive for velocity create loop all");
            }
            let mut rng = RanPark::new(seed)?;
            for tag in 1..=natoms {
                let v = draw(&mut rng);
                if let Some(i) = sim.atoms.index_of(tag) {
                    if sim.atoms.mask[i] & bit != 0 {
                        assign(sim, i, v);
                    }
                }
            }
        }
        Loop::Local => {
            let mut rng = RanPark::new(seed)?;
            for _ in 0..100 {
                rng.uniform();
            }
            for i in 0..n {
                if sim.atoms.mask[i] & bit != 0 {
                    let v = draw(&mut rng);
                    assign(sim, i, v);
                }
            }
        }
        Loop::Geom => {
            let mut rng = RanPark::new(1)?;
            for i in 0..n {
                if sim.atoms.mask[i] & bit != 0 {
                    let x = sim.atoms.x[i];
                    rng.reset(seed as i32, &[x.x, x.y, x.z]);
                    let v = draw(&mut rng);
                    assign(sim, i, v);
                }
            }
        }
    }
    if o.mom {
        zero_momentum(sim, bit)?;
    }
    if o.rot {
        zero_rotation(sim, bit)?;
    }
    let t = temperature(sim, g, bit, o)?;
    rescale(sim, bit, t, t_desired)?;
    if let Some(vh) = vhold {
        for i in 0..n {
            if sim.atoms.mask[i] & bit != 0 {
                sim.atoms.v[i] += vh[i];
            }
        }
    }
    Ok(())
}

/// Temperature of the group as LAMMPS's compute temp gives it (or the `temp` compute).
fn temperature(sim: &mut Sim, g: usize, bit: u32, o: &Opts) -> Result<f64> {
    if let Some(id) = &o.temp {
        let k = crate::styles::modify::compute_index(sim, id)?;
        if sim.modify.computes[k].info.group != g {
            sim.warning("Mismatch between velocity and compute groups");
        }
        return crate::styles::modify::with_compute(sim, k, |c, s| {
            c.init(s)?;
            c.scalar(s)
        });
    }
    use crate::styles::compute::temp;
    let t = temp::sum_mv2(sim, bit);
    let count = crate::styles::compute::group_count(sim, bit);
    let dim = sim.domain.dimension as f64;
    let dof = temp::dof_of(sim, bit, dim);
    temp::dof_warnings(sim);
    if dof < 0.0 && count > 0 {
        bail!("Temperature compute degrees of freedom < 0");
    }
    let tfactor = if dof > 0.0 {
        sim.units.mvv2e / (dof * sim.units.boltz)
    } else {
        0.0
    };
    Ok(t * tfactor)
}

fn rescale(sim: &mut Sim, bit: u32, t_old: f64, t_new: f64) -> Result<()> {
    if t_old == 0.0 {
        bail!("Attempting to rescale a 0.0 temperature");
    }
    let factor = (t_new / t_old).sqrt();
    for i in 0..sim.atoms.len() {
        if sim.atoms.mask[i] & bit != 0 {
            sim.atoms.v[i] *= factor;
        }
    }
    Ok(())
}

fn group_mass(sim: &Sim, bit: u32) -> (f64, usize) {
    let a = &sim.atoms;
    let mut m = 0.0;
    let mut n = 0;
    for i in 0..a.len() {
        if a.mask[i] & bit != 0 {
            m += a.mass_of(i);
            n += 1;
        }
    }
    (m, n)
}

/// Group centre-of-mass velocity (LAMMPS `Group::vcm`).
pub fn group_vcm(sim: &Sim, bit: u32, masstotal: f64) -> Vec3 {
    let a = &sim.atoms;
    let mut p = [0.0; 3];
    for i in 0..a.len() {
        if a.mask[i] & bit != 0 {
            let m = a.mass_of(i);
            p[0] += a.v[i].x * m;
            p[1] += a.v[i].y * m;
            p[2] += a.v[i].z * m;
        }
    }
    if masstotal > 0.0 {
        for c in p.iter_mut() {
            *c /= masstotal;
        }
    }
    Vec3::new(p[0], p[1], p[2])
}

/// Group centre of mass with unwrapped coordinates (LAMMPS `Group::xcm`).
pub fn group_xcm(sim: &Sim, bit: u32, masstotal: f64) -> Vec3 {
    let a = &sim.atoms;
    let mut c = [0.0; 3];
    for i in 0..a.len() {
        if a.mask[i] & bit != 0 {
            let m = a.mass_of(i);
            let u = sim.domain.unmap(&a.x[i], &a.image[i]);
            c[0] += u.x * m;
            c[1] += u.y * m;
            c[2] += u.z * m;
        }
    }
    if masstotal > 0.0 {
        for v in c.iter_mut() {
            *v /= masstotal;
        }
    }
    Vec3::new(c[0], c[1], c[2])
}

fn zero_momentum(sim: &mut Sim, bit: u32) -> Result<()> {
    let (masstotal, count) = group_mass(sim, bit);
    if count == 0 {
        bail!("Cannot zero momentum of no atoms");
    }
    let vcm = group_vcm(sim, bit, masstotal);
    for i in 0..sim.atoms.len() {
        if sim.atoms.mask[i] & bit != 0 {
            sim.atoms.v[i] -= vcm;
        }
    }
    Ok(())
}

fn zero_rotation(sim: &mut Sim, bit: u32) -> Result<()> {
    let (masstotal, count) = group_mass(sim, bit);
    if count == 0 {
        bail!("Cannot zero momentum of no atoms");
    }
    let xcm = group_xcm(sim, bit, masstotal);
    let a = &sim.atoms;
    let mut l = [0.0; 3];
    let mut ine = [[0.0; 3]; 3];
    for i in 0..a.len() {
        if a.mask[i] & bit == 0 {
            continue;
        }
        let u = sim.domain.unmap(&a.x[i], &a.image[i]);
        let (dx, dy, dz) = (u.x - xcm.x, u.y - xcm.y, u.z - xcm.z);
        let m = a.mass_of(i);
        let v = a.v[i];
        l[0] += m * (dy * v.z - dz * v.y);
        l[1] += m * (dz * v.x - dx * v.z);
        l[2] += m * (dx * v.y - dy * v.x);
        ine[0][0] += m * (dy * dy + dz * dz);
        ine[1][1] += m * (dx * dx + dz * dz);
        ine[2][2] += m * (dx * dx + dy * dy);
        ine[0][1] -= m * dx * dy;
        ine[1][2] -= m * dy * dz;
        ine[0][2] -= m * dx * dz;
    }
    ine[1][0] = ine[0][1];
    ine[2][1] = ine[1][2];
    ine[2][0] = ine[0][2];
    let w = omega(&l, &ine);
    let n = sim.atoms.len();
    for i in 0..n {
        if sim.atoms.mask[i] & bit == 0 {
            continue;
        }
        let u = sim.domain.unmap(&sim.atoms.x[i], &sim.atoms.image[i]);
        let (dx, dy, dz) = (u.x - xcm.x, u.y - xcm.y, u.z - xcm.z);
        let v = &mut sim.atoms.v[i];
        v.x -= w[1] * dz - w[2] * dy;
        v.y -= w[2] * dx - w[0] * dz;
        v.z -= w[0] * dy - w[1] * dx;
    }
    Ok(())
}

/// Angular velocity from angular momentum and inertia tensor (LAMMPS `Group::omega`).
pub fn omega(l: &[f64; 3], i: &[[f64; 3]; 3]) -> [f64; 3] {
    const EPSILON: f64 = 1.0e-6;
    let det =
        i[0][0] * i[1][1] * i[2][2] + i[0][1] * i[1][2] * i[2][0] + i[0][2] * i[1][0] * i[2][1]
            - i[0][0] * i[1][2] * i[2][1]
            - i[0][1] * i[1][0] * i[2][2]
            - i[2][0] * i[1][1] * i[0][2];
    if det > EPSILON {
        let mut inv = [[0.0; 3]; 3];
        inv[0][0] = i[1][1] * i[2][2] - i[1][2] * i[2][1];
        inv[0][1] = -(i[0][1] * i[2][2] - i[0][2] * i[2][1]);
        inv[0][2] = i[0][1] * i[1][2] - i[0][2] * i[1][1];
        inv[1][0] = -(i[1][0] * i[2][2] - i[1][2] * i[2][0]);
        inv[1][1] = i[0][0] * i[2][2] - i[0][2] * i[2][0];
        inv[1][2] = -(i[0][0] * i[1][2] - i[0][2] * i[1][0]);
        inv[2][0] = i[1][0] * i[2][1] - i[1][1] * i[2][0];
        inv[2][1] = -(i[0][0] * i[2][1] - i[0][1] * i[2][0]);
        inv[2][2] = i[0][0] * i[1][1] - i[0][1] * i[1][0];
        for r in inv.iter_mut() {
            for c in r.iter_mut() {
                *c /= det;
            }
        }
        let mut w = [0.0; 3];
        for k in 0..3 {
            w[k] = inv[k][0] * l[0] + inv[k][1] * l[1] + inv[k][2] * l[2];
        }
        return w;
    }
    // (Nearly) singular inertia: diagonalize, drop tiny principal moments.
    // LAMMPS's Group::omega sorts the moments decreasing
    let Some((mut idiag, ev)) = crate::styles::fix::rigid_math::jacobi3(i, false) else {
        return [0.0; 3];
    };
    let ex = [ev[0][0], ev[1][0], ev[2][0]];
    let ey = [ev[0][1], ev[1][1], ev[2][1]];
    let mut ez = [ev[0][2], ev[1][2], ev[2][2]];
    let cr = [
        ex[1] * ey[2] - ex[2] * ey[1],
        ex[2] * ey[0] - ex[0] * ey[2],
        ex[0] * ey[1] - ex[1] * ey[0],
    ];
    if cr[0] * ez[0] + cr[1] * ez[1] + cr[2] * ez[2] < 0.0 {
        ez = [-ez[0], -ez[1], -ez[2]];
    }
    let max = idiag[0].max(idiag[1]).max(idiag[2]);
    for d in idiag.iter_mut() {
        if *d < EPSILON * max {
            *d = 0.0;
        }
    }
    let proj = |e: &[f64; 3], d: f64| {
        if d == 0.0 {
            0.0
        } else {
            (l[0] * e[0] + l[1] * e[1] + l[2] * e[2]) / d
        }
    };
    let wb = [
        proj(&ex, idiag[0]),
        proj(&ey, idiag[1]),
        proj(&ez, idiag[2]),
    ];
    [
        wb[0] * ex[0] + wb[1] * ey[0] + wb[2] * ez[0],
        wb[0] * ex[1] + wb[1] * ey[1] + wb[2] * ez[1],
        wb[0] * ex[2] + wb[1] * ey[2] + wb[2] * ez[2],
    ]
}

enum Comp {
    Null,
    Const(f64),
    Equal(f64),
    Atom(Vec<f64>),
}

fn set(sim: &mut Sim, bit: u32, a: &[String], o: &Opts) -> Result<()> {
    let spacing = sim.lattice.spacing();
    let mut comps = Vec::with_capacity(3);
    for d in 0..3 {
        let s = a[d].as_str();
        let c = if s == "NULL" {
            Comp::Null
        } else if let Some(name) = s.strip_prefix("v_") {
            match variable::kind(sim, name) {
                None => bail!("Variable name {name} for velocity set does not exist"),
                Some(VarKind::Equal) => Comp::Equal(variable::evaluate_equal(sim, name)?),
                Some(VarKind::Atom) => Comp::Atom(variable::evaluate_atom(sim, name, bit)?),
                Some(VarKind::Text) => bail!("Variable {name} for velocity set is invalid style"),
            }
        } else {
            let scale = if o.lattice { spacing[d] } else { 1.0 };
            Comp::Const(numeric(s)? * scale)
        };
        comps.push(c);
    }
    if sim.domain.dimension == 2 {
        match &comps[2] {
            Comp::Const(v) if *v != 0.0 => {
                bail!("Cannot set non-zero z velocity for 2d simulation")
            }
            Comp::Equal(_) | Comp::Atom(_) => {
                bail!("Cannot set variable z velocity for 2d simulation")
            }
            _ => {}
        }
    }
    for i in 0..sim.atoms.len() {
        if sim.atoms.mask[i] & bit == 0 {
            continue;
        }
        for (d, c) in comps.iter().enumerate() {
            let val = match c {
                Comp::Null => continue,
                Comp::Const(v) | Comp::Equal(v) => *v,
                Comp::Atom(v) => v[i],
            };
            if o.sum {
                sim.atoms.v[i][d] += val;
            } else {
                sim.atoms.v[i][d] = val;
            }
        }
    }
    Ok(())
}

fn dim_of(s: &str, prefix: &str) -> Result<usize> {
    match s.strip_prefix(prefix) {
        Some("x") => Ok(0),
        Some("y") => Ok(1),
        Some("z") => Ok(2),
        _ => bail!("Illegal velocity ramp argument: {s}"),
    }
}

fn ramp(sim: &mut Sim, bit: u32, a: &[String], o: &Opts) -> Result<()> {
    let scale = if o.lattice {
        sim.lattice.spacing()
    } else {
        Vec3::new(1.0, 1.0, 1.0)
    };
    let vd = dim_of(&a[0], "v")?;
    if vd == 2 && sim.domain.dimension == 2 {
        bail!("Velocity ramp in z for a 2d problem");
    }
    let v_lo = scale[vd] * numeric(&a[1])?;
    let v_hi = scale[vd] * numeric(&a[2])?;
    let cd = dim_of(&a[3], "")?;
    let c_lo = scale[cd] * numeric(&a[4])?;
    let c_hi = scale[cd] * numeric(&a[5])?;
    for i in 0..sim.atoms.len() {
        if sim.atoms.mask[i] & bit == 0 {
            continue;
        }
        let mut fraction = (sim.atoms.x[i][cd] - c_lo) / (c_hi - c_lo);
        fraction = fraction.max(0.0);
        fraction = fraction.min(1.0);
        let vramp = v_lo + fraction * (v_hi - v_lo);
        if o.sum {
            sim.atoms.v[i][vd] += vramp;
        } else {
            sim.atoms.v[i][vd] = vramp;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::output::{console::Console, Output};
    use crate::sim::Sim;

    fn run(sim: &mut Sim, line: &str) {
        let w: Vec<String> = line.split_whitespace().map(String::from).collect();
        let f = crate::commands::lookup(&w[0]).unwrap();
        f(sim, &w[1..]).unwrap();
    }

    /// Numbers written by LAMMPS 22 Jul 2025 for the same deck (gaussian, rot yes).
    #[test]
    fn create_matches_lammps() {
        let mut sim = Sim::new(Output::new(Console::silent()));
        for l in [
            "units lj",
            "lattice bcc 1.2 origin 0.1 0.1 0.1",
            "region box block 0 4 0 3 0 5",
            "create_box 3 box",
            "region s sphere 2 1.5 2.5 1.2",
            "create_atoms 1 region s",
            "create_atoms 2 box basis 2 3",
            "mass 1 1.0",
            "mass 2*3 2.0",
            "velocity all create 3.0 4928459 dist gaussian rot yes",
        ] {
            run(&mut sim, l);
        }
        let v = sim.atoms.v[sim.atoms.index_of(1).unwrap()];
        let want = [3.5020482972255498, 2.619922704166301, -0.491089888323163];
        for d in 0..3 {
            assert!(
                (v[d] - want[d]).abs() <= 1e-15 * want[d].abs(),
                "{d}: {}",
                v[d]
            );
        }
        run(&mut sim, "velocity all create 1.0 777 loop local sum yes");
        let v = sim.atoms.v[sim.atoms.index_of(2).unwrap()];
        let want = [2.0560587167709214, -4.290066770893418, -1.3635299915485546];
        for d in 0..3 {
            assert!(
                (v[d] - want[d]).abs() <= 1e-15 * want[d].abs(),
                "{d}: {}",
                v[d]
            );
        }
    }
}
