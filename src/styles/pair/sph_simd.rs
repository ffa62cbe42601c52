//! Hand-vectorised (AVX2, 4 lanes; AVX-512VL's 32 registers when present) loops of
//! sph/rhosum and sph/taitwater/morris during steps. With one set of pair constants
//! (every type pair alike, one mass: one-fluid decks, the benchmark) the constants
//! are broadcast; otherwise ("typed") each lane loads its type pair's row of a small
//! table and its masses. Without AVX2 the batched loop of [`super::sph_batch`] and
//! the scalar loop of [`super::sph_rhosum`] run instead.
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

/// The AVX2 and AVX-512VL builds of the loops, and the 4-lane helpers they share with
/// [`super::sph_fused`].
#[cfg(target_arch = "x86_64")]
pub(crate) mod x86 {
    use super::*;
    use std::arch::x86_64::*;

    /// Transpose four rows of four doubles into four columns.
    #[inline(always)]
    pub(crate) unsafe fn transpose(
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
    pub(crate) unsafe fn hsum(v: __m256d) -> f64 {
        let mut a = [0.0f64; 4];
        _mm256_storeu_pd(a.as_mut_ptr(), v);
        (a[0] + a[1]) + (a[2] + a[3])
    }

    /// One group of up to four neighbours of the current atom: the entries, their
    /// indices and shift indices, and the number of valid lanes.
    pub(crate) struct Group<'a> {
        pub(crate) e: &'a [NeighEntry],
        pub(crate) j: [usize; 4],
        pub(crate) sh: [usize; 4],
        pub(crate) n: usize,
    }

    /// Split a neighbour slice into groups of four (the last one padded with its
    /// first neighbour, masked off).
    #[inline(always)]
    pub(crate) fn groups(
        nbrs: &[NeighEntry],
        nall: usize,
        nsh: usize,
    ) -> impl Iterator<Item = Group<'_>> {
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

