//! `displace_atoms group style args [units box|lattice]` with LAMMPS's styles (its
//! `displace_atoms.cpp`):
//!
//! * `move dx dy dz`: numbers, equal- or atom-style variables (`v_name`);
//! * `ramp ddim dlo dhi cdim clo chi`: displacement along `ddim` ramped linearly with
//!   the coordinate along `cdim`, clamped outside `[clo, chi]`;
//! * `random dx dy dz seed`: each atom by a uniform deviate in `[-d, d)` per dimension
//!   from a Park-Miller generator reseeded from the seed and the atom's own coordinates
//!   (`RanPark::reset(seed, x)`), so the result does not depend on the atom order;
//! * `rotate Px Py Pz Rx Ry Rz theta`: rotation by `theta` degrees (right-hand rule)
//!   about the axis R through P; the atoms are unwrapped with their image flags first
//!   and their image flags cleared.
//!
//! Lengths are lattice spacings by default (`units lattice`); the rotation axis and
//! angle are not scaled. In 2d nothing moves along z. Afterwards every atom is remapped
//! into the periodic box (image flags updated) and shrink-wrapped faces are reset.

use crate::bail;
use crate::error::Result;
use crate::input::variable::{self, VarKind};
use crate::sim::Sim;
use crate::system::random::RanPark;
use crate::system::Vec3;
use crate::util::numeric;

/// The `displace_atoms` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Displace_atoms command before simulation box is defined\nFor more information see https://docs.lammps.org/err0033");
    }
    if args.len() < 2 {
        bail!("Illegal displace_atoms command: missing argument(s)");
    }
    sim.message("Displacing atoms ...");
    let Some(g) = sim.groups.find(&args[0]) else {
        // sic: LAMMPS's own wording
        bail!("Could not find display_atoms group {}", args[0]);
    };
    let bit = crate::system::Groups::bit(g);
    let nfixed = match args[1].as_str() {
        "move" => 5,
        "ramp" => 8,
        "random" => 6,
        "rotate" => 9,
        o => bail!("Unknown displace_atoms keyword {o}"),
    };
    if args.len() < nfixed {
        bail!("Illegal displace_atoms command: missing argument(s)");
    }
    let lattice = options(&args[nfixed..])?;
    let scale = if lattice {
        sim.lattice.spacing()
    } else {
        Vec3::new(1.0, 1.0, 1.0)
    };
    let a = &args[2..];
    match args[1].as_str() {
        "move" => move_by(sim, bit, a, scale)?,
        "ramp" => ramp(sim, bit, a, scale)?,
        "random" => random(sim, bit, a, scale)?,
        _ => rotate(sim, bit, a, scale)?,
    }
    // remap() rather than pbc(): atoms may have moved many box lengths
    let n = sim.atoms.len();
    for i in 0..n {
        let (x, img) = (&mut sim.atoms.x[i], &mut sim.atoms.image[i]);
        sim.domain.remap(x, img)?;
    }
    crate::engine::build::reset_box(sim)?;
    Ok(())
}

/// The trailing `units box|lattice` keyword; true for lattice units (the default).
fn options(args: &[String]) -> Result<bool> {
    let mut lattice = true;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "units" => {
                let Some(v) = args.get(i + 1) else {
                    bail!("Illegal displace_atoms units command: missing argument(s)");
                };
                lattice = match v.as_str() {
                    "box" => false,
                    "lattice" => true,
                    o => bail!("Unknown displace_atoms units argument {o}"),
                };
                i += 2;
            }
            o => bail!("Unknown displace_atoms keyword {o}"),
        }
    }
    Ok(lattice)
}

/// `x`, `y` or `z` as a dimension index.
fn ramp_dim(s: &str) -> Result<usize> {
    match s {
        "x" => Ok(0),
        "y" => Ok(1),
        "z" => Ok(2),
        o => bail!("Unknown displace_atoms ramp dimension {o}"),
    }
}

fn no_z_in_2d(sim: &Sim) -> Result<()> {
    if sim.domain.dimension == 2 {
        bail!("Must not displace atoms in z-direction with 2d system");
    }
    Ok(())
}

/// `move dx dy dz` (a = [dx, dy, dz]).
fn move_by(sim: &mut Sim, bit: u32, a: &[String], scale: Vec3) -> Result<()> {
    let n = sim.atoms.len();
    let dims = if sim.domain.dimension == 3 { 3 } else { 2 };
    for d in 0..dims {
        let s = &a[d];
        let delta: Vec<f64> = if let Some(name) = s.strip_prefix("v_") {
            match variable::kind(sim, name) {
                None => bail!("Variable name {name} for displace_atoms does not exist"),
                Some(VarKind::Equal) => vec![scale[d] * variable::evaluate_equal(sim, name)?; n],
                Some(VarKind::Atom) => variable::evaluate_atom(sim, name, bit)?
                    .iter()
                    .map(|x| scale[d] * x)
                    .collect(),
                Some(VarKind::Text) => {
                    bail!("Variable {name} for displace_atoms is invalid style")
                }
            }
        } else {
            vec![scale[d] * numeric(s)?; n]
        };
        for i in 0..n {
            if sim.atoms.mask[i] & bit != 0 {
                sim.atoms.x[i][d] += delta[i];
            }
        }
    }
    Ok(())
}

