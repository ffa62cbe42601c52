//! `compute ID group reduce mode input1 input2 ...`: reduce per-atom values over the
//! group to a scalar (one input) or a vector (several). Modes sum, min, max, ave, sumsq,
//! avesq, sumabs, aveabs; inputs x y z vx vy vz fx fy fz, c_ID, c_ID[i], f_ID, f_ID[i],
//! v_name. `compute ID group reduce/region region-ID mode input1 ...` (LAMMPS's
//! `ComputeReduceRegion`) reduces over the atoms of the group that are in the region
//! at the time of evaluation (the ave modes divide by their count).

use super::refs::Ref;
use super::{group_count, Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::output::peratom::Attr;
use crate::sim::Sim;

/// Reduction mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Sum,
    SumSq,
    SumAbs,
    Min,
    Max,
    Ave,
    AveSq,
    AveAbs,
}

/// One reduced input.
enum Input {
    Attr(Attr),
    Ref(Ref),
}

/// The `reduce` compute.
pub struct ComputeReduce {
    groupbit: u32,
    /// Region ID of `reduce/region`.
    region: Option<String>,
    mode: Mode,
    inputs: Vec<Input>,
    /// The values reduced inside the open variable scope (its
    /// [`crate::input::variable::scope_serial`], then one value per input): the same
    /// inputs give the same bits again there, as a LAMMPS compute invoked once per
    /// `clearstep`.
    cache: (u64, Vec<Option<f64>>),
}

const BIG: f64 = 1.0e20;

/// Factory.
pub fn create(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    create_with(sim, info, args, None)
}

/// Factory of `reduce/region`: the region ID, then reduce's arguments.
pub fn create_region(
    sim: &mut Sim,
    info: &ComputeInfo,
    args: &[String],
) -> Result<Box<dyn Compute>> {
    let Some(id) = args.first() else {
        bail!("Illegal compute reduce/region command: missing argument(s)");
    };
    find_region(sim, id)?;
    create_with(sim, info, &args[1..], Some(id.clone()))
}

fn find_region(sim: &Sim, id: &str) -> Result<std::sync::Arc<dyn crate::styles::region::Region>> {
    match sim.regions.find(id) {
        Some(r) => Ok(r),
        None => bail!("Region {id} for compute reduce/region does not exist"),
    }
}

fn create_with(
    sim: &mut Sim,
    info: &ComputeInfo,
    args: &[String],
    region: Option<String>,
) -> Result<Box<dyn Compute>> {
    if args.len() < 2 {
        bail!(
            "Illegal compute {} command: missing argument(s)",
            info.style
        );
    }
    let mode = match args[0].as_str() {
        "sum" => Mode::Sum,
        "sumsq" => Mode::SumSq,
        "sumabs" => Mode::SumAbs,
        "min" => Mode::Min,
        "max" => Mode::Max,
        "ave" => Mode::Ave,
        "avesq" => Mode::AveSq,
        "aveabs" => Mode::AveAbs,
        m => bail!("Unknown compute reduce mode: {m}"),
    };
    let mut inputs = Vec::new();
    for a in &args[1..] {
        if a == "replace" || a == "inputs" {
            bail!("Compute reduce keyword {a} is not supported by rlmp");
        }
        match Attr::parse(a) {
            Some(
                attr @ (Attr::X
                | Attr::Y
                | Attr::Z
                | Attr::Vx
                | Attr::Vy
                | Attr::Vz
                | Attr::Fx
                | Attr::Fy
                | Attr::Fz),
            ) => inputs.push(Input::Attr(attr)),
            _ => match Ref::parse(a)? {
                Some(r) => {
                    r.check_peratom(sim, "compute reduce")?;
                    inputs.push(Input::Ref(r));
                }
                None => bail!("Unknown compute reduce keyword: {a}"),
            },
        }
    }
    Ok(Box::new(ComputeReduce {
        groupbit: info.groupbit,
        region,
        mode,
        inputs,
        cache: (0, Vec::new()),
    }))
}