    /// `a · b` per lane, in the scalar order (ax bx + ay by) + az bz.
    #[inline(always)]
    pub(crate) unsafe fn dot3(
        (ax, ay, az): (__m256d, __m256d, __m256d),
        (bx, by, bz): (__m256d, __m256d, __m256d),
    ) -> __m256d {
        _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(ax, bx), _mm256_mul_pd(ay, by)),
            _mm256_mul_pd(az, bz),
        )
    }

    /// The Lucy kernel factor `(h - r)² kw` (LAMMPS's wfd).
    #[inline(always)]
    unsafe fn lucy(h: __m256d, kw: __m256d, rsq: __m256d) -> __m256d {
        let w = _mm256_sub_pd(h, _mm256_sqrt_pd(rsq));
        _mm256_mul_pd(_mm256_mul_pd(w, w), kw)
    }

    /// `dv = v_i - v_j` and `del · dv`.
    #[inline(always)]
    unsafe fn approach(
        (vxi, vyi, vzi): (__m256d, __m256d, __m256d),
        (vxj, vyj, vzj): (__m256d, __m256d, __m256d),
        del: (__m256d, __m256d, __m256d),
    ) -> (__m256d, __m256d, __m256d, __m256d) {
        let dv = (
            _mm256_sub_pd(vxi, vxj),
            _mm256_sub_pd(vyi, vyj),
            _mm256_sub_pd(vzi, vzj),
        );
        (dv.0, dv.1, dv.2, dot3(del, dv))
    }

    /// `del = x_i - x_j`, `rsq = |del|²` (the scalar order: (dx² + dy²) + dz²) and
    /// the mask of the first `n` lanes with `rsq < cutsq`.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    unsafe fn separation(
        (xi, yi, zi): (__m256d, __m256d, __m256d),
        (xj, yj, zj): (__m256d, __m256d, __m256d),
        cutsq: __m256d,
        n: usize,
    ) -> (__m256d, __m256d, __m256d, __m256d, __m256d) {
        let dx = _mm256_sub_pd(xi, xj);
        let dy = _mm256_sub_pd(yi, yj);
        let dz = _mm256_sub_pd(zi, zj);
        let rsq = dot3((dx, dy, dz), (dx, dy, dz));
        let inside = _mm256_and_pd(_mm256_cmp_pd(rsq, cutsq, _CMP_LT_OQ), valid(n));
        (dx, dy, dz, rsq, inside)
    }

    /// Lane mask of the first `n` lanes.
    #[inline(always)]
    pub(crate) unsafe fn valid(n: usize) -> __m256d {
        let m = [
            if n > 0 { -1i64 } else { 0 },
            if n > 1 { -1 } else { 0 },
            if n > 2 { -1 } else { 0 },
            if n > 3 { -1 } else { 0 },
        ];
        _mm256_castsi256_pd(_mm256_loadu_si256(m.as_ptr() as *const __m256i))
    }

    pub(crate) type V3 = (__m256d, __m256d, __m256d);

    /// A vector broadcast to all lanes.
    #[inline(always)]
    pub(crate) unsafe fn splat3(v: &Vec3) -> V3 {
        (
            _mm256_set1_pd(v.x),
            _mm256_set1_pd(v.y),
            _mm256_set1_pd(v.z),
        )
    }

    /// The packed particles of a group's lanes (`pp`: [`SphP`] records, images
    /// shifted), as columns: (x, y, z, vx) and (vy, vz, s0, s1).
    #[inline(always)]
    pub(crate) unsafe fn load_particles(
        pp: *const f64,
        shifts: &[[f64; 4]],
        g: &Group,
    ) -> ([__m256d; 4], [__m256d; 4]) {
        let zero = _mm256_setzero_pd();
        let mut r = [[zero; 2]; 4];
        for l in 0..4 {
            let p = pp.add(g.j[l] * 8);
            let s = _mm256_loadu_pd(shifts.get_unchecked(g.sh[l]).as_ptr());
            r[l][0] = _mm256_add_pd(_mm256_loadu_pd(p), s);
            r[l][1] = _mm256_loadu_pd(p.add(4));
        }
        let a = transpose(r[0][0], r[1][0], r[2][0], r[3][0]);
        let b = transpose(r[0][1], r[1][1], r[2][1], r[3][1]);
        ([a.0, a.1, a.2, a.3], [b.0, b.1, b.2, b.3])
    }

    /// Per lane: the type pair's row `[a, b, c, d]` of a per-type-pair table (row of
    /// type i at `row`) as four columns, and `mass[tj]`.
    #[inline(always)]
    unsafe fn lane_table(
        typ: &[i32],
        row: *const [f64; 4],
        mass: &[f64],
        n1: usize,
        g: &Group,
    ) -> ([__m256d; 4], __m256d) {
        let tj = |l: usize| (*typ.get_unchecked(g.j[l]) as usize).min(n1 - 1);
        let t = |l: usize| _mm256_loadu_pd((*row.add(tj(l))).as_ptr());
        let c = transpose(t(0), t(1), t(2), t(3));
        let m = |l: usize| *mass.get_unchecked(tj(l));
        ([c.0, c.1, c.2, c.3], _mm256_set_pd(m(3), m(2), m(1), m(0)))
    }

    /// Add `del ⊗ f` of the lanes to the virial sums.
    #[inline(always)]
    pub(crate) unsafe fn add_virial(vir: &mut [__m256d; 6], (dx, dy, dz): V3, (fx, fy, fz): V3) {
        vir[0] = _mm256_add_pd(vir[0], _mm256_mul_pd(dx, fx));
        vir[1] = _mm256_add_pd(vir[1], _mm256_mul_pd(dy, fy));
        vir[2] = _mm256_add_pd(vir[2], _mm256_mul_pd(dz, fz));
        vir[3] = _mm256_add_pd(vir[3], _mm256_mul_pd(dx, fy));
        vir[4] = _mm256_add_pd(vir[4], _mm256_mul_pd(dx, fz));
        vir[5] = _mm256_add_pd(vir[5], _mm256_mul_pd(dy, fz));
    }

    /// The lane sums of the current atom i: force, drho, desph.
    struct Own {
        f: V3,
        drho: __m256d,
        de: __m256d,
    }

    impl Own {
        #[inline(always)]
        unsafe fn new() -> Own {
            let z = _mm256_setzero_pd();
            Own {
                f: (z, z, z),
                drho: z,
                de: z,
            }
        }

        /// One group's pair terms: force `f` and drho `a` to i, the virial (when
        /// `EV`), and `-f`, `aj`, `de` to the j's.
        #[inline(always)]
        #[allow(clippy::too_many_arguments)]
        unsafe fn add<const EV: bool>(
            &mut self,
            vir: &mut [__m256d; 6],
            ap: *mut f64,
            g: &Group,
            del: V3,
            f: V3,
            (a, aj): (__m256d, __m256d),
            de: __m256d,
        ) {
            self.f = (
                _mm256_add_pd(self.f.0, f.0),
                _mm256_add_pd(self.f.1, f.1),
                _mm256_add_pd(self.f.2, f.2),
            );
            self.drho = _mm256_add_pd(self.drho, a);
            self.de = _mm256_add_pd(self.de, de);
            if EV {
                add_virial(vir, del, f);
            }
            scatter(ap, g, (f.0, f.1, f.2, aj), de);
        }

        /// Add the lane sums to `acc[i]`.
        #[inline(always)]
        unsafe fn finish(self, q: &mut SphAcc) {
            q.f += Vec3::new(hsum(self.f.0), hsum(self.f.1), hsum(self.f.2));
            q.drho += hsum(self.drho);
            q.de += hsum(self.de);
        }
    }

    /// The virial from its lane sums (zero unless `ev`).
    #[inline(always)]
    pub(crate) unsafe fn virial_out(vir: &[__m256d; 6], ev: bool) -> [f64; 6] {
        let mut out = [0.0; 6];
        if ev {
            for c in 0..6 {
                out[c] = hsum(vir[c]);
            }
        }
        out
    }

    /// The Morris loop over atoms `lo..hi` (see the module docs).
    #[inline(always)]
    unsafe fn morris_body<const EV: bool, const TIGHT: bool, const TYPED: bool>(
        inp: &MorrisIn,
        tight: &TightList,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
    ) -> [f64; 6] {
        let (ps, list, shifts, k) = (inp.ps, inp.list, inp.shifts, &inp.k);
        let nall = ps.len().min(acc.len());
        let mut vir = [_mm256_setzero_pd(); 6];
        if nall == 0 || shifts.is_empty() {
            return [0.0; 6];
        }
        let empty = MorrisTyped {
            typ: &[],
            tab: &[],
            mass: &[],
            n1: 0,
        };
        let ty = inp.typed.as_ref().unwrap_or(&empty);
        if TYPED
            && (ty.n1 == 0
                || ty.typ.len() < nall
                || ty.tab.len() < ty.n1 * ty.n1
                || ty.mass.len() < ty.n1)
        {
            return [0.0; 6];
        }
        let two = _mm256_set1_pd(2.0);
        let sign = _mm256_set1_pd(-0.0);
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
        // per type ti: the one row of constants and the one mass of every type j, when
        // they are all the same (a fluid type beside a wall type whose own pairs
        // differ): an i of that type needs no per-lane gathers
        let uni: Vec<Option<([f64; 4], f64)>> = if TYPED {
            (0..ty.n1)
                .map(|ti| {
                    let r = &ty.tab[ti * ty.n1..(ti + 1) * ty.n1];
                    (ti >= 1
                        && ty.n1 >= 2
                        && (1..ty.n1).all(|tj| r[tj] == r[1] && ty.mass[tj] == ty.mass[1]))
                    .then(|| (r[1], ty.mass[1]))
                })
                .collect()
        } else {
            Vec::new()
        };
        for i in lo..hi.min(nall) {
            let pi = ps[i];
            let (xi, yi, zi) = splat3(&pi.x);
            let (vxi, vyi, vzi) = splat3(&pi.v);
            let s0i = _mm256_set1_pd(pi.s0);
            // fvisc = 2 mu (1/ρi) (1/ρj) mi mj wfd, left to right
            let ci = _mm256_set1_pd(2.0 * k.visc * pi.s1);
            let s1i = _mm256_set1_pd(pi.s1);
            // with several types: i's row of the table and i's mass
            let (row, mi, u) = if TYPED {
                let ti = (*ty.typ.get_unchecked(i) as usize).min(ty.n1 - 1);
                (
                    ty.tab.as_ptr().add(ti * ty.n1),
                    *ty.mass.get_unchecked(ti),
                    *uni.get_unchecked(ti),
                )
            } else {
                (std::ptr::null(), k.m, None)
            };
            let vmi = _mm256_set1_pd(mi);
            // i's constants when they do not vary by lane (the typed formulas, so
            // the result is the same as with the gathers)
            let (cut_i, h_i, kw_i, ci_i, vmm_i, nmm_i, vmj_i) = match u {
                Some(([c, hh, kk, visc], mj)) => {
                    let vmj = _mm256_set1_pd(mj);
                    let vmm = _mm256_mul_pd(vmi, vmj);
                    let ci = _mm256_mul_pd(_mm256_mul_pd(two, _mm256_set1_pd(visc)), s1i);
                    (
                        _mm256_set1_pd(c),
                        _mm256_set1_pd(hh),
                        _mm256_set1_pd(kk),
                        ci,
                        vmm,
                        _mm256_xor_pd(vmm, sign),
                        vmj,
                    )
                }
                None => (cutsq, h, kw, ci, vmm, nmm, vm),
            };
            let gather = TYPED && u.is_none();
            let mut own = Own::new();
            let nbrs = list.pairs(TIGHT.then_some(tight), i);
            for g in groups(nbrs, nall, shifts.len()) {
                let ([xj, yj, zj, vxj], [vyj, vzj, s0j, s1j]) = load_particles(pp, shifts, &g);
                // per lane constants of the type pair, and the masses
                let (cutsq, h, kw, ci, vmm, nmm, vmj) = if gather {
                    let ([cutsq, h, kw, visc], vmj) = lane_table(ty.typ, row, ty.mass, ty.n1, &g);
                    let vmm = _mm256_mul_pd(vmi, vmj);
                    let ci = _mm256_mul_pd(_mm256_mul_pd(two, visc), s1i);
                    (cutsq, h, kw, ci, vmm, _mm256_xor_pd(vmm, sign), vmj)
                } else {
                    (cut_i, h_i, kw_i, ci_i, vmm_i, nmm_i, vmj_i)
                };
                let (dx, dy, dz, rsq, inside) = separation((xi, yi, zi), (xj, yj, zj), cutsq, g.n);
                let wfd = lucy(h, kw, rsq);
                let (dvx, dvy, dvz, dvdr) =
                    approach((vxi, vyi, vzi), (vxj, vyj, vzj), (dx, dy, dz));
                let fvisc = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(ci, s1j), vmm), wfd);
                let fpair = _mm256_mul_pd(_mm256_mul_pd(nmm, _mm256_add_pd(s0i, s0j)), wfd);
                let dvsq = dot3((dvx, dvy, dvz), (dvx, dvy, dvz));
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
                // drho of i (m_j dvdr wfd) and of j (m_i dvdr wfd)
                let a = _mm256_and_pd(inside, _mm256_mul_pd(_mm256_mul_pd(vmj, dvdr), wfd));
                let aj = if TYPED {
                    _mm256_and_pd(inside, _mm256_mul_pd(_mm256_mul_pd(vmi, dvdr), wfd))
                } else {
                    a
                };
                own.add::<EV>(&mut vir, ap, &g, (dx, dy, dz), (fx, fy, fz), (a, aj), de);
            }
            own.finish(&mut acc[i]);
        }
        virial_out(&vir, EV)
    }

    /// The density sums of atoms `lo..hi`; `xs` are the positions padded to four
    /// doubles.
    #[inline(always)]
    unsafe fn rho_body<const TYPED: bool>(inp: &RhoIn, lo: usize, hi: usize, acc: &mut [f64]) {
        let (xs, list, shifts, k, tight) = (inp.xs, inp.list, inp.shifts, &inp.k, inp.tight);
        let nall = xs.len().min(acc.len());
        if nall == 0 || shifts.is_empty() {
            return;
        }
        let empty = RhoTyped {
            typ: &[],
            tab: &[],
            mass: &[],
            n1: 0,
        };
        let ty = inp.typed.as_ref().unwrap_or(&empty);
        if TYPED && (ty.n1 == 0 || ty.typ.len() < nall || ty.tab.len() < ty.n1 * ty.n1) {
            return;
        }
        let cutsq = _mm256_set1_pd(k.cutsq);
        let ihsq = _mm256_set1_pd(k.ihsq);
        let c = _mm256_set1_pd(k.c);
        let vm = _mm256_set1_pd(k.m);
        let one = _mm256_set1_pd(1.0);
        let ap = acc.as_mut_ptr();
        // the current atom's entries from the first one out of order on: the
        // in-cutoff ones (`ins`) and the skin's (`stash`), written back after its loop
        let mut stash: Vec<NeighEntry> = Vec::new();
        let mut ins: Vec<NeighEntry> = Vec::new();
        for i in lo..hi.min(nall) {
            let p = xs[i];
            let (xi, yi, zi) = (
                _mm256_set1_pd(p[0]),
                _mm256_set1_pd(p[1]),
                _mm256_set1_pd(p[2]),
            );
            let mut sai = _mm256_setzero_pd();
            // i's entries, reordered: the in-cutoff ones first, then the skin's,
            // each in their order; written back once i's groups are done (never
            // while they are read)
            let (src, len) = tight.ents.atom(list, i);
            if src.is_null() {
                continue;
            }
            if stash.len() < len {
                let none = NeighEntry {
                    j: 0,
                    shift: 0,
                    special: 0,
                };
                stash.resize(len, none);
                ins.resize(len, none);
            }
            let (sp, ip) = (stash.as_mut_ptr(), ins.as_mut_ptr());
            let (mut m, mut s) = (0usize, 0usize);
            // while the entries read so far are in order (those inside the cutoff
            // first: the last scan's order, which most atoms keep from one step to
            // the next), nothing is copied; from the first one out of order on (the
            // first `m0` in-cutoff ones stay where they are), every entry is copied
            // to `ins` or `stash` (the skin's so far first)
            let mut moved = false;
            let mut m0 = 0usize;
            let nbrs = std::slice::from_raw_parts(src as *const NeighEntry, len);
            // with several types: i's row of the table and i's mass
            let (row, vmi) = if TYPED {
                let ti = (*ty.typ.get_unchecked(i) as usize).min(ty.n1 - 1);
                (
                    ty.tab.as_ptr().add(ti * ty.n1),
                    _mm256_set1_pd(ty.mass.get(ti).copied().unwrap_or(0.0)),
                )
            } else {
                (std::ptr::null(), vm)
            };
            for g in groups(nbrs, nall, shifts.len()) {
                let mut r = [_mm256_setzero_pd(); 4];
                for l in 0..4 {
                    let s = _mm256_loadu_pd(shifts.get_unchecked(g.sh[l]).as_ptr());
                    r[l] = _mm256_add_pd(_mm256_loadu_pd(xs.get_unchecked(g.j[l]).as_ptr()), s);
                }
                let (xj, yj, zj, _) = transpose(r[0], r[1], r[2], r[3]);
                // per lane (cutsq, 1/h², C', m_j) of the type pair
                let (cutsq, ihsq, c, vmj) = if TYPED {
                    let t = |l: usize| {
                        let tj = (*ty.typ.get_unchecked(g.j[l]) as usize).min(ty.n1 - 1);
                        _mm256_loadu_pd((*row.add(tj)).as_ptr())
                    };
                    transpose(t(0), t(1), t(2), t(3))
                } else {
                    (cutsq, ihsq, c, vm)
                };
                let (_, _, _, rsq, inside) = separation((xi, yi, zi), (xj, yj, zj), cutsq, g.n);
                let mut wf = _mm256_sub_pd(one, _mm256_mul_pd(rsq, ihsq));
                wf = _mm256_mul_pd(wf, wf);
                wf = _mm256_mul_pd(wf, wf);
                wf = _mm256_mul_pd(wf, c);
                // i gets m_j W, j gets m_i W
                let a = _mm256_and_pd(inside, _mm256_mul_pd(vmj, wf));
                sai = _mm256_add_pd(sai, a);
                let aj = if TYPED {
                    _mm256_and_pd(inside, _mm256_mul_pd(vmi, wf))
                } else {
                    a
                };
                // branch-free compaction of the pairs inside the cutoff
                let bits = _mm256_movemask_pd(inside) as usize & ((1usize << g.n) - 1);
                if !moved {
                    if s == 0 && bits & (bits + 1) == 0 {
                        // the first lanes inside, the rest (if any) outside
                        let k = bits.count_ones() as usize;
                        m += k;
                        s += g.n - k;
                    } else if bits == 0 {
                        s += g.n;
                    } else {
                        moved = true;
                        m0 = m;
                        std::ptr::copy_nonoverlapping(nbrs.as_ptr().add(m), sp, s);
                    }
                }
                if moved {
                    for l in 0..g.n {
                        let e = *g.e.get_unchecked(l);
                        let inside = (bits >> l) & 1;
                        ip.add(m - m0).write(e);
                        sp.add(s).write(e);
                        m += inside;
                        s += 1 - inside;
                    }
                }
                let mut av = [0.0f64; 4];
                _mm256_storeu_pd(av.as_mut_ptr(), aj);
                for l in 0..g.n {
                    *ap.add(g.j[l]) += av[l];
                }
            }
            acc[i] += hsum(sai);
            if moved {
                // `nbrs` is not read any more
                std::ptr::copy_nonoverlapping(ip, src.add(m0), m - m0);
                std::ptr::copy_nonoverlapping(sp, src.add(m), s);
            }
            *tight.count.add(i) = m as u32;
        }
    }

    /// Whether the CPU has AVX-512 (F and VL): the same 4-lane code then gets 32
    /// vector registers instead of 16 (fewer spills).
    pub(crate) fn wide() -> bool {
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
    }

    /// Defines two builds of one loop body: `$a` for AVX2 and `$b` for AVX2 with
    /// AVX-512VL (the same 4-lane code with 32 vector registers).
    macro_rules! isa_twins {
        ($a:ident, $b:ident, [$($cg:tt)*], ($($p:ident: $t:ty),*) $(-> $r:ty)?,
         $body:ident [$($ca:tt)*]) => {
            #[target_feature(enable = "avx2")]
            #[allow(clippy::too_many_arguments)]
            pub(super) unsafe fn $a<$($cg)*>($($p: $t),*) $(-> $r)? {
                $body::<$($ca)*>($($p),*)
            }
            #[target_feature(enable = "avx2,avx512f,avx512vl")]
            #[allow(clippy::too_many_arguments)]
            pub(super) unsafe fn $b<$($cg)*>($($p: $t),*) $(-> $r)? {
                $body::<$($ca)*>($($p),*)
            }
        };
    }

    isa_twins!(morris_avx2, morris_avx512, [const EV: bool, const TIGHT: bool, const TYPED: bool],
        (inp: &MorrisIn, tight: &TightList, lo: usize, hi: usize, acc: &mut [SphAcc])
        -> [f64; 6], morris_body [EV, TIGHT, TYPED]);

    /// The Morris loop (see the module docs); the CPU must have AVX2.
    pub unsafe fn morris<const EV: bool, const TIGHT: bool>(
        inp: &MorrisIn,
        tight: &TightList,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
    ) -> [f64; 6] {
        match (wide(), inp.typed.is_some()) {
            (true, true) => morris_avx512::<EV, TIGHT, true>(inp, tight, lo, hi, acc),
            (true, false) => morris_avx512::<EV, TIGHT, false>(inp, tight, lo, hi, acc),
            (false, true) => morris_avx2::<EV, TIGHT, true>(inp, tight, lo, hi, acc),
            (false, false) => morris_avx2::<EV, TIGHT, false>(inp, tight, lo, hi, acc),
        }
    }

    /// The Monaghan (sph/taitwater, sph/idealgas) loop over atoms `lo..hi`.
    #[inline(always)]
    unsafe fn monaghan_body<const EV: bool, const TIGHT: bool>(
        inp: &MonaghanIn,
        tight: &TightList,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
    ) -> [f64; 6] {
        let (ps, list, shifts) = (inp.ps, inp.list, inp.shifts);
        let nall = ps
            .len()
            .min(acc.len())
            .min(inp.rho.len())
            .min(inp.typ.len());
        let mut vir = [_mm256_setzero_pd(); 6];
        let n1 = inp.n1;
        if nall == 0
            || shifts.is_empty()
            || n1 == 0
            || inp.tab.len() < n1 * n1
            || inp.mass.len() < n1
        {
            return [0.0; 6];
        }
        let (pp, ap) = (ps.as_ptr() as *const f64, acc.as_mut_ptr() as *mut f64);
        let (rho, typ, mass) = (inp.rho, inp.typ, inp.mass);
        let half = _mm256_set1_pd(-0.5);
        for i in lo..hi.min(nall) {
            let pi = ps[i];
            let (xi, yi, zi) = splat3(&pi.x);
            let (vxi, vyi, vzi) = splat3(&pi.v);
            let (pri, ci, rhoi) = (
                _mm256_set1_pd(pi.s0),
                _mm256_set1_pd(pi.s1),
                _mm256_set1_pd(*rho.get_unchecked(i)),
            );
            let ti = (*typ.get_unchecked(i) as usize).min(n1 - 1);
            let row = inp.tab.as_ptr().add(ti * n1);
            let mi = *mass.get_unchecked(ti);
            let (vmi, nmi) = (_mm256_set1_pd(mi), _mm256_set1_pd(-mi));
            let mut own = Own::new();
            for g in groups(list.pairs(TIGHT.then_some(tight), i), nall, shifts.len()) {
                let ([xj, yj, zj, vxj], [vyj, vzj, prj, cj]) = load_particles(pp, shifts, &g);
                let ([cutsq, h, kw, mut visc], vmj) = lane_table(typ, row, mass, n1, &g);
                if let Some(o) = inp.orient {
                    let mut v = [0.0f64; 4];
                    _mm256_storeu_pd(v.as_mut_ptr(), visc);
                    let lanes = [0, 1, 2, 3].map(|l| (g.j[l], g.sh[l]));
                    super::one_sided_visc(o, inp, i, ti, lanes, &mut v, g.n);
                    visc = _mm256_loadu_pd(v.as_ptr());
                }
                let rr = |l: usize| *rho.get_unchecked(g.j[l]);
                let rhoj = _mm256_set_pd(rr(3), rr(2), rr(1), rr(0));
                let (dx, dy, dz, rsq, inside) = separation((xi, yi, zi), (xj, yj, zj), cutsq, g.n);
                let wfd = lucy(h, kw, rsq);
                let (_, _, _, dvdr) = approach((vxi, vyi, vzi), (vxj, vyj, vzj), (dx, dy, dz));
                let fpair = monaghan_fpair(
                    (h, visc, rsq, dvdr, wfd),
                    (ci, cj),
                    (rhoi, rhoj),
                    (pri, prj),
                    _mm256_mul_pd(nmi, vmj),
                );
                let de = _mm256_and_pd(inside, _mm256_mul_pd(_mm256_mul_pd(half, fpair), dvdr));
                let fx = _mm256_and_pd(inside, _mm256_mul_pd(dx, fpair));
                let fy = _mm256_and_pd(inside, _mm256_mul_pd(dy, fpair));
                let fz = _mm256_and_pd(inside, _mm256_mul_pd(dz, fpair));
                let a = _mm256_and_pd(inside, _mm256_mul_pd(_mm256_mul_pd(vmj, dvdr), wfd));
                let aj = _mm256_and_pd(inside, _mm256_mul_pd(_mm256_mul_pd(vmi, dvdr), wfd));
                own.add::<EV>(&mut vir, ap, &g, (dx, dy, dz), (fx, fy, fz), (a, aj), de);
            }
            own.finish(&mut acc[i]);
        }
        virial_out(&vir, EV)
    }

    /// Monaghan's `fpair = -mi mj (P_i/ρ_i² + P_j/ρ_j² + Π) wfd` (left to right), with
    /// the artificial viscosity `Π = -α (c_i + c_j) μ / (ρ_i + ρ_j)`,
    /// `μ = h dvdr / (r² + 0.01 h²)`, where the pair approaches (dvdr < 0), else 0;
    /// `nmm` is `-mi mj`.
    #[inline(always)]
    pub(crate) unsafe fn monaghan_fpair(
        k: (__m256d, __m256d, __m256d, __m256d, __m256d),
        c: (__m256d, __m256d),
        rho: (__m256d, __m256d),
        pr: (__m256d, __m256d),
        nmm: __m256d,
    ) -> __m256d {
        super::super::sph_lanes::x86::monaghan_fpair::<super::super::sph_lanes::x86::W4>(
            k, c, rho, pr, nmm,
        )
    }

    /// Add `[-fx, -fy, -fz, aj]` and `de` of each valid lane to `acc[j]` (records of
    /// five doubles at `ap`), lane by lane.
    #[inline(always)]
    pub(crate) unsafe fn scatter(
        ap: *mut f64,
        g: &Group,
        (fx, fy, fz, aj): (__m256d, __m256d, __m256d, __m256d),
        de: __m256d,
    ) {
        let zero = _mm256_setzero_pd();
        let (q0, q1, q2, q3) = transpose(
            _mm256_sub_pd(zero, fx),
            _mm256_sub_pd(zero, fy),
            _mm256_sub_pd(zero, fz),
            aj,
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

    isa_twins!(monaghan_avx2, monaghan_avx512, [const EV: bool, const TIGHT: bool],
        (inp: &MonaghanIn, tight: &TightList, lo: usize, hi: usize, acc: &mut [SphAcc])
        -> [f64; 6], monaghan_body [EV, TIGHT]);

    /// The Monaghan loop; the CPU must have AVX2.
    pub unsafe fn monaghan<const EV: bool, const TIGHT: bool>(
        inp: &MonaghanIn,
        tight: &TightList,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
    ) -> [f64; 6] {
        if wide() {
            monaghan_avx512::<EV, TIGHT>(inp, tight, lo, hi, acc)
        } else {
            monaghan_avx2::<EV, TIGHT>(inp, tight, lo, hi, acc)
        }
    }

    /// The sph/heatconduction loop over atoms `lo..hi`: `acc[i] += de`, `acc[j] -= de`.
    #[inline(always)]
    unsafe fn heat_body<const TIGHT: bool>(
        inp: &HeatIn,
        tight: &TightList,
        lo: usize,
        hi: usize,
        acc: &mut [f64],
    ) {
        let (ps, list, shifts, n1) = (inp.ps, inp.list, inp.shifts, inp.n1);
        let nall = ps.len().min(acc.len()).min(inp.typ.len());
        if nall == 0
            || shifts.is_empty()
            || n1 == 0
            || inp.tab.len() < n1 * n1
            || inp.mred.len() < n1 * n1
        {
            return;
        }
        let (pp, typ) = (ps.as_ptr() as *const f64, inp.typ);
        let zero = _mm256_setzero_pd();
        for i in lo..hi.min(nall) {
            let pi = ps[i];
            let (xi, yi, zi) = (
                _mm256_set1_pd(pi[0]),
                _mm256_set1_pd(pi[1]),
                _mm256_set1_pd(pi[2]),
            );
            let (ei, iri) = (_mm256_set1_pd(pi[3]), _mm256_set1_pd(pi[4]));
            let ti = (*typ.get_unchecked(i) as usize).min(n1 - 1);
            let row = inp.tab.as_ptr().add(ti * n1);
            let mrow = &inp.mred[ti * n1..(ti + 1) * n1];
            let mut sde = zero;
            for g in groups(list.pairs(TIGHT.then_some(tight), i), nall, shifts.len()) {
                // records [x, y, z, e | 1/ρ, ...]
                let ([xj, yj, zj, ej], [irj, ..]) = load_particles(pp, shifts, &g);
                let ([cutsq, h, kw, d], mred) = lane_table(typ, row, mrow, n1, &g);
                let (_, _, _, rsq, inside) = separation((xi, yi, zi), (xj, yj, zj), cutsq, g.n);
                let wfd = lucy(h, kw, rsq);
                // de = mred (1/ρi + 1/ρj) (D (ei - ej) wfd), left to right
                let de = _mm256_and_pd(
                    inside,
                    _mm256_mul_pd(
                        _mm256_mul_pd(mred, _mm256_add_pd(iri, irj)),
                        _mm256_mul_pd(_mm256_mul_pd(d, _mm256_sub_pd(ei, ej)), wfd),
                    ),
                );
                sde = _mm256_add_pd(sde, de);
                let mut des = [0.0f64; 4];
                _mm256_storeu_pd(des.as_mut_ptr(), de);
                let ap = acc.as_mut_ptr();
                for l in 0..g.n {
                    *ap.add(g.j[l]) += -des[l];
                }
            }
            acc[i] += hsum(sde);
        }
    }

    isa_twins!(heat_avx2, heat_avx512, [const TIGHT: bool],
        (inp: &HeatIn, tight: &TightList, lo: usize, hi: usize, acc: &mut [f64]),
        heat_body [TIGHT]);

    /// The heat-conduction loop; the CPU must have AVX2.
    pub unsafe fn heat<const TIGHT: bool>(
        inp: &HeatIn,
        tight: &TightList,
        lo: usize,
        hi: usize,
        acc: &mut [f64],
    ) {
        if wide() {
            heat_avx512::<TIGHT>(inp, tight, lo, hi, acc)
        } else {
            heat_avx2::<TIGHT>(inp, tight, lo, hi, acc)
        }
    }

    isa_twins!(rho_avx2, rho_avx512, [const TYPED: bool],
        (inp: &RhoIn, lo: usize, hi: usize, acc: &mut [f64]), rho_body [TYPED]);

    /// The density sums (see the module docs); the CPU must have AVX2.
    pub unsafe fn rho(inp: &RhoIn, lo: usize, hi: usize, acc: &mut [f64]) {
        match (wide(), inp.typed.is_some()) {
            (true, true) => rho_avx512::<true>(inp, lo, hi, acc),
            (true, false) => rho_avx512::<false>(inp, lo, hi, acc),
            (false, true) => rho_avx2::<true>(inp, lo, hi, acc),
            (false, false) => rho_avx2::<false>(inp, lo, hi, acc),
        }
    }
}

/// Where [`rho`] puts the in-cutoff pairs: the counts of a [`TightList`], and the
/// half list's entries, which it reorders in place (each atom's pairs inside the
/// cutoff first, see [`TightList`]). Each block of atoms `lo..hi` writes only
/// `count[lo..hi]` and the entries of its atoms, so blocks running in parallel never
/// touch the same element.
pub struct TightOut {
    count: *mut u32,
    ents: crate::engine::neighbor::EntriesMut,
}

// SAFETY: see the type's docs: concurrent users write disjoint ranges
unsafe impl Send for TightOut {}
unsafe impl Sync for TightOut {}

impl TightOut {
    /// Size `t` for `list` (n atoms) and point at its counts and at the list's
    /// entries (`list` is then passed, unchanged, as [`RhoIn::list`]).
    pub fn new(t: &mut TightList, list: &mut NeighList, n: usize) -> TightOut {
        // every count is written by the loop
        t.count.resize(n, 0);
        TightOut {
            count: t.count.as_mut_ptr(),
            ents: list.entries_mut(),
        }
    }
}

/// The inputs of [`morris`]: the packed particles (x, vest, P/ρ², 1/ρ), the half
/// list, the in-cutoff pairs of this evaluation and cutoff when sph/rhosum found
/// them, the padded shifts and the constants.
pub struct MorrisIn<'a> {
    pub ps: &'a [SphP],
    pub list: &'a NeighList,
    pub tight: Option<&'a TightList>,
    pub shifts: &'a [[f64; 4]],
    /// One set of constants, or (with `typed`) only `k.cutsq`, unused.
    pub k: MorrisConst,
    pub typed: Option<MorrisTyped<'a>>,
}

