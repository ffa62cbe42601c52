//! Test-only prototype (issue 10): the Morris momentum/continuity kernel in a
//! cluster-pair layout (GROMACS's nbnxm), timed against the fused sweep's
//! i-j list on the same particles. Not used by any run; it answers one question
//! with numbers: does loading j clusters as plain vectors (no gathers, no
//! transposes, j sums added once per cluster pair) pay for the lanes it computes
//! outside the cutoff?
//!
//! Layout: the particles of a disordered cubic lattice (spacing 1) in columns of
//! 2 x 2 spacings, sorted by z, cut into clusters of 4; each cluster stores its
//! fields as `[f64; 4]` rows (x, y, z, vx, vy, vz, P/ρ², 1/ρ). An i-cluster lists
//! the j-clusters (j >= i) whose bounding boxes lie within the list radius. The
//! kernel runs in AVX-512F with 8 lanes: two i atoms (each repeated 4 times) by
//! the 4 atoms of a j cluster (repeated twice), i.e. two vectors per cluster pair.
//! The arithmetic is [`super::x86::body`]'s Morris branch operation for operation
//! (no FMA), so the sums agree with the fused sweep's to round-off (checked).
//!
//! Run: `cargo test --release --lib cluster_timing -- --ignored --nocapture`.

use super::*;
use crate::engine::neighbor::NeighEntry;
use crate::system::Vec3;

/// One cluster: 8 fields by 4 slots.
#[derive(Clone, Copy, Default)]
#[repr(C, align(64))]
struct Clu {
    f: [[f64; 4]; 8],
}

/// Per-cluster sums: fx, fy, fz, drho, de by 4 slots.
type CluAcc = [[f64; 4]; 5];

/// The Morris coefficients of one type pair (all pairs alike here).
#[derive(Clone, Copy)]
struct Coef {
    cutsq: f64,
    h: f64,
    kw: f64,
    visc: f64,
    mass: f64,
}

/// A disordered cubic lattice of `m^3` sites, spacing 1, with random velocities
/// and per-particle P/ρ² and 1/ρ (the values of [`super::sph_simd::tests::cloud`]).
fn lattice(m: usize, disorder: f64) -> Vec<SphP> {
    let mut seed = 987654321u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut out = Vec::with_capacity(m * m * m);
    for a in 0..m {
        for b in 0..m {
            for c in 0..m {
                let mut d = || disorder * (rnd() - 0.5) * 2.0;
                let x = Vec3::new(a as f64 + d(), b as f64 + d(), c as f64 + d());
                out.push(SphP {
                    x,
                    v: Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5),
                    s0: 0.5 + rnd(),
                    s1: 0.8 + 0.4 * rnd(),
                });
            }
        }
    }
    out
}

/// The half list of every pair within `rc` (open box), atoms in cells of 2
/// spacings (the engine's sorted order), as the fused sweep walks it.
fn ij_list(ps: &[SphP], rc: f64) -> (Vec<usize>, NeighList) {
    let n = ps.len();
    let key = |p: &SphP| {
        let c = |x: f64| ((x + 0.5) / 2.0).floor().max(0.0) as usize;
        (c(p.x.x) * 64 + c(p.x.y)) * 64 + c(p.x.z)
    };
    let mut perm: Vec<usize> = (0..n).collect();
    perm.sort_by_key(|&i| key(&ps[i]));
    let mut list = NeighList {
        offsets: vec![0],
        shifts: vec![Vec3::zeros()],
        ..Default::default()
    };
    for (a, &i) in perm.iter().enumerate() {
        for (b, &j) in perm.iter().enumerate().skip(a + 1) {
            if (ps[i].x - ps[j].x).norm_squared() < rc * rc {
                list.entries.push(NeighEntry {
                    j: b as u32,
                    shift: 0,
                    special: 0,
                });
            }
        }
        list.offsets.push(list.entries.len());
    }
    (perm, list)
}

