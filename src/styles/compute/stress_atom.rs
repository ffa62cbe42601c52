//! `compute ID group stress/atom temp-ID [ke] [pair] [bond] [angle] [dihedral]
//! [improper] [kspace] [fix] [virial]` (LAMMPS's `ComputeStressAtom`): the per-atom
//! stress tensor times volume, 6 columns xx yy zz xy xz yz,
//! `-(m v_a v_b + W_ab) · nktv2p`, 0 for atoms outside the group.
//!
//! `W` is the sum of the per-atom virials the force evaluation of this step tallied:
//! pair (half of each pair's `del ⊗ del · fpair`; the SPH styles give only their
//! central `fpair`, so the Morris viscous force is left out, as in LAMMPS), bond (half
//! of each bond's) and the fixes with `fix_modify virial yes` that have per-atom
//! virials (fix addforce). The virials are tallied only on the steps the output asked
//! for ([`crate::styles::modify::Modify::vflag_atom`]); evaluated on another step the
//! compute stops with LAMMPS's "Per-atom virial was not tallied on needed timestep".
//! `temp-ID` is checked to be a temperature compute; rlmp's temperature computes have
//! no velocity bias, so the kinetic part uses v as it is.

use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// The `stress/atom` compute.
pub struct ComputeStressAtom {
    groupbit: u32,
    temp_id: Option<String>,
    keflag: bool,
    pairflag: bool,
    bondflag: bool,
    fixflag: bool,
}

/// Factory.
pub fn create(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if args.is_empty() {
        bail!("Illegal compute stress/atom command");
    }
    let temp_id = if args[0] == "NULL" {
        None
    } else {
        let id = &args[0];
        check_temp(sim, id)?;
        Some(id.clone())
    };
    let (mut keflag, mut pairflag, mut bondflag, mut fixflag) = (true, true, true, true);
    if args.len() > 1 {
        keflag = false;
        pairflag = false;
        bondflag = false;
        fixflag = false;
        for a in &args[1..] {
            match a.as_str() {
                "ke" => keflag = true,
                "pair" => pairflag = true,
                "bond" => bondflag = true,
                "fix" => fixflag = true,
                // no angle, dihedral, improper or kspace styles in rlmp: nothing to add
                "angle" | "dihedral" | "improper" | "kspace" => {}
                "virial" => {
                    pairflag = true;
                    bondflag = true;
                    fixflag = true;
                }
                _ => bail!("Illegal compute stress/atom command"),
            }
        }
    }
    Ok(Box::new(ComputeStressAtom {
        groupbit: info.groupbit,
        temp_id,
        keflag,
        pairflag,
        bondflag,
        fixflag,
    }))
}

fn check_temp(sim: &Sim, id: &str) -> Result<()> {
    let Some(k) = sim.modify.find_compute(id) else {
        bail!("Could not find compute stress/atom temperature compute {id}");
    };
    if let Some(c) = sim.modify.computes[k].compute.as_ref() {
        if !c.is_temperature() {
            bail!("Compute stress/atom compute {id} does not compute temperature");
        }
    }
    Ok(())
}

impl ComputeStressAtom {
    /// Column `col` (0..6: xx yy zz xy xz yz) for every local atom. Each atom's value is
    /// summed in the order LAMMPS sums it (0, pair, bond, the fixes, the kinetic part,
    /// times `-nktv2p`), one column at a time: a formula reading two columns does not
    /// pay for six.
    fn column(&self, sim: &Sim, col: usize) -> Result<Vec<f64>> {
        let n = sim.atoms.len();
        if sim.force.vatom_step != Some(sim.update.ntimestep) {
            bail!("Per-atom virial was not tallied on needed timestep");
        }
        let mut srcs: Vec<&[[f64; 6]]> = Vec::new();
        if self.pairflag && sim.force.pair.is_some() {
            srcs.push(&sim.force.vatom_pair);
        }
        if self.bondflag && sim.force.bond.is_some() {
            srcs.push(&sim.force.vatom_bond);
        }
        if self.fixflag {
            for slot in &sim.modify.fixes {
                if !slot.virial {
                    continue;
                }
                if let Some(v) = slot.fix.as_ref().and_then(|f| f.vatom()) {
                    srcs.push(v);
                }
            }
        }
        let a = &sim.atoms;
        let mvv2e = sim.units.mvv2e;
        let nktv2p = -sim.units.nktv2p;
        // the velocity components of the kinetic part of this column
        let (p, q) = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)][col];
        let mut s = vec![0.0f64; n];
        for (i, out) in s.iter_mut().enumerate() {
            if a.mask[i] & self.groupbit == 0 {
                continue;
            }
            let mut w = 0.0f64;
            for src in &srcs {
                if let Some(b) = src.get(i) {
                    w += b[col];
                }
            }
            if self.keflag {
                let onemass = mvv2e * a.mass_of(i);
                let v = &a.v[i];
                w += onemass * v[p] * v[q];
            }
            *out = w * nktv2p;
        }
        Ok(s)
    }
}

impl Compute for ComputeStressAtom {
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        if let Some(id) = &self.temp_id {
            check_temp(sim, id)?;
        }
        Ok(())
    }
    fn peratom_cols(&self) -> usize {
        6
    }
    fn peratom(&mut self, sim: &mut Sim, col: usize) -> Result<Vec<f64>> {
        if col >= 6 {
            bail!("Compute stress/atom column is out of range");
        }
        self.column(sim, col)
    }
    fn peratom_virial(&self) -> bool {
        true
    }
    fn pure(&self, _sim: &Sim) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use crate::output::console::Console;
    use crate::output::Output;
    use crate::sim::Sim;

    fn sim_with(thermo: &str) -> Sim {
        let console = Console {
            screen: None,
            log: None,
            flush: false,
        };
        let mut sim = Sim::new(Output::new(console));
        let deck = [
            "units lj",
            "lattice sc 1.0",
            "region box block 0 4 0 4 0 4",
            "create_box 1 box",
            "create_atoms 1 box",
            "mass 1 1.0",
            "displace_atoms all random 0.1 0.1 0.1 4711",
            "pair_style soft 1.5",
            "pair_coeff * * 2.0",
            "velocity all create 0.2 8172",
            "fix 1 all nve",
            "compute st all stress/atom NULL virial",
            "compute s all reduce sum c_st[1] c_st[4]",
            thermo,
            "thermo 5",
            "run 12",
        ];
        for l in deck {
            crate::input::execute(&mut sim, l).unwrap_or_else(|e| panic!("{l}: {e}"));
        }
        sim
    }

    #[test]
    fn tallied_on_the_steps_output_asks_for() {
        // thermo reads the stress every 5 steps and at the last step
        let mut sim = sim_with("thermo_style custom step pe c_s[1]");
        assert_eq!(sim.force.vatom_step, Some(12));
        // the per-atom pair virials of a central pair style sum to the global virial
        let sum: f64 = sim.force.vatom_pair.iter().map(|v| v[0]).sum();
        let g = sim.force.virial[0];
        assert!((sum - g).abs() <= 1e-10 * g.abs().max(1.0), "{sum} vs {g}");
        crate::input::execute(&mut sim, "print \"$(c_s[1])\"").unwrap();
        // nothing asks: only the setup step (every compute may be invoked there)
        let mut sim = sim_with("thermo_style custom step pe");
        assert_eq!(sim.force.vatom_step, Some(0));
        let e = crate::input::execute(&mut sim, "print \"$(c_s[1])\"").unwrap_err();
        assert!(
            e.msg
                .contains("Per-atom virial was not tallied on needed timestep"),
            "{}",
            e.msg
        );
    }
}