/// Per type pair Morris constants: `tab[ti * n1 + tj] = [cutsq, h, kw, mu]`
/// (cutsq 0 where the pair does not interact), the atoms' types and the per-type
/// masses.
pub struct MorrisTyped<'a> {
    pub typ: &'a [i32],
    pub tab: &'a [[f64; 4]],
    pub mass: &'a [f64],
    pub n1: usize,
}

/// The inputs of [`rho`]: positions padded to four doubles, the half list, the
/// padded shifts, the constants (one set in `k`, or per type pair in `typed`), and
/// where the in-cutoff pairs go.
pub struct RhoIn<'a> {
    pub xs: &'a [[f64; 4]],
    pub list: &'a NeighList,
    pub shifts: &'a [[f64; 4]],
    pub k: RhoConst,
    pub typed: Option<RhoTyped<'a>>,
    pub tight: &'a TightOut,
}

/// Per type pair density constants: `tab[ti * n1 + tj] = [cutsq, 1/h², C'/h^d,
/// mass[tj]]` (cutsq 0 where the pair takes no part), the atoms' types and the
/// per-type masses.
pub struct RhoTyped<'a> {
    pub typ: &'a [i32],
    pub tab: &'a [[f64; 4]],
    pub mass: &'a [f64],
    pub n1: usize,
}