/// The cluster layout: clusters, the atom of each slot (`usize::MAX`: padding),
/// and the cluster-pair list (CSR) within `rl`.
fn clusters(ps: &[SphP], rl: f64) -> (Vec<Clu>, Vec<usize>, Vec<usize>, Vec<u32>) {
    let col = |x: f64| ((x + 0.5) / 2.0).floor().max(0.0) as usize;
    let mut order: Vec<usize> = (0..ps.len()).collect();
    order.sort_by(|&a, &b| {
        let ka = (col(ps[a].x.x), col(ps[a].x.y));
        let kb = (col(ps[b].x.x), col(ps[b].x.y));
        ka.cmp(&kb).then(ps[a].x.z.total_cmp(&ps[b].x.z))
    });
    let (mut cl, mut slot) = (Vec::new(), Vec::new());
    let mut k = 0;
    while k < order.len() {
        let key = (col(ps[order[k]].x.x), col(ps[order[k]].x.y));
        let mut c = Clu::default();
        for s in 0..4 {
            let same = k < order.len() && (col(ps[order[k]].x.x), col(ps[order[k]].x.y)) == key;
            if same {
                let p = ps[order[k]];
                let v = [p.x.x, p.x.y, p.x.z, p.v.x, p.v.y, p.v.z, p.s0, p.s1];
                for (f, v) in v.iter().enumerate() {
                    c.f[f][s] = *v;
                }
                slot.push(order[k]);
                k += 1;
            } else {
                // padding: far from everything and from each other
                let far = 1.0e6 * (1.0 + cl.len() as f64) + 10.0 * s as f64;
                c.f[0][s] = far;
                c.f[7][s] = 1.0;
                slot.push(usize::MAX);
            }
        }
        cl.push(c);
    }
    let bbox = |c: &Clu| {
        let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
        for s in 0..4 {
            if c.f[0][s] < 1.0e5 {
                for d in 0..3 {
                    lo[d] = lo[d].min(c.f[d][s]);
                    hi[d] = hi[d].max(c.f[d][s]);
                }
            }
        }
        (lo, hi)
    };
    let boxes: Vec<_> = cl.iter().map(bbox).collect();
    let (mut off, mut list) = (vec![0], Vec::new());
    for (a, (lo, hi)) in boxes.iter().enumerate() {
        for (b, (lo2, hi2)) in boxes.iter().enumerate().skip(a) {
            let mut g2 = 0.0;
            for d in 0..3 {
                let g = (lo2[d] - hi[d]).max(lo[d] - hi2[d]).max(0.0);
                g2 += g * g;
            }
            if g2 < rl * rl {
                list.push(b as u32);
            }
        }
        off.push(list.len());
    }
    (cl, slot, off, list)
}

#[cfg(target_arch = "x86_64")]
mod kern {
    use super::{Clu, CluAcc, Coef};
    use std::arch::x86_64::*;

