//! The lane width of the hand-vectorised SPH pair loops, behind one small trait of
//! vector operations ([`x86::Lanes`]): [`x86::W4`] (AVX2, `__m256d`, four
//! neighbours per group) and [`x86::W8`] (AVX-512F, `__m512d`, eight neighbours per
//! group, masks in `k` registers), and for mixed precision (`-sf mixed`) [`x86::W8s`]
//! (AVX2, `__m256`, eight f32 lanes). A loop body written against the trait is built
//! once per width inside a `#[target_feature]` function (the trait's methods are
//! `#[inline(always)]`, so they compile to the width's instructions there).
//!
//! Both widths load the lanes' records as rows and transpose them into columns
//! ([`x86::Lanes::rows`]; 8 lanes: rows paired into 512-bit registers, then 4
//! unpacks and 4 two-source permutes), and add the pair results to the j
//! accumulators lane by lane ([`x86::Lanes::scatter`]), so a j met twice in one
//! group (an atom and its image) still gets both terms. The pair terms are the same
//! operations in the same order at every width, so the widths differ only by the
//! order in which the lane sums are added up.
//!
//! Measured on this Xeon (`sph_fused`'s ignored timing test, 8000 atoms, 24 pairs per
//! atom, in cache): the 8-lane build is no faster than the 4-lane one (Morris 5.9 vs
//! 5.6 ns per pair with AVX-512VL's 32 registers, Monaghan 6.6 vs 5.9), and eight
//! gathers per group instead of the transposes gave the same (6.1, 6.7). With 512-bit
//! instructions only ports 0 and 5 take vector work (port 1's vector unit is off), and
//! port 5 also takes every shuffle and insert: 8 lanes on 2 ports against 4 lanes on 3
//! buys ~1.3x of arithmetic, eaten by the longer transposes. So the default stays
//! the 4-lane code ([`Isa`]); the 8-lane build is kept, tested, and picked with
//! `RLMP_SIMD=avx512`.

use crate::engine::neighbor::NeighEntry;

/// One group of up to [`MAX_LANES`] neighbours of the current atom: the entries, their
/// indices and shift indices (the first `width` used), and the number of valid lanes.
pub(crate) struct Group<'a> {
    pub(crate) e: &'a [NeighEntry],
    pub(crate) j: [usize; MAX_LANES],
    pub(crate) sh: [usize; MAX_LANES],
    pub(crate) n: usize,
}

/// The widest lane count (AVX-512: eight doubles).
pub(crate) const MAX_LANES: usize = 8;

/// Which build of the vector loops runs. The default is the 4-lane loop built with
/// AVX-512VL where the CPU has it (the same `__m256d` code with 32 vector registers:
/// measured the fastest on this Xeon, see `sph_fused`'s timing test), else AVX2.
/// `RLMP_SIMD` in the environment (read once) picks another one the CPU runs:
/// `avx2`, `avx512vl` or `avx512` (8 lanes), so that each can be tested and timed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Isa {
    /// 4 lanes, `__m256d`.
    Avx2,
    /// 4 lanes, `__m256d`, built with AVX-512VL (32 vector registers).
    Avx512Vl,
    /// 8 lanes, `__m512d`.
    Avx512,
}

impl Isa {
    /// The build to run (the CPU must have AVX2): `RLMP_SIMD`'s where set and run
    /// by this CPU, else the default (see [`Isa`]).
    pub fn best() -> Isa {
        static BEST: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *BEST.get_or_init(|| {
            let asked = match std::env::var("RLMP_SIMD").as_deref() {
                Ok("avx2") => Some(Isa::Avx2),
                Ok("avx512vl") => Some(Isa::Avx512Vl),
                Ok("avx512") => Some(Isa::Avx512),
                _ => None,
            };
            match asked {
                Some(i) if i.runs() => i,
                _ if Isa::Avx512Vl.runs() => Isa::Avx512Vl,
                _ => Isa::Avx2,
            }
        })
    }

    /// Whether this CPU runs the build.
    pub fn runs(self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            match self {
                Isa::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
                Isa::Avx512 => {
                    std::arch::is_x86_feature_detected!("avx2")
                        && std::arch::is_x86_feature_detected!("avx512f")
                }
                Isa::Avx512Vl => {
                    Isa::Avx512.runs() && std::arch::is_x86_feature_detected!("avx512vl")
                }
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = self;
            false
        }
    }

