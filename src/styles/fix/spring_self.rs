//! `fix ID group spring/self K [xyz|xy|xz|yz|x|y|z]` (LAMMPS `FixSpringSelf`): tether
//! each atom to its unwrapped position at the time the fix was defined.

use super::common::{resolve_var, PerAtom, VarErrors};
use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::input::variable;
use crate::sim::Sim;
use crate::system::Vec3;
use crate::util;

const VAR_ERRORS: VarErrors = VarErrors {
    missing: "Variable {} for fix spring/self does not exist",
    invalid: "Variable {} for fix spring/self is invalid style",
};

/// Per-atom harmonic tether.
pub struct FixSpringSelf {
    groupbit: u32,
    /// Spring constant (the last value of `kstr` when it is a variable).
    k: f64,
    /// Equal-style variable for K (2025 syntax `v_K`).
    kstr: Option<String>,
    /// Which components are tethered.
    flags: [bool; 3],
    /// Unwrapped positions at fix creation (0 for atoms outside the group).
    xoriginal: PerAtom<Vec3>,
    espring: f64,
}

/// Factory for `fix ID group spring/self K [dir]`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.is_empty() || args.len() > 2 {
        bail!("Illegal fix spring/self command");
    }
    let (k, kstr) = match args[0].strip_prefix("v_") {
        Some(name) => (0.0, Some(name.to_string())),
        None => {
            let k = util::numeric(&args[0])?;
            if k <= 0.0 {
                bail!("Illegal force constant for fix spring/self command");
            }
            (k, None)
        }
    };
    let flags = match args.get(1).map(|s| s.as_str()) {
        None | Some("xyz") => [true, true, true],
        Some("xy") => [true, true, false],
        Some("xz") => [true, false, true],
        Some("yz") => [false, true, true],
        Some("x") => [true, false, false],
        Some("y") => [false, true, false],
        Some("z") => [false, false, true],
        Some(_) => bail!("Illegal fix spring/self command"),
    };
    let groupbit = info.groupbit;
    let (atoms, domain) = (&sim.atoms, &sim.domain);
    let xoriginal = PerAtom::new(atoms, |i| {
        if atoms.mask[i] & groupbit != 0 {
            domain.unmap(&atoms.x[i], &atoms.image[i])
        } else {
            Vec3::zeros()
        }
    });
    Ok(Box::new(FixSpringSelf {
        groupbit,
        k,
        kstr,
        flags,
        xoriginal,
        espring: 0.0,
    }))
}

impl Fix for FixSpringSelf {
    fn stability(&self, sim: &Sim, info: &FixInfo, out: &mut crate::engine::stability::Info) {
        use crate::engine::stability as st;
        let mask = &sim.atoms.mask;
        let Some(m) = st::lightest(sim, |i| mask[i] & self.groupbit != 0) else {
            return;
        };
        let g = |x: f64| crate::util::fmt_g(x, 6);
        out.add(
            "spring",
            "(pi/10) sqrt(m/K)",
            st::spring_dt(m, self.k),
            format!("fix {} spring/self: K {}, m {}", info.id, g(self.k), g(m)),
        );
    }