    /// The Morris sums of every listed cluster pair, added to `acc` (one entry per
    /// cluster); see the module docs for the lane layout.
    /// `LEAN`: one mask (on the kernel gradient, which zeroes every term of a lane
    /// outside the cutoff) instead of one per output, and fused multiply-adds (round-off
    /// differs from LAMMPS's separate multiply and add).
    #[target_feature(enable = "avx2,avx512f,fma")]
    pub unsafe fn morris<const LEAN: bool>(
        cl: &[Clu],
        off: &[usize],
        list: &[u32],
        c: Coef,
        acc: &mut [CluAcc],
    ) {
        let nc = cl.len().min(acc.len()).min(off.len().saturating_sub(1));
        let (cutsq, h, kw) = (
            _mm512_set1_pd(c.cutsq),
            _mm512_set1_pd(c.h),
            _mm512_set1_pd(c.kw),
        );
        let vmm = _mm512_set1_pd(c.mass * c.mass);
        let nmm = _mm512_set1_pd(-(c.mass * c.mass));
        let (vm, two, half) = (
            _mm512_set1_pd(c.mass),
            _mm512_set1_pd(2.0),
            _mm512_set1_pd(-0.5),
        );
        let visc = _mm512_set1_pd(c.visc);
        let zero = _mm512_setzero_pd();
        // lanes 0-3 take slot 2h, lanes 4-7 slot 2h+1
        let pick = [
            _mm512_set_epi64(1, 1, 1, 1, 0, 0, 0, 0),
            _mm512_set_epi64(3, 3, 3, 3, 2, 2, 2, 2),
        ];
        // an i cluster with itself: only j > i
        let tri: [__mmask8; 2] = [0b1100_1110, 0b0000_1000];
        let ap = acc.as_mut_ptr() as *mut f64;
        for ci in 0..nc {
            let cp = cl.as_ptr().add(ci) as *const f64;
            let mut iv = [[zero; 8]; 2];
            for (hh, ivh) in iv.iter_mut().enumerate() {
                for (f, v) in ivh.iter_mut().enumerate() {
                    let row = _mm512_broadcast_f64x4(_mm256_load_pd(cp.add(f * 4)));
                    *v = _mm512_permutexvar_pd(pick[hh], row);
                }
            }
            let ci2 = [0, 1].map(|hh| _mm512_mul_pd(_mm512_mul_pd(two, visc), iv[hh][7]));
            let mut ia = [[zero; 5]; 2];
            for &cj in list.get_unchecked(off[ci]..off[ci + 1]) {
                let cj = (cj as usize).min(nc - 1);
                let jp = cl.as_ptr().add(cj) as *const f64;
                let mut jv = [zero; 8];
                for (f, v) in jv.iter_mut().enumerate() {
                    *v = _mm512_broadcast_f64x4(_mm256_load_pd(jp.add(f * 4)));
                }
                let mut ja = [zero; 5];
                for hh in 0..2 {
                    let i = &iv[hh];
                    let dx = _mm512_sub_pd(i[0], jv[0]);
                    let dy = _mm512_sub_pd(i[1], jv[1]);
                    let dz = _mm512_sub_pd(i[2], jv[2]);
                    let rsq = dot::<LEAN>([dx, dy, dz], [dx, dy, dz]);
                    let mut m = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(rsq, cutsq);
                    if cj == ci {
                        m &= tri[hh];
                    }
                    if m == 0 {
                        continue;
                    }
                    let r = _mm512_sqrt_pd(rsq);
                    let w = _mm512_sub_pd(h, r);
                    let mut wfd = _mm512_mul_pd(_mm512_mul_pd(w, w), kw);
                    if LEAN {
                        wfd = _mm512_maskz_mov_pd(m, wfd);
                    }
                    let dvx = _mm512_sub_pd(i[3], jv[3]);
                    let dvy = _mm512_sub_pd(i[4], jv[4]);
                    let dvz = _mm512_sub_pd(i[5], jv[5]);
                    let dvdr = dot::<LEAN>([dx, dy, dz], [dvx, dvy, dvz]);
                    let fvisc =
                        _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(ci2[hh], jv[7]), vmm), wfd);
                    let fpair = _mm512_mul_pd(_mm512_mul_pd(nmm, _mm512_add_pd(i[6], jv[6])), wfd);
                    let dvsq = dot::<LEAN>([dvx, dvy, dvz], [dvx, dvy, dvz]);
                    let de = keep::<LEAN>(
                        m,
                        _mm512_mul_pd(half, madd::<LEAN>(fpair, dvdr, _mm512_mul_pd(fvisc, dvsq))),
                    );
                    let f = [(dx, dvx), (dy, dvy), (dz, dvz)].map(|(d, dv)| {
                        keep::<LEAN>(m, madd::<LEAN>(d, fpair, _mm512_mul_pd(dv, fvisc)))
                    });
                    // equal masses: a (to i) and aj (to j) are the same term
                    let a = keep::<LEAN>(m, _mm512_mul_pd(_mm512_mul_pd(vm, dvdr), wfd));
                    let ih = &mut ia[hh];
                    for d in 0..3 {
                        ih[d] = _mm512_add_pd(ih[d], f[d]);
                        ja[d] = _mm512_sub_pd(ja[d], f[d]);
                    }
                    ih[3] = _mm512_add_pd(ih[3], a);
                    ja[3] = _mm512_add_pd(ja[3], a);
                    ih[4] = _mm512_add_pd(ih[4], de);
                    ja[4] = _mm512_add_pd(ja[4], de);
                }
                let q = ap.add(cj * 20);
                for (k, v) in ja.iter().enumerate() {
                    let s =
                        _mm256_add_pd(_mm512_castpd512_pd256(*v), _mm512_extractf64x4_pd::<1>(*v));
                    _mm256_storeu_pd(
                        q.add(k * 4),
                        _mm256_add_pd(_mm256_loadu_pd(q.add(k * 4)), s),
                    );
                }
            }
            let q = ap.add(ci * 20);
            for (hh, ih) in ia.iter().enumerate() {
                for (k, v) in ih.iter().enumerate() {
                    let (lo, hi) = (_mm512_castpd512_pd256(*v), _mm512_extractf64x4_pd::<1>(*v));
                    *q.add(k * 4 + 2 * hh) += hsum(lo);
                    *q.add(k * 4 + 2 * hh + 1) += hsum(hi);
                }
            }
        }
    }

    /// `a * b + c`, fused where `LEAN`.
    #[inline(always)]
    unsafe fn madd<const LEAN: bool>(a: __m512d, b: __m512d, c: __m512d) -> __m512d {
        if LEAN {
            _mm512_fmadd_pd(a, b, c)
        } else {
            _mm512_add_pd(_mm512_mul_pd(a, b), c)
        }
    }

    /// The dot product of two 3-vectors of lanes (LAMMPS's order: x, then y, then z).
    #[inline(always)]
    unsafe fn dot<const LEAN: bool>(a: [__m512d; 3], b: [__m512d; 3]) -> __m512d {
        madd::<LEAN>(
            a[2],
            b[2],
            madd::<LEAN>(a[1], b[1], _mm512_mul_pd(a[0], b[0])),
        )
    }

    /// Lanes of `m` kept, the others zero, unless `LEAN` (where the gradient is
    /// already masked).
    #[inline(always)]
    unsafe fn keep<const LEAN: bool>(m: __mmask8, v: __m512d) -> __m512d {
        if LEAN {
            v
        } else {
            _mm512_maskz_mov_pd(m, v)
        }
    }

    #[inline(always)]
    unsafe fn hsum(v: __m256d) -> f64 {
        let mut a = [0.0; 4];
        _mm256_storeu_pd(a.as_mut_ptr(), v);
        (a[0] + a[1]) + (a[2] + a[3])
    }
}

