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
    /// Accumulators of the per-atom virial pass.
    vblocks: super::sph_common::Blocks<[f64; 6]>,
    /// The buffers of the fused sweep, which runs the style in mixed precision.
    fused: super::sph_fused::Scratch,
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
/// pass over the same kernel ([`monaghan_vatom`], with accumulators of this call).
pub fn monaghan_passes(
    sim: &mut Sim,
    co: &SphCoeffs,
    arrays: (&[f64], &[f64], &[f64]),
    lrc: Option<fn(f64) -> f64>,
    simd_done: bool,
) {
    if !simd_done {
        monaghan_force_pass(sim, co, arrays, lrc);
    }
    monaghan_vatom(sim, co, arrays, lrc, &mut Default::default());
}

/// The Monaghan kernel of the current state.
fn monaghan_kernel<'a>(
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

/// The scalar Monaghan force pass (forces, drho, desph and the tallies).
fn monaghan_force_pass(
    sim: &mut Sim,
    co: &SphCoeffs,
    arrays: (&[f64], &[f64], &[f64]),
    lrc: Option<fn(f64) -> f64>,
) {
    let t = with_outputs(sim, |sim, out| {
        super::sph_common::sph_half_loop(
            sim,
            co,
            &monaghan_kernel(sim, co, arrays, lrc),
            out,
            sim.force.evflag,
        )
    });
    add_tallies(sim, &t);
}

/// On steps with `vflag_atom`: the per-atom virial of the Monaghan kernel
/// ([`crate::engine::pairloop::vatom_loop`] over the in-cutoff pairs,
/// [`crate::engine::pairloop::vatom_pairs`]), with the accumulators `blocks`.
pub fn monaghan_vatom(
    sim: &mut Sim,
    co: &SphCoeffs,
    arrays: (&[f64], &[f64], &[f64]),
    lrc: Option<fn(f64) -> f64>,
    blocks: &mut super::sph_common::Blocks<[f64; 6]>,
) {
    if !sim.force.vflag_atom {
        return;
    }
    let mut va = std::mem::take(&mut sim.force.vatom_pair);
    let maxsq = co.tab.iter().map(|t| t.cutsq).fold(0.0, f64::max);
    let (list, tight) = crate::engine::pairloop::vatom_pairs(sim, maxsq);
    let k = monaghan_kernel(sim, co, arrays, lrc);
    if k.vest.ghost.is_none() && k.lrc.is_none() && k.orient.is_none() {
        // the common case on the packed particles: one cache line per neighbour
        use rayon::prelude::*;
        let (_, pr, c) = arrays;
        let a = &sim.atoms;
        let nall = a.len().min(pr.len()).min(c.len());
        let packed: Vec<Packed> = (0..nall)
            .into_par_iter()
            .with_min_len(4096)
            .map(|i| Packed {
                v: a.vest[i],
                pr: pr[i],
                c: c[i],
                rho: a.rho[i],
                typ: a.typ[i] as usize,
            })
            .collect();
        let pk = PackedMonaghan {
            co,
            mass: arrays.0,
            p: &packed,
        };
        let need = crate::engine::pairloop::vatom_need(sim);
        crate::engine::pairloop::vatom_loop(&a.x[..nall], list, tight, need, &pk, &mut va, blocks);
    } else {
        let need = crate::engine::pairloop::vatom_need(sim);
        crate::engine::pairloop::vatom_loop(&sim.atoms.x, list, tight, need, &k, &mut va, blocks);
    }
    sim.force.vatom_pair = va;
}

/// One particle's inputs of [`PackedMonaghan`] (one cache line).
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(64))]
struct Packed {
    v: Vec3,
    pr: f64,
    c: f64,
    rho: f64,
    typ: usize,
}

/// [`MonaghanKernel`]'s `fpair` without a velocity-estimate ghost copy, a long-range
/// term or a one-sided viscosity, on packed particles: the same arithmetic.
struct PackedMonaghan<'a> {
    co: &'a SphCoeffs,
    mass: &'a [f64],
    p: &'a [Packed],
}

impl PairKernel for PackedMonaghan<'_> {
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
    fn fpair(&self, i: usize, j: usize, _image: bool, _s: u8, del: &Vec3, rsq: f64) -> Option<f64> {
        let (pi, pj) = (&self.p[i], &self.p[j]);
        let t = self.co.get(pi.typ, pj.typ);
        if !(rsq < t.cutsq) {
            return None;
        }
        let w = t.h - rsq.sqrt();
        let wfd = w * w * t.kw;
        let dv = pi.v - pj.v;
        let dvdr = del.dot(&dv);
        let fvisc = if dvdr < 0.0 {
            let mu = t.h * dvdr / (rsq + t.reg);
            -t.visc * (pi.c + pj.c) * mu / (pi.rho + pj.rho)
        } else {
            0.0
        };
        let (mi, mj) = (self.mass[pi.typ], self.mass[pj.typ]);
        Some(-mi * mj * (pi.pr + pj.pr + fvisc) * wfd)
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
        self.fused.half_only = true;
        if sim.force.precision == super::sph_fused::Precision::Mixed {
            if let Some(swept) =
                super::sph_fused::run(sim, (co, false), None, None, &mut self.fused)
            {
                if !swept.vatom {
                    self.vatom_pass(sim);
                }
                return Ok(());
            }
        }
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
        if !simd {
            monaghan_force_pass(sim, co, (&mass, &pr, &c), None);
        }
        monaghan_vatom(sim, co, (&mass, &pr, &c), None, &mut self.vblocks);
        Ok(())
    }
    fn sub_style_mut(&mut self, name: &str) -> Option<&mut dyn Pair> {
        (name == self.style()).then_some(self as &mut dyn Pair)
    }
    fn fused_part(&self) -> Option<super::sph_fused::Part<'_>> {
        Some(super::sph_fused::Part::Tait(&self.co))
    }
    fn runs_mixed(&self) -> bool {
        super::sph_simd::available()
    }
    fn vatom_pass(&mut self, sim: &mut Sim) {
        if !sim.force.vflag_atom {
            return;
        }
        use rayon::prelude::*;
        let co = &self.co;
        let pr = tait_p_over_rho2(sim, co);
        let c: Vec<f64> = sim
            .atoms
            .typ
            .par_iter()
            .with_min_len(4096)
            .map(|&t| co.c0[t as usize])
            .collect();
        let mass = type_masses(sim);
        monaghan_vatom(sim, co, (&mass, &pr, &c), None, &mut self.vblocks);
    }
}
