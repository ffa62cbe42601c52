//! One sweep of the neighbour list for the sub-styles of `pair_style hybrid[/overlay]`
//! that the thesis decks combine: one SPH force style (sph/taitwater or
//! sph/taitwater/morris), at most one sph/heatconduction and at most one soft, all on
//! the hybrid's one half list. Per group of four neighbours the particle data are
//! loaded once and the momentum/continuity terms, the heat-conduction term and the
//! soft term are computed, each masked by its own sub-style's per-type-pair table
//! (cutoff 0 where the type pair is not the sub-style's, as LAMMPS's skip lists), so
//! every sub-style sees exactly the pairs it would see alone, with its own cutoff.
//!
//! The pair terms are the per-style loops' ([`super::sph_simd`], the soft kernel of
//! [`super::soft`]) operation for operation; only the order in which the terms of
//! different sub-styles are added to f, drho and desph differs from LAMMPS's (all of
//! sub-style 1, then all of sub-style 2), which changes the last bits only. The soft
//! term (sin, cos) is computed lane by lane, only in groups where some lane is inside
//! a soft cutoff, with its special_bonds weight (factor_lj); the SPH terms ignore
//! special_bonds, as in LAMMPS. Energy (soft's) and virial (`del ⊗ f` of the summed
//! pair force, LAMMPS's f·r) are tallied only when `sim.force.evflag`.
//! Where soft's type pairs are a small part of the list (a fluid around a small
//! solid: soft's skip list below [`SOFT_SHARE_MIN`] of the pairs), soft runs on its
//! own skip list after the sweep instead: that is cheaper than testing every group.
//!
//! Run only during steps on CPUs with AVX2 ([`run`] returns false otherwise, and the
//! hybrid style runs its sub-styles one by one as before).

use super::sph_common::{type_masses, Blocks, SphAcc, SphCoeffs, SphP};
use crate::engine::neighbor::NeighList;
use crate::sim::Sim;