    /// The builds this CPU runs (for tests: every one of them is checked).
    pub fn all_here() -> Vec<Isa> {
        [Isa::Avx2, Isa::Avx512Vl, Isa::Avx512]
            .into_iter()
            .filter(|i| i.runs())
            .collect()
    }
}

/// The vector operations of the pair loops and their two x86 widths.
#[cfg(target_arch = "x86_64")]
pub(crate) mod x86 {
    use super::{Group, MAX_LANES};
    use crate::engine::neighbor::NeighEntry;
    use crate::styles::pair::sph_simd::x86 as s4;
    use std::arch::x86_64::*;

    /// A lane width: a vector of `N` doubles `V` and a lane mask `M`. Every method
    /// is unsafe: the CPU must have the width's instruction set, and pointers must
    /// be valid for the lanes read or written.
    pub(crate) trait Lanes: Copy {
        /// The number of lanes.
        const N: usize;
        /// The element type of the lanes and of the records [`Lanes::rows`] reads
        /// (f64, or f32 in the mixed-precision widths). Values given or taken as f64
        /// ([`Lanes::splat`], [`Lanes::set`], [`Lanes::hsum`], [`Lanes::store`],
        /// [`Lanes::load`], [`Lanes::scatter`]'s accumulators) are converted.
        type R: Copy + Into<f64>;
        /// The lanes hold doubles: sums kept in lanes over many atoms (the virial) are
        /// exact enough; f32 lanes flush them to f64 per atom instead.
        const WIDE: bool;
        /// A vector of `N` elements.
        type V: Copy;
        /// A lane mask.
        type M: Copy;
        unsafe fn splat(x: f64) -> Self::V;
        unsafe fn zero() -> Self::V;
        unsafe fn add(a: Self::V, b: Self::V) -> Self::V;
        unsafe fn sub(a: Self::V, b: Self::V) -> Self::V;
        unsafe fn mul(a: Self::V, b: Self::V) -> Self::V;
        unsafe fn div(a: Self::V, b: Self::V) -> Self::V;
        unsafe fn sqrt(a: Self::V) -> Self::V;
        /// `-a` by flipping the sign bit (as `xor -0.0`).
        unsafe fn neg(a: Self::V) -> Self::V;
        /// Lanes with `a < b` (ordered: false for NaN).
        unsafe fn lt(a: Self::V, b: Self::V) -> Self::M;
        unsafe fn and(a: Self::M, b: Self::M) -> Self::M;
        /// The first `n` lanes.
        unsafe fn first(n: usize) -> Self::M;
        /// `a` in the lanes of `m`, exact +0 elsewhere.
        unsafe fn keep(m: Self::M, a: Self::V) -> Self::V;
        /// The mask as bits, lane 0 lowest.
        unsafe fn bits(m: Self::M) -> usize;
        /// The sum of the lanes.
        unsafe fn hsum(a: Self::V) -> f64;
        /// Store the `N` lanes at `p`.
        unsafe fn store(a: Self::V, p: *mut f64);
        /// Load `N` lanes from `p`.
        unsafe fn load(p: *const f64) -> Self::V;
        /// The vector of lanes `f(0), ..., f(N - 1)`.
        unsafe fn set(f: impl Fn(usize) -> f64) -> Self::V;
        /// Lane l's row of four elements at `p(l)`, as four columns.
        unsafe fn rows(p: impl Fn(usize) -> *const Self::R) -> [Self::V; 4];
        /// [`Lanes::rows`] plus, per lane, the row of four at `s(l)` (a shift).
        unsafe fn rows_plus(
            p: impl Fn(usize) -> *const Self::R,
            s: impl Fn(usize) -> *const Self::R,
        ) -> [Self::V; 4];
        /// Add `[c0, c1, c2, c3]` and `de` of lane l to the record of five doubles at
        /// `ap + 5 g.j[l]`, for the group's valid lanes, one after the other.
        unsafe fn scatter(ap: *mut f64, g: &Group, c: [Self::V; 4], de: Self::V);
        /// The group of the (1 to `N`) neighbours `c`, indices clamped below `nall`
        /// and `nsh` (an out-of-range entry would be a bug of the list builder: the
        /// clamp keeps the loops' unchecked loads in bounds).
        unsafe fn group<'a>(c: &'a [NeighEntry], nall: usize, nsh: usize) -> Group<'a>;
    }

    /// Split a neighbour slice into groups of `L::N` (the last group's missing lanes
    /// padded with valid indices, masked off by [`Group::n`]).
    #[inline(always)]
    pub(crate) fn groups<L: Lanes>(nbrs: &[NeighEntry], nall: usize, nsh: usize) -> Groups<'_, L> {
        Groups {
            rest: nbrs,
            nall,
            nsh,
            lanes: std::marker::PhantomData,
        }
    }

    /// The iterator of [`groups`].
    pub(crate) struct Groups<'a, L> {
        rest: &'a [NeighEntry],
        nall: usize,
        nsh: usize,
        lanes: std::marker::PhantomData<L>,
    }

    impl<'a, L: Lanes> Iterator for Groups<'a, L> {
        type Item = Group<'a>;

        #[inline(always)]
        fn next(&mut self) -> Option<Group<'a>> {
            if self.rest.is_empty() || self.nall == 0 || self.nsh == 0 {
                return None;
            }
            let (c, rest) = self.rest.split_at(L::N.min(self.rest.len()));
            self.rest = rest;
            // SAFETY: the caller of the loop runs on a CPU with L's instruction set
            Some(unsafe { L::group(c, self.nall, self.nsh) })
        }
    }

    /// The scalar build of a group: lane by lane, the missing lanes padded with the
    /// last neighbour.
    #[inline(always)]
    unsafe fn group_scalar(c: &[NeighEntry], nall: usize, nsh: usize, width: usize) -> Group<'_> {
        let mut g = Group {
            e: c,
            j: [0; MAX_LANES],
            sh: [0; MAX_LANES],
            n: c.len(),
        };
        for k in 0..width {
            let e = c.get_unchecked(k.min(c.len() - 1));
            g.j[k] = (e.j as usize).min(nall - 1);
            g.sh[k] = (e.shift as usize).min(nsh - 1);
        }
        g
    }

    /// Whether a [`NeighEntry`] is 8 bytes with `j` in the low and `shift` in the next
    /// 32 bits (little-endian), so that eight entries load as one 512-bit vector.
    const PACKED_ENTRY: bool = std::mem::size_of::<NeighEntry>() == 8
        && std::mem::offset_of!(NeighEntry, j) == 0
        && std::mem::offset_of!(NeighEntry, shift) == 4
        && cfg!(target_endian = "little");

    /// AVX2: four lanes in a `__m256d`, masks as all-ones lanes.
    #[derive(Clone, Copy)]
    pub(crate) struct W4;

    impl Lanes for W4 {
        const N: usize = 4;
        type R = f64;
        const WIDE: bool = true;
        type V = __m256d;
        type M = __m256d;
        #[inline(always)]
        unsafe fn splat(x: f64) -> __m256d {
            _mm256_set1_pd(x)
        }
        #[inline(always)]
        unsafe fn zero() -> __m256d {
            _mm256_setzero_pd()
        }
        #[inline(always)]
        unsafe fn add(a: __m256d, b: __m256d) -> __m256d {
            _mm256_add_pd(a, b)
        }
        #[inline(always)]
        unsafe fn sub(a: __m256d, b: __m256d) -> __m256d {
            _mm256_sub_pd(a, b)
        }
        #[inline(always)]
        unsafe fn mul(a: __m256d, b: __m256d) -> __m256d {
            _mm256_mul_pd(a, b)
        }
        #[inline(always)]
        unsafe fn div(a: __m256d, b: __m256d) -> __m256d {
            _mm256_div_pd(a, b)
        }
        #[inline(always)]
        unsafe fn sqrt(a: __m256d) -> __m256d {
            _mm256_sqrt_pd(a)
        }
        #[inline(always)]
        unsafe fn neg(a: __m256d) -> __m256d {
            _mm256_xor_pd(a, _mm256_set1_pd(-0.0))
        }
        #[inline(always)]
        unsafe fn lt(a: __m256d, b: __m256d) -> __m256d {
            _mm256_cmp_pd(a, b, _CMP_LT_OQ)
        }
        #[inline(always)]
        unsafe fn and(a: __m256d, b: __m256d) -> __m256d {
            _mm256_and_pd(a, b)
        }
        #[inline(always)]
        unsafe fn first(n: usize) -> __m256d {
            s4::valid(n)
        }
        #[inline(always)]
        unsafe fn keep(m: __m256d, a: __m256d) -> __m256d {
            _mm256_and_pd(m, a)
        }
        #[inline(always)]
        unsafe fn bits(m: __m256d) -> usize {
            _mm256_movemask_pd(m) as usize
        }
        #[inline(always)]
        unsafe fn hsum(a: __m256d) -> f64 {
            s4::hsum(a)
        }
        #[inline(always)]
        unsafe fn store(a: __m256d, p: *mut f64) {
            _mm256_storeu_pd(p, a)
        }
        #[inline(always)]
        unsafe fn load(p: *const f64) -> __m256d {
            _mm256_loadu_pd(p)
        }
        #[inline(always)]
        unsafe fn set(f: impl Fn(usize) -> f64) -> __m256d {
            _mm256_set_pd(f(3), f(2), f(1), f(0))
        }
        #[inline(always)]
        unsafe fn rows(p: impl Fn(usize) -> *const f64) -> [__m256d; 4] {
            let c = s4::transpose(
                _mm256_loadu_pd(p(0)),
                _mm256_loadu_pd(p(1)),
                _mm256_loadu_pd(p(2)),
                _mm256_loadu_pd(p(3)),
            );
            [c.0, c.1, c.2, c.3]
        }
        #[inline(always)]
        unsafe fn rows_plus(
            p: impl Fn(usize) -> *const f64,
            s: impl Fn(usize) -> *const f64,
        ) -> [__m256d; 4] {
            let c = s4::transpose(
                _mm256_add_pd(_mm256_loadu_pd(p(0)), _mm256_loadu_pd(s(0))),
                _mm256_add_pd(_mm256_loadu_pd(p(1)), _mm256_loadu_pd(s(1))),
                _mm256_add_pd(_mm256_loadu_pd(p(2)), _mm256_loadu_pd(s(2))),
                _mm256_add_pd(_mm256_loadu_pd(p(3)), _mm256_loadu_pd(s(3))),
            );
            [c.0, c.1, c.2, c.3]
        }
        #[inline(always)]
        unsafe fn scatter(ap: *mut f64, g: &Group, c: [__m256d; 4], de: __m256d) {
            let (q0, q1, q2, q3) = s4::transpose(c[0], c[1], c[2], c[3]);
            let q = [q0, q1, q2, q3];
            let mut des = [0.0f64; 4];
            _mm256_storeu_pd(des.as_mut_ptr(), de);
            for l in 0..g.n.min(4) {
                let p = ap.add(g.j[l] * 5);
                _mm256_storeu_pd(p, _mm256_add_pd(_mm256_loadu_pd(p), q[l]));
                *p.add(4) += des[l];
            }
        }
        #[inline(always)]
        unsafe fn group<'a>(c: &'a [NeighEntry], nall: usize, nsh: usize) -> Group<'a> {
            group_scalar(c, nall, nsh, 4)
        }
    }

    /// AVX-512F: eight lanes in a `__m512d`, masks in `__mmask8`.
    #[derive(Clone, Copy)]
    pub(crate) struct W8;

    /// Four 512-bit rows `[r_l | r_{l+4}]` (l = 0..3; r: four doubles) to the four
    /// columns of the eight r's, or back (the shuffle is its own inverse): per
    /// column pair an unpack, then a two-source permute of 128-bit pairs.
    #[inline(always)]
    unsafe fn transpose8(a: [__m512d; 4]) -> [__m512d; 4] {
        let t0 = _mm512_unpacklo_pd(a[0], a[1]);
        let t1 = _mm512_unpackhi_pd(a[0], a[1]);
        let t2 = _mm512_unpacklo_pd(a[2], a[3]);
        let t3 = _mm512_unpackhi_pd(a[2], a[3]);
        let lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
        let hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
        [
            _mm512_permutex2var_pd(t0, lo, t2),
            _mm512_permutex2var_pd(t1, lo, t3),
            _mm512_permutex2var_pd(t0, hi, t2),
            _mm512_permutex2var_pd(t1, hi, t3),
        ]
    }

    /// The rows of four at `p` and `q` in one register: `[*p | *q]`.
    #[inline(always)]
    unsafe fn pair(p: *const f64, q: *const f64) -> __m512d {
        _mm512_insertf64x4::<1>(
            _mm512_castpd256_pd512(_mm256_loadu_pd(p)),
            _mm256_loadu_pd(q),
        )
    }

    impl Lanes for W8 {
        const N: usize = 8;
        type R = f64;
        const WIDE: bool = true;
        type V = __m512d;
        type M = __mmask8;
        #[inline(always)]
        unsafe fn splat(x: f64) -> __m512d {
            _mm512_set1_pd(x)
        }
        #[inline(always)]
        unsafe fn zero() -> __m512d {
            _mm512_setzero_pd()
        }
        #[inline(always)]
        unsafe fn add(a: __m512d, b: __m512d) -> __m512d {
            _mm512_add_pd(a, b)
        }
        #[inline(always)]
        unsafe fn sub(a: __m512d, b: __m512d) -> __m512d {
            _mm512_sub_pd(a, b)
        }
        #[inline(always)]
        unsafe fn mul(a: __m512d, b: __m512d) -> __m512d {
            _mm512_mul_pd(a, b)
        }
        #[inline(always)]
        unsafe fn div(a: __m512d, b: __m512d) -> __m512d {
            _mm512_div_pd(a, b)
        }
        #[inline(always)]
        unsafe fn sqrt(a: __m512d) -> __m512d {
            _mm512_sqrt_pd(a)
        }
        #[inline(always)]
        unsafe fn neg(a: __m512d) -> __m512d {
            _mm512_castsi512_pd(_mm512_xor_si512(
                _mm512_castpd_si512(a),
                _mm512_set1_epi64(i64::MIN),
            ))
        }
        #[inline(always)]
        unsafe fn lt(a: __m512d, b: __m512d) -> __mmask8 {
            _mm512_cmp_pd_mask::<_CMP_LT_OQ>(a, b)
        }
        #[inline(always)]
        unsafe fn and(a: __mmask8, b: __mmask8) -> __mmask8 {
            a & b
        }
        #[inline(always)]
        unsafe fn first(n: usize) -> __mmask8 {
            ((1u32 << n.min(8)) - 1) as u8
        }
        #[inline(always)]
        unsafe fn keep(m: __mmask8, a: __m512d) -> __m512d {
            _mm512_maskz_mov_pd(m, a)
        }
        #[inline(always)]
        unsafe fn bits(m: __mmask8) -> usize {
            m as usize
        }
        #[inline(always)]
        unsafe fn hsum(a: __m512d) -> f64 {
            let s = _mm256_add_pd(_mm512_castpd512_pd256(a), _mm512_extractf64x4_pd::<1>(a));
            s4::hsum(s)
        }
        #[inline(always)]
        unsafe fn store(a: __m512d, p: *mut f64) {
            _mm512_storeu_pd(p, a)
        }
        #[inline(always)]
        unsafe fn load(p: *const f64) -> __m512d {
            _mm512_loadu_pd(p)
        }
        #[inline(always)]
        unsafe fn set(f: impl Fn(usize) -> f64) -> __m512d {
            _mm512_set_pd(f(7), f(6), f(5), f(4), f(3), f(2), f(1), f(0))
        }
        #[inline(always)]
        unsafe fn rows(p: impl Fn(usize) -> *const f64) -> [__m512d; 4] {
            transpose8([
                pair(p(0), p(4)),
                pair(p(1), p(5)),
                pair(p(2), p(6)),
                pair(p(3), p(7)),
            ])
        }
        #[inline(always)]
        unsafe fn rows_plus(
            p: impl Fn(usize) -> *const f64,
            s: impl Fn(usize) -> *const f64,
        ) -> [__m512d; 4] {
            transpose8([
                _mm512_add_pd(pair(p(0), p(4)), pair(s(0), s(4))),
                _mm512_add_pd(pair(p(1), p(5)), pair(s(1), s(5))),
                _mm512_add_pd(pair(p(2), p(6)), pair(s(2), s(6))),
                _mm512_add_pd(pair(p(3), p(7)), pair(s(3), s(7))),
            ])
        }
        #[inline(always)]
        unsafe fn scatter(ap: *mut f64, g: &Group, c: [__m512d; 4], de: __m512d) {
            let q = transpose8(c);
            let mut des = [0.0f64; 8];
            _mm512_storeu_pd(des.as_mut_ptr(), de);
            let n = g.n.min(8);
            for l in 0..4 {
                if l < n {
                    let p = ap.add(g.j[l] * 5);
                    let r = _mm512_castpd512_pd256(q[l]);
                    _mm256_storeu_pd(p, _mm256_add_pd(_mm256_loadu_pd(p), r));
                    *p.add(4) += des[l];
                }
            }
            for l in 0..4 {
                if l + 4 < n {
                    let p = ap.add(g.j[l + 4] * 5);
                    let r = _mm512_extractf64x4_pd::<1>(q[l]);
                    _mm256_storeu_pd(p, _mm256_add_pd(_mm256_loadu_pd(p), r));
                    *p.add(4) += des[l + 4];
                }
            }
        }
        #[inline(always)]
        unsafe fn group<'a>(c: &'a [NeighEntry], nall: usize, nsh: usize) -> Group<'a> {
            if !PACKED_ENTRY {
                return group_scalar(c, nall, nsh, 8);
            }
            // the entries as eight 64-bit lanes (missing lanes: zero, i.e. atom 0
            // with shift 0), j and shift cut out and clamped
            let raw = _mm512_maskz_loadu_epi64(Self::first(c.len()), c.as_ptr() as *const i64);
            let low = |v: __m512i, bits: u32, max: usize| {
                _mm512_min_epu64(
                    _mm512_and_si512(v, _mm512_set1_epi64(((1u64 << bits) - 1) as i64)),
                    _mm512_set1_epi64(max as i64),
                )
            };
            let mut g = Group {
                e: c,
                j: [0; MAX_LANES],
                sh: [0; MAX_LANES],
                n: c.len(),
            };
            let j = low(raw, 32, nall - 1);
            let sh = low(_mm512_srli_epi64::<32>(raw), 16, nsh - 1);
            _mm512_storeu_si512(g.j.as_mut_ptr() as *mut __m512i, j);
            _mm512_storeu_si512(g.sh.as_mut_ptr() as *mut __m512i, sh);
            g
        }
    }

    /// Mixed precision (`-sf mixed`): eight f32 lanes in a `__m256` (AVX2), masks as
    /// all-ones lanes. Records are rows of f32 (a particle: 32 bytes), so a transpose
    /// moves half the bytes of [`W4`]'s per lane; sums leave the lanes as f64
    /// ([`Lanes::hsum`], [`Lanes::scatter`]). The groups are cut out of the list lane
    /// by lane: [`W8`]'s AVX-512 loads made the loop slower (7.0 against 4.6 ns per
    /// pair in `sph_fused`'s timing test: 512-bit instructions close port 1's vector
    /// unit).
    #[derive(Clone, Copy)]
    pub(crate) struct W8s;

    /// Four 256-bit rows `[r_l | r_{l+4}]` (l = 0..3; r: four f32) to the four columns
    /// of the eight r's, or back (its own inverse): the 4x4 transpose in each half.
    #[inline(always)]
    unsafe fn transpose8s(a: [__m256; 4]) -> [__m256; 4] {
        let t0 = _mm256_unpacklo_ps(a[0], a[1]);
        let t1 = _mm256_unpackhi_ps(a[0], a[1]);
        let t2 = _mm256_unpacklo_ps(a[2], a[3]);
        let t3 = _mm256_unpackhi_ps(a[2], a[3]);
        [
            _mm256_shuffle_ps::<0x44>(t0, t2),
            _mm256_shuffle_ps::<0xEE>(t0, t2),
            _mm256_shuffle_ps::<0x44>(t1, t3),
            _mm256_shuffle_ps::<0xEE>(t1, t3),
        ]
    }

    /// The rows of four f32 at `p` and `q` in one register: `[*p | *q]`.
    #[inline(always)]
    unsafe fn pair_s(p: *const f32, q: *const f32) -> __m256 {
        _mm256_insertf128_ps::<1>(_mm256_castps128_ps256(_mm_loadu_ps(p)), _mm_loadu_ps(q))
    }

    impl Lanes for W8s {
        const N: usize = 8;
        type R = f32;
        const WIDE: bool = false;
        type V = __m256;
        type M = __m256;
        #[inline(always)]
        unsafe fn splat(x: f64) -> __m256 {
            _mm256_set1_ps(x as f32)
        }
        #[inline(always)]
        unsafe fn zero() -> __m256 {
            _mm256_setzero_ps()
        }
        #[inline(always)]
        unsafe fn add(a: __m256, b: __m256) -> __m256 {
            _mm256_add_ps(a, b)
        }
        #[inline(always)]
        unsafe fn sub(a: __m256, b: __m256) -> __m256 {
            _mm256_sub_ps(a, b)
        }
        #[inline(always)]
        unsafe fn mul(a: __m256, b: __m256) -> __m256 {
            _mm256_mul_ps(a, b)
        }
        #[inline(always)]
        unsafe fn div(a: __m256, b: __m256) -> __m256 {
            _mm256_div_ps(a, b)
        }
        #[inline(always)]
        unsafe fn sqrt(a: __m256) -> __m256 {
            _mm256_sqrt_ps(a)
        }
        #[inline(always)]
        unsafe fn neg(a: __m256) -> __m256 {
            _mm256_xor_ps(a, _mm256_set1_ps(-0.0))
        }
        #[inline(always)]
        unsafe fn lt(a: __m256, b: __m256) -> __m256 {
            _mm256_cmp_ps::<_CMP_LT_OQ>(a, b)
        }
        #[inline(always)]
        unsafe fn and(a: __m256, b: __m256) -> __m256 {
            _mm256_and_ps(a, b)
        }
        #[inline(always)]
        unsafe fn first(n: usize) -> __m256 {
            let idx = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
            _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(n.min(8) as i32), idx))
        }
        #[inline(always)]
        unsafe fn keep(m: __m256, a: __m256) -> __m256 {
            _mm256_and_ps(m, a)
        }
        #[inline(always)]
        unsafe fn bits(m: __m256) -> usize {
            _mm256_movemask_ps(m) as usize
        }
        #[inline(always)]
        unsafe fn hsum(a: __m256) -> f64 {
            let lo = _mm256_cvtps_pd(_mm256_castps256_ps128(a));
            let hi = _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(a));
            s4::hsum(_mm256_add_pd(lo, hi))
        }
        #[inline(always)]
        unsafe fn store(a: __m256, p: *mut f64) {
            _mm256_storeu_pd(p, _mm256_cvtps_pd(_mm256_castps256_ps128(a)));
            _mm256_storeu_pd(p.add(4), _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(a)));
        }
        #[inline(always)]
        unsafe fn load(p: *const f64) -> __m256 {
            let lo = _mm256_cvtpd_ps(_mm256_loadu_pd(p));
            let hi = _mm256_cvtpd_ps(_mm256_loadu_pd(p.add(4)));
            _mm256_insertf128_ps::<1>(_mm256_castps128_ps256(lo), hi)
        }
        #[inline(always)]
        unsafe fn set(f: impl Fn(usize) -> f64) -> __m256 {
            let g = |l: usize| f(l) as f32;
            _mm256_set_ps(g(7), g(6), g(5), g(4), g(3), g(2), g(1), g(0))
        }
        #[inline(always)]
        unsafe fn rows(p: impl Fn(usize) -> *const f32) -> [__m256; 4] {
            transpose8s([
                pair_s(p(0), p(4)),
                pair_s(p(1), p(5)),
                pair_s(p(2), p(6)),
                pair_s(p(3), p(7)),
            ])
        }
        #[inline(always)]
        unsafe fn rows_plus(
            p: impl Fn(usize) -> *const f32,
            s: impl Fn(usize) -> *const f32,
        ) -> [__m256; 4] {
            transpose8s([
                _mm256_add_ps(pair_s(p(0), p(4)), pair_s(s(0), s(4))),
                _mm256_add_ps(pair_s(p(1), p(5)), pair_s(s(1), s(5))),
                _mm256_add_ps(pair_s(p(2), p(6)), pair_s(s(2), s(6))),
                _mm256_add_ps(pair_s(p(3), p(7)), pair_s(s(3), s(7))),
            ])
        }
        #[inline(always)]
        unsafe fn scatter(ap: *mut f64, g: &Group, c: [__m256; 4], de: __m256) {
            // rows [q_l | q_{l+4}] of (c0..c3) per lane, each widened to f64
            let q = transpose8s(c);
            let mut des = [0.0f64; 8];
            Self::store(de, des.as_mut_ptr());
            let n = g.n.min(8);
            for l in 0..8 {
                if l < n {
                    let p = ap.add(g.j[l] * 5);
                    let r = if l < 4 {
                        _mm256_castps256_ps128(q[l])
                    } else {
                        _mm256_extractf128_ps::<1>(q[l - 4])
                    };
                    _mm256_storeu_pd(p, _mm256_add_pd(_mm256_loadu_pd(p), _mm256_cvtps_pd(r)));
                    *p.add(4) += des[l];
                }
            }
        }
        #[inline(always)]
        unsafe fn group<'a>(c: &'a [NeighEntry], nall: usize, nsh: usize) -> Group<'a> {
            group_scalar(c, nall, nsh, 8)
        }
    }

    /// Monaghan's `fpair = -mi mj (P_i/ρ_i² + P_j/ρ_j² + Π) wfd` (left to right), with
    /// the artificial viscosity `Π = -α (c_i + c_j) μ / (ρ_i + ρ_j)`,
    /// `μ = h dvdr / (r² + 0.01 h²)`, where the pair approaches (dvdr < 0), else 0;
    /// `nmm` is `-mi mj`.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    pub(crate) unsafe fn monaghan_fpair<L: Lanes>(
        (h, visc, rsq, dvdr, wfd): (L::V, L::V, L::V, L::V, L::V),
        (ci, cj): (L::V, L::V),
        (rhoi, rhoj): (L::V, L::V),
        (pri, prj): (L::V, L::V),
        nmm: L::V,
    ) -> L::V {
        let reg = L::mul(L::mul(L::splat(0.01), h), h);
        let mu = L::div(L::mul(h, dvdr), L::add(rsq, reg));
        let fv = L::div(
            L::mul(L::mul(L::neg(visc), L::add(ci, cj)), mu),
            L::add(rhoi, rhoj),
        );
        let fvisc = L::keep(L::lt(dvdr, L::zero()), fv);
        L::mul(L::mul(nmm, L::add(L::add(pri, prj), fvisc)), wfd)
    }

    /// `a · b` per lane, in the scalar order (ax bx + ay by) + az bz.
    #[inline(always)]
    pub(crate) unsafe fn dot3<L: Lanes>(a: (L::V, L::V, L::V), b: (L::V, L::V, L::V)) -> L::V {
        L::add(L::add(L::mul(a.0, b.0), L::mul(a.1, b.1)), L::mul(a.2, b.2))
    }

    /// Add `del ⊗ f` of the lanes to the virial sums.
    #[inline(always)]
    pub(crate) unsafe fn add_virial<L: Lanes>(
        vir: &mut [L::V; 6],
        (dx, dy, dz): (L::V, L::V, L::V),
        (fx, fy, fz): (L::V, L::V, L::V),
    ) {
        vir[0] = L::add(vir[0], L::mul(dx, fx));
        vir[1] = L::add(vir[1], L::mul(dy, fy));
        vir[2] = L::add(vir[2], L::mul(dz, fz));
        vir[3] = L::add(vir[3], L::mul(dx, fy));
        vir[4] = L::add(vir[4], L::mul(dx, fz));
        vir[5] = L::add(vir[5], L::mul(dy, fz));
    }

    /// The virial from its lane sums (zero unless `ev`).
    #[inline(always)]
    pub(crate) unsafe fn virial_out<L: Lanes>(vir: &[L::V; 6], ev: bool) -> [f64; 6] {
        let mut out = [0.0; 6];
        if ev {
            for c in 0..6 {
                out[c] = L::hsum(vir[c]);
            }
        }
        out
    }
}
