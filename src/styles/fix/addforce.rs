//! `fix ID group addforce fx fy fz [every N] [region R] [energy v_E]` (LAMMPS
//! `FixAddForce`): add a force, constant or from equal/atom-style variables.

use super::common::{evaluate, find_region, resolve_var, Arg, VarErrors};
use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::input::variable::VarKind;
use crate::sim::Sim;
use crate::util;

const VAR_ERRORS: VarErrors = VarErrors {
    missing: "Variable {} for fix addforce does not exist",
    invalid: "Variable {} for fix addforce is invalid style",
};

/// Adds a force to the group's atoms every N steps.
pub struct FixAddForce {
    groupbit: u32,
    comps: [Arg; 3],
    nevery: i64,
    region: Option<String>,
    /// Atom-style variable giving each atom's potential energy (`energy v_E`).
    estr: Option<String>,
    /// `[0]`: potential energy of the added force; `[1..3]`: total force on the
    /// affected atoms before the force was added.
    foriginal: [f64; 4],
    /// `fix_modify virial yes`.
    thermo_virial: bool,
    /// Global virial of the last tallying step (LAMMPS's `virial`).
    virial: [f64; 6],
    /// Per-atom virial of the last step that tallied it (LAMMPS's `vatom`).
    vatom: Vec<[f64; 6]>,
}

/// Factory for `fix ID group addforce fx fy fz [keywords]`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.len() < 3 {
        bail!("Illegal fix addforce command: missing argument(s)");
    }
    let comps = [
        Arg::parse(&args[0])?,
        Arg::parse(&args[1])?,
        Arg::parse(&args[2])?,
    ];
    let mut nevery = 1;
    let mut region = None;
    let mut estr = None;
    let mut i = 3;
    while i < args.len() {
        let kw = args[i].as_str();
        match kw {
            "every" | "region" | "energy" => {
                if i + 2 > args.len() {
                    bail!("Illegal fix addforce {kw} command: missing argument(s)");
                }
            }
            _ => bail!("Unknown fix addforce keyword: {kw}"),
        }
        let val = &args[i + 1];
        match kw {
            "every" => {
                nevery = util::inumeric(val)?;
                if nevery <= 0 {
                    bail!("Invalid fix addforce every argument: {nevery}");
                }
            }
            "region" => {
                find_region(sim, val, "addforce")?;
                region = Some(val.clone());
            }
            _ => match val.strip_prefix("v_") {
                Some(name) => estr = Some(name.to_string()),
                None => bail!("Invalid fix addforce energy argument: {val}"),
            },
        }
        i += 2;
    }
    Ok(Box::new(FixAddForce {
        groupbit: info.groupbit,
        comps,
        nevery,
        region,
        estr,
        foriginal: [0.0; 4],
        thermo_virial: false,
        virial: [0.0; 6],
        vatom: Vec::new(),
    }))
}

impl FixAddForce {
    /// LAMMPS `init()` checks: variables exist and have a usable style; an energy
    /// variable needs variable forces.
    fn check(&self, sim: &Sim) -> Result<()> {
        for c in &self.comps {
            if let Arg::Var(name) = c {
                resolve_var(sim, name, true, &VAR_ERRORS)?;
            }
        }
        if let Some(e) = &self.estr {
            match crate::input::variable::kind(sim, e) {
                None => bail!("Variable {e} for fix addforce does not exist"),
                Some(VarKind::Atom) => {}
                Some(_) => bail!("Variable {e} for fix addforce is invalid style"),
            }
        }
        if let Some(r) = &self.region {
            find_region(sim, r, "addforce")?;
        }
        if self.estr.is_some() && !self.comps.iter().any(|c| c.is_var()) {
            bail!("Cannot use variable energy with constant force in fix addforce");
        }
        Ok(())
    }
}

impl Fix for FixAddForce {
    fn stability(&self, sim: &Sim, info: &FixInfo, out: &mut crate::engine::stability::Info) {
        let mut f2 = 0.0;
        for c in &self.comps {
            match c {
                Arg::Const(v) => f2 += v * v,
                Arg::Null => {}
                Arg::Var(_) => return,
            }
        }
        let mask = &sim.atoms.mask;
        let sel = |i: usize| mask[i] & self.groupbit != 0;
        if let Some(m) = crate::engine::stability::lightest(sim, sel) {
            out.add_accel(f2.sqrt() / m, format!("fix {} addforce", info.id));
        }
    }