    fn mask(&self) -> u32 {
        mask::POST_FORCE
    }

    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        if let Some(name) = &self.kstr {
            resolve_var(sim, name, false, &VAR_ERRORS)?;
        }
        Ok(())
    }

    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        self.post_force(sim)
    }

    fn post_force(&mut self, sim: &mut Sim) -> Result<()> {
        if let Some(name) = &self.kstr {
            resolve_var(sim, name, false, &VAR_ERRORS)?;
            self.k = variable::evaluate_equal(sim, name)?;
            if self.k < 0.0 {
                bail!(
                    "Evaluation of {name} gave bad value {} for fix spring/self",
                    self.k
                );
            }
        }
        self.xoriginal.sync(&sim.atoms, |_| Vec3::zeros());
        let k = self.k;
        let mut espring = 0.0;
        let domain = &sim.domain;
        let a = &mut sim.atoms;
        for i in 0..a.len() {
            if a.mask[i] & self.groupbit == 0 {
                continue;
            }
            let unwrap = domain.unmap(&a.x[i], &a.image[i]);
            let mut d = unwrap - self.xoriginal.vals[i];
            for c in 0..3 {
                if !self.flags[c] {
                    d[c] = 0.0;
                }
            }
            a.f[i][0] -= k * d[0];
            a.f[i][1] -= k * d[1];
            a.f[i][2] -= k * d[2];
            espring += k * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        }
        self.espring = espring * 0.5;
        Ok(())
    }

    fn has_scalar(&self) -> bool {
        true
    }

    fn compute_scalar(&mut self, _sim: &mut Sim) -> Result<f64> {
        Ok(self.espring)
    }

    fn energy(&mut self, _sim: &mut Sim) -> Result<f64> {
        Ok(self.espring)
    }

    fn energy_global(&self) -> bool {
        true
    }

    fn respa_support(&self) -> bool {
        true
    }

    fn peratom_cols(&self) -> usize {
        0
    }

    fn reorder(&mut self, order: &[usize]) {
        self.xoriginal.reorder(order);
    }

    fn grow(&mut self, sim: &Sim) {
        self.xoriginal.sync(&sim.atoms, |_| Vec3::zeros());
    }

    /// Restart (LAMMPS's `restart_peratom`): the anchor `xoriginal` of each atom.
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
            style: "spring/self".into(),
            group: 1,
            groupbit: 2,
        }
    }

    #[test]
    fn tether_unwrapped_with_flags_and_sorting() {
        let mut sim = sim_with(&[(1, [9.5, 1.0, 1.0]), (2, [2.0, 2.0, 2.0]), (1, [3.0; 3])]);
        sim.atoms.mask = vec![3, 3, 1];
        let mut f = create(&mut sim, &info(), &words("2.0 xz")).unwrap();
        // atom 1 crosses the periodic x face; atom 2 moves in x, y and z
        sim.atoms.x[0] = Vec3::new(0.5, 1.0, 1.0);
        sim.atoms.image[0] = [1, 0, 0];
        sim.atoms.x[1] = Vec3::new(2.5, 2.5, 1.5);
        sim.atoms.x[2] = Vec3::new(4.0, 4.0, 4.0);
        // storage order reversed by a sort
        sim.atoms.permute(&[2, 1, 0]);
        f.reorder(&[2, 1, 0]);
        f.setup(&mut sim).unwrap();
        assert_eq!(sim.atoms.f[0], Vec3::zeros()); // not in group
        assert_eq!(sim.atoms.f[1], Vec3::new(-1.0, 0.0, 1.0));
        assert!((sim.atoms.f[2].x + 2.0).abs() < 1e-12);
        // E = 1/2 K (0.25 + 0.25 + 1.0)
        assert!((f.compute_scalar(&mut sim).unwrap() - 1.5).abs() < 1e-12);
    }

    #[test]
    fn bad_arguments() {
        let mut sim = sim_with(&[]);
        let msg = |s: &str, sim: &mut Sim| create(sim, &info(), &words(s)).err().unwrap().msg;
        assert_eq!(
            msg("0", &mut sim),
            "Illegal force constant for fix spring/self command"
        );
        assert_eq!(msg("1 xx", &mut sim), "Illegal fix spring/self command");
        assert_eq!(msg("1 x y", &mut sim), "Illegal fix spring/self command");
        assert_eq!(msg("", &mut sim), "Illegal fix spring/self command");
        let mut f = create(&mut sim, &info(), &words("v_k")).unwrap();
        assert_eq!(
            f.init(&mut sim).err().unwrap().msg,
            "Variable k for fix spring/self does not exist"
        );
    }
}
