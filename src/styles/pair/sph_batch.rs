//! The sph/taitwater/morris loop during steps: [`morris_loop`] runs the 4-lane loop
//! of [`super::sph_simd`] where the CPU has AVX2, else the batched loop here. For
//! each atom i its neighbours within the cutoff are first gathered into
//! small structure-of-arrays buffers, then the pair terms are computed in one
//! branch-free loop the compiler vectorises (4 lanes with AVX2, chosen at run time),
//! then the results are added to i and scattered to the j's in list order. The
//! arithmetic per pair is the scalar kernel's, operation for operation, so the result
//! does not depend on the batching.

use super::sph_common::{Blocks, SphAcc, SphCoeffs, SphP};
use crate::engine::neighbor::{NeighList, TightList};
use crate::sim::Sim;
use crate::system::Vec3;

/// Batch capacity (neighbours of one atom are processed in chunks of this size).
const CAP: usize = 64;

/// Gathered inputs and computed outputs of one batch.
struct Batch {
    j: [u32; CAP],
    dx: [f64; CAP],
    dy: [f64; CAP],
    dz: [f64; CAP],
    rsq: [f64; CAP],
    vx: [f64; CAP],
    vy: [f64; CAP],
    vz: [f64; CAP],
    s0: [f64; CAP],
    s1: [f64; CAP],
    h: [f64; CAP],
    kw: [f64; CAP],
    visc: [f64; CAP],
    mj: [f64; CAP],
    // outputs
    fx: [f64; CAP],
    fy: [f64; CAP],
    fz: [f64; CAP],
    ai: [f64; CAP],
    aj: [f64; CAP],
    de: [f64; CAP],
}

impl Batch {
    fn new() -> Box<Batch> {
        Box::new(Batch {
            j: [0; CAP],
            dx: [0.0; CAP],
            dy: [0.0; CAP],
            dz: [0.0; CAP],
            rsq: [0.0; CAP],
            vx: [0.0; CAP],
            vy: [0.0; CAP],
            vz: [0.0; CAP],
            s0: [0.0; CAP],
            s1: [0.0; CAP],
            h: [0.0; CAP],
            kw: [0.0; CAP],
            visc: [0.0; CAP],
            mj: [0.0; CAP],
            fx: [0.0; CAP],
            fy: [0.0; CAP],
            fz: [0.0; CAP],
            ai: [0.0; CAP],
            aj: [0.0; CAP],
            de: [0.0; CAP],
        })
    }

    /// The Morris terms of the first `m` gathered pairs (`s0` = P/ρ², `s1` = 1/ρ).
    #[inline(always)]
    fn morris(&mut self, pi: &SphP, mi: f64, m: usize) {
        let m = m.min(CAP);
        for k in 0..m {
            let w = self.h[k] - self.rsq[k].sqrt();
            let wfd = w * w * self.kw[k];
            let dvx = pi.v.x - self.vx[k];
            let dvy = pi.v.y - self.vy[k];
            let dvz = pi.v.z - self.vz[k];
            let (dx, dy, dz) = (self.dx[k], self.dy[k], self.dz[k]);
            let dvdr = dx * dvx + dy * dvy + dz * dvz;
            let mj = self.mj[k];
            let mm = mi * mj;
            let fvisc = 2.0 * self.visc[k] * pi.s1 * self.s1[k] * mm * wfd;
            let fpair = -mm * (pi.s0 + self.s0[k]) * wfd;
            self.de[k] = -0.5 * (fpair * dvdr + fvisc * (dvx * dvx + dvy * dvy + dvz * dvz));
            self.fx[k] = dx * fpair + dvx * fvisc;
            self.fy[k] = dy * fpair + dvy * fvisc;
            self.fz[k] = dz * fpair + dvz * fvisc;
            self.ai[k] = mj * dvdr * wfd;
            self.aj[k] = mi * dvdr * wfd;
        }
    }
}

