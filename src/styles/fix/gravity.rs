//! `fix ID group gravity magnitude vector|spherical|chute args [disable]` (LAMMPS
//! `FixGravity`): add `m * acc` to each atom's force. Any number may be an equal-style
//! variable, re-evaluated every step.

use super::common::{resolve_var, Arg, VarErrors};
use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::input::variable;
use crate::sim::Sim;

const VAR_ERRORS: VarErrors = VarErrors {
    missing: "Variable name for fix gravity does not exist",
    invalid: "Variable for fix gravity is invalid style",
};

/// How the direction is given.
#[derive(Debug, Clone, PartialEq)]
enum Style {
    /// `chute angle`: phi = 0, theta = 180 - angle.
    Chute(Arg),
    /// `spherical phi theta` (degrees).
    Spherical(Arg, Arg),
    /// `vector x y z` (normalized; x and y only in 2d).
    Vector(Arg, Arg, Arg),
}

/// Uniform gravitational acceleration.
pub struct FixGravity {
    groupbit: u32,
    magnitude: Arg,
    style: Style,
    /// `disable`: compute the acceleration but add no force.
    disable: bool,
    /// Current acceleration.
    acc: [f64; 3],
    egrav: f64,
}

/// Factory for `fix ID group gravity ...`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.len() < 2 {
        bail!("Illegal fix gravity command");
    }
    let magnitude = Arg::parse(&args[0])?;
    let (style, mut i) = match args[1].as_str() {
        "chute" => {
            if args.len() < 3 {
                bail!("Illegal fix gravity command");
            }
            (Style::Chute(Arg::parse(&args[2])?), 3)
        }
        "spherical" => {
            if args.len() < 4 {
                bail!("Illegal fix gravity command");
            }
            (
                Style::Spherical(Arg::parse(&args[2])?, Arg::parse(&args[3])?),
                4,
            )
        }
        "vector" => {
            if args.len() < 5 {
                bail!("Illegal fix gravity command");
            }
            (
                Style::Vector(
                    Arg::parse(&args[2])?,
                    Arg::parse(&args[3])?,
                    Arg::parse(&args[4])?,
                ),
                5,
            )
        }
        _ => bail!("Illegal fix gravity command"),
    };
    let mut disable = false;
    while i < args.len() {
        if args[i] == "disable" {
            disable = true;
            i += 1;
        } else {
            bail!("Illegal fix gravity command");
        }
    }
    let mut fix = FixGravity {
        groupbit: info.groupbit,
        magnitude,
        style,
        disable,
        acc: [0.0; 3],
        egrav: 0.0,
    };
    if !fix.has_vars() {
        fix.set_acceleration(sim)?;
    }
    Ok(Box::new(fix))
}

impl FixGravity {
    fn args(&self) -> Vec<&Arg> {
        let mut v = vec![&self.magnitude];
        match &self.style {
            Style::Chute(a) => v.push(a),
            Style::Spherical(p, t) => v.extend([p, t]),
            Style::Vector(x, y, z) => v.extend([x, y, z]),
        }
        v
    }

    fn has_vars(&self) -> bool {
        self.args().iter().any(|a| a.is_var())
    }

    fn value(sim: &mut Sim, a: &Arg) -> Result<f64> {
        match a {
            Arg::Var(name) => {
                resolve_var(sim, name, false, &VAR_ERRORS)?;
                variable::evaluate_equal(sim, name)
            }
            Arg::Const(v) => Ok(*v),
            Arg::Null => Ok(0.0),
        }
    }

    /// LAMMPS `set_acceleration()`: direction from the style, times the magnitude.
    fn set_acceleration(&mut self, sim: &mut Sim) -> Result<()> {
        let magnitude = Self::value(sim, &self.magnitude)?;
        let degree2rad = std::f64::consts::PI / 180.0;
        let dim3 = sim.domain.dimension == 3;
        let angles = |theta: f64, phi: f64| {
            let (t, p) = (degree2rad * theta, degree2rad * phi);
            if dim3 {
                [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
            } else {
                [t.sin(), t.cos(), 0.0]
            }
        };
        let grav = match self.style.clone() {
            Style::Chute(vert) => angles(180.0 - Self::value(sim, &vert)?, 0.0),
            Style::Spherical(p, t) => {
                let phi = Self::value(sim, &p)?;
                angles(Self::value(sim, &t)?, phi)
            }
            Style::Vector(x, y, z) => {
                let (x, y, z) = (
                    Self::value(sim, &x)?,
                    Self::value(sim, &y)?,
                    Self::value(sim, &z)?,
                );
                if dim3 {
                    let len = (x * x + y * y + z * z).sqrt();
                    [x / len, y / len, z / len]
                } else {
                    let len = (x * x + y * y).sqrt();
                    [x / len, y / len, 0.0]
                }
            }
        };
        self.acc = [
            magnitude * grav[0],
            magnitude * grav[1],
            magnitude * grav[2],
        ];
        Ok(())
    }
}

impl Fix for FixGravity {
    fn stability(&self, _sim: &Sim, info: &FixInfo, out: &mut crate::engine::stability::Info) {
        if !self.disable {
            let [x, y, z] = self.acc;
            out.add_accel(
                (x * x + y * y + z * z).sqrt(),
                format!("fix {} gravity", info.id),
            );
        }
    }