/// Reduce `values` over the atoms whose mask has `groupbit` (in atom order).
pub fn reduce(mode: Mode, values: &[f64], mask: &[u32], groupbit: u32) -> f64 {
    // the atoms of the group, with their values; a value past the end of `mask` is
    // outside the group
    let members = || {
        values
            .iter()
            .zip(mask)
            .filter(move |(_, &m)| m & groupbit != 0)
            .map(|(&v, _)| v)
    };
    // one loop per mode, each summing in atom order from LAMMPS's start value
    match mode {
        Mode::Sum | Mode::Ave => members().fold(0.0, |one, v| one + v),
        Mode::SumSq | Mode::AveSq => members().fold(0.0, |one, v| one + v * v),
        Mode::SumAbs | Mode::AveAbs => members().fold(0.0, |one, v| one + v.abs()),
        // C's MIN/MAX macros (keep their handling of -0 and ties).
        Mode::Min => members().fold(BIG, |one, v| if one < v { one } else { v }),
        Mode::Max => members().fold(-BIG, |one, v| if one > v { one } else { v }),
    }
}

impl ComputeReduce {
    /// Input `k` reduced: from [`ComputeReduce::cache`] when it was reduced before in
    /// the open scope and the compute is pure.
    fn one(&mut self, sim: &mut Sim, k: usize) -> Result<f64> {
        let serial = crate::input::variable::scope_serial(sim);
        if let (Some(s), (c, vals)) = (serial, &self.cache) {
            if *c == s {
                if let Some(Some(v)) = vals.get(k) {
                    return Ok(*v);
                }
            }
        }
        let v = self.reduce_input(sim, k)?;
        if let Some(s) = serial {
            if self.pure(sim) {
                if self.cache.0 != s {
                    self.cache = (s, vec![None; self.inputs.len()]);
                }
                if let Some(slot) = self.cache.1.get_mut(k) {
                    *slot = Some(v);
                }
            }
        }
        Ok(v)
    }

    /// Input `k` reduced over the group (and region).
    fn reduce_input(&mut self, sim: &mut Sim, k: usize) -> Result<f64> {
        let values = match &self.inputs[k] {
            Input::Attr(a) => a.column(sim),
            Input::Ref(r) => r.peratom(sim, self.groupbit)?,
        };
        // reduce/region: atoms outside the region count as outside the group
        let masked: Option<Vec<u32>> = match &self.region {
            Some(id) => {
                let r = find_region(sim, id)?;
                let a = &sim.atoms;
                Some(
                    (0..a.len())
                        .map(|i| if r.matches(&a.x[i]) { a.mask[i] } else { 0 })
                        .collect(),
                )
            }
            None => None,
        };
        let mask = masked.as_deref().unwrap_or(&sim.atoms.mask);
        let mut v = reduce(self.mode, &values, mask, self.groupbit);
        if matches!(self.mode, Mode::Ave | Mode::AveSq | Mode::AveAbs) {
            let count = match &masked {
                Some(m) => m.iter().filter(|&&b| b & self.groupbit != 0).count(),
                None => group_count(sim, self.groupbit),
            };
            if count > 0 {
                v /= count as f64;
            }
        }
        Ok(v)
    }
}

impl Compute for ComputeReduce {
    fn has_scalar(&self) -> bool {
        self.inputs.len() == 1
    }
    fn scalar(&mut self, sim: &mut Sim) -> Result<f64> {
        if self.inputs.len() != 1 {
            bail!("Compute reduce does not compute a scalar");
        }
        self.one(sim, 0)
    }
    fn size_vector(&self) -> usize {
        if self.inputs.len() > 1 {
            self.inputs.len()
        } else {
            0
        }
    }
    fn vector(&mut self, sim: &mut Sim, i: usize) -> Result<f64> {
        if self.inputs.len() < 2 || i >= self.inputs.len() {
            bail!("Compute reduce vector is accessed out-of-range");
        }
        self.one(sim, i)
    }
    fn extensive(&self) -> bool {
        matches!(self.mode, Mode::Sum | Mode::SumSq | Mode::SumAbs)
    }
    fn pure(&self, sim: &Sim) -> bool {
        self.inputs.iter().all(|i| match i {
            Input::Attr(_) => true,
            Input::Ref(r) => r.pure(sim),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn modes() {
        let v = [1.0, -2.0, 3.0];
        let m = [1, 1, 2];
        assert_eq!(reduce(Mode::Sum, &v, &m, 1), -1.0);
        assert_eq!(reduce(Mode::Min, &v, &m, 1), -2.0);
        assert_eq!(reduce(Mode::Max, &v, &m, 1), 1.0);
        assert_eq!(reduce(Mode::SumSq, &v, &m, 1), 5.0);
        assert_eq!(reduce(Mode::SumAbs, &v, &m, 3), 6.0);
        assert_eq!(reduce(Mode::Min, &v, &m, 4), BIG);
    }
}