/// `ramp ddim dlo dhi cdim clo chi` (a = those six).
fn ramp(sim: &mut Sim, bit: u32, a: &[String], scale: Vec3) -> Result<()> {
    let ddim = ramp_dim(&a[0])?;
    if ddim == 2 {
        no_z_in_2d(sim)?;
    }
    let dlo = scale[ddim] * numeric(&a[1])?;
    let dhi = scale[ddim] * numeric(&a[2])?;
    let cdim = ramp_dim(&a[3])?;
    let clo = scale[cdim] * numeric(&a[4])?;
    let chi = scale[cdim] * numeric(&a[5])?;
    for i in 0..sim.atoms.len() {
        if sim.atoms.mask[i] & bit == 0 {
            continue;
        }
        let mut fraction = (sim.atoms.x[i][cdim] - clo) / (chi - clo);
        // C's MAX/MIN macros: a NaN fraction (clo == chi at the atom) becomes 0
        fraction = if fraction > 0.0 { fraction } else { 0.0 };
        fraction = if fraction < 1.0 { fraction } else { 1.0 };
        sim.atoms.x[i][ddim] += dlo + fraction * (dhi - dlo);
    }
    Ok(())
}

/// `random dx dy dz seed` (a = those four).
fn random(sim: &mut Sim, bit: u32, a: &[String], scale: Vec3) -> Result<()> {
    let dx = scale.x * numeric(&a[0])?;
    let dy = scale.y * numeric(&a[1])?;
    let dz = scale.z * numeric(&a[2])?;
    let seed = crate::util::inumeric32(&a[3])?;
    if seed <= 0 {
        bail!("Illegal displace_atoms random seed {}", a[3]);
    }
    if dz != 0.0 {
        no_z_in_2d(sim)?;
    }
    let mut rng = RanPark::new(seed)?;
    for i in 0..sim.atoms.len() {
        if sim.atoms.mask[i] & bit == 0 {
            continue;
        }
        let x = &mut sim.atoms.x[i];
        rng.reset(seed as i32, &[x.x, x.y, x.z]);
        x.x += dx * 2.0 * (rng.uniform() - 0.5);
        x.y += dy * 2.0 * (rng.uniform() - 0.5);
        x.z += dz * 2.0 * (rng.uniform() - 0.5);
    }
    Ok(())
}

/// `rotate Px Py Pz Rx Ry Rz theta` (a = those seven): x = P + C + A cos(theta) +
/// B sin(theta), with D = x - P, C = (D.r) r the part along the unit axis r, A = D - C
/// and B = r x A.
fn rotate(sim: &mut Sim, bit: u32, a: &[String], scale: Vec3) -> Result<()> {
    let dim = sim.domain.dimension;
    let point = Vec3::new(
        scale.x * numeric(&a[0])?,
        scale.y * numeric(&a[1])?,
        scale.z * numeric(&a[2])?,
    );
    let axis = [numeric(&a[3])?, numeric(&a[4])?, numeric(&a[5])?];
    let theta = numeric(&a[6])?;
    if dim == 2 && (axis[0] != 0.0 || axis[1] != 0.0) {
        bail!("Invalid displace_atoms rotate axis for 2d system");
    }
    let len = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    if len == 0.0 {
        bail!("Zero length rotation vector with displace_atoms");
    }
    let r = [axis[0] / len, axis[1] / len, axis[2] / len];
    // LAMMPS's DEG2RAD constant times theta (not PI*theta/180: differs in the last bit)
    const DEG2RAD: f64 = std::f64::consts::PI / 180.0;
    let angle = DEG2RAD * theta;
    let (cosine, sine) = (angle.cos(), angle.sin());
    for i in 0..sim.atoms.len() {
        if sim.atoms.mask[i] & bit == 0 {
            continue;
        }
        // unwrapped coordinates, image flags cleared
        let x = sim.domain.unmap(&sim.atoms.x[i], &sim.atoms.image[i]);
        sim.atoms.image[i] = [0; 3];
        let (c, disp) = crate::util::rotate_about_axis(
            [x.x, x.y, x.z],
            [point.x, point.y, point.z],
            r,
            cosine,
            sine,
        );
        let xi = &mut sim.atoms.x[i];
        xi.x = point.x + c[0] + disp[0];
        xi.y = point.y + c[1] + disp[1];
        xi.z = if dim == 3 {
            point.z + c[2] + disp[2]
        } else {
            x.z
        };
    }
    Ok(())
}