/// The body of a public loop: the AVX2 builds (with or without the tight list,
/// which must cover the list's atoms) where the CPU has AVX2, else a panic (callers
/// check [`available`] first).
macro_rules! tight_dispatch {
    ($inp:expr, $lo:expr, $hi:expr, $acc:expr, $f:ident $(, $g:ident)*) => {{
        #[cfg(target_arch = "x86_64")]
        if available() {
            let hi = $hi.min($inp.list.inum());
            // SAFETY: AVX2 is present; indices are clamped to the arrays inside, and a
            // tight list covers the atoms of the list (checked here)
            return unsafe {
                match $inp.tight {
                    Some(t) if t.count.len() >= hi => {
                        x86::$f::<$($g,)* true>($inp, t, $lo, hi, $acc)
                    }
                    _ => x86::$f::<$($g,)* false>($inp, &TightList::default(), $lo, hi, $acc),
                }
            };
        }
        let _ = ($inp, $lo, $hi, $acc);
        unreachable!(concat!("sph_simd::", stringify!($f), " without AVX2"))
    }};
}

/// The inputs of [`monaghan`]: packed particles (x, vest, P/ρ² in `s0`, sound speed
/// in `s1`), densities, the half list, the in-cutoff pairs when sph/rhosum found
/// them, the padded shifts, and per type pair `tab[ti * n1 + tj] = [cutsq, h, kw,
/// alpha]` with the atoms' types and the per-type masses.
pub struct MonaghanIn<'a> {
    pub ps: &'a [SphP],
    pub rho: &'a [f64],
    pub list: &'a NeighList,
    pub tight: Option<&'a TightList>,
    pub shifts: &'a [[f64; 4]],
    pub typ: &'a [i32],
    pub tab: &'a [[f64; 4]],
    pub mass: &'a [f64],
    pub n1: usize,
    /// LAMMPS's side of each pair, where a cross-type viscosity is one-sided
    /// (sph/idealgas with several types); `None` for a symmetric table.
    pub orient: Option<&'a super::sph_common::Orientation<'a>>,
}

