//! `pair_style sph/heatconduction`: heat (or concentration) diffusion between SPH
//! particles; changes desph only (semantics §4.5).

use super::sph_common::sph_pair_lifecycle;
use super::sph_common::{type_masses, with_outputs, SphCoeffs};
use super::{Pair, PairInit};
use crate::engine::pairloop::{PairKernel, PairOut};
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;

/// Pair style sph/heatconduction.
#[derive(Debug, Default)]
pub struct PairSphHeatconduction {
    co: SphCoeffs,
    blocks: super::sph_common::Blocks<f64>,
    ps: Vec<[f64; 8]>,
}

/// Factory for the registry.
pub fn create() -> Box<dyn Pair> {
    Box::new(PairSphHeatconduction::default())
}

struct HeatKernel<'a> {
    co: &'a SphCoeffs,
    typ: &'a [i32],
    /// `2 mi mj/(mi + mj)` per type pair, flattened like the coefficient table.
    mred: &'a [f64],
    irho: &'a [f64],
    e: &'a [f64],
}

impl PairKernel for HeatKernel<'_> {
    const FORCE: bool = false;
    const A: bool = false;
    const B: bool = true;
    #[inline(always)]
    fn pair(
        &self,
        i: usize,
        j: usize,
        _im: bool,
        _s: u8,
        _del: &Vec3,
        rsq: f64,
    ) -> Option<PairOut> {
        let ti = self.typ[i] as usize;
        let tj = self.typ[j] as usize;
        let k = ti * (self.co.n + 1) + tj;
        let t = &self.co.tab[k];
        if !(rsq < t.cutsq) {
            return None;
        }
        let w = t.h - rsq.sqrt();
        let wfd = w * w * t.kw;
        let de =
            self.mred[k] * (self.irho[i] + self.irho[j]) * (t.visc * (self.e[i] - self.e[j]) * wfd);
        Some(PairOut {
            b_i: de,
            b_j: -de,
            ..Default::default()
        })
    }
}

impl PairSphHeatconduction {
    /// The pass on the 4-lane loop of [`super::sph_simd`]: desph added to the atoms.
    fn simd(&mut self, sim: &mut Sim, mred: &[f64], irho: &[f64]) {
        use rayon::prelude::*;
        let a = &sim.atoms;
        let nall = a.len().min(irho.len());
        (0..nall)
            .into_par_iter()
            .with_min_len(4096)
            .map(|i| {
                let x = a.x[i];
                [x.x, x.y, x.z, a.esph[i], irho[i], 0.0, 0.0, 0.0]
            })
            .collect_into_vec(&mut self.ps);
        let co = &self.co;
        let list = &sim.neighbor.list;
        let shifts = super::sph_simd::padded_shifts(list);
        let inp = super::sph_simd::HeatIn {
            ps: &self.ps,
            list,
            tight: super::sph_common::tight_for(sim, co),
            shifts: &shifts,
            typ: &a.typ,
            tab: &co.lanes,
            mred,
            n1: co.n + 1,
        };
        let n = list.inum().min(nall);
        self.blocks.run(n, nall, &list.offsets, |lo, hi, acc| {
            super::sph_simd::heat(&inp, lo, hi, acc);
            [0.0; 6]
        });
        let bufs = self.blocks.bufs();
        sim.atoms.desph[..nall]
            .par_chunks_mut(4096)
            .enumerate()
            .for_each(|(c, de)| {
                for (o, d) in de.iter_mut().enumerate() {
                    let mut s = *d;
                    for b in bufs {
                        s += b[c * 4096 + o];
                    }
                    *d = s;
                }
            });
    }
}

impl Pair for PairSphHeatconduction {
    sph_pair_lifecycle!(
        "sph/heatconduction",
        "attributes energy and density",
        false,
        "Incorrect number of args for pair_style sph/heatconduction coefficients",
        false,
        super::sph_common::StabilityKind::Heat
    );
    fn compute(&mut self, sim: &mut Sim) -> Result<()> {
        let co = &self.co;
        let n = co.n;
        let mass = type_masses(sim);
        let mut mred = vec![0.0; (n + 1) * (n + 1)];
        for i in 1..=n {
            for j in 1..=n {
                mred[i * (n + 1) + j] = 2.0 * mass[i] * mass[j] / (mass[i] + mass[j]);
            }
        }
        use rayon::prelude::*;
        let irho: Vec<f64> = sim
            .atoms
            .rho
            .par_iter()
            .with_min_len(4096)
            .map(|r| 1.0 / r)
            .collect();
        if super::sph_simd::available() {
            self.simd(sim, &mred, &irho);
            return Ok(());
        }
        with_outputs(sim, |sim, out| {
            let k = HeatKernel {
                co,
                typ: &sim.atoms.typ,
                mred: &mred,
                irho: &irho,
                e: &sim.atoms.esph,
            };
            super::sph_common::sph_half_loop(sim, co, &k, out, false)
        });
        Ok(())
    }
    fn sub_style_mut(&mut self, name: &str) -> Option<&mut dyn Pair> {
        (name == self.style()).then_some(self as &mut dyn Pair)
    }
    fn fused_part(&self) -> Option<super::sph_fused::Part<'_>> {
        Some(super::sph_fused::Part::Heat(&self.co))
    }
}