/// Add the first `m` computed pairs to i's sums, the j accumulators and the virial.
#[inline(always)]
fn scatter<const EV: bool>(
    b: &Batch,
    m: usize,
    acc: &mut [SphAcc],
    fi: &mut Vec3,
    ai: &mut f64,
    bi: &mut f64,
    vir: &mut [f64; 6],
) {
    for k in 0..m.min(CAP) {
        let f = Vec3::new(b.fx[k], b.fy[k], b.fz[k]);
        *fi += f;
        *ai += b.ai[k];
        *bi += b.de[k];
        if let Some(q) = acc.get_mut(b.j[k] as usize) {
            q.f -= f;
            q.drho += b.aj[k];
            q.de += b.de[k];
        }
        if EV {
            let (dx, dy, dz) = (b.dx[k], b.dy[k], b.dz[k]);
            vir[0] += dx * f.x;
            vir[1] += dy * f.y;
            vir[2] += dz * f.z;
            vir[3] += dx * f.y;
            vir[4] += dx * f.z;
            vir[5] += dy * f.z;
        }
    }
}

/// Atoms `lo..hi`: gather, compute, scatter.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn block<const EV: bool>(inp: &BatchIn, lo: usize, hi: usize, acc: &mut [SphAcc]) -> [f64; 6] {
    let BatchIn {
        ps,
        typ,
        co,
        mass,
        list,
        tight,
    } = *inp;
    let mut vir = [0.0f64; 6];
    let n1 = co.n + 1;
    let nall = ps.len().min(typ.len());
    let mut b = Batch::new();
    for i in lo..hi.min(nall) {
        let pi = ps[i];
        let ti = typ[i] as usize;
        let Some(row) = co.tab.get(ti * n1..(ti + 1) * n1) else {
            continue;
        };
        let mi = mass[ti];
        let mut fi = Vec3::zeros();
        let mut ai = 0.0;
        let mut bi = 0.0;
        let mut m = 0;
        let nbrs = list.pairs(tight, i);
        for e in nbrs {
            let j = e.j as usize;
            if j >= nall {
                continue;
            }
            // SAFETY: j < nall <= ps.len(), typ.len()
            let pj = unsafe { ps.get_unchecked(j) };
            let xj = pj.x + list.shifts[e.shift as usize];
            let del = pi.x - xj;
            let rsq = del.x * del.x + del.y * del.y + del.z * del.z;
            let tj = unsafe { *typ.get_unchecked(j) } as usize;
            let Some(t) = row.get(tj) else {
                continue;
            };
            // branch-free compaction: every candidate is written to slot m, and m
            // moves on only for pairs inside the cutoff
            b.j[m] = j as u32;
            b.dx[m] = del.x;
            b.dy[m] = del.y;
            b.dz[m] = del.z;
            b.rsq[m] = rsq;
            b.vx[m] = pj.v.x;
            b.vy[m] = pj.v.y;
            b.vz[m] = pj.v.z;
            b.s0[m] = pj.s0;
            b.s1[m] = pj.s1;
            b.h[m] = t.h;
            b.kw[m] = t.kw;
            b.visc[m] = t.visc;
            b.mj[m] = mass[tj];
            m += (rsq < t.cutsq) as usize;
            if m == CAP {
                b.morris(&pi, mi, m);
                scatter::<EV>(&b, m, acc, &mut fi, &mut ai, &mut bi, &mut vir);
                m = 0;
            }
        }
        if m > 0 {
            b.morris(&pi, mi, m);
            scatter::<EV>(&b, m, acc, &mut fi, &mut ai, &mut bi, &mut vir);
        }
        let q = &mut acc[i];
        q.f += fi;
        q.drho += ai;
        q.de += bi;
    }
    vir
}

/// The inputs of the batched loop: packed particles, types, coefficients, masses,
/// the half list and, when sph/rhosum found them, the in-cutoff pairs.
#[derive(Clone, Copy)]
struct BatchIn<'a> {
    ps: &'a [SphP],
    typ: &'a [i32],
    co: &'a SphCoeffs,
    mass: &'a [f64],
    list: &'a NeighList,
    tight: Option<&'a TightList>,
}

