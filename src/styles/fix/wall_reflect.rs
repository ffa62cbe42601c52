//! `fix ID group wall/reflect face arg ... [units box|lattice]` (LAMMPS
//! `FixWallReflect`): flat walls at box faces that reflect atoms crossing them.
//!
//! Each `face` is `xlo xhi ylo yhi zlo zhi`; its `arg` is `EDGE` (the box bound when
//! the fix is created), a number, or `v_name` (an equal-style variable evaluated every
//! step). Numbers and variable values are in lattice units unless `units box`. After
//! the integrators moved the atoms (post_integrate), an atom of the group beyond a wall
//! is put back at its mirror image, `x = 2 coord - x`, and that velocity component
//! changes sign; the walls are applied one after the other in the order given.

use super::common::{resolve_var, VarErrors};
use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::input::variable;
use crate::sim::Sim;
use crate::util;

const VAR_ERRORS: VarErrors = VarErrors {
    missing: "Variable {} for fix wall/reflect does not exist",
    invalid: "Variable {} for fix wall/reflect is invalid style",
};

/// Where one wall sits.
#[derive(Debug, Clone)]
enum Coord {
    /// `EDGE` or a number: a fixed coordinate (already scaled).
    Fixed(f64),
    /// `v_name`: the variable's value times the lattice scale of its dimension.
    Var(String),
}

/// One wall: dimension, side (0 = lo, 1 = hi) and position.
#[derive(Debug, Clone)]
struct Wall {
    dim: usize,
    side: usize,
    coord: Coord,
}

/// Reflecting walls.
pub struct FixWallReflect {
    groupbit: u32,
    walls: Vec<Wall>,
    /// Lattice scale per dimension (1 with `units box`), applied to variable walls.
    scale: [f64; 3],
}

const FACES: [&str; 6] = ["xlo", "xhi", "ylo", "yhi", "zlo", "zhi"];

/// Factory for `fix ID group wall/reflect face arg ... [units box|lattice]`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.is_empty() {
        bail!("Illegal fix wall/reflect command: missing argument(s)");
    }
    let mut walls: Vec<(usize, Option<f64>, Option<String>, bool)> = Vec::new();
    let mut lattice_units = true;
    let mut i = 0;
    while i < args.len() {
        let kw = args[i].as_str();
        if let Some(which) = FACES.iter().position(|f| *f == kw) {
            let Some(val) = args.get(i + 1) else {
                bail!("Illegal fix wall/reflect {kw} command: missing argument(s)");
            };
            if walls.iter().any(|w| w.0 == which) {
                bail!("Wall defined twice in fix wall/reflect command");
            }
            let (dim, side) = (which / 2, which % 2);
            if val == "EDGE" {
                let c = if side == 0 {
                    sim.domain.boxlo[dim]
                } else {
                    sim.domain.boxhi[dim]
                };
                walls.push((which, Some(c), None, true));
            } else if let Some(name) = val.strip_prefix("v_") {
                walls.push((which, None, Some(name.to_string()), false));
            } else {
                walls.push((which, Some(util::numeric(val)?), None, false));
            }
            i += 2;
        } else if kw == "units" {
            let Some(val) = args.get(i + 1) else {
                bail!("Illegal fix wall/reflect units command: missing argument(s)");
            };
            lattice_units = match val.as_str() {
                "box" => false,
                "lattice" => true,
                u => bail!("Unknown fix wall/reflect units argument: {u}"),
            };
            i += 2;
        } else {
            bail!("Unknown fix wall/reflect keyword: {kw}");
        }
    }
    if walls.is_empty() {
        bail!("Illegal fix wall command");
    }
    const DIMS: [&str; 3] = ["x", "y", "z"];
    for w in &walls {
        let dim = w.0 / 2;
        if sim.domain.periodic(dim) {
            bail!(
                "Cannot use fix wall/reflect in periodic dimension {}",
                DIMS[dim]
            );
        }
    }
    if sim.domain.dimension == 2 && walls.iter().any(|w| w.0 >= 4) {
        bail!("Cannot use fix wall/reflect zlo/zhi for a 2d simulation");
    }
    let s = if lattice_units {
        sim.lattice.spacing()
    } else {
        crate::system::Vec3::new(1.0, 1.0, 1.0)
    };
    let scale = [s.x, s.y, s.z];
    let walls = walls
        .into_iter()
        .map(|(which, c, name, edge)| {
            let (dim, side) = (which / 2, which % 2);
            let coord = match (c, name) {
                (_, Some(n)) => Coord::Var(n),
                (Some(c), None) if edge => Coord::Fixed(c),
                (Some(c), None) => Coord::Fixed(c * scale[dim]),
                (None, None) => Coord::Fixed(0.0),
            };
            Wall { dim, side, coord }
        })
        .collect();
    Ok(Box::new(FixWallReflect {
        groupbit: info.groupbit,
        walls,
        scale,
    }))
}

