//! `pair_style sph/taitwater/morris`: Tait EOS with Morris's laminar viscosity
//! (semantics §4.3). The virial includes the viscous force: LAMMPS computes it by f·r (fdotr).

use super::sph_common::sph_pair_lifecycle;
use super::sph_common::{add_tallies, type_masses, with_outputs, SphCoeffs, SphP, VestView};
use super::sph_taitwater::{tait_p_over_rho2, tait_p_over_rho2_one};
use super::{Pair, PairInit};
use crate::engine::pairloop::{PairKernel, PairOut};
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;

/// Pair style sph/taitwater/morris.
#[derive(Debug, Default)]
pub struct PairSphTaitwaterMorris {
    co: SphCoeffs,
    blocks: super::sph_common::Blocks<super::sph_common::SphAcc>,
    /// The packed particles of the last step (kept to reuse the allocation).
    ps: Vec<SphP>,
    /// Accumulators of the per-atom virial pass.
    vblocks: super::sph_common::Blocks<[f64; 6]>,
    /// The buffers of the fused sweep, which runs the style in mixed precision.
    fused: super::sph_fused::Scratch,
}

/// Factory for the registry.
pub fn create() -> Box<dyn Pair> {
    Box::new(PairSphTaitwaterMorris::default())
}

/// The Morris pair kernel.
pub struct MorrisKernel<'a> {
    pub co: &'a SphCoeffs,
    pub typ: &'a [i32],
    pub mass: &'a [f64],
    /// 1/ρ per particle.
    pub irho: &'a [f64],
    /// P/ρ² per particle.
    pub pr: &'a [f64],
    pub vest: VestView<'a>,
}

impl PairKernel for MorrisKernel<'_> {
    const FORCE: bool = true;
    const A: bool = true;
    const B: bool = true;
    #[inline(always)]
    fn pair(
        &self,
        i: usize,
        j: usize,
        image: bool,
        _s: u8,
        del: &Vec3,
        rsq: f64,
    ) -> Option<PairOut> {
        let ti = self.typ[i] as usize;
        let tj = self.typ[j] as usize;
        let t = self.co.get(ti, tj);
        if !(rsq < t.cutsq) {
            return None;
        }
        let w = t.h - rsq.sqrt();
        let wfd = w * w * t.kw;
        let dv = self.vest.dv(i, j, image, del);
        let dvdr = del.dot(&dv);
        let (mi, mj) = (self.mass[ti], self.mass[tj]);
        let mm = mi * mj;
        // fvisc = 2 mu/(ρi ρj) · mi mj wfd
        let fvisc = 2.0 * t.visc * self.irho[i] * self.irho[j] * mm * wfd;
        let fpair = -mm * (self.pr[i] + self.pr[j]) * wfd;
        let de = -0.5 * (fpair * dvdr + fvisc * dv.dot(&dv));
        Some(PairOut {
            f: del * fpair + dv * fvisc,
            fpair,
            a_i: mj * dvdr * wfd,
            a_j: mi * dvdr * wfd,
            b_i: de,
            b_j: de,
            e: 0.0,
        })
    }
}

/// The central part of the Morris kernel, `fpair = -mi mj (P_i/ρi² + P_j/ρj²) wfd`:
/// what LAMMPS's sph/taitwater/morris gives `ev_tally` (its viscous force is not
/// tallied), so the per-atom virial pass needs neither velocities nor densities.
struct MorrisCentral<'a> {
    co: &'a SphCoeffs,
    typ: &'a [i32],
    mass: &'a [f64],
    /// P/ρ² per particle.
    pr: &'a [f64],
}

impl PairKernel for MorrisCentral<'_> {
    const FORCE: bool = true;
    const A: bool = false;
    const B: bool = false;
    #[inline(always)]
    fn pair(
        &self,
        i: usize,
        j: usize,
        image: bool,
        s: u8,
        del: &Vec3,
        rsq: f64,
    ) -> Option<PairOut> {
        let fpair = self.fpair(i, j, image, s, del, rsq)?;
        Some(PairOut::central(del, fpair))
    }
    #[inline(always)]
    fn fpair(
        &self,
        i: usize,
        j: usize,
        _image: bool,
        _s: u8,
        _del: &Vec3,
        rsq: f64,
    ) -> Option<f64> {
        let ti = self.typ[i] as usize;
        let tj = self.typ[j] as usize;
        let t = self.co.get(ti, tj);
        if !(rsq < t.cutsq) {
            return None;
        }
        let w = t.h - rsq.sqrt();
        let wfd = w * w * t.kw;
        let mm = self.mass[ti] * self.mass[tj];
        Some(-mm * (self.pr[i] + self.pr[j]) * wfd)
    }
}