/// The viscosity of lane `l` (pair i, `g.j[l]`) as LAMMPS reads it: the table row of
/// LAMMPS's i-type when its list holds the pair from j.
#[inline(never)]
fn one_sided_visc(
    o: &super::sph_common::Orientation<'_>,
    inp: &MonaghanIn,
    i: usize,
    ti: usize,
    lanes: [(usize, usize); 4],
    visc: &mut [f64; 4],
    n: usize,
) {
    let n1 = inp.n1;
    for (l, &(j, sh)) in lanes.iter().enumerate().take(n) {
        let tj = (inp.typ[j] as usize).min(n1 - 1);
        if tj == ti {
            continue;
        }
        let shift = (sh != 0).then(|| {
            let s = inp.shifts[sh];
            crate::system::Vec3::new(s[0], s[1], s[2])
        });
        if !o.i_first_shifted(i, j, shift.as_ref()) {
            visc[l] = inp.tab[tj * n1 + ti][3];
        }
    }
}

/// The Monaghan loop (sph/taitwater, sph/idealgas: pressure and artificial
/// viscosity) over atoms `lo..hi`: forces, drho and desph added to `acc`; returns the
/// virial (zero unless `EV`). Call only when [`available`] says so.
pub fn monaghan<const EV: bool>(
    inp: &MonaghanIn,
    lo: usize,
    hi: usize,
    acc: &mut [SphAcc],
) -> [f64; 6] {
    tight_dispatch!(inp, lo, hi, acc, monaghan, EV)
}

