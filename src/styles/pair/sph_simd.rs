//! Hand-vectorised (AVX2, 4 lanes) SPH pair loops for the common case of one set of
//! pair constants: every type pair has the same cutoff, kernel and viscosity, and
//! every type the same mass (one-type decks, the benchmark). Other cases take the
//! batched loops of [`super::sph_batch`] and [`super::sph_rhosum`].
//!
//! Four neighbours are handled at once: their packed particle records are loaded as
//! rows and transposed into lanes, the pair terms are computed with the scalar
//! kernels' operation order, a pair outside the cutoff gets exact zeros (no branch),
//! and the results are transposed back and added to the j accumulators lane by lane
//! (so a j seen twice in one group, as an atom and its image, is still right). The
//! sums of atom i are kept per lane and added up at the end of its list, so they
//! differ from the scalar loops' only by round-off, and do not depend on the number
//! of threads.

use super::sph_common::{SphAcc, SphP};
use crate::engine::neighbor::{NeighEntry, NeighList, TightList};
use crate::system::Vec3;

/// Shift vectors padded to four doubles `[sx, sy, sz, 0]` (index 0 is zero).
pub fn padded_shifts(list: &NeighList) -> Vec<[f64; 4]> {
    list.shifts.iter().map(|s| [s.x, s.y, s.z, 0.0]).collect()
}

/// Whether this CPU runs the AVX2 loops.
pub fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The constants of the Morris loop.
#[derive(Debug, Clone, Copy)]
pub struct MorrisConst {
    pub cutsq: f64,
    pub h: f64,
    /// Lucy constant: `wfd = (h - r)^2 * kw`.
    pub kw: f64,
    /// The viscosity mu.
    pub visc: f64,
    /// The (one) mass.
    pub m: f64,
}

/// The constants of the density summation.
#[derive(Debug, Clone, Copy)]
pub struct RhoConst {
    pub cutsq: f64,
    pub ihsq: f64,
    /// C'/h^d.
    pub c: f64,
    pub m: f64,
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::*;
    use std::arch::x86_64::*;

    /// Transpose four rows of four doubles into four columns.
    #[inline(always)]
    unsafe fn transpose(
        r0: __m256d,
        r1: __m256d,
        r2: __m256d,
        r3: __m256d,
    ) -> (__m256d, __m256d, __m256d, __m256d) {
        let t0 = _mm256_unpacklo_pd(r0, r1);
        let t1 = _mm256_unpackhi_pd(r0, r1);
        let t2 = _mm256_unpacklo_pd(r2, r3);
        let t3 = _mm256_unpackhi_pd(r2, r3);
        (
            _mm256_permute2f128_pd(t0, t2, 0x20),
            _mm256_permute2f128_pd(t1, t3, 0x20),
            _mm256_permute2f128_pd(t0, t2, 0x31),
            _mm256_permute2f128_pd(t1, t3, 0x31),
        )
    }

    #[inline(always)]
    unsafe fn hsum(v: __m256d) -> f64 {
        let mut a = [0.0f64; 4];
        _mm256_storeu_pd(a.as_mut_ptr(), v);
        (a[0] + a[1]) + (a[2] + a[3])
    }

