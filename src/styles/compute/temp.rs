//! `compute ID group temp`: temperature from the kinetic energy, with
//! dof = dim·N − extra/dof (default dim) − dof removed by fixes.

use super::{group_count, Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util::{logical, numeric};

/// The `temp` compute.
pub struct ComputeTemp {
    groupbit: u32,
    /// `compute_modify extra/dof` (None = the dimension).
    extra_dof: Option<f64>,
    /// `compute_modify dynamic/dof` (accepted; dof is recounted at every evaluation).
    dynamic: bool,
    dof: f64,
    /// dof was counted at this run's init (LAMMPS counts it once per run unless
    /// `dynamic/dof yes`; atoms lost during the run keep their share).
    dof_set: bool,
}

/// Factory.
pub fn create(_sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    super::no_more(args, "temp")?;
    Ok(Box::new(ComputeTemp {
        groupbit: info.groupbit,
        extra_dof: None,
        dynamic: false,
        dof: 0.0,
        dof_set: false,
    }))
}

/// Degrees of freedom of the atoms in `groupbit`, as LAMMPS's `dof_compute`.
pub fn dof_of(sim: &Sim, groupbit: u32, extra_dof: f64) -> f64 {
    let dim = sim.domain.dimension as f64;
    let natoms = group_count(sim, groupbit) as f64;
    let mut fix_dof = 0.0;
    for slot in &sim.modify.fixes {
        if let Some(f) = slot.fix.as_ref() {
            fix_dof += f.dof(sim, groupbit);
        }
    }
    dim * natoms - (extra_dof + fix_dof)
}

/// Print what the fixes' `dof()` warned about while counting (fix rigid before its
/// first run), after a dof count.
pub fn dof_warnings(sim: &mut Sim) {
    let warnings: Vec<&str> = sim
        .modify
        .fixes
        .iter()
        .filter_map(|s| s.fix.as_ref().and_then(|f| f.dof_warning()))
        .collect();
    for w in warnings {
        sim.warning(w);
    }
}

/// Σ m v² over the group (the sum LAMMPS's temperature uses, before the factor).
pub fn sum_mv2(sim: &Sim, groupbit: u32) -> f64 {
    let a = &sim.atoms;
    let mut t = 0.0;
    for i in 0..a.len() {
        if a.mask[i] & groupbit != 0 {
            let v = &a.v[i];
            t += (v.x * v.x + v.y * v.y + v.z * v.z) * a.mass_of(i);
        }
    }
    t
}

/// Kinetic energy tensor Σ m v_a v_b · mvv2e (xx yy zz xy xz yz).
pub fn ke_tensor(sim: &Sim, groupbit: u32) -> [f64; 6] {
    let a = &sim.atoms;
    let mut t = [0.0; 6];
    for i in 0..a.len() {
        if a.mask[i] & groupbit != 0 {
            let m = a.mass_of(i);
            let v = &a.v[i];
            t[0] += m * v.x * v.x;
            t[1] += m * v.y * v.y;
            t[2] += m * v.z * v.z;
            t[3] += m * v.x * v.y;
            t[4] += m * v.x * v.z;
            t[5] += m * v.y * v.z;
        }
    }
    let mvv2e = sim.units.mvv2e;
    t.map(|x| x * mvv2e)
}

impl ComputeTemp {
    fn extra(&self, sim: &Sim) -> f64 {
        self.extra_dof.unwrap_or(sim.domain.dimension as f64)
    }
}

impl Compute for ComputeTemp {
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        self.dof = dof_of(sim, self.groupbit, self.extra(sim));
        dof_warnings(sim);
        self.dof_set = true;
        Ok(())
    }
    fn has_scalar(&self) -> bool {
        true
    }
    fn scalar(&mut self, sim: &mut Sim) -> Result<f64> {
        if self.dynamic || !self.dof_set || !sim.update.running {
            self.dof = dof_of(sim, self.groupbit, self.extra(sim));
        }
        let tfactor = if self.dof > 0.0 {
            sim.units.mvv2e / (self.dof * sim.units.boltz)
        } else {
            0.0
        };
        Ok(sum_mv2(sim, self.groupbit) * tfactor)
    }
    fn size_vector(&self) -> usize {
        6
    }
    fn vector(&mut self, sim: &mut Sim, i: usize) -> Result<f64> {
        if i >= 6 {
            bail!("Compute temp vector is accessed out-of-range");
        }
        Ok(ke_tensor(sim, self.groupbit)[i])
    }
    fn extensive(&self) -> bool {
        false
    }
    fn dof(&self) -> f64 {
        self.dof
    }
    fn is_temperature(&self) -> bool {
        true
    }
    fn modify_param(&mut self, args: &[String]) -> Result<usize> {
        match args[0].as_str() {
            "extra/dof" | "extra" => {
                if args.len() < 2 {
                    bail!("Illegal compute_modify command: missing argument(s)");
                }
                self.extra_dof = Some(numeric(&args[1])?);
                Ok(2)
            }
            "dynamic/dof" | "dynamic" => {
                if args.len() < 2 {
                    bail!("Illegal compute_modify command: missing argument(s)");
                }
                self.dynamic = logical(&args[1])?;
                Ok(2)
            }
            _ => Ok(0),
        }
    }
}
