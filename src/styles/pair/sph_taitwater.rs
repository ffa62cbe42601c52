//! `pair_style sph/taitwater`: Tait equation of state with Monaghan's artificial
//! viscosity (LAMMPS's `PairSPHTaitwater`, semantics §4.2).

use super::sph_common::sph_pair_lifecycle;
use super::sph_common::{add_tallies, type_masses, with_outputs, SphCoeffs, VestView};
use super::{Pair, PairInit};
use crate::engine::pairloop::{PairKernel, PairOut};
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;

/// Pair style sph/taitwater.
#[derive(Debug, Default)]
pub struct PairSphTaitwater {
    co: SphCoeffs,
    blocks: super::sph_common::Blocks<super::sph_common::SphAcc>,
    ps: Vec<super::sph_common::SphP>,
}

/// Factory for the registry.
pub fn create() -> Box<dyn Pair> {
    Box::new(PairSphTaitwater::default())
}

/// `P/ρ²` of the Tait EOS for a particle of type `t` and density `rho`, with LAMMPS's
/// operation order: `tmp = ρ/ρ0; f = tmp³; f = B (f·f·tmp − 1)/(ρ·ρ)`.
#[inline(always)]
pub fn tait_p_over_rho2_one(co: &SphCoeffs, t: usize, rho: f64) -> f64 {
    let tmp = rho / co.rho0[t];
    let f = tmp * tmp * tmp;
    co.b[t] * (f * f * tmp - 1.0) / (rho * rho)
}

/// Per-particle `P/ρ²` of the Tait EOS ([`tait_p_over_rho2_one`]).
pub fn tait_p_over_rho2(sim: &Sim, co: &SphCoeffs) -> Vec<f64> {
    use rayon::prelude::*;
    let a = &sim.atoms;
    (0..a.len())
        .into_par_iter()
        .with_min_len(4096)
        .map(|i| tait_p_over_rho2_one(co, a.typ[i] as usize, a.rho[i]))
        .collect()
}

/// The Monaghan pass of a step (sph/taitwater, sph/idealgas) on the 4-lane loop of
/// [`super::sph_simd`], with P/ρ² `pr` and sound speed `c` per particle; false (and
/// nothing done) at run setup, where ghosts may hold a stale vest, or without AVX2.
pub fn monaghan_step(
    sim: &mut Sim,
    co: &SphCoeffs,
    pr: &[f64],
    c: &[f64],
    blocks: &mut super::sph_common::Blocks<super::sph_common::SphAcc>,
    ps: &mut Vec<super::sph_common::SphP>,
) -> bool {
    use rayon::prelude::*;
    if sim.neighbor.vest_ghost.is_some() || !super::sph_simd::available() {
        return false;
    }
    let mass = type_masses(sim);
    let a = &sim.atoms;
    let nall = a.len().min(pr.len()).min(c.len());
    (0..nall)
        .into_par_iter()
        .with_min_len(4096)
        .map(|i| super::sph_common::SphP {
            x: a.x[i],
            v: a.vest[i],
            s0: pr[i],
            s1: c[i],
        })
        .collect_into_vec(ps);
    let orient = co
        .one_sided()
        .then(|| super::sph_common::Orientation::new(sim));
    let list = &sim.neighbor.list;
    let shifts = super::sph_simd::padded_shifts(list);
    let inp = super::sph_simd::MonaghanIn {
        ps,
        rho: &a.rho,
        list,
        tight: super::sph_common::tight_for(sim, co),
        shifts: &shifts,
        typ: &a.typ,
        tab: &co.lanes,
        mass: &mass,
        n1: co.n + 1,
        orient: orient.as_ref(),
    };
    let ev = sim.force.evflag;
    let n = list.inum().min(nall);
    let vir = blocks.run(n, nall, &list.offsets, |lo, hi, acc| {
        if ev {
            super::sph_simd::monaghan::<true>(&inp, lo, hi, acc)
        } else {
            super::sph_simd::monaghan::<false>(&inp, lo, hi, acc)
        }
    });
    super::sph_common::add_accumulators(sim, blocks);
    for k in 0..6 {
        sim.force.virial[k] += vir[k];
    }
    true
}