/// [`block`] compiled with AVX2 so the batch loop runs 4 lanes wide (no FMA
/// contraction: the results equal the baseline build's).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn block_avx2<const EV: bool>(
    inp: &BatchIn,
    lo: usize,
    hi: usize,
    acc: &mut [SphAcc],
) -> [f64; 6] {
    block::<EV>(inp, lo, hi, acc)
}

/// [`block`] in the best build this CPU runs.
fn block_best<const EV: bool>(inp: &BatchIn, lo: usize, hi: usize, acc: &mut [SphAcc]) -> [f64; 6] {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked just above)
        return unsafe { block_avx2::<EV>(inp, lo, hi, acc) };
    }
    block::<EV>(inp, lo, hi, acc)
}

/// The one set of Morris constants when every type pair and every type share them.
fn uniform(co: &SphCoeffs, mass: &[f64]) -> Option<super::sph_simd::MorrisConst> {
    let n = co.n;
    if n == 0 || mass.len() <= n {
        return None;
    }
    let t0 = *co.get(1, 1);
    if !(t0.cutsq > 0.0) {
        return None;
    }
    for i in 1..=n {
        if mass[i] != mass[1] {
            return None;
        }
        for j in 1..=n {
            let t = co.get(i, j);
            if (t.cutsq, t.h, t.kw, t.visc) != (t0.cutsq, t0.h, t0.kw, t0.visc) {
                return None;
            }
        }
    }
    Some(super::sph_simd::MorrisConst {
        cutsq: t0.cutsq,
        h: t0.h,
        kw: t0.kw,
        visc: t0.visc,
        m: mass[1],
    })
}

/// The Morris forces, drho and desph of the current step added to the atoms;
/// returns the virial (zero unless `sim.force.evflag`). `ps` holds x, vest, P/ρ² and
/// 1/ρ per atom. Parallel over contiguous atom blocks, reduced in block order. With
/// one set of pair constants and AVX2 the 4-lane loop of [`super::sph_simd`] runs.
pub fn morris_loop(
    sim: &mut Sim,
    ps: &[SphP],
    co: &SphCoeffs,
    mass: &[f64],
    blocks: &mut Blocks<SphAcc>,
) -> [f64; 6] {
    let nall = ps.len();
    let list = &sim.neighbor.list;
    let typ = &sim.atoms.typ;
    let n = list.inum().min(nall);
    let ev = sim.force.evflag;
    let vir = if super::sph_simd::available() {
        let uni = uniform(co, mass);
        let n1 = co.n + 1;
        let shifts = super::sph_simd::padded_shifts(list);
        let inp = super::sph_simd::MorrisIn {
            ps,
            list,
            tight: super::sph_common::tight_for(sim, co),
            shifts: &shifts,
            k: uni.unwrap_or(super::sph_simd::MorrisConst {
                cutsq: 0.0,
                h: 0.0,
                kw: 0.0,
                visc: 0.0,
                m: 0.0,
            }),
            typed: uni.is_none().then_some(super::sph_simd::MorrisTyped {
                typ,
                tab: &co.lanes,
                mass,
                n1,
            }),
        };
        blocks.run(n, nall, &list.offsets, |lo, hi, acc| {
            if ev {
                super::sph_simd::morris::<true>(&inp, lo, hi, acc)
            } else {
                super::sph_simd::morris::<false>(&inp, lo, hi, acc)
            }
        })
    } else {
        let inp = BatchIn {
            ps,
            typ,
            co,
            mass,
            list,
            tight: super::sph_common::tight_for(sim, co),
        };
        blocks.run(n, nall, &list.offsets, |lo, hi, acc| {
            if ev {
                block_best::<true>(&inp, lo, hi, acc)
            } else {
                block_best::<false>(&inp, lo, hi, acc)
            }
        })
    };
    super::sph_common::add_accumulators(sim, blocks);
    vir
}