    /// One group of up to four neighbours of the current atom: the entries, their
    /// indices and shift indices, and the number of valid lanes.
    struct Group<'a> {
        e: &'a [NeighEntry],
        j: [usize; 4],
        sh: [usize; 4],
        n: usize,
    }

    /// Split a neighbour slice into groups of four (the last one padded with its
    /// first neighbour, masked off).
    #[inline(always)]
    fn groups(nbrs: &[NeighEntry], nall: usize, nsh: usize) -> impl Iterator<Item = Group<'_>> {
        nbrs.chunks(4).map(move |c| {
            let mut g = Group {
                e: c,
                j: [0; 4],
                sh: [0; 4],
                n: c.len(),
            };
            for k in 0..4 {
                let e = &c[k.min(c.len() - 1)];
                // an out-of-range entry would be a bug of the list builder: clamp it
                // so the unchecked loads below stay in bounds
                g.j[k] = (e.j as usize).min(nall - 1);
                g.sh[k] = (e.shift as usize).min(nsh - 1);
            }
            g
        })
    }

    /// Lane mask of the first `n` lanes.
    #[inline(always)]
    unsafe fn valid(n: usize) -> __m256d {
        let m = [
            if n > 0 { -1i64 } else { 0 },
            if n > 1 { -1 } else { 0 },
            if n > 2 { -1 } else { 0 },
            if n > 3 { -1 } else { 0 },
        ];
        _mm256_castsi256_pd(_mm256_loadu_si256(m.as_ptr() as *const __m256i))
    }

    /// The Morris loop over atoms `lo..hi` (see the module docs).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    unsafe fn morris_body<const EV: bool, const TIGHT: bool>(
        ps: &[SphP],
        list: &NeighList,
        tight: &TightList,
        shifts: &[[f64; 4]],
        k: &MorrisConst,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
    ) -> [f64; 6] {
        let nall = ps.len().min(acc.len());
        let mut vir = [_mm256_setzero_pd(); 6];
        if nall == 0 || shifts.is_empty() {
            return [0.0; 6];
        }
        let pp = ps.as_ptr() as *const f64;
        let ap = acc.as_mut_ptr() as *mut f64;
        let cutsq = _mm256_set1_pd(k.cutsq);
        let h = _mm256_set1_pd(k.h);
        let kw = _mm256_set1_pd(k.kw);
        let mm = k.m * k.m;
        let vmm = _mm256_set1_pd(mm);
        let nmm = _mm256_set1_pd(-mm);
        let vm = _mm256_set1_pd(k.m);
        let half = _mm256_set1_pd(-0.5);
        let zero = _mm256_setzero_pd();
        for i in lo..hi.min(nall) {
            let pi = ps[i];
            let (xi, yi, zi) = (
                _mm256_set1_pd(pi.x.x),
                _mm256_set1_pd(pi.x.y),
                _mm256_set1_pd(pi.x.z),
            );
            let (vxi, vyi, vzi) = (
                _mm256_set1_pd(pi.v.x),
                _mm256_set1_pd(pi.v.y),
                _mm256_set1_pd(pi.v.z),
            );
            let s0i = _mm256_set1_pd(pi.s0);
            // fvisc = 2 mu (1/ρi) (1/ρj) mi mj wfd, left to right
            let ci = _mm256_set1_pd(2.0 * k.visc * pi.s1);
            let (mut sfx, mut sfy, mut sfz, mut sai, mut sde) = (zero, zero, zero, zero, zero);
            let nbrs = if TIGHT {
                let o = list.offsets[i];
                &tight.entries[o..o + tight.count[i] as usize]
            } else {
                list.neighbors(i)
            };
            for g in groups(nbrs, nall, shifts.len()) {
                let mut r = [[zero; 2]; 4];
                for l in 0..4 {
                    let p = pp.add(g.j[l] * 8);
                    let s = _mm256_loadu_pd(shifts.get_unchecked(g.sh[l]).as_ptr());
                    r[l][0] = _mm256_add_pd(_mm256_loadu_pd(p), s);
                    r[l][1] = _mm256_loadu_pd(p.add(4));
                }
                let (xj, yj, zj, vxj) = transpose(r[0][0], r[1][0], r[2][0], r[3][0]);
                let (vyj, vzj, s0j, s1j) = transpose(r[0][1], r[1][1], r[2][1], r[3][1]);
                let dx = _mm256_sub_pd(xi, xj);
                let dy = _mm256_sub_pd(yi, yj);
                let dz = _mm256_sub_pd(zi, zj);
                let rsq = _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                    _mm256_mul_pd(dz, dz),
                );
                // the tight list holds only pairs inside the cutoff
                let inside = if TIGHT {
                    valid(g.n)
                } else {
                    _mm256_and_pd(_mm256_cmp_pd(rsq, cutsq, _CMP_LT_OQ), valid(g.n))
                };
                let w = _mm256_sub_pd(h, _mm256_sqrt_pd(rsq));
                let wfd = _mm256_mul_pd(_mm256_mul_pd(w, w), kw);
                let dvx = _mm256_sub_pd(vxi, vxj);
                let dvy = _mm256_sub_pd(vyi, vyj);
                let dvz = _mm256_sub_pd(vzi, vzj);
                let dvdr = _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(dx, dvx), _mm256_mul_pd(dy, dvy)),
                    _mm256_mul_pd(dz, dvz),
                );
                let fvisc = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(ci, s1j), vmm), wfd);
                let fpair = _mm256_mul_pd(_mm256_mul_pd(nmm, _mm256_add_pd(s0i, s0j)), wfd);
                let dvsq = _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(dvx, dvx), _mm256_mul_pd(dvy, dvy)),
                    _mm256_mul_pd(dvz, dvz),
                );
                let de = _mm256_and_pd(
                    inside,
                    _mm256_mul_pd(
                        half,
                        _mm256_add_pd(_mm256_mul_pd(fpair, dvdr), _mm256_mul_pd(fvisc, dvsq)),
                    ),
                );
                let fx = _mm256_and_pd(
                    inside,
                    _mm256_add_pd(_mm256_mul_pd(dx, fpair), _mm256_mul_pd(dvx, fvisc)),
                );
                let fy = _mm256_and_pd(
                    inside,
                    _mm256_add_pd(_mm256_mul_pd(dy, fpair), _mm256_mul_pd(dvy, fvisc)),
                );
                let fz = _mm256_and_pd(
                    inside,
                    _mm256_add_pd(_mm256_mul_pd(dz, fpair), _mm256_mul_pd(dvz, fvisc)),
                );
                // drho of i and of j (equal masses): m dvdr wfd
                let a = _mm256_and_pd(inside, _mm256_mul_pd(_mm256_mul_pd(vm, dvdr), wfd));
                sfx = _mm256_add_pd(sfx, fx);
                sfy = _mm256_add_pd(sfy, fy);
                sfz = _mm256_add_pd(sfz, fz);
                sai = _mm256_add_pd(sai, a);
                sde = _mm256_add_pd(sde, de);
                if EV {
                    vir[0] = _mm256_add_pd(vir[0], _mm256_mul_pd(dx, fx));
                    vir[1] = _mm256_add_pd(vir[1], _mm256_mul_pd(dy, fy));
                    vir[2] = _mm256_add_pd(vir[2], _mm256_mul_pd(dz, fz));
                    vir[3] = _mm256_add_pd(vir[3], _mm256_mul_pd(dx, fy));
                    vir[4] = _mm256_add_pd(vir[4], _mm256_mul_pd(dx, fz));
                    vir[5] = _mm256_add_pd(vir[5], _mm256_mul_pd(dy, fz));
                }
                // rows [-fx, -fy, -fz, a] per lane, added to acc[j][0..4]
                let (q0, q1, q2, q3) = transpose(
                    _mm256_sub_pd(zero, fx),
                    _mm256_sub_pd(zero, fy),
                    _mm256_sub_pd(zero, fz),
                    a,
                );
                let q = [q0, q1, q2, q3];
                let mut des = [0.0f64; 4];
                _mm256_storeu_pd(des.as_mut_ptr(), de);
                for l in 0..g.n {
                    let p = ap.add(g.j[l] * 5);
                    _mm256_storeu_pd(p, _mm256_add_pd(_mm256_loadu_pd(p), q[l]));
                    *p.add(4) += des[l];
                }
            }
            let q = &mut acc[i];
            q.f += Vec3::new(hsum(sfx), hsum(sfy), hsum(sfz));
            q.drho += hsum(sai);
            q.de += hsum(sde);
        }
        let mut out = [0.0; 6];
        if EV {
            for c in 0..6 {
                out[c] = hsum(vir[c]);
            }
        }
        out
    }

    /// The density sums of atoms `lo..hi`; `xs` are the positions padded to four
    /// doubles.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    unsafe fn rho_body(
        xs: &[[f64; 4]],
        list: &NeighList,
        shifts: &[[f64; 4]],
        k: &RhoConst,
        lo: usize,
        hi: usize,
        acc: &mut [f64],
        tight: &TightOut,
    ) {
        let nall = xs.len().min(acc.len());
        if nall == 0 || shifts.is_empty() {
            return;
        }
        let cutsq = _mm256_set1_pd(k.cutsq);
        let ihsq = _mm256_set1_pd(k.ihsq);
        let c = _mm256_set1_pd(k.c);
        let vm = _mm256_set1_pd(k.m);
        let one = _mm256_set1_pd(1.0);
        let ap = acc.as_mut_ptr();
        for i in lo..hi.min(nall) {
            let p = xs[i];
            let (xi, yi, zi) = (
                _mm256_set1_pd(p[0]),
                _mm256_set1_pd(p[1]),
                _mm256_set1_pd(p[2]),
            );
            let mut sai = _mm256_setzero_pd();
            let base = list.offsets[i];
            let mut m = 0usize;
            for g in groups(list.neighbors(i), nall, shifts.len()) {
                let mut r = [_mm256_setzero_pd(); 4];
                for l in 0..4 {
                    let s = _mm256_loadu_pd(shifts.get_unchecked(g.sh[l]).as_ptr());
                    r[l] = _mm256_add_pd(_mm256_loadu_pd(xs.get_unchecked(g.j[l]).as_ptr()), s);
                }
                let (xj, yj, zj, _) = transpose(r[0], r[1], r[2], r[3]);
                let dx = _mm256_sub_pd(xi, xj);
                let dy = _mm256_sub_pd(yi, yj);
                let dz = _mm256_sub_pd(zi, zj);
                let rsq = _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                    _mm256_mul_pd(dz, dz),
                );
                let inside = _mm256_and_pd(_mm256_cmp_pd(rsq, cutsq, _CMP_LT_OQ), valid(g.n));
                let mut wf = _mm256_sub_pd(one, _mm256_mul_pd(rsq, ihsq));
                wf = _mm256_mul_pd(wf, wf);
                wf = _mm256_mul_pd(wf, wf);
                wf = _mm256_mul_pd(wf, c);
                let a = _mm256_and_pd(inside, _mm256_mul_pd(vm, wf));
                sai = _mm256_add_pd(sai, a);
                // branch-free compaction of the pairs inside the cutoff
                let bits = _mm256_movemask_pd(inside) as usize;
                for l in 0..g.n {
                    tight.entries.add(base + m).write(g.e[l]);
                    m += (bits >> l) & 1;
                }
                let mut av = [0.0f64; 4];
                _mm256_storeu_pd(av.as_mut_ptr(), a);
                for l in 0..g.n {
                    *ap.add(g.j[l]) += av[l];
                }
            }
            acc[i] += hsum(sai);
            *tight.count.add(i) = m as u32;
        }
    }

    /// Whether the CPU has AVX-512 (F and VL): the same 4-lane code then gets 32
    /// vector registers instead of 16 (fewer spills).
    fn wide() -> bool {
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
    }

    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn morris_avx2<const EV: bool, const TIGHT: bool>(
        ps: &[SphP],
        list: &NeighList,
        tight: &TightList,
        shifts: &[[f64; 4]],
        k: &MorrisConst,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
    ) -> [f64; 6] {
        morris_body::<EV, TIGHT>(ps, list, tight, shifts, k, lo, hi, acc)
    }

    #[target_feature(enable = "avx2,avx512f,avx512vl")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn morris_avx512<const EV: bool, const TIGHT: bool>(
        ps: &[SphP],
        list: &NeighList,
        tight: &TightList,
        shifts: &[[f64; 4]],
        k: &MorrisConst,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
    ) -> [f64; 6] {
        morris_body::<EV, TIGHT>(ps, list, tight, shifts, k, lo, hi, acc)
    }

    /// The Morris loop (see the module docs); the CPU must have AVX2.
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn morris<const EV: bool, const TIGHT: bool>(
        ps: &[SphP],
        list: &NeighList,
        tight: &TightList,
        shifts: &[[f64; 4]],
        k: &MorrisConst,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
    ) -> [f64; 6] {
        if wide() {
            morris_avx512::<EV, TIGHT>(ps, list, tight, shifts, k, lo, hi, acc)
        } else {
            morris_avx2::<EV, TIGHT>(ps, list, tight, shifts, k, lo, hi, acc)
        }
    }

    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn rho_avx2(
        xs: &[[f64; 4]],
        list: &NeighList,
        shifts: &[[f64; 4]],
        k: &RhoConst,
        lo: usize,
        hi: usize,
        acc: &mut [f64],
        tight: &TightOut,
    ) {
        rho_body(xs, list, shifts, k, lo, hi, acc, tight)
    }

    #[target_feature(enable = "avx2,avx512f,avx512vl")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn rho_avx512(
        xs: &[[f64; 4]],
        list: &NeighList,
        shifts: &[[f64; 4]],
        k: &RhoConst,
        lo: usize,
        hi: usize,
        acc: &mut [f64],
        tight: &TightOut,
    ) {
        rho_body(xs, list, shifts, k, lo, hi, acc, tight)
    }

    /// The density sums (see the module docs); the CPU must have AVX2.
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn rho(
        xs: &[[f64; 4]],
        list: &NeighList,
        shifts: &[[f64; 4]],
        k: &RhoConst,
        lo: usize,
        hi: usize,
        acc: &mut [f64],
        tight: &TightOut,
    ) {
        if wide() {
            rho_avx512(xs, list, shifts, k, lo, hi, acc, tight)
        } else {
            rho_avx2(xs, list, shifts, k, lo, hi, acc, tight)
        }
    }
}