#[test]
#[ignore]
fn cluster_timing() {
    if !(std::arch::is_x86_feature_detected!("avx512f")
        && crate::styles::pair::sph_simd::available())
    {
        return;
    }
    let m = 24;
    let ps = lattice(m, 0.1);
    let n = ps.len();
    for &(hsp, buf) in &[(2.0, 0.0), (2.5, 0.0), (2.5, 0.15), (4.0, 0.0), (4.0, 0.15)] {
        let c = Coef {
            cutsq: hsp * hsp,
            h: hsp,
            kw: -0.7 / hsp,
            visc: 0.1,
            mass: 1.0,
        };
        // the fused sweep on its i-j list (every pair within the cutoff)
        let (perm, list) = ij_list(&ps, hsp);
        let pairs = list.entries.len();
        let sorted: Vec<SphP> = perm.iter().map(|&i| ps[i]).collect();
        let typ = vec![1i32; n];
        let ex: Vec<[f64; 4]> = sorted.iter().map(|p| [0.0, p.s1, 1.0, 0.0]).collect();
        let shifts = crate::styles::pair::sph_simd::padded_shifts(&list);
        let row = [c.cutsq, c.h, c.kw, c.visc];
        let (ftab, mass) = (vec![row; 4], [1.0; 2]);
        let funi = vec![None, Some((row, 1.0))];
        let inp = In {
            ps: records(&sorted),
            ex: &ex,
            list: &list,
            shifts: &shifts,
            typ: &typ,
            n1: 2,
            ftab: &ftab,
            mass: &mass,
            funi: &funi,
            htab: &ftab,
            mred: &ftab.iter().map(|_| 1.0).collect::<Vec<_>>(),
            stab: &[],
            special_lj: [1.0; 4],
            hon: &[false; 2],
            smax: &[0.0; 2],
            vneed: None,
            stale: None,
        };
        let mut best_ij = f64::MAX;
        let mut acc = vec![SphAcc::default(); n];
        for _ in 0..9 {
            acc.iter_mut().for_each(|a| *a = SphAcc::default());
            let t = std::time::Instant::now();
            dispatch(
                &inp,
                Isa::Avx512Vl,
                (false, true, false, false),
                0,
                n,
                &mut acc,
                &mut [],
            );
            best_ij = best_ij.min(t.elapsed().as_secs_f64());
        }
        // the cluster layout, packed from atom order each time (as a step would)
        let (mut cl, slot, off, clist) = clusters(&ps, hsp + buf);
        let lanes = clist.len() * 16;
        let mut cacc = vec![[[0.0; 4]; 5]; cl.len()];
        for lean in [false, true] {
            let (mut best_k, mut best_all) = (f64::MAX, f64::MAX);
            for _ in 0..9 {
                let t0 = std::time::Instant::now();
                for (k, &a) in slot.iter().enumerate() {
                    if a != usize::MAX {
                        let p = &ps[a];
                        let v = [p.x.x, p.x.y, p.x.z, p.v.x, p.v.y, p.v.z, p.s0, p.s1];
                        for (f, v) in v.iter().enumerate() {
                            cl[k / 4].f[f][k % 4] = *v;
                        }
                    }
                }
                cacc.iter_mut().for_each(|a| *a = [[0.0; 4]; 5]);
                let t1 = std::time::Instant::now();
                // SAFETY: AVX-512F checked above; indices clamped inside
                unsafe {
                    if lean {
                        kern::morris::<true>(&cl, &off, &clist, c, &mut cacc)
                    } else {
                        kern::morris::<false>(&cl, &off, &clist, c, &mut cacc)
                    }
                };
                best_k = best_k.min(t1.elapsed().as_secs_f64());
                best_all = best_all.min(t0.elapsed().as_secs_f64());
            }
            // the same sums, atom by atom
            let mut by_atom = vec![[0.0f64; 5]; n];
            for (k, &a) in slot.iter().enumerate() {
                if a != usize::MAX {
                    for f in 0..5 {
                        by_atom[a][f] = cacc[k / 4][f][k % 4];
                    }
                }
            }
            let mut worst: f64 = 0.0;
            let scale = acc.iter().map(|a| a.f.norm()).fold(0.0, f64::max);
            for (k, &a) in perm.iter().enumerate() {
                let q = &acc[k];
                let want = [q.f.x, q.f.y, q.f.z, q.drho, q.de];
                for f in 0..5 {
                    worst = worst.max((want[f] - by_atom[a][f]).abs());
                }
            }
            println!(
            "h = {hsp} sp, list radius +{buf}: {:.0} pairs/atom (half); fused i-j {:.2} ns/pair; \
             cluster kernel (lean {lean}) {:.2} ns/pair ({:.2} with packing), lane efficiency {:.2}; \
             max |diff| {:.1e} of max |f| {:.2e}",
            pairs as f64 / n as f64,
            best_ij * 1e9 / pairs as f64,
            best_k * 1e9 / pairs as f64,
            best_all * 1e9 / pairs as f64,
            pairs as f64 / lanes as f64,
            worst,
            scale
        );
            assert!(
                worst <= 1e-9 * scale.max(1.0),
                "the layouts disagree: {worst}"
            );
        }
    }
}