/// What a sub-style hands the fused pass ([`super::Pair::fused_part`]).
pub enum Part<'a> {
    /// sph/taitwater's coefficients.
    Tait(&'a SphCoeffs),
    /// sph/taitwater/morris's coefficients.
    Morris(&'a SphCoeffs),
    /// sph/heatconduction's coefficients.
    Heat(&'a SphCoeffs),
    /// soft's `(cutsq, prefactor, cut)` per type pair (flattened, `n + 1` types).
    /// `share`: the part of the list's pairs whose types have a soft term (its skip
    /// list's size).
    Soft {
        n: usize,
        tab: &'a [(f64, f64, f64)],
        share: f64,
    },
}

/// Which sub-styles of a hybrid the fused pass runs (indices into its list).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// The SPH force style.
    pub force: usize,
    /// The heat-conduction style.
    pub heat: Option<usize>,
    /// The soft style.
    pub soft: Option<usize>,
}

impl Plan {
    /// The plan when the sub-styles are one SPH force style plus at most one heat
    /// and at most one soft, and nothing else (at least two sub-styles).
    pub fn new(parts: &[Option<Part<'_>>]) -> Option<Plan> {
        let (mut force, mut heat, mut soft) = (None, None, None);
        for (m, p) in parts.iter().enumerate() {
            let slot = match p.as_ref()? {
                Part::Tait(_) | Part::Morris(_) => &mut force,
                Part::Heat(_) => &mut heat,
                Part::Soft { .. } => &mut soft,
            };
            if slot.replace(m).is_some() {
                return None;
            }
        }
        (parts.len() >= 2).then_some(Plan {
            force: force?,
            heat,
            soft,
        })
    }
}

/// Soft joins the sweep when at least this share of the list's pairs has a soft term
/// (mini_usp2: 0.41, run-loop instructions -2 % against soft's own loop); below it
/// soft's own loop over its skip list is cheaper than the per-group test in the sweep
/// (colon_peristalsis: share 0.03-0.08, -11 % with soft on its own; dcm and
/// colon_tablet: 0.08).
pub const SOFT_SHARE_MIN: f64 = 0.25;

/// Buffers kept from one step to the next.
#[derive(Debug, Default)]
pub struct Scratch {
    blocks: Blocks<SphAcc>,
    ps: Vec<SphP>,
    ex: Vec<[f64; 4]>,
}

/// The inputs of the fused loop.
pub(crate) struct In<'a> {
    /// Packed particles: x, vest, P/ρ² (`s0`), and 1/ρ (Morris) or c0 (Monaghan) in
    /// `s1`.
    ps: &'a [SphP],
    /// Per particle `[esph, 1/ρ, ρ, 0]`.
    ex: &'a [[f64; 4]],
    list: &'a NeighList,
    shifts: &'a [[f64; 4]],
    typ: &'a [i32],
    n1: usize,
    /// The force style's `[cutsq, h, kw, visc]` per type pair, and the masses.
    ftab: &'a [[f64; 4]],
    mass: &'a [f64],
    /// Per type i: the one row of `ftab` and the one mass of every type j, when they
    /// are all the same (a fluid type beside wall types): no per-lane gathers then.
    funi: &'a [Option<([f64; 4], f64)>],
    /// The heat style's `[cutsq, h, kw, D]` and `2 mi mj / (mi + mj)` per type pair.
    htab: &'a [[f64; 4]],
    mred: &'a [f64],
    /// Soft's `(cutsq, prefactor, cut)` per type pair.
    stab: &'a [(f64, f64, f64)],
    special_lj: [f64; 4],
    /// Per type: some pair of it has heat conduction; the largest soft cutsq of its
    /// pairs (0: none).
    hon: &'a [bool],
    smax: &'a [f64],
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::In;
    use crate::styles::pair::sph_common::SphAcc;
    use crate::styles::pair::sph_simd::x86::*;
    use std::arch::x86_64::*;
    use std::f64::consts::PI;

    /// The soft term of lane pairs inside soft's cutoff (`bits`), as
    /// [`crate::styles::pair::soft`]'s kernel computes it; returns the forces per
    /// lane and the energy.
    #[inline(never)]
    unsafe fn soft_lanes(
        inp: &In,
        row: usize,
        tj: &[usize; 4],
        g: &Group,
        (dx, dy, dz, rsq): (__m256d, __m256d, __m256d, __m256d),
        bits: usize,
    ) -> ([[f64; 4]; 3], f64) {
        let mut d = [[0.0f64; 4]; 4];
        _mm256_storeu_pd(d[0].as_mut_ptr(), dx);
        _mm256_storeu_pd(d[1].as_mut_ptr(), dy);
        _mm256_storeu_pd(d[2].as_mut_ptr(), dz);
        _mm256_storeu_pd(d[3].as_mut_ptr(), rsq);
        let mut f = [[0.0f64; 4]; 3];
        let mut e = 0.0;
        for l in 0..g.n {
            if (bits >> l) & 1 == 0 {
                continue;
            }
            let (_, pre, cut) = *inp.stab.get_unchecked(row + tj[l]);
            let s = g.e[l].special as usize;
            let factor = if s == 0 { 1.0 } else { inp.special_lj[s & 3] };
            let r = d[3][l].sqrt();
            let arg = PI * r / cut;
            let fpair = if r > 0.0 {
                factor * pre * arg.sin() * PI / cut / r
            } else {
                0.0
            };
            for c in 0..3 {
                f[c][l] = d[c][l] * fpair;
            }
            e += factor * pre * (1.0 + arg.cos());
        }
        (f, e)
    }

    /// The fused loop over atoms `lo..hi` (see the module docs): `MORRIS` selects the
    /// force style, `HEAT`/`SOFT` whether the hybrid has those sub-styles. Returns
    /// the virial and soft's energy (zero unless `EV`).
    #[inline(always)]
    pub(super) unsafe fn body<
        const EV: bool,
        const MORRIS: bool,
        const HEAT: bool,
        const SOFT: bool,
    >(
        inp: &In,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
    ) -> ([f64; 6], f64) {
        let (ps, ex, list, shifts, typ, n1) =
            (inp.ps, inp.ex, inp.list, inp.shifts, inp.typ, inp.n1);
        let nall = ps.len().min(ex.len()).min(acc.len()).min(typ.len());
        let nn = n1 * n1;
        if nall == 0
            || shifts.is_empty()
            || n1 == 0
            || inp.ftab.len() < nn
            || inp.mass.len() < n1
            || inp.funi.len() < n1
            || (HEAT && (inp.htab.len() < nn || inp.mred.len() < nn || inp.hon.len() < n1))
            || (SOFT && (inp.stab.len() < nn || inp.smax.len() < n1))
        {
            return ([0.0; 6], 0.0);
        }
        let (pp, xp) = (ps.as_ptr() as *const f64, ex.as_ptr() as *const f64);
        let ap = acc.as_mut_ptr() as *mut f64;
        let zero = _mm256_setzero_pd();
        let (two, half) = (_mm256_set1_pd(2.0), _mm256_set1_pd(-0.5));
        let sign = _mm256_set1_pd(-0.0);
        let mut vir = [zero; 6];
        let mut evdwl = 0.0;
        for i in lo..hi.min(nall) {
            let pi = ps[i];
            let (xi, yi, zi) = splat3(&pi.x);
            let (vxi, vyi, vzi) = splat3(&pi.v);
            let (s0i, s1i) = (_mm256_set1_pd(pi.s0), _mm256_set1_pd(pi.s1));
            let exi = *ex.get_unchecked(i);
            let (ei, iri, rhoi) = (
                _mm256_set1_pd(exi[0]),
                _mm256_set1_pd(exi[1]),
                _mm256_set1_pd(exi[2]),
            );
            let ti = (*typ.get_unchecked(i) as usize).min(n1 - 1);
            let row = ti * n1;
            let frow = inp.ftab.as_ptr().add(row);
            let hrow = inp.htab.as_ptr().add(if HEAT { row } else { 0 });
            let mi = *inp.mass.get_unchecked(ti);
            let (vmi, nmi) = (_mm256_set1_pd(mi), _mm256_set1_pd(-mi));
            let uni = *inp.funi.get_unchecked(ti);
            let (ucut, uh, ukw, uvisc, umj) = match uni {
                Some((r, m)) => (
                    _mm256_set1_pd(r[0]),
                    _mm256_set1_pd(r[1]),
                    _mm256_set1_pd(r[2]),
                    _mm256_set1_pd(r[3]),
                    _mm256_set1_pd(m),
                ),
                None => (zero, zero, zero, zero, zero),
            };
            let heat_i = HEAT && *inp.hon.get_unchecked(ti);
            let smax = if SOFT {
                *inp.smax.get_unchecked(ti)
            } else {
                0.0
            };
            let soft_i = SOFT && smax > 0.0;
            let smax = _mm256_set1_pd(smax);
            let (mut ofx, mut ofy, mut ofz) = (zero, zero, zero);
            let (mut odrho, mut ode, mut odh) = (zero, zero, zero);
            for g in groups(list.neighbors(i), nall, shifts.len()) {
                let ([xj, yj, zj, vxj], [vyj, vzj, s0j, s1j]) = load_particles(pp, shifts, &g);
                let tj = [0, 1, 2, 3].map(|l| (*typ.get_unchecked(g.j[l]) as usize).min(n1 - 1));
                let (cutsq, h, kw, visc, vmj) = if uni.is_some() {
                    (ucut, uh, ukw, uvisc, umj)
                } else {
                    let t = |l: usize| _mm256_loadu_pd((*frow.add(tj[l])).as_ptr());
                    let (cutsq, h, kw, visc) = transpose(t(0), t(1), t(2), t(3));
                    let m = |l: usize| *inp.mass.get_unchecked(tj[l]);
                    (cutsq, h, kw, visc, _mm256_set_pd(m(3), m(2), m(1), m(0)))
                };
                let dx = _mm256_sub_pd(xi, xj);
                let dy = _mm256_sub_pd(yi, yj);
                let dz = _mm256_sub_pd(zi, zj);
                let rsq = dot3((dx, dy, dz), (dx, dy, dz));
                let lanes = valid(g.n);
                let inside = _mm256_and_pd(_mm256_cmp_pd(rsq, cutsq, _CMP_LT_OQ), lanes);
                let r = _mm256_sqrt_pd(rsq);
                let w = _mm256_sub_pd(h, r);
                let wfd = _mm256_mul_pd(_mm256_mul_pd(w, w), kw);
                let dvx = _mm256_sub_pd(vxi, vxj);
                let dvy = _mm256_sub_pd(vyi, vyj);
                let dvz = _mm256_sub_pd(vzi, vzj);
                let dvdr = dot3((dx, dy, dz), (dvx, dvy, dvz));
                // [esph, 1/ρ, ρ] of the lanes, where needed (Morris: 1/ρ is s1)
                let (ej, irj, rhoj) = if !MORRIS {
                    let q = |l: usize| _mm256_loadu_pd(xp.add(g.j[l] * 4));
                    let (a, b, c, _) = transpose(q(0), q(1), q(2), q(3));
                    (a, b, c)
                } else if heat_i {
                    let q = |l: usize| *xp.add(g.j[l] * 4);
                    (_mm256_set_pd(q(3), q(2), q(1), q(0)), s1j, zero)
                } else {
                    (zero, zero, zero)
                };
                let (mut fx, mut fy, mut fz, de);
                if MORRIS {
                    // sph/taitwater/morris (the typed Morris loop's order)
                    let vmm = _mm256_mul_pd(vmi, vmj);
                    let nmm = _mm256_xor_pd(vmm, sign);
                    let ci = _mm256_mul_pd(_mm256_mul_pd(two, visc), s1i);
                    let fvisc = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(ci, s1j), vmm), wfd);
                    let fpair = _mm256_mul_pd(_mm256_mul_pd(nmm, _mm256_add_pd(s0i, s0j)), wfd);
                    let dvsq = dot3((dvx, dvy, dvz), (dvx, dvy, dvz));
                    de = _mm256_and_pd(
                        inside,
                        _mm256_mul_pd(
                            half,
                            _mm256_add_pd(_mm256_mul_pd(fpair, dvdr), _mm256_mul_pd(fvisc, dvsq)),
                        ),
                    );
                    let comp = |d: __m256d, dv: __m256d| {
                        _mm256_and_pd(
                            inside,
                            _mm256_add_pd(_mm256_mul_pd(d, fpair), _mm256_mul_pd(dv, fvisc)),
                        )
                    };
                    fx = comp(dx, dvx);
                    fy = comp(dy, dvy);
                    fz = comp(dz, dvz);
                } else {
                    // sph/taitwater (the Monaghan loop's order)
                    let fpair = monaghan_fpair(
                        (h, visc, rsq, dvdr, wfd),
                        (s1i, s1j),
                        (rhoi, rhoj),
                        (s0i, s0j),
                        _mm256_mul_pd(nmi, vmj),
                    );
                    de = _mm256_and_pd(inside, _mm256_mul_pd(_mm256_mul_pd(half, fpair), dvdr));
                    fx = _mm256_and_pd(inside, _mm256_mul_pd(dx, fpair));
                    fy = _mm256_and_pd(inside, _mm256_mul_pd(dy, fpair));
                    fz = _mm256_and_pd(inside, _mm256_mul_pd(dz, fpair));
                }
                let a = _mm256_and_pd(inside, _mm256_mul_pd(_mm256_mul_pd(vmj, dvdr), wfd));
                let aj = _mm256_and_pd(inside, _mm256_mul_pd(_mm256_mul_pd(vmi, dvdr), wfd));
                // sph/heatconduction: de to i, -de to j
                let mut dej = de;
                if heat_i {
                    let t = |l: usize| _mm256_loadu_pd((*hrow.add(tj[l])).as_ptr());
                    let (hc, hh, hkw, d) = transpose(t(0), t(1), t(2), t(3));
                    let mr = |l: usize| *inp.mred.get_unchecked(row + tj[l]);
                    let mred = _mm256_set_pd(mr(3), mr(2), mr(1), mr(0));
                    let hin = _mm256_and_pd(_mm256_cmp_pd(rsq, hc, _CMP_LT_OQ), lanes);
                    let hw = _mm256_sub_pd(hh, r);
                    let hwfd = _mm256_mul_pd(_mm256_mul_pd(hw, hw), hkw);
                    let dh = _mm256_and_pd(
                        hin,
                        _mm256_mul_pd(
                            _mm256_mul_pd(mred, _mm256_add_pd(iri, irj)),
                            _mm256_mul_pd(_mm256_mul_pd(d, _mm256_sub_pd(ei, ej)), hwfd),
                        ),
                    );
                    odh = _mm256_add_pd(odh, dh);
                    dej = _mm256_sub_pd(de, dh);
                }
                // soft, lane by lane where some lane is inside its cutoff (first
                // against the largest cutoff of i's type)
                if soft_i
                    && _mm256_movemask_pd(_mm256_and_pd(
                        _mm256_cmp_pd(rsq, smax, _CMP_LT_OQ),
                        lanes,
                    )) != 0
                {
                    let sc = |l: usize| inp.stab.get_unchecked(row + tj[l]).0;
                    let scut = _mm256_set_pd(sc(3), sc(2), sc(1), sc(0));
                    let sin = _mm256_and_pd(_mm256_cmp_pd(rsq, scut, _CMP_LT_OQ), lanes);
                    let bits = _mm256_movemask_pd(sin) as usize;
                    if bits != 0 {
                        let (sf, e) = soft_lanes(inp, row, &tj, &g, (dx, dy, dz, rsq), bits);
                        fx = _mm256_add_pd(fx, _mm256_loadu_pd(sf[0].as_ptr()));
                        fy = _mm256_add_pd(fy, _mm256_loadu_pd(sf[1].as_ptr()));
                        fz = _mm256_add_pd(fz, _mm256_loadu_pd(sf[2].as_ptr()));
                        if EV {
                            evdwl += e;
                        }
                    }
                }
                ofx = _mm256_add_pd(ofx, fx);
                ofy = _mm256_add_pd(ofy, fy);
                ofz = _mm256_add_pd(ofz, fz);
                odrho = _mm256_add_pd(odrho, a);
                ode = _mm256_add_pd(ode, de);
                if EV {
                    add_virial(&mut vir, (dx, dy, dz), (fx, fy, fz));
                }
                scatter(ap, &g, (fx, fy, fz, aj), dej);
            }
            let q = &mut acc[i];
            q.f += crate::system::Vec3::new(hsum(ofx), hsum(ofy), hsum(ofz));
            q.drho += hsum(odrho);
            q.de += hsum(ode);
            if heat_i {
                q.de += hsum(odh);
            }
        }
        (virial_out(&vir, EV), evdwl)
    }

    isa_twins!(body_avx2, body_avx512,
        [const EV: bool, const MORRIS: bool, const HEAT: bool, const SOFT: bool],
        (inp: &In, lo: usize, hi: usize, acc: &mut [SphAcc]) -> ([f64; 6], f64),
        body [EV, MORRIS, HEAT, SOFT]);
}