/// Where [`rho`] writes the in-cutoff pairs: the count and entry arrays of a
/// [`TightList`] sized like the half list. Each block of atoms `lo..hi` writes only
/// `count[lo..hi]` and `entries[offsets[lo]..offsets[hi]]`, so blocks running in
/// parallel never touch the same element.
pub struct TightOut {
    count: *mut u32,
    entries: *mut NeighEntry,
}

// SAFETY: see the type's docs: concurrent users write disjoint ranges
unsafe impl Send for TightOut {}
unsafe impl Sync for TightOut {}

impl TightOut {
    /// Size `t` for `list` (n atoms) and point at its arrays.
    pub fn new(t: &mut TightList, list: &NeighList, n: usize) -> TightOut {
        // every count is written by the loop, and entries past an atom's count are
        // never read: only grow the arrays (no clearing, no allocation per step)
        t.count.resize(n, 0);
        let blank = NeighEntry {
            j: 0,
            shift: 0,
            special: 0,
        };
        let need = list
            .entries
            .len()
            .max(list.offsets.get(n).copied().unwrap_or(0));
        if t.entries.len() < need {
            t.entries.resize(need, blank);
        }
        TightOut {
            count: t.count.as_mut_ptr(),
            entries: t.entries.as_mut_ptr(),
        }
    }
}