impl PairSphTaitwaterMorris {
    /// The per-atom virial pass (steps with `vflag_atom`): LAMMPS tallies only the
    /// central `fpair`, not the viscous force.
    fn tally_atom(&mut self, sim: &mut Sim, mass: &[f64]) {
        let co = &self.co;
        let pr = tait_p_over_rho2(sim, co);
        let mut va = std::mem::take(&mut sim.force.vatom_pair);
        let k = MorrisCentral {
            co,
            typ: &sim.atoms.typ,
            mass,
            pr: &pr,
        };
        let maxsq = co.tab.iter().map(|t| t.cutsq).fold(0.0, f64::max);
        let (list, tight) = crate::engine::pairloop::vatom_pairs(sim, maxsq);
        let need = crate::engine::pairloop::vatom_need(sim);
        crate::engine::pairloop::vatom_loop(
            &sim.atoms.x,
            list,
            tight,
            need,
            &k,
            &mut va,
            &mut self.vblocks,
        );
        sim.force.vatom_pair = va;
    }
}

impl Pair for PairSphTaitwaterMorris {
    sph_pair_lifecycle!(
        "sph/taitwater/morris",
        "attributes energy, density, and velocity estimates",
        true,
        "Incorrect args for pair_style sph/taitwater/morris coefficients",
        false,
        super::sph_common::StabilityKind::Morris
    );
    fn compute(&mut self, sim: &mut Sim) -> Result<()> {
        let co = &self.co;
        self.fused.half_only = true;
        if sim.force.precision == super::sph_fused::Precision::Mixed {
            if let Some(swept) = super::sph_fused::run(sim, (co, true), None, None, &mut self.fused)
            {
                if !swept.vatom {
                    self.vatom_pass(sim);
                }
                return Ok(());
            }
        }
        let mass = type_masses(sim);
        if sim.neighbor.vest_ghost.is_none() {
            let a = &sim.atoms;
            // one pass: position, vest, P/ρ² (LAMMPS's operation order) and 1/ρ
            use rayon::prelude::*;
            let mut ps = std::mem::take(&mut self.ps);
            (0..a.len())
                .into_par_iter()
                .with_min_len(4096)
                .map(|i| {
                    let rho = a.rho[i];
                    SphP {
                        x: a.x[i],
                        v: a.vest[i],
                        s0: tait_p_over_rho2_one(co, a.typ[i] as usize, rho),
                        s1: 1.0 / rho,
                    }
                })
                .collect_into_vec(&mut ps);
            let vir = super::sph_batch::morris_loop(sim, &ps, co, &mass, &mut self.blocks);
            self.ps = ps;
            for k in 0..6 {
                sim.force.virial[k] += vir[k];
            }
            if sim.force.vflag_atom {
                self.tally_atom(sim, &mass);
            }
            return Ok(());
        }
        let pr = tait_p_over_rho2(sim, co);
        let irho: Vec<f64> = sim.atoms.rho.iter().map(|r| 1.0 / r).collect();
        let t = with_outputs(sim, |sim, out| {
            let k = MorrisKernel {
                co,
                typ: &sim.atoms.typ,
                mass: &mass,
                irho: &irho,
                pr: &pr,
                vest: VestView::new(sim),
            };
            super::sph_common::sph_half_loop(sim, co, &k, out, sim.force.evflag)
        });
        add_tallies(sim, &t);
        if sim.force.vflag_atom {
            self.tally_atom(sim, &mass);
        }
        Ok(())
    }
    fn sub_style_mut(&mut self, name: &str) -> Option<&mut dyn Pair> {
        (name == self.style()).then_some(self as &mut dyn Pair)
    }
    fn fused_part(&self) -> Option<super::sph_fused::Part<'_>> {
        Some(super::sph_fused::Part::Morris(&self.co))
    }
    fn runs_mixed(&self) -> bool {
        super::sph_simd::available()
    }
    fn vatom_pass(&mut self, sim: &mut Sim) {
        if sim.force.vflag_atom {
            let mass = type_masses(sim);
            self.tally_atom(sim, &mass);
        }
    }
}