/// The fused loop over atoms `lo..hi` in the best build of this CPU (which must have
/// AVX2: [`super::sph_simd::available`]).
fn launch<const EV: bool, const MORRIS: bool, const HEAT: bool, const SOFT: bool>(
    inp: &In,
    lo: usize,
    hi: usize,
    acc: &mut [SphAcc],
) -> ([f64; 6], f64) {
    #[cfg(target_arch = "x86_64")]
    if super::sph_simd::available() {
        let hi = hi.min(inp.list.inum());
        // SAFETY: AVX2 is present (AVX-512F/VL where `wide` says so); every index is
        // clamped to the arrays inside the loop
        return unsafe {
            if super::sph_simd::x86::wide() {
                x86::body_avx512::<EV, MORRIS, HEAT, SOFT>(inp, lo, hi, acc)
            } else {
                x86::body_avx2::<EV, MORRIS, HEAT, SOFT>(inp, lo, hi, acc)
            }
        };
    }
    let _ = (inp, lo, hi, acc);
    unreachable!("sph_fused without AVX2")
}

/// [`launch`] for the style combination (`ev`, Morris, heat, soft) given at run time.
fn dispatch(
    inp: &In,
    (ev, morris, heat, soft): (bool, bool, bool, bool),
    lo: usize,
    hi: usize,
    acc: &mut [SphAcc],
) -> ([f64; 6], f64) {
    macro_rules! pick {
        ($ev:literal, $m:literal) => {
            match (heat, soft) {
                (true, true) => launch::<$ev, $m, true, true>(inp, lo, hi, acc),
                (true, false) => launch::<$ev, $m, true, false>(inp, lo, hi, acc),
                (false, true) => launch::<$ev, $m, false, true>(inp, lo, hi, acc),
                (false, false) => launch::<$ev, $m, false, false>(inp, lo, hi, acc),
            }
        };
    }
    match (ev, morris) {
        (true, true) => pick!(true, true),
        (true, false) => pick!(true, false),
        (false, true) => pick!(false, true),
        (false, false) => pick!(false, false),
    }
}

