//! `fix ID group setforce fx fy fz [region R]` (LAMMPS `FixSetForce`): overwrite force
//! components with numbers or variables; `NULL` leaves a component alone.

use super::common::{evaluate, find_region, Arg, VarErrors};
use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

const VAR_ERRORS: VarErrors = VarErrors {
    missing: "Variable {} for fix setforce does not exist",
    invalid: "Variable {} for fix setforce is invalid style",
};

/// Sets the force on the group's atoms (optionally only inside a region).
pub struct FixSetForce {
    groupbit: u32,
    comps: [Arg; 3],
    region: Option<String>,
    /// Total force on the affected atoms before it was set (`f_ID[1..3]`).
    foriginal: [f64; 3],
}

/// Factory for `fix ID group setforce fx fy fz [region R]`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.len() < 3 {
        bail!("Illegal fix setforce command: missing argument(s)");
    }
    let comps = [
        Arg::parse_or_null(&args[0])?,
        Arg::parse_or_null(&args[1])?,
        Arg::parse_or_null(&args[2])?,
    ];
    let mut region = None;
    let mut i = 3;
    while i < args.len() {
        match args[i].as_str() {
            "region" => {
                if i + 2 > args.len() {
                    bail!("Illegal fix setforce region command: missing argument(s)");
                }
                find_region(sim, &args[i + 1], "setforce")?;
                region = Some(args[i + 1].clone());
                i += 2;
            }
            kw => bail!("Unknown fix setforce keyword: {kw}"),
        }
    }
    Ok(Box::new(FixSetForce {
        groupbit: info.groupbit,
        comps,
        region,
        foriginal: [0.0; 3],
    }))
}

impl FixSetForce {
    fn check(&self, sim: &Sim) -> Result<()> {
        for c in &self.comps {
            if let Arg::Var(name) = c {
                super::common::resolve_var(sim, name, true, &VAR_ERRORS)?;
            }
        }
        if let Some(r) = &self.region {
            find_region(sim, r, "setforce")?;
        }
        Ok(())
    }
}

impl Fix for FixSetForce {
    fn mask(&self) -> u32 {
        mask::POST_FORCE
    }

    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        self.check(sim)
    }

    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        self.post_force(sim)
    }

    fn post_force(&mut self, sim: &mut Sim) -> Result<()> {
        let region = match &self.region {
            Some(r) => {
                let r = find_region(sim, r, "setforce")?;
                crate::styles::region::prematch(sim, &r)?;
                Some(r)
            }
            None => None,
        };
        let mut vals = Vec::with_capacity(3);
        for c in &self.comps {
            vals.push(evaluate(sim, c, true, self.groupbit, &VAR_ERRORS)?);
        }
        self.foriginal = [0.0; 3];
        let a = &mut sim.atoms;
        for i in 0..a.len() {
            if a.mask[i] & self.groupbit == 0 {
                continue;
            }
            if let Some(r) = &region {
                if !r.matches(&a.x[i]) {
                    continue;
                }
            }
            for d in 0..3 {
                self.foriginal[d] += a.f[i][d];
            }
            for d in 0..3 {
                if vals[d].is_set() {
                    a.f[i][d] = vals[d].at(i);
                }
            }
        }
        Ok(())
    }

    fn size_vector(&self) -> usize {
        3
    }

    fn compute_vector(&mut self, _sim: &mut Sim, i: usize) -> Result<f64> {
        match self.foriginal.get(i) {
            Some(v) => Ok(*v),
            None => bail!("Fix setforce vector index {} is out of range", i + 1),
        }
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

    #[test]
    fn sets_components_and_records_original() {
        let mut sim = sim_with(&[(1, [1.0, 1.0, 1.0]), (2, [2.0, 2.0, 2.0])]);
        let info = FixInfo {
            id: "1".into(),
            style: "setforce".into(),
            group: 0,
            groupbit: 1,
        };
        let mut f = create(&mut sim, &info, &words("0.5 NULL 0")).unwrap();
        sim.atoms.f[0] = Vec3::new(1.0, 2.0, 3.0);
        sim.atoms.f[1] = Vec3::new(1.0, 2.0, 3.0);
        f.setup(&mut sim).unwrap();
        assert_eq!(sim.atoms.f[0], Vec3::new(0.5, 2.0, 0.0));
        assert_eq!(f.compute_vector(&mut sim, 0).unwrap(), 2.0);
        assert_eq!(f.compute_vector(&mut sim, 2).unwrap(), 6.0);
        assert!(create(&mut sim, &info, &words("0 0")).is_err());
        assert!(create(&mut sim, &info, &words("0 0 0 foo")).is_err());
        let e = create(&mut sim, &info, &words("0 0 0 region nope"))
            .err()
            .unwrap();
        assert_eq!(e.msg, "Region nope for fix setforce does not exist");
    }

    #[test]
    fn undefined_variable_is_an_error() {
        let mut sim = sim_with(&[(1, [1.0, 1.0, 1.0])]);
        let info = FixInfo {
            id: "1".into(),
            style: "setforce".into(),
            group: 0,
            groupbit: 1,
        };
        let mut f = create(&mut sim, &info, &words("v_a 0 0")).unwrap();
        let e = f.init(&mut sim).err().unwrap();
        assert_eq!(e.msg, "Variable a for fix setforce does not exist");
    }
}