    fn mask(&self) -> u32 {
        mask::POST_FORCE
    }

    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        for a in self.args() {
            if let Arg::Var(name) = a {
                resolve_var(sim, name, false, &VAR_ERRORS)?;
            }
        }
        Ok(())
    }

    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        self.post_force(sim)
    }

    fn post_force(&mut self, sim: &mut Sim) -> Result<()> {
        if self.has_vars() {
            self.set_acceleration(sim)?;
        }
        if self.disable {
            return Ok(());
        }
        let [xacc, yacc, zacc] = self.acc;
        let mut egrav = 0.0;
        let a = &mut sim.atoms;
        let (mass, g) = (&a.mass, self.groupbit);
        // zipped columns (no index checks per atom), in atom order
        let atoms = a.mask.iter().zip(&a.typ).zip(&a.x).zip(a.f.iter_mut());
        for (((&m, &t), x), f) in atoms {
            if m & g != 0 {
                let massone = mass[t as usize];
                f[0] += massone * xacc;
                f[1] += massone * yacc;
                f[2] += massone * zacc;
                egrav -= massone * (xacc * x[0] + yacc * x[1] + zacc * x[2]);
            }
        }
        self.egrav = egrav;
        Ok(())
    }

    fn has_scalar(&self) -> bool {
        true
    }

    fn compute_scalar(&mut self, _sim: &mut Sim) -> Result<f64> {
        Ok(self.egrav)
    }

    fn energy(&mut self, _sim: &mut Sim) -> Result<f64> {
        Ok(self.egrav)
    }

    fn energy_global(&self) -> bool {
        true
    }

    fn respa_support(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::super::common::testutil::*;
    use super::*;
    use crate::system::Vec3;

    fn run(sim: &mut Sim, s: &str) -> (Vec3, f64) {
        let info = FixInfo {
            id: "1".into(),
            style: "gravity".into(),
            group: 0,
            groupbit: 1,
        };
        let mut f = create(sim, &info, &words(s)).unwrap();
        sim.atoms.force_clear();
        f.setup(sim).unwrap();
        (sim.atoms.f[0], f.compute_scalar(sim).unwrap())
    }

    #[test]
    fn styles_3d_and_2d() {
        let mut sim = sim_with(&[(2, [1.0, 2.0, 3.0])]);
        let (f, e) = run(&mut sim, "9.8 vector 0 0 -2");
        assert!((f - Vec3::new(0.0, 0.0, -19.6)).norm() < 1e-12);
        assert!((e - 2.0 * 9.8 * 3.0).abs() < 1e-12);
        let (f, _) = run(&mut sim, "1 spherical 0 90");
        assert!((f - Vec3::new(2.0, 0.0, 0.0)).norm() < 1e-12);
        let (f, _) = run(&mut sim, "1 chute 90");
        assert!((f - Vec3::new(2.0, 0.0, 0.0)).norm() < 1e-12);
        sim.domain.dimension = 2;
        let (f, _) = run(&mut sim, "1 vector 3 4 7");
        assert!((f - Vec3::new(1.2, 1.6, 0.0)).norm() < 1e-12);
        let (f, _) = run(&mut sim, "1 spherical 45 0");
        assert!((f - Vec3::new(0.0, 2.0, 0.0)).norm() < 1e-12);
        let (f, e) = run(&mut sim, "1 spherical 45 0 disable");
        assert_eq!((f, e), (Vec3::zeros(), 0.0));
    }

    #[test]
    fn bad_arguments() {
        let mut sim = sim_with(&[]);
        let info = FixInfo {
            id: "1".into(),
            style: "gravity".into(),
            group: 0,
            groupbit: 1,
        };
        for bad in [
            "1",
            "1 vector 0 0",
            "1 chute",
            "1 foo 1 2 3",
            "1 vector 0 0 1 x",
        ] {
            assert!(create(&mut sim, &info, &words(bad)).is_err(), "{bad}");
        }
        let mut f = create(&mut sim, &info, &words("v_g vector 0 0 -1")).unwrap();
        assert_eq!(
            f.init(&mut sim).err().unwrap().msg,
            "Variable name for fix gravity does not exist"
        );
    }
}
