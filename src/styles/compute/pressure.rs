//! `compute ID group pressure temp-ID [ke] [pair] [bond] [virial]`: the pressure scalar
//! (N·kB·T/V + W/(dim·V))·nktv2p and the pressure tensor, LAMMPS's `ComputePressure`.
//! The virial is the engine's pair+bond tally `sim.force.virial`.

use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::styles::modify::{compute_index, with_compute};

/// The `pressure` compute.
pub struct ComputePressure {
    /// ID of the temperature compute (None for `NULL`).
    temp_id: Option<String>,
    keflag: bool,
    virialflag: bool,
    /// Add the virials of fixes with `fix_modify virial yes` (LAMMPS's `fixflag`).
    fixflag: bool,
}

/// Factory.
pub fn create(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if info.group != 0 {
        bail!("Compute pressure must use group all");
    }
    if args.is_empty() {
        bail!("Illegal compute pressure command: missing argument(s)");
    }
    let temp_id = if args[0] == "NULL" {
        None
    } else {
        let id = args[0].clone();
        if info.id != "thermo_press" {
            check_temp(sim, &id)?;
        }
        Some(id)
    };
    let (mut keflag, mut virialflag, mut fixflag) = (true, true, true);
    if args.len() > 1 {
        keflag = false;
        virialflag = false;
        fixflag = false;
        let mut pair = false;
        let mut bond = false;
        for a in &args[1..] {
            match a.as_str() {
                "ke" => keflag = true,
                "virial" => {
                    virialflag = true;
                    fixflag = true;
                }
                "pair" => pair = true,
                "bond" => bond = true,
                "fix" => fixflag = true,
                _ => bail!("Illegal compute pressure command: unknown keyword {a}"),
            }
        }
        if pair && bond {
            virialflag = true;
        } else if pair || bond {
            bail!("Compute pressure with only one of pair/bond virial is not supported by rlmp");
        }
    }
    if keflag && temp_id.is_none() {
        bail!("Compute pressure requires temperature ID to include kinetic energy");
    }
    Ok(Box::new(ComputePressure {
        temp_id,
        keflag,
        virialflag,
        fixflag,
    }))
}

fn check_temp(sim: &Sim, id: &str) -> Result<usize> {
    let Some(k) = sim.modify.find_compute(id) else {
        bail!("Could not find compute pressure temperature ID {id}");
    };
    if let Some(c) = sim.modify.computes[k].compute.as_ref() {
        if !c.is_temperature() {
            bail!("Compute pressure temperature ID {id} does not compute temperature");
        }
    }
    Ok(k)
}

impl ComputePressure {
    /// Pair + bond virial, then the fixes' (LAMMPS's order of `vptr`).
    fn virial(&self, sim: &Sim) -> [f64; 6] {
        let mut v = if self.virialflag {
            sim.force.virial
        } else {
            [0.0; 6]
        };
        if self.fixflag {
            for slot in sim.modify.fixes.iter().filter(|s| s.virial) {
                if let Some(fv) = slot.fix.as_ref().and_then(|f| f.virial()) {
                    for k in 0..6 {
                        v[k] += fv[k];
                    }
                }
            }
        }
        v
    }
    fn inv_volume(sim: &Sim) -> f64 {
        let p = sim.domain.prd();
        if sim.domain.dimension == 3 {
            1.0 / (p.x * p.y * p.z)
        } else {
            1.0 / (p.x * p.y)
        }
    }
    fn temp_index(&self, sim: &Sim) -> Result<Option<usize>> {
        match &self.temp_id {
            Some(id) if self.keflag => Ok(Some(compute_index(sim, id)?)),
            _ => Ok(None),
        }
    }
}

impl Compute for ComputePressure {
    fn has_scalar(&self) -> bool {
        true
    }
    fn scalar(&mut self, sim: &mut Sim) -> Result<f64> {
        let v = self.virial(sim);
        let inv_volume = Self::inv_volume(sim);
        let nktv2p = sim.units.nktv2p;
        let boltz = sim.units.boltz;
        let ke = match self.temp_index(sim)? {
            Some(k) => {
                let (t, dof) = with_compute(sim, k, |c, s| {
                    let t = c.scalar(s)?;
                    Ok((t, c.dof()))
                })?;
                Some(dof * boltz * t)
            }
            None => None,
        };
        Ok(if sim.domain.dimension == 3 {
            match ke {
                Some(k) => (k + v[0] + v[1] + v[2]) / 3.0 * inv_volume * nktv2p,
                None => (v[0] + v[1] + v[2]) / 3.0 * inv_volume * nktv2p,
            }
        } else {
            match ke {
                Some(k) => (k + v[0] + v[1]) / 2.0 * inv_volume * nktv2p,
                None => (v[0] + v[1]) / 2.0 * inv_volume * nktv2p,
            }
        })
    }
    fn size_vector(&self) -> usize {
        6
    }
    fn vector(&mut self, sim: &mut Sim, i: usize) -> Result<f64> {
        if i >= 6 {
            bail!("Compute pressure vector is accessed out-of-range");
        }
        let v = self.virial(sim);
        let inv_volume = Self::inv_volume(sim);
        let nktv2p = sim.units.nktv2p;
        if sim.domain.dimension == 2 && matches!(i, 2 | 4 | 5) {
            return Ok(0.0);
        }
        let ke = match self.temp_index(sim)? {
            Some(k) => Some(with_compute(sim, k, |c, s| c.vector(s, i))?),
            None => None,
        };
        Ok(match ke {
            Some(k) => (k + v[i]) * inv_volume * nktv2p,
            None => v[i] * inv_volume * nktv2p,
        })
    }
    fn is_pressure(&self) -> bool {
        true
    }
    fn reset_extra_compute(&mut self, id: &str) -> Result<()> {
        self.temp_id = Some(id.to_string());
        Ok(())
    }
}