impl Fix for FixWallReflect {
    fn mask(&self) -> u32 {
        mask::POST_INTEGRATE
    }

    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        for w in &self.walls {
            if let Coord::Var(name) = &w.coord {
                resolve_var(sim, name, false, &VAR_ERRORS)?;
            }
        }
        // LAMMPS counts fixes with rigid_flag (the fix rigid family)
        if sim
            .modify
            .fixes
            .iter()
            .any(|s| s.info.style.starts_with("rigid"))
        {
            sim.warning("Should not use reflecting walls with rigid bodies");
        }
        Ok(())
    }

    fn post_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        for w in &self.walls {
            let coord = match &w.coord {
                Coord::Fixed(c) => *c,
                Coord::Var(name) => variable::evaluate_equal(sim, name)? * self.scale[w.dim],
            };
            let (dim, groupbit) = (w.dim, self.groupbit);
            let a = &mut sim.atoms;
            for i in 0..a.len() {
                if a.mask[i] & groupbit == 0 {
                    continue;
                }
                let x = a.x[i][dim];
                let beyond = if w.side == 0 { x < coord } else { x > coord };
                if beyond {
                    a.x[i][dim] = if w.side == 0 {
                        coord + (coord - x)
                    } else {
                        coord - (x - coord)
                    };
                    a.v[i][dim] = -a.v[i][dim];
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::common::testutil::*;
    use super::*;

    fn info() -> FixInfo {
        FixInfo {
            id: "w".into(),
            style: "wall/reflect".into(),
            group: 0,
            groupbit: 1,
        }
    }

    #[test]
    fn reflects_and_checks() {
        let mut sim = sim_with(&[(1, [0.5, 5.0, 5.0]), (1, [9.7, 5.0, 5.0])]);
        sim.domain.boundary[0] = [crate::system::domain::Bound::Fixed; 2];
        sim.lattice.xlattice = 2.0;
        sim.atoms.v[0].x = -1.0;
        sim.atoms.v[1].x = 1.0;
        let mut f = create(&mut sim, &info(), &words("xlo 0.5 xhi EDGE")).unwrap();
        sim.atoms.x[0].x = 0.8; // wall at 1.0 (lattice units)
        sim.atoms.x[1].x = 10.25; // wall at the box face 10
        f.post_integrate(&mut sim).unwrap();
        assert!((sim.atoms.x[0].x - 1.2).abs() < 1e-12);
        assert_eq!(sim.atoms.v[0].x, 1.0);
        assert!((sim.atoms.x[1].x - 9.75).abs() < 1e-12);
        assert_eq!(sim.atoms.v[1].x, -1.0);
        let msg = |s: &str, sim: &mut Sim| create(sim, &info(), &words(s)).err().unwrap().msg;
        assert_eq!(
            msg("ylo 0", &mut sim),
            "Cannot use fix wall/reflect in periodic dimension y"
        );
        assert_eq!(
            msg("xlo 0 xlo 1", &mut sim),
            "Wall defined twice in fix wall/reflect command"
        );
        assert_eq!(
            msg("xlo", &mut sim),
            "Illegal fix wall/reflect xlo command: missing argument(s)"
        );
        assert_eq!(
            msg("xlo 0 foo", &mut sim),
            "Unknown fix wall/reflect keyword: foo"
        );
    }
}