/// The forces, drho and desph of the plan's sub-styles in one sweep, added to the
/// atoms, with the virial and soft's energy added to `sim.force` (when
/// `sim.force.evflag`). `force`: the SPH force style's coefficients and whether it is
/// Morris's; `heat`, `soft` ([`Part::Soft`]'s fields): the other sub-styles'. Returns
/// false, having done nothing, where the fused loop does not run (run setup, where
/// ghosts may hold a stale vest; no AVX2; tables of another size).
pub fn run(
    sim: &mut Sim,
    (force, morris): (&SphCoeffs, bool),
    heat: Option<&SphCoeffs>,
    soft: Option<(usize, &[(f64, f64, f64)])>,
    sc: &mut Scratch,
) -> bool {
    use rayon::prelude::*;
    let n = force.n;
    let n1 = n + 1;
    let sized = |co: &SphCoeffs| co.n == n && co.lanes.len() == n1 * n1;
    if sim.neighbor.vest_ghost.is_some()
        || !super::sph_simd::available()
        || sim.atoms.ntypes != n
        || !sized(force)
        || force.rho0.len() < n1
        || heat.is_some_and(|h| !sized(h))
        || soft.is_some_and(|(ns, t)| ns != n || t.len() != n1 * n1)
    {
        return false;
    }
    let mass = type_masses(sim);
    let a = &sim.atoms;
    let nall = a.len();
    if a.rho.len() < nall || a.esph.len() < nall || a.vest.len() < nall {
        return false;
    }
    // one pass over the atoms: x, vest, P/ρ² (LAMMPS's operation order), 1/ρ or c0;
    // and esph, 1/ρ, ρ
    (0..nall)
        .into_par_iter()
        .with_min_len(4096)
        .map(|i| {
            let t = (a.typ[i] as usize).min(n);
            let rho = a.rho[i];
            SphP {
                x: a.x[i],
                v: a.vest[i],
                s0: super::sph_taitwater::tait_p_over_rho2_one(force, t, rho),
                s1: if morris { 1.0 / rho } else { force.c0[t] },
            }
        })
        .collect_into_vec(&mut sc.ps);
    (0..nall)
        .into_par_iter()
        .with_min_len(4096)
        .map(|i| [a.esph[i], 1.0 / a.rho[i], a.rho[i], 0.0])
        .collect_into_vec(&mut sc.ex);
    let mut mred = Vec::new();
    let mut hon = Vec::new();
    if let Some(h) = heat {
        mred = vec![0.0; n1 * n1];
        for i in 1..=n {
            for j in 1..=n {
                mred[i * n1 + j] = 2.0 * mass[i] * mass[j] / (mass[i] + mass[j]);
            }
        }
        hon = (0..n1)
            .map(|t| (1..n1).any(|u| h.lanes[t * n1 + u][0] > 0.0))
            .collect();
    }
    // a soft pair with prefactor 0 (a deck's zero term, there only to reach a bond
    // length with the list) adds exact zeros: it is left out
    let stab: Vec<(f64, f64, f64)> = soft.map_or(Vec::new(), |(_, tab)| {
        tab.iter()
            .map(|&(c, pre, cut)| (if pre != 0.0 { c } else { 0.0 }, pre, cut))
            .collect()
    });
    let smax: Vec<f64> = if soft.is_some() {
        (0..n1)
            .map(|t| (1..n1).map(|u| stab[t * n1 + u].0).fold(0.0, f64::max))
            .collect()
    } else {
        Vec::new()
    };
    let funi: Vec<Option<([f64; 4], f64)>> = (0..n1)
        .map(|ti| {
            let r = &force.lanes[ti * n1..(ti + 1) * n1];
            (ti >= 1 && n1 >= 2 && (1..n1).all(|tj| r[tj] == r[1] && mass[tj] == mass[1]))
                .then(|| (r[1], mass[1]))
        })
        .collect();
    // the inner list (the pairs within the force cutoffs plus an inner skin) when it
    // was filtered for this evaluation, else the half list; asked for again
    let nb = &mut sim.neighbor;
    nb.inner.wanted = true;
    let list = nb.inner.get(&nb.list, sim.force.neval).unwrap_or(&nb.list);
    let shifts = super::sph_simd::padded_shifts(list);
    let inp = In {
        ps: &sc.ps,
        ex: &sc.ex,
        list,
        shifts: &shifts,
        typ: &a.typ,
        n1,
        ftab: &force.lanes,
        mass: &mass,
        funi: &funi,
        htab: heat.map_or(&[][..], |h| &h.lanes[..]),
        mred: &mred,
        stab: &stab,
        special_lj: sim.force.special_lj,
        hon: &hon,
        smax: &smax,
    };
    let ev = sim.force.evflag;
    let kinds = (ev, morris, heat.is_some(), soft.is_some());
    let inum = list.inum().min(nall);
    let out = sc
        .blocks
        .run_with(inum, nall, &list.offsets, |lo, hi, acc| {
            dispatch(&inp, kinds, lo, hi, acc)
        });
    super::sph_common::add_accumulators(sim, &mut sc.blocks);
    for (vir, e) in &out {
        for k in 0..6 {
            sim.force.virial[k] += vir[k];
        }
        sim.force.eng_vdwl += e;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::styles::pair::sph_simd::tests::cloud;
    use crate::system::Vec3;
    use std::f64::consts::PI;

    /// Per type pair `[cutsq, h, kw, c]` of two types with cutoffs `h(a, b)` (0: no
    /// interaction) and coefficient `c(a, b)`.
    fn table(h: impl Fn(usize, usize) -> f64, c: impl Fn(usize, usize) -> f64) -> Vec<[f64; 4]> {
        let mut t = vec![[0.0; 4]; 9];
        for a in 1..3 {
            for b in 1..3 {
                let hh = h(a, b);
                if hh > 0.0 {
                    t[a * 3 + b] = [hh * hh, hh, -0.7 / hh, c(a, b)];
                }
            }
        }
        t
    }

    /// The fused loop against the pair terms written out plainly, sub-style by
    /// sub-style, for Morris and Monaghan, with heat on type pair 1-1 only and soft
    /// on 1-2 only (its own cutoff, special weights), for 1 and 3 threads.
    #[test]
    fn fused_loop_matches_plain_pair_sums() {
        if !crate::styles::pair::sph_simd::available() {
            return;
        }
        let n = 5000;
        let (mut ps, mut list) = cloud(n, 13.0, 1.8);
        for (k, e) in list.entries.iter_mut().enumerate() {
            e.special = (k % 7 == 0) as u8 + (k % 11 == 0) as u8;
        }
        let special_lj = [1.0, 0.5, 0.25, 1.0];
        let typ: Vec<i32> = (0..n).map(|i| 1 + (i % 2) as i32).collect();
        let htab = table(|a, b| if a + b == 2 { 1.3 } else { 0.0 }, |_, _| 0.4);
        let mut stab = vec![(0.0, 0.0, 0.0); 9];
        for (a, b) in [(1, 2), (2, 1)] {
            stab[a * 3 + b] = (1.0, 0.3, 1.0);
        }
        let ex: Vec<[f64; 4]> = (0..n)
            .map(|i| {
                let rho = 0.9 + 0.2 * ps[i].s1;
                [ps[i].s0 * 3.0, 1.0 / rho, rho, 0.0]
            })
            .collect();
        let shifts = crate::styles::pair::sph_simd::padded_shifts(&list);
        let hon = [false, true, false];
        let smax = [0.0, 1.0, 1.0];
        // (uniform: type 2 sees one row and one mass, the loop's broadcast path)
        for (morris, uniform) in [(true, false), (false, false), (true, true), (false, true)] {
            let mass = [0.0, 1.1, if uniform { 1.1 } else { 0.7 }];
            let mut ftab = table(
                |a, b| if a == b { 1.5 } else { 1.2 },
                |a, b| 0.1 * (a + b) as f64,
            );
            let mut funi = vec![None; 3];
            if uniform {
                ftab[2 * 3 + 1] = ftab[2 * 3 + 2];
                funi[2] = Some((ftab[2 * 3 + 2], 1.1));
            }
            let mut mred = vec![0.0; 9];
            for a in 1..3 {
                for b in 1..3 {
                    mred[a * 3 + b] = 2.0 * mass[a] * mass[b] / (mass[a] + mass[b]);
                }
            }
            for p in ps.iter_mut().enumerate() {
                // Morris: s1 = 1/ρ; Monaghan: s1 = c
                p.1.s1 = if morris {
                    ex[p.0][1]
                } else {
                    1.0 + 0.1 * (p.0 % 3) as f64
                };
            }
            let mut want = vec![SphAcc::default(); n];
            let mut want_e = 0.0;
            for i in 0..n {
                for e in list.neighbors(i) {
                    let j = e.j as usize;
                    let (ti, tj) = (typ[i] as usize, typ[j] as usize);
                    let (pi, pj) = (&ps[i], &ps[j]);
                    let del = pi.x - (pj.x + list.shifts[e.shift as usize]);
                    let rsq = del.norm_squared();
                    let dv = pi.v - pj.v;
                    let dvdr = del.dot(&dv);
                    let (mi, mj) = (mass[ti], mass[tj]);
                    let [cutsq, h, kw, visc] = ftab[ti * 3 + tj];
                    if rsq < cutsq {
                        let w = h - rsq.sqrt();
                        let wfd = w * w * kw;
                        let (f, de) = if morris {
                            let mm = mi * mj;
                            let fvisc = 2.0 * visc * pi.s1 * pj.s1 * mm * wfd;
                            let fpair = -mm * (pi.s0 + pj.s0) * wfd;
                            (
                                del * fpair + dv * fvisc,
                                -0.5 * (fpair * dvdr + fvisc * dv.dot(&dv)),
                            )
                        } else {
                            let fvisc = if dvdr < 0.0 {
                                let mu = h * dvdr / (rsq + 0.01 * h * h);
                                -visc * (pi.s1 + pj.s1) * mu / (ex[i][2] + ex[j][2])
                            } else {
                                0.0
                            };
                            let fpair = -mi * mj * (pi.s0 + pj.s0 + fvisc) * wfd;
                            (del * fpair, -0.5 * fpair * dvdr)
                        };
                        want[i].f += f;
                        want[i].drho += mj * dvdr * wfd;
                        want[i].de += de;
                        want[j].f -= f;
                        want[j].drho += mi * dvdr * wfd;
                        want[j].de += de;
                    }
                    let [hc, hh, hkw, d] = htab[ti * 3 + tj];
                    if rsq < hc {
                        let w = hh - rsq.sqrt();
                        let wfd = w * w * hkw;
                        let q = mred[ti * 3 + tj]
                            * (ex[i][1] + ex[j][1])
                            * (d * (ex[i][0] - ex[j][0]) * wfd);
                        want[i].de += q;
                        want[j].de -= q;
                    }
                    let (sc, pre, cut) = stab[ti * 3 + tj];
                    if rsq < sc {
                        let factor = special_lj[e.special as usize];
                        let r = rsq.sqrt();
                        let arg = PI * r / cut;
                        let fpair = factor * pre * arg.sin() * PI / cut / r;
                        want[i].f += del * fpair;
                        want[j].f -= del * fpair;
                        want_e += factor * pre * (1.0 + arg.cos());
                    }
                }
            }
            let inp = In {
                ps: &ps,
                ex: &ex,
                list: &list,
                shifts: &shifts,
                typ: &typ,
                n1: 3,
                ftab: &ftab,
                mass: &mass,
                funi: &funi,
                htab: &htab,
                mred: &mred,
                stab: &stab,
                special_lj,
                hon: &hon,
                smax: &smax,
            };
            let scale = want
                .iter()
                .map(|q| q.f.norm().max(q.drho.abs()).max(q.de.abs()))
                .fold(0.0, f64::max);
            for threads in [1, 3] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let (got, e) = pool.install(|| {
                    let mut b = Blocks::<SphAcc>::default();
                    let out = b.run_with(n, n, &list.offsets, |lo, hi, acc| {
                        dispatch(&inp, (true, morris, true, true), lo, hi, acc)
                    });
                    let mut got = vec![SphAcc::default(); n];
                    for acc in b.bufs() {
                        for (o, q) in got.iter_mut().zip(acc) {
                            o.f += q.f;
                            o.drho += q.drho;
                            o.de += q.de;
                        }
                    }
                    (got, out.iter().map(|o| o.1).sum::<f64>())
                });
                for (p, q) in want.iter().zip(&got) {
                    assert!((p.f - q.f).norm() <= 1e-12 * scale, "{p:?} {q:?}");
                    assert!((p.drho - q.drho).abs() <= 1e-12 * scale);
                    assert!((p.de - q.de).abs() <= 1e-12 * scale, "{p:?} {q:?}");
                }
                assert!(want_e > 0.0 && (e - want_e).abs() <= 1e-12 * want_e);
                assert!(got.iter().any(|q| q.f != Vec3::zeros()));
            }
        }
    }
}