    fn mask(&self) -> u32 {
        mask::POST_FORCE
    }

    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        self.check(sim)
    }

    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        self.post_force(sim)
    }

    /// Adds the force on steps that are multiples of `every` (LAMMPS returns at once on
    /// other steps, leaving the previous tallies).
    fn post_force(&mut self, sim: &mut Sim) -> Result<()> {
        if sim.update.ntimestep % self.nevery != 0 {
            return Ok(());
        }
        let region = match &self.region {
            Some(r) => {
                let r = find_region(sim, r, "addforce")?;
                crate::styles::region::prematch(sim, &r)?;
                Some(r)
            }
            None => None,
        };
        self.foriginal = [0.0; 4];
        // LAMMPS's v_init(vflag): the virials are zeroed and tallied only on steps
        // that need them, and only with fix_modify virial yes
        let vglobal = self.thermo_virial && sim.force.evflag;
        let vperatom = self.thermo_virial && sim.force.vflag_atom;
        if vglobal {
            self.virial = [0.0; 6];
        }
        if vperatom {
            self.vatom.clear();
            self.vatom.resize(sim.atoms.len(), [0.0; 6]);
        }
        let constant = !self.comps.iter().any(|c| c.is_var());
        // variables may invoke computes: wrap with clear/add, as LAMMPS (a compute
        // that needs per-atom virials is then tallied on the next step too)
        if !constant {
            sim.modify.clearstep();
        }
        // the components share the atom-style variables they have in common (nothing
        // changes until all are evaluated)
        let (vals, evals, members) = crate::input::variable::with_scope(sim, |sim| {
            let mut vals = Vec::with_capacity(3);
            for c in &self.comps {
                vals.push(evaluate(sim, c, true, self.groupbit, &VAR_ERRORS)?);
            }
            let members = crate::input::variable::group_members(sim, self.groupbit);
            let evals = match &self.estr {
                Some(e) => {
                    if resolve_var(sim, e, true, &VAR_ERRORS)? != VarKind::Atom {
                        bail!("Variable {e} for fix addforce is invalid style");
                    }
                    Some(crate::input::variable::evaluate_atom(
                        sim,
                        e,
                        self.groupbit,
                    )?)
                }
                None => None,
            };
            Ok((vals, evals, members))
        })?;
        if !constant {
            let next = sim.update.ntimestep + 1;
            sim.modify.addstep(next, false);
        }
        let domain = &sim.domain;
        let a = &mut sim.atoms;
        // the group's atoms in atom order (as a scan of the masks)
        for &i in members.iter() {
            if let Some(r) = &region {
                if !r.matches(&a.x[i]) {
                    continue;
                }
            }
            let unwrap = domain.unmap(&a.x[i], &a.image[i]);
            let (fx, fy, fz) = (vals[0].at(i), vals[1].at(i), vals[2].at(i));
            if constant {
                self.foriginal[0] -= fx * unwrap[0] + fy * unwrap[1] + fz * unwrap[2];
            } else if let Some(e) = &evals {
                self.foriginal[0] += e.get(i).copied().unwrap_or(0.0);
            } else {
                self.foriginal[0] -= fx * unwrap[0];
                self.foriginal[0] -= fy * unwrap[1];
                self.foriginal[0] -= fz * unwrap[2];
            }
            self.foriginal[1] += a.f[i][0];
            self.foriginal[2] += a.f[i][1];
            self.foriginal[3] += a.f[i][2];
            a.f[i][0] += fx;
            a.f[i][1] += fy;
            a.f[i][2] += fz;
            if vglobal || vperatom {
                // LAMMPS's v[6] (a NULL component counts 0 there too)
                let v = [
                    fx * unwrap[0],
                    fy * unwrap[1],
                    fz * unwrap[2],
                    fx * unwrap[1],
                    fx * unwrap[2],
                    fy * unwrap[2],
                ];
                for c in 0..6 {
                    if vglobal {
                        self.virial[c] += v[c];
                    }
                    if vperatom {
                        self.vatom[i][c] += v[c];
                    }
                }
            }
        }
        Ok(())
    }

    fn has_scalar(&self) -> bool {
        true
    }

    fn compute_scalar(&mut self, _sim: &mut Sim) -> Result<f64> {
        Ok(self.foriginal[0])
    }

    fn size_vector(&self) -> usize {
        3
    }

    fn compute_vector(&mut self, _sim: &mut Sim, i: usize) -> Result<f64> {
        match self.foriginal.get(i + 1) {
            Some(v) => Ok(*v),
            None => bail!("Fix addforce vector index {} is out of range", i + 1),
        }
    }

    fn energy(&mut self, _sim: &mut Sim) -> Result<f64> {
        Ok(self.foriginal[0])
    }

    fn energy_global(&self) -> bool {
        true
    }

    fn virial_global(&self) -> bool {
        true
    }

    fn set_thermo_virial(&mut self, on: bool) {
        self.thermo_virial = on;
    }

    fn virial(&self) -> Option<[f64; 6]> {
        Some(self.virial)
    }

    fn vatom(&self) -> Option<&[[f64; 6]]> {
        (!self.vatom.is_empty()).then_some(&self.vatom[..])
    }

    fn reorder(&mut self, order: &[usize]) {
        if !self.vatom.is_empty() {
            self.vatom = order
                .iter()
                .map(|&k| self.vatom.get(k).copied().unwrap_or([0.0; 6]))
                .collect();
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

    fn info() -> FixInfo {
        FixInfo {
            id: "1".into(),
            style: "addforce".into(),
            group: 0,
            groupbit: 1,
        }
    }

    #[test]
    fn constant_force_energy_and_every() {
        let mut sim = sim_with(&[(1, [1.0, 2.0, 3.0]), (2, [2.0, 2.0, 2.0])]);
        sim.atoms.image[1] = [1, 0, 0];
        let mut f = create(&mut sim, &info(), &words("1 0 -2 every 2")).unwrap();
        f.init(&mut sim).unwrap();
        sim.atoms.f[0] = Vec3::new(1.0, 1.0, 1.0);
        f.setup(&mut sim).unwrap();
        assert_eq!(sim.atoms.f[0], Vec3::new(2.0, 1.0, -1.0));
        assert_eq!(sim.atoms.f[1], Vec3::new(1.0, 0.0, -2.0));
        // potential = -sum F.x_unwrapped: -(1 - 6) - (12 - 4) = 5 - 8
        assert_eq!(f.compute_scalar(&mut sim).unwrap(), -3.0);
        assert_eq!(f.compute_vector(&mut sim, 0).unwrap(), 1.0);
        sim.update.ntimestep = 1;
        sim.atoms.force_clear();
        f.post_force(&mut sim).unwrap();
        assert_eq!(sim.atoms.f[0], Vec3::zeros());
        // previous tallies are kept on skipped steps
        assert_eq!(f.compute_scalar(&mut sim).unwrap(), -3.0);
        sim.update.ntimestep = 2;
        f.post_force(&mut sim).unwrap();
        assert_eq!(sim.atoms.f[0], Vec3::new(1.0, 0.0, -2.0));
    }

    #[test]
    fn parse_errors() {
        let mut sim = sim_with(&[]);
        let msg = |s: &str, sim: &mut Sim| create(sim, &info(), &words(s)).err().unwrap().msg;
        assert_eq!(
            msg("1 0 0 every 0", &mut sim),
            "Invalid fix addforce every argument: 0"
        );
        assert_eq!(
            msg("1 0 0 every", &mut sim),
            "Illegal fix addforce every command: missing argument(s)"
        );
        assert_eq!(
            msg("1 0 0 energy 3", &mut sim),
            "Invalid fix addforce energy argument: 3"
        );
        assert_eq!(
            msg("1 0 0 foo", &mut sim),
            "Unknown fix addforce keyword: foo"
        );
        assert_eq!(
            msg("1 0", &mut sim),
            "Illegal fix addforce command: missing argument(s)"
        );
        let mut f = create(&mut sim, &info(), &words("1 0 0 energy v_e")).unwrap();
        assert!(f.init(&mut sim).is_err());
    }
}