/// What sph/taitwater, sph/idealgas and sph/lj do once their per-particle P/ρ² (`pr`)
/// and sound speeds (`c`) are known: the scalar Monaghan pass unless the SIMD step
/// already ran (`simd_done`), then, on steps that ask for it, the per-atom virial
/// pass over the same kernel.
pub fn monaghan_passes(
    sim: &mut Sim,
    co: &SphCoeffs,
    (mass, pr, c): (&[f64], &[f64], &[f64]),
    lrc: Option<fn(f64) -> f64>,
    simd_done: bool,
) {
    fn kernel<'a>(
        sim: &'a Sim,
        co: &'a SphCoeffs,
        (mass, pr, c): (&'a [f64], &'a [f64], &'a [f64]),
        lrc: Option<fn(f64) -> f64>,
    ) -> MonaghanKernel<'a> {
        MonaghanKernel {
            co,
            typ: &sim.atoms.typ,
            mass,
            rho: &sim.atoms.rho,
            pr,
            c,
            vest: VestView::new(sim),
            lrc,
            orient: co
                .one_sided()
                .then(|| super::sph_common::Orientation::new(sim)),
        }
    }
    if !simd_done {
        let t = with_outputs(sim, |sim, out| {
            super::sph_common::sph_half_loop(
                sim,
                co,
                &kernel(sim, co, (mass, pr, c), lrc),
                out,
                sim.force.evflag,
            )
        });
        add_tallies(sim, &t);
    }
    if sim.force.vflag_atom {
        let mut va = std::mem::take(&mut sim.force.vatom_pair);
        crate::engine::pairloop::vatom_loop(
            &sim.atoms.x,
            &sim.neighbor.list,
            &kernel(sim, co, (mass, pr, c), lrc),
            &mut va,
        );
        sim.force.vatom_pair = va;
    }
}

/// The taitwater pair kernel (also used by sph/idealgas and sph/lj, which differ only
/// in the per-particle pressure term and sound speed).
pub struct MonaghanKernel<'a> {
    pub co: &'a SphCoeffs,
    pub typ: &'a [i32],
    pub mass: &'a [f64],
    pub rho: &'a [f64],
    /// P/ρ² per particle.
    pub pr: &'a [f64],
    /// Sound speed per particle.
    pub c: &'a [f64],
    pub vest: VestView<'a>,
    /// Constant added to both P/ρ² terms of a pair with cutoff h (sph/lj's long-range
    /// correction); `None` for the other styles.
    pub lrc: Option<fn(f64) -> f64>,
    /// LAMMPS's orientation of each pair, where the viscosity of a cross-type pair
    /// depends on it ([`SphCoeffs::visc_upper_only`] with several types); `None`
    /// when the table is symmetric.
    pub orient: Option<super::sph_common::Orientation<'a>>,
}

impl PairKernel for MonaghanKernel<'_> {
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
        let fvisc = if dvdr < 0.0 {
            let mu = t.h * dvdr / (rsq + t.reg);
            // the viscosity LAMMPS reads: [itype][jtype] of its own orientation
            let visc = match &self.orient {
                Some(o) if ti != tj && !o.i_first(i, j, image, del) => self.co.get(tj, ti).visc,
                _ => t.visc,
            };
            -visc * (self.c[i] + self.c[j]) * mu / (self.rho[i] + self.rho[j])
        } else {
            0.0
        };
        let (mi, mj) = (self.mass[ti], self.mass[tj]);
        let (mut fi, mut fj) = (self.pr[i], self.pr[j]);
        if let Some(l) = self.lrc {
            let c = l(t.h);
            fi += c;
            fj += c;
        }
        let fpair = -mi * mj * (fi + fj + fvisc) * wfd;
        let de = -0.5 * fpair * dvdr;
        Some(PairOut {
            f: del * fpair,
            fpair,
            a_i: mj * dvdr * wfd,
            a_j: mi * dvdr * wfd,
            b_i: de,
            b_j: de,
            e: 0.0,
        })
    }
}

impl Pair for PairSphTaitwater {
    sph_pair_lifecycle!(
        "sph/taitwater",
        "attributes energy, density, and velocity estimates",
        true,
        "Incorrect args for pair_style sph/taitwater coefficients",
        false,
        super::sph_common::StabilityKind::Tait
    );
    fn compute(&mut self, sim: &mut Sim) -> Result<()> {
        let co = &self.co;
        let pr = tait_p_over_rho2(sim, co);
        use rayon::prelude::*;
        let c: Vec<f64> = sim
            .atoms
            .typ
            .par_iter()
            .with_min_len(4096)
            .map(|&t| co.c0[t as usize])
            .collect();
        let mass = type_masses(sim);
        let simd = monaghan_step(sim, co, &pr, &c, &mut self.blocks, &mut self.ps);
        monaghan_passes(sim, co, (&mass, &pr, &c), None, simd);
        Ok(())
    }
    fn sub_style_mut(&mut self, name: &str) -> Option<&mut dyn Pair> {
        (name == self.style()).then_some(self as &mut dyn Pair)
    }
    fn fused_part(&self) -> Option<super::sph_fused::Part<'_>> {
        Some(super::sph_fused::Part::Tait(&self.co))
    }
    fn vatom_pass(&mut self, sim: &mut Sim) {
        if !sim.force.vflag_atom {
            return;
        }
        let co = &self.co;
        let pr = tait_p_over_rho2(sim, co);
        let c: Vec<f64> = sim.atoms.typ.iter().map(|&t| co.c0[t as usize]).collect();
        let mass = type_masses(sim);
        monaghan_passes(sim, co, (&mass, &pr, &c), None, true);
    }
}