/// The Morris loop over atoms `lo..hi` with one set of constants: forces, drho and
/// desph added to `acc`; returns the virial (zero unless `EV`). Call only when
/// [`available`] says so.
/// With `tight` (a [`TightList`] of this evaluation and cutoff) only its pairs are
/// visited.
#[allow(clippy::too_many_arguments)]
pub fn morris<const EV: bool>(
    ps: &[SphP],
    list: &NeighList,
    tight: Option<&TightList>,
    shifts: &[[f64; 4]],
    k: &MorrisConst,
    lo: usize,
    hi: usize,
    acc: &mut [SphAcc],
) -> [f64; 6] {
    #[cfg(target_arch = "x86_64")]
    if available() {
        let hi = hi.min(list.inum());
        // SAFETY: AVX2 is present; indices are clamped to the arrays inside, and a
        // tight list covers the atoms of the list (checked here)
        return unsafe {
            match tight {
                Some(t) if t.count.len() >= hi && t.entries.len() >= list.entries.len() => {
                    x86::morris::<EV, true>(ps, list, t, shifts, k, lo, hi, acc)
                }
                _ => x86::morris::<EV, false>(
                    ps,
                    list,
                    &TightList::default(),
                    shifts,
                    k,
                    lo,
                    hi,
                    acc,
                ),
            }
        };
    }
    let _ = (ps, list, tight, shifts, k, lo, hi, acc);
    unreachable!("sph_simd::morris without AVX2")
}

/// The density sums of atoms `lo..hi` with one set of constants, added to `acc`;
/// the pairs inside the cutoff go to `tight` (made by [`TightOut::new`] for this
/// list). Call only when [`available`] says so.
#[allow(clippy::too_many_arguments)]
pub fn rho(
    xs: &[[f64; 4]],
    list: &NeighList,
    shifts: &[[f64; 4]],
    k: &RhoConst,
    lo: usize,
    hi: usize,
    acc: &mut [f64],
    tight: &TightOut,
) {
    #[cfg(target_arch = "x86_64")]
    if available() {
        let hi = hi.min(list.inum());
        // SAFETY: AVX2 is present; indices are clamped to the arrays inside; `tight`
        // was sized for this list and this block writes only its own range
        return unsafe { x86::rho(xs, list, shifts, k, lo, hi, acc, tight) };
    }
    let _ = (xs, list, shifts, k, lo, hi, acc, tight);
    unreachable!("sph_simd::rho without AVX2")
}