/// The inputs of [`heat`]: per particle `[x, y, z, esph, 1/ρ, 0, 0, 0]`, the half
/// list, the in-cutoff pairs when sph/rhosum found them, the padded shifts, per type
/// pair `tab[ti * n1 + tj] = [cutsq, h, kw, D]` and `mred` (2 mi mj / (mi + mj)), and
/// the atoms' types.
pub struct HeatIn<'a> {
    pub ps: &'a [[f64; 8]],
    pub list: &'a NeighList,
    pub tight: Option<&'a TightList>,
    pub shifts: &'a [[f64; 4]],
    pub typ: &'a [i32],
    pub tab: &'a [[f64; 4]],
    pub mred: &'a [f64],
    pub n1: usize,
}

/// The sph/heatconduction loop over atoms `lo..hi`: the desph of both atoms of each
/// pair added to `acc`. Call only when [`available`] says so.
pub fn heat(inp: &HeatIn, lo: usize, hi: usize, acc: &mut [f64]) {
    tight_dispatch!(inp, lo, hi, acc, heat)
}

/// The Morris loop over atoms `lo..hi` (one set of constants, or per type pair with
/// `inp.typed`): forces, drho and
/// desph added to `acc`; returns the virial (zero unless `EV`). With a tight list
/// only its pairs are visited. Call only when [`available`] says so.
pub fn morris<const EV: bool>(
    inp: &MorrisIn,
    lo: usize,
    hi: usize,
    acc: &mut [SphAcc],
) -> [f64; 6] {
    tight_dispatch!(inp, lo, hi, acc, morris, EV)
}

/// The density sums of atoms `lo..hi` with one set of constants, added to `acc`;
/// each atom's pairs inside the cutoff are moved to the front of its entries of the
/// list, and their number goes to `inp.tight` (made by [`TightOut::new`] for this
/// list). Call only when [`available`] says so.
pub fn rho(inp: &RhoIn, lo: usize, hi: usize, acc: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if available() {
        let hi = hi.min(inp.list.inum());
        // SAFETY: AVX2 is present; indices are clamped to the arrays inside; `tight`
        // was sized for this list and this block writes only its own range
        return unsafe { x86::rho(inp, lo, hi, acc) };
    }
    let _ = (inp, lo, hi, acc);
    unreachable!("sph_simd::rho without AVX2")
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::styles::pair::sph_common::Blocks;

    /// A disordered cloud of `n` particles in a periodic cube of side `l`, with every
    /// pair within `rc` (images included) in a half list.
    pub(crate) fn cloud(n: usize, l: f64, rc: f64) -> (Vec<SphP>, NeighList) {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let ps: Vec<SphP> = (0..n)
            .map(|_| SphP {
                x: Vec3::new(rnd() * l, rnd() * l, rnd() * l),
                v: Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5),
                s0: 0.5 + rnd(),
                s1: 0.8 + 0.4 * rnd(),
            })
            .collect();
        let mut list = NeighList {
            offsets: vec![0],
            entries: Vec::new(),
            shifts: Vec::new(),
            ..Default::default()
        };
        let mut offs = vec![[0i32; 3]];
        for sx in -1..=1 {
            for sy in -1..=1 {
                for sz in -1..=1 {
                    if (sx, sy, sz) != (0, 0, 0) {
                        offs.push([sx, sy, sz]);
                    }
                }
            }
        }
        list.shifts = offs
            .iter()
            .map(|o| Vec3::new(o[0] as f64 * l, o[1] as f64 * l, o[2] as f64 * l))
            .collect();
        for i in 0..n {
            for j in i..n {
                for (k, s) in list.shifts.iter().enumerate() {
                    if j == i && offs[k] <= [0, 0, 0] {
                        continue;
                    }
                    if (ps[i].x - ps[j].x - s).norm_squared() <= rc * rc {
                        list.entries.push(NeighEntry {
                            j: j as u32,
                            shift: k as u16,
                            special: 0,
                        });
                    }
                }
            }
            list.offsets.push(list.entries.len());
        }
        (ps, list)
    }

    const K: MorrisConst = MorrisConst {
        cutsq: 1.5 * 1.5,
        h: 1.5,
        kw: -0.7,
        visc: 0.3,
        m: 1.1,
    };

    /// The Morris terms pair by pair, written out plainly.
    fn reference(ps: &[SphP], list: &NeighList) -> Vec<SphAcc> {
        reference_typed(ps, list, |_, _| (K, K.m, K.m))
    }

    /// The same with constants `(k, mi, mj)` per pair of atoms.
    fn reference_typed(
        ps: &[SphP],
        list: &NeighList,
        consts: impl Fn(usize, usize) -> (MorrisConst, f64, f64),
    ) -> Vec<SphAcc> {
        let mut acc = vec![SphAcc::default(); ps.len()];
        for i in 0..ps.len() {
            for e in list.neighbors(i) {
                let j = e.j as usize;
                let (k, mi, mj) = consts(i, j);
                let (pi, pj) = (&ps[i], &ps[j]);
                let del = pi.x - (pj.x + list.shifts[e.shift as usize]);
                let rsq = del.norm_squared();
                if rsq >= k.cutsq {
                    continue;
                }
                let w = k.h - rsq.sqrt();
                let wfd = w * w * k.kw;
                let dv = pi.v - pj.v;
                let mm = mi * mj;
                let fvisc = 2.0 * k.visc * pi.s1 * pj.s1 * mm * wfd;
                let fpair = -mm * (pi.s0 + pj.s0) * wfd;
                let f = del * fpair + dv * fvisc;
                let de = -0.5 * (fpair * del.dot(&dv) + fvisc * dv.dot(&dv));
                acc[i].f += f;
                acc[i].drho += mj * del.dot(&dv) * wfd;
                acc[i].de += de;
                let q = &mut acc[j];
                q.f -= f;
                q.drho += mi * del.dot(&dv) * wfd;
                q.de += de;
            }
        }
        acc
    }

    #[test]
    fn typed_morris_matches_plain_pair_sums() {
        if !available() {
            return;
        }
        // two types (alternating), their own masses, and per type pair cutoffs and
        // viscosities; the 1-2 pair interacts at a shorter range
        let n = 5000;
        let (ps, list) = cloud(n, 13.0, 1.8);
        let typ: Vec<i32> = (0..n).map(|i| 1 + (i % 2) as i32).collect();
        let mass = [0.0, 1.1, 0.7];
        let pair = |a: usize, b: usize| {
            let h = if a == b { 1.5 } else { 1.2 };
            MorrisConst {
                cutsq: h * h,
                h,
                kw: -0.7 / h,
                visc: 0.1 * (a + b) as f64,
                m: 0.0,
            }
        };
        let n1 = 3;
        let mut tab = vec![[0.0; 4]; n1 * n1];
        for a in 1..n1 {
            for b in 1..n1 {
                let k = pair(a, b);
                tab[a * n1 + b] = [k.cutsq, k.h, k.kw, k.visc];
            }
        }
        let want = reference_typed(&ps, &list, |i, j| {
            let (a, b) = (typ[i] as usize, typ[j] as usize);
            (pair(a, b), mass[a], mass[b])
        });
        let shifts = padded_shifts(&list);
        let inp = MorrisIn {
            ps: &ps,
            list: &list,
            tight: None,
            shifts: &shifts,
            k: pair(1, 1),
            typed: Some(MorrisTyped {
                typ: &typ,
                tab: &tab,
                mass: &mass,
                n1,
            }),
        };
        let mut b = Blocks::default();
        b.run(n, n, &list.offsets, |lo, hi, acc| {
            morris::<true>(&inp, lo, hi, acc)
        });
        close(&want, &total(&b, n));
        // the AVX2 build (what CPUs without AVX-512 run) gives the same bits
        #[cfg(target_arch = "x86_64")]
        {
            let mut acc2 = vec![SphAcc::default(); n];
            let no_tight = TightList::default();
            // SAFETY: AVX2 is available (checked above)
            let v2 =
                unsafe { x86::morris_avx2::<true, false, true>(&inp, &no_tight, 0, n, &mut acc2) };
            if x86::wide() {
                let mut acc5 = vec![SphAcc::default(); n];
                // SAFETY: AVX-512F/VL present (x86::wide)
                let v5 = unsafe {
                    x86::morris_avx512::<true, false, true>(&inp, &no_tight, 0, n, &mut acc5)
                };
                assert_eq!(v2, v5);
                for (p, q) in acc2.iter().zip(&acc5) {
                    assert_eq!((p.f, p.drho, p.de), (q.f, q.drho, q.de));
                }
            }
            close(&want, &acc2);
        }
    }

    /// Two types alternating, their masses, and per type pair [cutsq, h, kw, coeff]
    /// (the 1-2 pair with a shorter cutoff).
    fn two_types(n: usize) -> (Vec<i32>, [f64; 3], Vec<[f64; 4]>) {
        let typ: Vec<i32> = (0..n).map(|i| 1 + (i % 2) as i32).collect();
        let mut tab = vec![[0.0; 4]; 9];
        for a in 1..3 {
            for b in 1..3 {
                let h: f64 = if a == b { 1.5 } else { 1.2 };
                tab[a * 3 + b] = [h * h, h, -0.7 / h, 0.1 * (a + b) as f64];
            }
        }
        (typ, [0.0, 1.1, 0.7], tab)
    }

    #[test]
    fn monaghan_and_heat_loops_match_plain_pair_sums() {
        if !available() {
            return;
        }
        let n = 5000;
        let (ps, list) = cloud(n, 13.0, 1.8);
        let (typ, mass, tab) = two_types(n);
        let rho: Vec<f64> = (0..n).map(|i| 0.9 + 0.2 * ps[i].s1).collect();
        let shifts = padded_shifts(&list);
        // plain sums, pair by pair, in the scalar kernels' order
        let mut want = vec![SphAcc::default(); n];
        let mut want_de = vec![0.0; n];
        for i in 0..n {
            for e in list.neighbors(i) {
                let j = e.j as usize;
                let (ti, tj) = (typ[i] as usize, typ[j] as usize);
                let [cutsq, h, kw, visc] = tab[ti * 3 + tj];
                let (pi, pj) = (&ps[i], &ps[j]);
                let del = pi.x - (pj.x + list.shifts[e.shift as usize]);
                let rsq = del.norm_squared();
                if rsq >= cutsq {
                    continue;
                }
                let w = h - rsq.sqrt();
                let wfd = w * w * kw;
                let dv = pi.v - pj.v;
                let dvdr = del.dot(&dv);
                let fvisc = if dvdr < 0.0 {
                    let mu = h * dvdr / (rsq + 0.01 * h * h);
                    -visc * (pi.s1 + pj.s1) * mu / (rho[i] + rho[j])
                } else {
                    0.0
                };
                let (mi, mj) = (mass[ti], mass[tj]);
                let fpair = -mi * mj * (pi.s0 + pj.s0 + fvisc) * wfd;
                let de = -0.5 * fpair * dvdr;
                want[i].f += del * fpair;
                want[i].drho += mj * dvdr * wfd;
                want[i].de += de;
                want[j].f -= del * fpair;
                want[j].drho += mi * dvdr * wfd;
                want[j].de += de;
                // heat conduction with the same table (D in the last column)
                let mred = 2.0 * mi * mj / (mi + mj);
                let q = mred * (1.0 / rho[i] + 1.0 / rho[j]) * (visc * (pi.s0 - pj.s0) * wfd);
                want_de[i] += q;
                want_de[j] -= q;
            }
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        pool.install(|| {
            let inp = MonaghanIn {
                ps: &ps,
                rho: &rho,
                list: &list,
                tight: None,
                shifts: &shifts,
                typ: &typ,
                tab: &tab,
                mass: &mass,
                n1: 3,
                orient: None,
            };
            let mut b = Blocks::default();
            b.run(n, n, &list.offsets, |lo, hi, acc| {
                monaghan::<true>(&inp, lo, hi, acc)
            });
            close(&want, &total(&b, n));
            // heat: esph = s0 of the cloud, 1/ρ from rho
            let hp: Vec<[f64; 8]> = (0..n)
                .map(|i| {
                    let x = ps[i].x;
                    [x.x, x.y, x.z, ps[i].s0, 1.0 / rho[i], 0.0, 0.0, 0.0]
                })
                .collect();
            let mut mred = vec![0.0; 9];
            for a in 1..3 {
                for c in 1..3 {
                    mred[a * 3 + c] = 2.0 * mass[a] * mass[c] / (mass[a] + mass[c]);
                }
            }
            let hin = HeatIn {
                ps: &hp,
                list: &list,
                tight: None,
                shifts: &shifts,
                typ: &typ,
                tab: &tab,
                mred: &mred,
                n1: 3,
            };
            let mut hb = Blocks::<f64>::default();
            hb.run(n, n, &list.offsets, |lo, hi, acc| {
                heat(&hin, lo, hi, acc);
                [0.0; 6]
            });
            let scale = want_de.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(scale > 0.0);
            for i in 0..n {
                let got: f64 = hb.bufs().iter().map(|a| a[i]).sum();
                assert!(
                    (got - want_de[i]).abs() <= 1e-12 * scale,
                    "{i}: {got} {}",
                    want_de[i]
                );
            }
        });
    }

    /// Block sums of `Blocks` added up (what add_accumulators gives the atoms).
    fn total(b: &Blocks<SphAcc>, n: usize) -> Vec<SphAcc> {
        let mut out = vec![SphAcc::default(); n];
        for acc in b.bufs() {
            for (o, q) in out.iter_mut().zip(acc) {
                o.f += q.f;
                o.drho += q.drho;
                o.de += q.de;
            }
        }
        out
    }

    fn close(a: &[SphAcc], b: &[SphAcc]) {
        let scale = a
            .iter()
            .map(|q| q.f.norm().max(q.drho.abs()))
            .fold(0.0, f64::max);
        for (p, q) in a.iter().zip(b) {
            assert!((p.f - q.f).norm() <= 1e-12 * scale, "{p:?} {q:?}");
            assert!((p.drho - q.drho).abs() <= 1e-12 * scale);
            assert!((p.de - q.de).abs() <= 1e-12 * scale.max(1.0));
        }
    }

    #[test]
    fn simd_loops_match_plain_pair_sums_for_any_thread_count() {
        if !available() {
            return;
        }
        // 5000 atoms (parallel blocks), and 40 in a box of 2.6 with a list cutoff of
        // 1.8, where atoms meet an atom and its image in one group of lanes
        for (n, l) in [(5000, 13.0), (40, 2.6)] {
            check_cloud(n, l);
        }
    }

    fn check_cloud(n: usize, l: f64) {
        let (ps, list) = cloud(n, l, 1.8);
        let want = reference(&ps, &list);
        assert!(want.iter().any(|q| q.f.norm() > 0.0));
        let shifts = padded_shifts(&list);
        let xs: Vec<[f64; 4]> = ps.iter().map(|p| [p.x.x, p.x.y, p.x.z, 0.0]).collect();
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                // without a tight list: every list pair, masked by the cutoff
                let inp = MorrisIn {
                    ps: &ps,
                    list: &list,
                    tight: None,
                    shifts: &shifts,
                    k: K,
                    typed: None,
                };
                let mut b = Blocks::default();
                b.run(n, n, &list.offsets, |lo, hi, acc| {
                    morris::<true>(&inp, lo, hi, acc)
                });
                close(&want, &total(&b, n));
                // with the tight list that the density loop hands over
                // (on a copy of the list: the density loop reorders its entries; a
                // second pass starts from the first one's order)
                let mut tl = list.clone();
                let mut tight = TightList::default();
                for _pass in 0..2 {
                    let out = TightOut::new(&mut tight, &mut tl, n);
                    let rin = RhoIn {
                        xs: &xs,
                        list: &tl,
                        shifts: &shifts,
                        k: RhoConst {
                            cutsq: K.cutsq,
                            ihsq: 1.0 / K.cutsq,
                            c: 1.0,
                            m: K.m,
                        },
                        typed: None,
                        tight: &out,
                    };
                    let mut rb = Blocks::<f64>::default();
                    rb.run(n, n, &list.offsets, |lo, hi, acc| {
                        rho(&rin, lo, hi, acc);
                        [0.0; 6]
                    });
                    // the density sums, pair by pair: m (1 - r²/cutsq)^4 to both atoms
                    let mut rho_want = vec![0.0; n];
                    for i in 0..n {
                        for e in list.neighbors(i) {
                            let d = ps[i].x - (ps[e.j as usize].x + list.shifts[e.shift as usize]);
                            let rsq = d.norm_squared();
                            if rsq < K.cutsq {
                                let w = (1.0 - rsq / K.cutsq).powi(4) * K.m;
                                rho_want[i] += w;
                                rho_want[e.j as usize] += w;
                            }
                        }
                    }
                    let rho_got: Vec<f64> = (0..n)
                        .map(|i| rb.bufs().iter().map(|a| a[i]).sum())
                        .collect();
                    for (a, b) in rho_want.iter().zip(&rho_got) {
                        assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "{a} {b}");
                    }
                    let inside: usize = tight.count.iter().map(|&c| c as usize).sum();
                    assert!(inside < list.total() && inside > 0);
                    // each atom's entries: the same ones, those inside the cutoff
                    // first, each part in the list's order
                    for i in 0..n {
                        let rsq = |e: &NeighEntry| {
                            (ps[i].x - (ps[e.j as usize].x + list.shifts[e.shift as usize]))
                                .norm_squared()
                        };
                        let old = list.neighbors(i);
                        let (ins, out): (Vec<NeighEntry>, Vec<NeighEntry>) =
                            old.iter().partition(|e| rsq(e) < K.cutsq);
                        let c = tight.count[i] as usize;
                        assert_eq!(c, ins.len());
                        assert_eq!(&tl.neighbors(i)[..c], &ins[..]);
                        assert_eq!(&tl.neighbors(i)[c..], &out[..]);
                        assert_eq!(tl.pairs(Some(&tight), i), &ins[..]);
                    }
                }
                let inp = MorrisIn {
                    tight: Some(&tight),
                    list: &tl,
                    ..inp
                };
                b.run(n, n, &list.offsets, |lo, hi, acc| {
                    morris::<true>(&inp, lo, hi, acc)
                });
                close(&want, &total(&b, n));
            });
        }
    }
}
