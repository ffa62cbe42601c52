//! One sweep of the neighbour list for the sub-styles of `pair_style hybrid[/overlay]`
//! that the thesis decks combine: one SPH force style (sph/taitwater or
//! sph/taitwater/morris), at most one sph/heatconduction and at most one soft, all on
//! the hybrid's one half list. Per group of neighbours (four with AVX2, eight with
//! AVX-512F: one body over the lane width of [`super::sph_lanes`]) the particle data are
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
//! Mixed precision (`-sf mixed`, [`Precision::Mixed`]): the same body over eight f32
//! lanes ([`super::sph_lanes::x86::W8s`]), with f32 records built in [`run`]'s prep
//! (positions relative to the box centre, esph relative to atom 0's); the sums per atom
//! i (and the virial) leave the lanes per i as f64, the j terms are added to the f64
//! accumulators, and integration is untouched. Single sph/taitwater[/morris] styles run
//! this sweep too in that mode ([`run`] with neither heat nor soft).
//!
//! Run only during steps on CPUs with AVX2 ([`run`] returns false otherwise, and the
//! hybrid style runs its sub-styles one by one as before); the build is
//! [`super::sph_lanes::Isa::best`] (`RLMP_SIMD=avx2` forces the 4-lane one).

use super::sph_common::{type_masses, Blocks, SphAcc, SphCoeffs, SphP};
use super::sph_lanes::Isa;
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
    /// The per-atom virial's accumulators of the blocks (steps with `vflag_atom`).
    vblocks: Blocks<[f64; 6]>,
    ps: Vec<SphP>,
    ex: Vec<[f64; 4]>,
    /// Mixed precision: the records and `ex` in f32 (positions relative to the box
    /// centre, esph relative to atom 0's).
    pf: Vec<[f32; 8]>,
    exf: Vec<[f32; 4]>,
    /// Sweep the half list as built, not the inner list: a single style's list has
    /// its own cutoff, and filtering it cost more than the skin's pairs (callgrind,
    /// sph_bench n 16: 34 M instructions of filter against 42 M of sweep).
    pub half_only: bool,
}

/// The precision of the fused sweep's pair arithmetic, chosen on the command line
/// (`-sf mixed`, [`crate::cli`]; [`crate::engine::force::Force::precision`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// Everything in f64 (the default: the agreement tests' results).
    #[default]
    Double,
    /// Pair arithmetic in f32 lanes (eight per AVX2 register instead of four), the
    /// per-atom sums leaving the lanes as f64, accumulation and integration in f64.
    /// f32 positions are taken relative to the box centre, esph relative to one
    /// atom's, so that differences keep their digits.
    Mixed,
}

/// The setup line naming mixed precision (with `-sf mixed`, where the sweep runs in
/// it) for a pair style whose loop is the fused sweep over `what`.
pub fn mixed_line(what: &str) -> String {
    format!("rlmp: pair {what} in mixed precision (f32 lanes, f64 accumulation)")
}

/// A [`SphP`] slice as rows of eight f64 (x, v, s0, s1), the fused loop's records.
fn records(ps: &[SphP]) -> &[[f64; 8]] {
    const _: () = assert!(std::mem::size_of::<SphP>() == 64 && std::mem::align_of::<SphP>() == 8);
    // SAFETY: SphP is repr(C), eight f64 without padding (asserted above)
    unsafe { std::slice::from_raw_parts(ps.as_ptr() as *const [f64; 8], ps.len()) }
}

/// A table of rows of four f64 in f32.
fn narrow4(t: &[[f64; 4]]) -> Vec<[f32; 4]> {
    t.iter().map(|r| r.map(|v| v as f32)).collect()
}

/// The shifts, the force style's and the heat style's tables in f32.
type Tables32<'b> = (&'b [[f32; 4]], &'b [[f32; 4]], &'b [[f32; 4]]);

impl<'a> In<'a, f64> {
    /// The same inputs with the records and tables the lanes load in f32.
    fn narrowed<'b>(
        &self,
        ps: &'b [[f32; 8]],
        ex: &'b [[f32; 4]],
        (shifts, ftab, htab): Tables32<'b>,
    ) -> In<'b, f32>
    where
        'a: 'b,
    {
        In {
            ps,
            ex,
            list: self.list,
            shifts,
            typ: self.typ,
            n1: self.n1,
            ftab,
            mass: self.mass,
            funi: self.funi,
            htab,
            mred: self.mred,
            stab: self.stab,
            special_lj: self.special_lj,
            hon: self.hon,
            smax: self.smax,
            vneed: self.vneed,
            stale: self.stale,
        }
    }
}

/// The inputs of the fused loop, with the particle records and the tables the lanes
/// load in element type `R` (f64; f32 in mixed precision, [`Precision::Mixed`]).
pub(crate) struct In<'a, R> {
    /// Packed particles: x, vest, P/ρ² (`s0`), and 1/ρ (Morris) or c0 (Monaghan) in
    /// `s1` (a [`SphP`] as eight elements).
    ps: &'a [[R; 8]],
    /// Per particle `[esph, 1/ρ, ρ, 0]`.
    ex: &'a [[R; 4]],
    list: &'a NeighList,
    shifts: &'a [[R; 4]],
    typ: &'a [i32],
    n1: usize,
    /// The force style's `[cutsq, h, kw, visc]` per type pair, and the masses.
    ftab: &'a [[R; 4]],
    mass: &'a [f64],
    /// Per type i: the one row of `ftab` and the one mass of every type j, when they
    /// are all the same (a fluid type beside wall types): no per-lane gathers then.
    funi: &'a [Option<([f64; 4], f64)>],
    /// The heat style's `[cutsq, h, kw, D]` and `2 mi mj / (mi + mj)` per type pair.
    htab: &'a [[R; 4]],
    mred: &'a [f64],
    /// Soft's `(cutsq, prefactor, cut)` per type pair.
    stab: &'a [(f64, f64, f64)],
    special_lj: [f64; 4],
    /// Per type: some pair of it has heat conduction; the largest soft cutsq of its
    /// pairs (0: none).
    hon: &'a [bool],
    smax: &'a [f64],
    /// The atoms whose per-atom virial an output reads
    /// ([`crate::engine::pairloop::vatom_need`]; `None`: every atom), for the sweep's
    /// per-atom virial tally.
    vneed: Option<(&'a [u32], u32)>,
    /// At run setup, where fix sph's `setup_pre_force` changed vest after the ghosts
    /// were made: the vest LAMMPS's ghosts still hold (P3), for the lanes that are
    /// periodic images. `None` in steps.
    stale: Option<&'a super::sph_common::VestView<'a>>,
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::In;
    use crate::styles::pair::sph_common::SphAcc;
    use crate::styles::pair::sph_lanes::x86::{
        add_virial, dot3, groups, monaghan_fpair, virial_out, Lanes, W8s, W4, W8,
    };
    use crate::styles::pair::sph_lanes::{Group, MAX_LANES};
    use std::f64::consts::PI;

    /// The soft term of lane pairs inside soft's cutoff (`bits`), as
    /// [`crate::styles::pair::soft`]'s kernel computes it; returns the forces per
    /// lane and the energy.
    #[inline(never)]
    unsafe fn soft_lanes<R>(
        inp: &In<R>,
        row: usize,
        tj: &[usize; MAX_LANES],
        g: &Group,
        d: &[[f64; MAX_LANES]; 4],
        bits: usize,
    ) -> ([[f64; MAX_LANES]; 3], f64) {
        let mut f = [[0.0f64; MAX_LANES]; 3];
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

    /// At run setup: `vest_i - vest_j` of the lanes that are periodic images (rows
    /// 3..6 of `d`, from `del` in rows 0..3), with the ghost's stale vest as LAMMPS's
    /// setup force evaluation sees it ([`crate::styles::pair::sph_common::VestView`]);
    /// the other lanes keep theirs.
    #[inline(never)]
    fn stale_dv(
        sv: &crate::styles::pair::sph_common::VestView,
        i: usize,
        g: &Group,
        d: &mut [[f64; MAX_LANES]; 6],
    ) {
        for l in 0..g.n {
            if g.sh[l] == 0 {
                continue;
            }
            let del = crate::system::Vec3::new(d[0][l], d[1][l], d[2][l]);
            let dv = sv.dv(i, g.j[l], true, &del);
            (d[3][l], d[4][l], d[5][l]) = (dv.x, dv.y, dv.z);
        }
    }

    /// The per-atom virial `0.5 del del fpair` of the lanes inside the cutoff (`bits`)
    /// added to atoms i and j, lane by lane in list order, with the separate pass's
    /// operations and its filter (a pair counts when i or j is in `need`). Atom i's
    /// sums stay in registers over the group, unless a lane is i's own image.
    /// (Inlined into the `VA` builds of [`body`], so that it is compiled with their
    /// instruction set: called, its lane stores were calls of their own.)
    #[inline(always)]
    unsafe fn vatom_lanes<L: Lanes>(
        need: Option<(&[u32], u32)>,
        i: usize,
        g: &Group,
        (dx, dy, dz, fp): (L::V, L::V, L::V, L::V),
        bits: usize,
        va: &mut [[f64; 6]],
    ) {
        let nall = va.len();
        if i >= nall {
            return;
        }
        let mut d = std::mem::MaybeUninit::<[[f64; MAX_LANES]; 4]>::uninit();
        let dp = d.as_mut_ptr() as *mut f64;
        for (c, v) in [dx, dy, dz, fp].into_iter().enumerate() {
            L::store(v, dp.add(c * MAX_LANES));
        }
        // SAFETY: lanes 0..L::N of each row are written, and only lanes < g.n <= L::N
        // are read below
        let d = d.assume_init_ref();
        let member = |k: usize| need.is_none_or(|(m, b)| m.get(k).is_some_and(|x| x & b != 0));
        let i_in = member(i);
        // a lane that is i's own periodic image adds to i through memory, in order
        let own = (0..g.n).any(|l| g.j[l] == i);
        let pv = va.as_mut_ptr();
        let mut vi = *pv.add(i);
        for l in 0..g.n {
            let j = g.j[l];
            if (bits >> l) & 1 == 0 || j >= nall || !(i_in || member(j)) {
                continue;
            }
            let (x, y, z, f) = (d[0][l], d[1][l], d[2][l], d[3][l]);
            let v = [
                0.5 * (x * x * f),
                0.5 * (y * y * f),
                0.5 * (z * z * f),
                0.5 * (x * y * f),
                0.5 * (x * z * f),
                0.5 * (y * z * f),
            ];
            if own {
                for c in 0..6 {
                    (*pv.add(i))[c] += v[c];
                }
            } else {
                for c in 0..6 {
                    vi[c] += v[c];
                }
            }
            for c in 0..6 {
                (*pv.add(j))[c] += v[c];
            }
        }
        if !own {
            *pv.add(i) = vi;
        }
    }

    /// The fused loop over atoms `lo..hi` (see the module docs) in lanes `L`:
    /// `MORRIS` selects the force style, `HEAT`/`SOFT` whether the hybrid has those
    /// sub-styles. Returns the virial and soft's energy (zero unless `EV`).
    ///
    /// `VA` (with `EV`): the per-atom virial of the force style's central `fpair`
    /// (LAMMPS's `ev_tally` of sph/taitwater[/morris]) added to `va` (indexed by
    /// atom), pair by pair in list order as the separate pass
    /// ([`crate::engine::pairloop::vatom_loop`]) adds it, so that its sums are the
    /// same bits.
    #[inline(always)]
    pub(super) unsafe fn body<
        L: Lanes,
        const EV: bool,
        const VA: bool,
        const MORRIS: bool,
        const HEAT: bool,
        const SOFT: bool,
    >(
        inp: &In<L::R>,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
        va: &mut [[f64; 6]],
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
            || (VA && va.len() < nall)
        {
            return ([0.0; 6], 0.0);
        }
        let (pp, xp) = (ps.as_ptr() as *const L::R, ex.as_ptr() as *const L::R);
        let sp = shifts.as_ptr() as *const L::R;
        let ap = acc.as_mut_ptr() as *mut f64;
        let zero = L::zero();
        let (two, half) = (L::splat(2.0), L::splat(-0.5));
        let mut vir = [zero; 6];
        // narrow lanes: the virial's lane sums flushed to f64 per atom i
        let mut vir_wide = [0.0f64; 6];
        let mut evdwl = 0.0;
        for i in lo..hi.min(nall) {
            let pi = *ps.get_unchecked(i);
            let c = |k: usize| L::splat(pi[k].into());
            let (xi, yi, zi) = (c(0), c(1), c(2));
            let (vxi, vyi, vzi) = (c(3), c(4), c(5));
            let (s0i, s1i) = (c(6), c(7));
            let exi = *ex.get_unchecked(i);
            let e = |k: usize| L::splat(exi[k].into());
            let (ei, iri, rhoi) = (e(0), e(1), e(2));
            let ti = (*typ.get_unchecked(i) as usize).min(n1 - 1);
            let row = ti * n1;
            let frow = inp.ftab.as_ptr().add(row) as *const L::R;
            let hrow = inp.htab.as_ptr().add(if HEAT { row } else { 0 }) as *const L::R;
            let mi = *inp.mass.get_unchecked(ti);
            let (vmi, nmi) = (L::splat(mi), L::splat(-mi));
            let uni = *inp.funi.get_unchecked(ti);
            let (ucut, uh, ukw, uvisc, umj) = match uni {
                Some((r, m)) => (
                    L::splat(r[0]),
                    L::splat(r[1]),
                    L::splat(r[2]),
                    L::splat(r[3]),
                    L::splat(m),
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
            let smax = L::splat(smax);
            let (mut ofx, mut ofy, mut ofz) = (zero, zero, zero);
            let (mut odrho, mut ode, mut odh) = (zero, zero, zero);
            for g in groups::<L>(list.neighbors(i), nall, shifts.len()) {
                // the lanes' records (images shifted) as columns
                let mut any_shift = 0;
                for l in 0..L::N {
                    any_shift |= g.sh[l];
                }
                let [xj, yj, zj, vxj] = if any_shift != 0 {
                    L::rows_plus(|l| pp.add(g.j[l] * 8), |l| sp.add(g.sh[l] * 4))
                } else {
                    L::rows(|l| pp.add(g.j[l] * 8))
                };
                let [vyj, vzj, s0j, s1j] = L::rows(|l| pp.add(g.j[l] * 8 + 4));
                // the lanes' types, where a table is looked up per lane
                let mut tj = [0usize; MAX_LANES];
                if uni.is_none() || heat_i || soft_i {
                    for l in 0..L::N {
                        tj[l] = (*typ.get_unchecked(g.j[l]) as usize).min(n1 - 1);
                    }
                }
                // all lanes of one type (a fluid's bulk; padded lanes repeat the last):
                // that type's row and mass, broadcast, instead of a transpose
                let one_type = (1..L::N).all(|l| tj[l] == tj[0]);
                let (cutsq, h, kw, visc, vmj) = if uni.is_some() {
                    (ucut, uh, ukw, uvisc, umj)
                } else if one_type {
                    let r = frow.add(tj[0] * 4);
                    (
                        L::splat((*r).into()),
                        L::splat((*r.add(1)).into()),
                        L::splat((*r.add(2)).into()),
                        L::splat((*r.add(3)).into()),
                        L::splat(*inp.mass.get_unchecked(tj[0])),
                    )
                } else {
                    let [cutsq, h, kw, visc] = L::rows(|l| frow.add(tj[l] * 4));
                    let m = L::set(|l| *inp.mass.get_unchecked(tj[l]));
                    (cutsq, h, kw, visc, m)
                };
                let dx = L::sub(xi, xj);
                let dy = L::sub(yi, yj);
                let dz = L::sub(zi, zj);
                let rsq = dot3::<L>((dx, dy, dz), (dx, dy, dz));
                let lanes = L::first(g.n);
                let inside = L::and(L::lt(rsq, cutsq), lanes);
                let r = L::sqrt(rsq);
                let w = L::sub(h, r);
                let wfd = L::mul(L::mul(w, w), kw);
                let mut dvx = L::sub(vxi, vxj);
                let mut dvy = L::sub(vyi, vyj);
                let mut dvz = L::sub(vzi, vzj);
                if any_shift != 0 {
                    if let Some(sv) = inp.stale {
                        // run setup: image lanes see the ghosts' stale vest (P3)
                        let mut d = [[0.0f64; MAX_LANES]; 6];
                        for (c, v) in [dx, dy, dz, dvx, dvy, dvz].into_iter().enumerate() {
                            L::store(v, d[c].as_mut_ptr());
                        }
                        stale_dv(sv, i, &g, &mut d);
                        dvx = L::load(d[3].as_ptr());
                        dvy = L::load(d[4].as_ptr());
                        dvz = L::load(d[5].as_ptr());
                    }
                }
                let dvdr = dot3::<L>((dx, dy, dz), (dvx, dvy, dvz));
                // [esph, 1/ρ, ρ] of the lanes, where needed (Morris: 1/ρ is s1)
                let (ej, irj, rhoj) = if !MORRIS {
                    let [a, b, c, _] = L::rows(|l| xp.add(g.j[l] * 4));
                    (a, b, c)
                } else if heat_i && !L::WIDE {
                    // f32 rows: one transpose is cheaper than eight inserts
                    (L::rows(|l| xp.add(g.j[l] * 4))[0], s1j, zero)
                } else if heat_i {
                    (L::set(|l| (*xp.add(g.j[l] * 4)).into()), s1j, zero)
                } else {
                    (zero, zero, zero)
                };
                let (mut fx, mut fy, mut fz, de, fcentral);
                if MORRIS {
                    // sph/taitwater/morris (the typed Morris loop's order)
                    let vmm = L::mul(vmi, vmj);
                    let nmm = L::neg(vmm);
                    let ci = L::mul(L::mul(two, visc), s1i);
                    let fvisc = L::mul(L::mul(L::mul(ci, s1j), vmm), wfd);
                    let fpair = L::mul(L::mul(nmm, L::add(s0i, s0j)), wfd);
                    let dvsq = dot3::<L>((dvx, dvy, dvz), (dvx, dvy, dvz));
                    de = L::keep(
                        inside,
                        L::mul(half, L::add(L::mul(fpair, dvdr), L::mul(fvisc, dvsq))),
                    );
                    fx = L::keep(inside, L::add(L::mul(dx, fpair), L::mul(dvx, fvisc)));
                    fy = L::keep(inside, L::add(L::mul(dy, fpair), L::mul(dvy, fvisc)));
                    fz = L::keep(inside, L::add(L::mul(dz, fpair), L::mul(dvz, fvisc)));
                    fcentral = fpair;
                } else {
                    // sph/taitwater (the Monaghan loop's order)
                    let fpair = monaghan_fpair::<L>(
                        (h, visc, rsq, dvdr, wfd),
                        (s1i, s1j),
                        (rhoi, rhoj),
                        (s0i, s0j),
                        L::mul(nmi, vmj),
                    );
                    de = L::keep(inside, L::mul(L::mul(half, fpair), dvdr));
                    fx = L::keep(inside, L::mul(dx, fpair));
                    fy = L::keep(inside, L::mul(dy, fpair));
                    fz = L::keep(inside, L::mul(dz, fpair));
                    fcentral = fpair;
                }
                let a = L::keep(inside, L::mul(L::mul(vmj, dvdr), wfd));
                let aj = L::keep(inside, L::mul(L::mul(vmi, dvdr), wfd));
                // sph/heatconduction: de to i, -de to j
                let mut dej = de;
                if heat_i {
                    let ([hc, hh, hkw, d], mred) = if one_type {
                        let r = hrow.add(tj[0] * 4);
                        (
                            [0, 1, 2, 3].map(|c| L::splat((*r.add(c)).into())),
                            L::splat(*inp.mred.get_unchecked(row + tj[0])),
                        )
                    } else {
                        (
                            L::rows(|l| hrow.add(tj[l] * 4)),
                            L::set(|l| *inp.mred.get_unchecked(row + tj[l])),
                        )
                    };
                    let hin = L::and(L::lt(rsq, hc), lanes);
                    let hw = L::sub(hh, r);
                    let hwfd = L::mul(L::mul(hw, hw), hkw);
                    let dh = L::keep(
                        hin,
                        L::mul(
                            L::mul(mred, L::add(iri, irj)),
                            L::mul(L::mul(d, L::sub(ei, ej)), hwfd),
                        ),
                    );
                    odh = L::add(odh, dh);
                    dej = L::sub(de, dh);
                }
                // soft, lane by lane where some lane is inside its cutoff (first
                // against the largest cutoff of i's type)
                if soft_i && L::bits(L::and(L::lt(rsq, smax), lanes)) != 0 {
                    let scut = L::set(|l| inp.stab.get_unchecked(row + tj[l]).0);
                    let bits = L::bits(L::and(L::lt(rsq, scut), lanes));
                    if bits != 0 {
                        let mut d = [[0.0f64; MAX_LANES]; 4];
                        L::store(dx, d[0].as_mut_ptr());
                        L::store(dy, d[1].as_mut_ptr());
                        L::store(dz, d[2].as_mut_ptr());
                        L::store(rsq, d[3].as_mut_ptr());
                        let (sf, e) = soft_lanes(inp, row, &tj, &g, &d, bits);
                        fx = L::add(fx, L::load(sf[0].as_ptr()));
                        fy = L::add(fy, L::load(sf[1].as_ptr()));
                        fz = L::add(fz, L::load(sf[2].as_ptr()));
                        if EV {
                            evdwl += e;
                        }
                    }
                }
                ofx = L::add(ofx, fx);
                ofy = L::add(ofy, fy);
                ofz = L::add(ofz, fz);
                odrho = L::add(odrho, a);
                ode = L::add(ode, de);
                if EV {
                    add_virial::<L>(&mut vir, (dx, dy, dz), (fx, fy, fz));
                }
                let (nx, ny, nz) = (L::sub(zero, fx), L::sub(zero, fy), L::sub(zero, fz));
                L::scatter(ap, &g, [nx, ny, nz, aj], dej);
                if VA {
                    let bits = L::bits(inside);
                    if bits != 0 {
                        vatom_lanes::<L>(inp.vneed, i, &g, (dx, dy, dz, fcentral), bits, va);
                    }
                }
            }
            let q = &mut acc[i];
            q.f += crate::system::Vec3::new(L::hsum(ofx), L::hsum(ofy), L::hsum(ofz));
            q.drho += L::hsum(odrho);
            q.de += L::hsum(ode);
            if heat_i {
                q.de += L::hsum(odh);
            }
            if EV && !L::WIDE {
                for k in 0..6 {
                    vir_wide[k] += L::hsum(vir[k]);
                    vir[k] = zero;
                }
            }
        }
        let mut out = virial_out::<L>(&vir, EV);
        if !L::WIDE {
            out = vir_wide;
        }
        (out, evdwl)
    }

    /// Defines one build of [`body`]: lanes `$l` compiled with the features `$f`.
    macro_rules! build {
        ($(#[$doc:meta])* $name:ident, $l:ty, $f:literal) => {
            $(#[$doc])*
            #[target_feature(enable = $f)]
            pub(super) unsafe fn $name<
                const EV: bool,
                const VA: bool,
                const MORRIS: bool,
                const HEAT: bool,
                const SOFT: bool,
            >(
                inp: &In<<$l as Lanes>::R>,
                lo: usize,
                hi: usize,
                acc: &mut [SphAcc],
                va: &mut [[f64; 6]],
            ) -> ([f64; 6], f64) {
                body::<$l, EV, VA, MORRIS, HEAT, SOFT>(inp, lo, hi, acc, va)
            }
        };
    }

    build!(
        /// The AVX2 build (4 lanes).
        body_avx2, W4, "avx2"
    );
    build!(
        /// The 4 lanes built with AVX-512VL (the same code with 32 vector registers).
        body_avx512vl, W4, "avx2,avx512f,avx512vl"
    );
    build!(
        /// The AVX-512F build (8 lanes).
        body_avx512, W8, "avx2,avx512f"
    );
    build!(
        /// Mixed precision: 8 f32 lanes, AVX2.
        body_mixed_avx2, W8s, "avx2"
    );
}

/// The element type of the fused loop's lanes and records: f64 (the default) or f32
/// (mixed precision); each picks its builds of the loop.
pub(crate) trait Real: Copy + Into<f64> + Sync {
    /// The build of the fused loop over atoms `lo..hi` for `isa`.
    ///
    /// # Safety
    /// The CPU must run `isa` ([`Isa::runs`]).
    #[cfg(target_arch = "x86_64")]
    unsafe fn build<
        const EV: bool,
        const VA: bool,
        const MORRIS: bool,
        const HEAT: bool,
        const SOFT: bool,
    >(
        inp: &In<Self>,
        isa: Isa,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
        va: &mut [[f64; 6]],
    ) -> ([f64; 6], f64);
}

impl Real for f64 {
    #[cfg(target_arch = "x86_64")]
    unsafe fn build<
        const EV: bool,
        const VA: bool,
        const MORRIS: bool,
        const HEAT: bool,
        const SOFT: bool,
    >(
        inp: &In<f64>,
        isa: Isa,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
        va: &mut [[f64; 6]],
    ) -> ([f64; 6], f64) {
        match isa {
            Isa::Avx512 => x86::body_avx512::<EV, VA, MORRIS, HEAT, SOFT>(inp, lo, hi, acc, va),
            Isa::Avx2 => x86::body_avx2::<EV, VA, MORRIS, HEAT, SOFT>(inp, lo, hi, acc, va),
            Isa::Avx512Vl => x86::body_avx512vl::<EV, VA, MORRIS, HEAT, SOFT>(inp, lo, hi, acc, va),
        }
    }
}

impl Real for f32 {
    /// 8 f32 lanes, the AVX2 build whatever `isa` (built with AVX-512VL the loop was
    /// slower where heat conduction takes part: 6.6 against 5.7 ns per pair in the
    /// timing test; as fast without), with denormals flushed. No per-atom virial
    /// (`VA`): in mixed precision the separate f64 pass tallies it ([`run`]).
    #[cfg(target_arch = "x86_64")]
    unsafe fn build<
        const EV: bool,
        const VA: bool,
        const MORRIS: bool,
        const HEAT: bool,
        const SOFT: bool,
    >(
        inp: &In<f32>,
        _isa: Isa,
        lo: usize,
        hi: usize,
        acc: &mut [SphAcc],
        _va: &mut [[f64; 6]],
    ) -> ([f64; 6], f64) {
        // Flush-to-zero and denormals-are-zero (MXCSR bits 15 and 6) for the sweep,
        // restored after it: f32 products of SI-unit decks fall below f32's normal
        // range (1.2e-38; e.g. a heat term with D = 1e-30, mini_usp2's spin-up), and
        // denormal operands made the loop three times slower (timing test, D = 1e-36:
        // 18.0 against 5.7 ns per pair). Those terms count as zero (as do f64 values
        // below 2.2e-308 in the sweep's f64 sums).
        #[allow(deprecated)]
        let csr = std::arch::x86_64::_mm_getcsr();
        #[allow(deprecated)]
        std::arch::x86_64::_mm_setcsr(csr | 0x8040);
        let r = x86::body_mixed_avx2::<EV, false, MORRIS, HEAT, SOFT>(inp, lo, hi, acc, &mut []);
        #[allow(deprecated)]
        std::arch::x86_64::_mm_setcsr(csr);
        r
    }
}

/// The fused loop over atoms `lo..hi` in build `isa` (which this CPU must run:
/// [`Isa::runs`]) for element type `R`.
fn launch<
    R: Real,
    const EV: bool,
    const VA: bool,
    const MORRIS: bool,
    const HEAT: bool,
    const SOFT: bool,
>(
    inp: &In<R>,
    isa: Isa,
    lo: usize,
    hi: usize,
    acc: &mut [SphAcc],
    va: &mut [[f64; 6]],
) -> ([f64; 6], f64) {
    #[cfg(target_arch = "x86_64")]
    if isa.runs() {
        let hi = hi.min(inp.list.inum());
        // SAFETY: the CPU has the build's instruction set; every index is clamped to
        // the arrays inside the loop
        return unsafe { R::build::<EV, VA, MORRIS, HEAT, SOFT>(inp, isa, lo, hi, acc, va) };
    }
    let _ = (inp, lo, hi, acc, va);
    unreachable!("sph_fused without {isa:?}")
}

/// [`launch`] for the style combination (`ev`, Morris, heat, soft) given at run
/// time; with a non-empty `va` (and `ev`) the per-atom virial is tallied into it.
fn dispatch<R: Real>(
    inp: &In<R>,
    isa: Isa,
    (ev, morris, heat, soft): (bool, bool, bool, bool),
    lo: usize,
    hi: usize,
    acc: &mut [SphAcc],
    va: &mut [[f64; 6]],
) -> ([f64; 6], f64) {
    macro_rules! pick {
        ($ev:literal, $va:literal, $m:literal) => {
            match (heat, soft) {
                (true, true) => launch::<R, $ev, $va, $m, true, true>(inp, isa, lo, hi, acc, va),
                (true, false) => launch::<R, $ev, $va, $m, true, false>(inp, isa, lo, hi, acc, va),
                (false, true) => launch::<R, $ev, $va, $m, false, true>(inp, isa, lo, hi, acc, va),
                (false, false) => {
                    launch::<R, $ev, $va, $m, false, false>(inp, isa, lo, hi, acc, va)
                }
            }
        };
    }
    match (ev, ev && !va.is_empty(), morris) {
        (true, true, true) => pick!(true, true, true),
        (true, true, false) => pick!(true, true, false),
        (true, false, true) => pick!(true, false, true),
        (true, false, false) => pick!(true, false, false),
        (false, _, true) => pick!(false, false, true),
        (false, _, false) => pick!(false, false, false),
    }
}

/// [`dispatch`] over atoms `0..inum` in blocks ([`Blocks::run_with2`]): the virial
/// and soft's energy per block. With `vblocks`, the per-atom virial too, in its
/// accumulators (block order).
fn sweep<R: Real>(
    blocks: &mut Blocks<SphAcc>,
    vblocks: Option<&mut Blocks<[f64; 6]>>,
    inp: &In<R>,
    isa: Isa,
    kinds: (bool, bool, bool, bool),
    inum: usize,
) -> Vec<([f64; 6], f64)> {
    let nall = inp.ps.len();
    let offsets = &inp.list.offsets;
    match vblocks {
        Some(vb) => blocks.run_with2(vb, inum, nall, offsets, |lo, hi, acc, va| {
            dispatch(inp, isa, kinds, lo, hi, acc, va)
        }),
        None => blocks.run_with(inum, nall, offsets, |lo, hi, acc| {
            dispatch(inp, isa, kinds, lo, hi, acc, &mut [])
        }),
    }
}

/// Atoms per task of [`pack`].
const PACK_CHUNK: usize = 4096;

/// Atom i's inputs of the sweep: the record (x, vest, P/ρ² in LAMMPS's operation
/// order, and 1/ρ (Morris) or c0 (Monaghan)) and `[esph, 1/ρ, ρ, 0]`.
#[inline(always)]
fn record(
    a: &crate::system::Atoms,
    (force, morris): (&SphCoeffs, bool),
    i: usize,
) -> (SphP, [f64; 4]) {
    let t = (a.typ[i] as usize).min(force.n);
    let rho = a.rho[i];
    let p = SphP {
        x: a.x[i],
        v: a.vest[i],
        s0: super::sph_taitwater::tait_p_over_rho2_one(force, t, rho),
        s1: if morris { 1.0 / rho } else { force.c0[t] },
    };
    (p, [a.esph[i], 1.0 / rho, rho, 0.0])
}

/// The sweep's per-atom inputs of atoms `0..nall` ([`record`]), in one parallel pass
/// (one synchronisation, each atom's ρ read once). Each atom's values depend on that
/// atom only, so they are the same bits for any thread count.
fn pack(
    a: &crate::system::Atoms,
    fm: (&SphCoeffs, bool),
    nall: usize,
    ps: &mut Vec<SphP>,
    ex: &mut Vec<[f64; 4]>,
) {
    pack_with(nall, ps, ex, |i| record(a, fm, i));
}

/// `ps[i], ex[i] = f(i)` for atoms `0..nall`, in parallel chunks of [`PACK_CHUNK`]
/// (kept buffers resized).
fn pack_with<P, E>(
    nall: usize,
    ps: &mut Vec<P>,
    ex: &mut Vec<E>,
    f: impl Fn(usize) -> (P, E) + Sync,
) where
    P: Clone + Default + Send,
    E: Clone + Default + Send,
{
    use rayon::prelude::*;
    ps.resize(nall, P::default());
    ex.resize(nall, E::default());
    ps[..nall]
        .par_chunks_mut(PACK_CHUNK)
        .zip(ex[..nall].par_chunks_mut(PACK_CHUNK))
        .enumerate()
        .for_each(|(c, (ps, ex))| {
            let base = c * PACK_CHUNK;
            for (o, (p, e)) in ps.iter_mut().zip(ex.iter_mut()).enumerate() {
                (*p, *e) = f(base + o);
            }
        });
}

/// What [`run`] did, where it ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Swept {
    /// The force style's per-atom virial was tallied in the sweep (a step with
    /// `sim.force.vflag_atom`, in double precision): its separate pass must not run.
    /// The heat style has none; soft's, when soft joined the sweep, still runs apart.
    pub vatom: bool,
}

/// The forces, drho and desph of the plan's sub-styles in one sweep, added to the
/// atoms, with the virial and soft's energy added to `sim.force` (when
/// `sim.force.evflag`) and, on steps with `vflag_atom` (double precision only), the
/// force style's per-atom virial to `sim.force.vatom_pair`. `force`: the SPH force
/// style's coefficients and whether it is Morris's; `heat`, `soft`
/// ([`Part::Soft`]'s fields): the other sub-styles'. Returns `None`, having done
/// nothing, where the fused loop does not run (no AVX2; tables of another size; run
/// setup in mixed precision). At run setup the image pairs see the ghosts' stale vest
/// (P3 of the semantics notes; [`super::sph_common::VestView`]), as in the per-style
/// loops.
pub fn run(
    sim: &mut Sim,
    (force, morris): (&SphCoeffs, bool),
    heat: Option<&SphCoeffs>,
    soft: Option<(usize, &[(f64, f64, f64)])>,
    sc: &mut Scratch,
) -> Option<Swept> {
    let n = force.n;
    let n1 = n + 1;
    let sized = |co: &SphCoeffs| co.n == n && co.lanes.len() == n1 * n1;
    let mixed = sim.force.precision == Precision::Mixed;
    if (mixed && sim.neighbor.vest_ghost.is_some())
        || !super::sph_simd::available()
        || sim.atoms.ntypes != n
        || !sized(force)
        || force.rho0.len() < n1
        || heat.is_some_and(|h| !sized(h))
        || soft.is_some_and(|(ns, t)| ns != n || t.len() != n1 * n1)
    {
        return None;
    }
    let mass = type_masses(sim);
    let a = &sim.atoms;
    let nall = a.len();
    if a.rho.len() < nall || a.esph.len() < nall || a.vest.len() < nall {
        return None;
    }
    if mixed {
        // the records in f32: positions from the box centre, esph from atom 0's
        let o = 0.5 * (sim.domain.boxlo + sim.domain.boxhi);
        let e0 = a.esph.first().copied().unwrap_or(0.0);
        pack_with(nall, &mut sc.pf, &mut sc.exf, |i| {
            let (p, mut e) = record(a, (force, morris), i);
            let x = p.x - o;
            e[0] -= e0;
            (
                [x.x, x.y, x.z, p.v.x, p.v.y, p.v.z, p.s0, p.s1].map(|v| v as f32),
                e.map(|v| v as f32),
            )
        });
    } else {
        pack(a, (force, morris), nall, &mut sc.ps, &mut sc.ex);
    }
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
    if !sc.half_only {
        sim.neighbor.inner.wanted = true;
    }
    let a = &sim.atoms;
    let nb = &sim.neighbor;
    let list = if sc.half_only {
        &nb.list
    } else {
        nb.inner.get(&nb.list, sim.force.neval).unwrap_or(&nb.list)
    };
    // the per-atom virial in the sweep: in double precision, when every atom has its
    // accumulator (the separate pass runs otherwise)
    let va = sim.force.vflag_atom && !mixed && sim.force.vatom_pair.len() == nall;
    let vneed = if va {
        crate::engine::pairloop::vatom_need(sim)
    } else {
        None
    };
    let shifts = super::sph_simd::padded_shifts(list);
    let view = super::sph_common::VestView::new(sim);
    let inp = In {
        ps: records(&sc.ps),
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
        vneed,
        stale: view.ghost.is_some().then_some(&view),
    };
    let ev = sim.force.evflag;
    // the per-atom virial is tallied by the EV builds (the virial and energy of a
    // step that needs only it are not added below)
    let kinds = (ev || va, morris, heat.is_some(), soft.is_some());
    let isa = Isa::best();
    let inum = list.inum().min(nall);
    let out = if mixed {
        let tabs = (
            &narrow4(&shifts)[..],
            &narrow4(inp.ftab)[..],
            &narrow4(inp.htab)[..],
        );
        sweep(
            &mut sc.blocks,
            None,
            &inp.narrowed(&sc.pf, &sc.exf, tabs),
            isa,
            kinds,
            inum,
        )
    } else {
        sweep(
            &mut sc.blocks,
            va.then_some(&mut sc.vblocks),
            &inp,
            isa,
            kinds,
            inum,
        )
    };
    super::sph_common::add_accumulators(sim, &mut sc.blocks);
    if va {
        crate::engine::pairloop::add_vatom_blocks(&mut sim.force.vatom_pair, sc.vblocks.bufs());
    }
    if ev {
        for (vir, e) in &out {
            for k in 0..6 {
                sim.force.virial[k] += vir[k];
            }
            sim.force.eng_vdwl += e;
        }
    }
    Some(Swept { vatom: va })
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

    /// The packing pass gives the plain per-atom values, bit for bit, at 1, 2 and 3
    /// threads (several tasks: more atoms than [`PACK_CHUNK`]), Morris and Monaghan,
    /// and resizes kept buffers of another length.
    #[test]
    fn pack_is_the_plain_map_at_any_thread_count() {
        let nall = 3 * PACK_CHUNK + 123;
        let mut a = crate::system::Atoms::new();
        for i in 0..nall {
            let f = i as f64;
            a.x.push(Vec3::new(f, 0.5 * f, -f));
            a.vest.push(Vec3::new(0.1 * f, 1.0, 2.0));
            a.rho.push(990.0 + (i % 17) as f64);
            a.esph.push(0.25 * f);
            a.typ.push(1 + (i % 2) as i32);
        }
        let mut co = SphCoeffs::default();
        co.n = 2;
        co.rho0 = vec![0.0, 1000.0, 1500.0];
        co.c0 = vec![0.0, 10.0, 20.0];
        co.b = vec![0.0, 3.0e4, 4.0e4];
        for morris in [true, false] {
            let want: Vec<(SphP, [f64; 4])> = (0..nall)
                .map(|i| {
                    let (t, rho) = (a.typ[i] as usize, a.rho[i]);
                    let p = SphP {
                        x: a.x[i],
                        v: a.vest[i],
                        s0: crate::styles::pair::sph_taitwater::tait_p_over_rho2_one(&co, t, rho),
                        s1: if morris { 1.0 / rho } else { co.c0[t] },
                    };
                    (p, [a.esph[i], 1.0 / rho, rho, 0.0])
                })
                .collect();
            for (threads, kept) in [(1, 0), (2, nall + 50), (3, 7)] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let mut ps = vec![SphP::default(); kept];
                let mut ex = vec![[9.0; 4]; kept];
                pool.install(|| pack(&a, (&co, morris), nall, &mut ps, &mut ex));
                assert_eq!((ps.len(), ex.len()), (nall, nall));
                for (i, (p, e)) in want.iter().enumerate() {
                    let q = &ps[i];
                    let same = |u: f64, v: f64| u.to_bits() == v.to_bits();
                    assert!(
                        q.x == p.x && q.v == p.v && same(q.s0, p.s0) && same(q.s1, p.s1),
                        "{threads} {i}"
                    );
                    assert!(e.iter().zip(&ex[i]).all(|(u, v)| same(*u, *v)));
                }
            }
        }
    }

    /// The fused loop against the pair terms written out plainly, sub-style by
    /// sub-style, for Morris and Monaghan, with heat on type pair 1-1 only and soft
    /// on 1-2 only (its own cutoff, special weights), for 1 and 3 threads; and the
    /// per-atom virial tallied in the sweep (`VA`) is the central force's
    /// `0.5 del del fpair` over the pairs with an atom in the `need` group, while the
    /// forces of that sweep are those of the sweep without it, bit for bit.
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
        // the group whose per-atom virial is read (bit 4): every third atom
        let need: Vec<u32> = (0..n).map(|i| if i % 3 == 0 { 5 } else { 1 }).collect();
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
            let mut want_va = vec![[0.0f64; 6]; n];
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
                        let (f, de, fcentral) = if morris {
                            let mm = mi * mj;
                            let fvisc = 2.0 * visc * pi.s1 * pj.s1 * mm * wfd;
                            let fpair = -mm * (pi.s0 + pj.s0) * wfd;
                            (
                                del * fpair + dv * fvisc,
                                -0.5 * (fpair * dvdr + fvisc * dv.dot(&dv)),
                                fpair,
                            )
                        } else {
                            let fvisc = if dvdr < 0.0 {
                                let mu = h * dvdr / (rsq + 0.01 * h * h);
                                -visc * (pi.s1 + pj.s1) * mu / (ex[i][2] + ex[j][2])
                            } else {
                                0.0
                            };
                            let fpair = -mi * mj * (pi.s0 + pj.s0 + fvisc) * wfd;
                            (del * fpair, -0.5 * fpair * dvdr, fpair)
                        };
                        if need[i] & 4 != 0 || need[j] & 4 != 0 {
                            let (x, y, z) = (del.x, del.y, del.z);
                            let v = [x * x, y * y, z * z, x * y, x * z, y * z];
                            for c in 0..6 {
                                want_va[i][c] += 0.5 * (v[c] * fcentral);
                                want_va[j][c] += 0.5 * (v[c] * fcentral);
                            }
                        }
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
                ps: records(&ps),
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
                vneed: Some((&need, 4)),
                stale: None,
            };
            let scale_va = want_va
                .iter()
                .flat_map(|v| v.iter())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let scale = want
                .iter()
                .map(|q| q.f.norm().max(q.drho.abs()).max(q.de.abs()))
                .fold(0.0, f64::max);
            for (isa, threads) in Isa::all_here()
                .into_iter()
                .flat_map(|isa| [(isa, 1), (isa, 3)])
            {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let sums = |b: &Blocks<SphAcc>| {
                    let mut got = vec![SphAcc::default(); n];
                    for acc in b.bufs() {
                        for (o, q) in got.iter_mut().zip(acc) {
                            o.f += q.f;
                            o.drho += q.drho;
                            o.de += q.de;
                        }
                    }
                    got
                };
                let (got, e, got_va, plain) = pool.install(|| {
                    let kinds = (true, morris, true, true);
                    let (mut b, mut vb) = (Blocks::<SphAcc>::default(), Blocks::default());
                    let out = b.run_with2(&mut vb, n, n, &list.offsets, |lo, hi, acc, va| {
                        dispatch(&inp, isa, kinds, lo, hi, acc, va)
                    });
                    let mut va = vec![[0.0; 6]; n];
                    crate::engine::pairloop::add_vatom_blocks(&mut va, vb.bufs());
                    let mut b0 = Blocks::<SphAcc>::default();
                    b0.run_with(n, n, &list.offsets, |lo, hi, acc| {
                        dispatch(&inp, isa, kinds, lo, hi, acc, &mut [])
                    });
                    (
                        sums(&b),
                        out.iter().map(|o| o.1).sum::<f64>(),
                        va,
                        sums(&b0),
                    )
                });
                assert!(got
                    .iter()
                    .zip(&plain)
                    .all(|(p, q)| p.f == q.f && p.drho == q.drho && p.de == q.de));
                for (i, (p, q)) in want_va.iter().zip(&got_va).enumerate() {
                    for c in 0..6 {
                        assert!((p[c] - q[c]).abs() <= 1e-12 * scale_va, "{i} {p:?} {q:?}");
                    }
                }
                assert!(scale_va > 0.0 && got_va.iter().any(|v| v[0] != 0.0));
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

/// Timing of the fused loop per build and style combination (not a check; run with
/// `cargo test --release --lib fused_timing -- --ignored --nocapture`).
#[cfg(test)]
#[path = "sph_cluster_proto.rs"]
mod cluster_proto;

#[cfg(test)]
mod timing {
    use super::*;
    use crate::styles::pair::sph_simd::tests::cloud;

    #[test]
    #[ignore]
    fn fused_timing() {
        if !crate::styles::pair::sph_simd::available() {
            return;
        }
        let n = 8000;
        let (ps0, list0) = cloud(n, 16.0, 1.8);
        // atoms in cell order (as the engine sorts them), the list relabelled
        let key = |p: &SphP| {
            let c = |x: f64| (x / 2.0).floor().clamp(0.0, 7.0) as usize;
            (c(p.x.x) * 8 + c(p.x.y)) * 8 + c(p.x.z)
        };
        let mut perm: Vec<usize> = (0..n).collect();
        perm.sort_by_key(|&i| key(&ps0[i]));
        let mut inv = vec![0; n];
        for (k, &i) in perm.iter().enumerate() {
            inv[i] = k;
        }
        let ps: Vec<SphP> = perm.iter().map(|&i| ps0[i]).collect();
        let mut list = list0.clone();
        list.entries.clear();
        list.offsets = vec![0];
        for &i in &perm {
            for e in list0.neighbors(i) {
                let mut e = *e;
                e.j = inv[e.j as usize] as u32;
                list.entries.push(e);
            }
            list.offsets.push(list.entries.len());
        }
        let typ: Vec<i32> = (0..n).map(|i| 1 + (i % 2) as i32).collect();
        let ex: Vec<[f64; 4]> = (0..n)
            .map(|i| [ps[i].s0, 1.0 / ps[i].s1, ps[i].s1, 0.0])
            .collect();
        let shifts = crate::styles::pair::sph_simd::padded_shifts(&list);
        let row = [1.8 * 1.8, 1.8, -0.7 / 1.8, 0.1];
        let ftab = vec![row; 9];
        let htab = ftab.clone();
        let mass = [1.0; 3];
        let mred = vec![1.0; 9];
        let stab = vec![(0.5, 0.3, 0.7); 9];
        let funi = vec![None, Some((row, 1.0)), Some((row, 1.0))];
        let hon = [true; 3];
        let smax = [0.5; 3];
        let inp = In {
            ps: records(&ps),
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
            special_lj: [1.0; 4],
            hon: &hon,
            smax: &smax,
            vneed: None,
            stale: None,
        };
        let ps32: Vec<[f32; 8]> = records(&ps).iter().map(|r| r.map(|v| v as f32)).collect();
        let ex32: Vec<[f32; 4]> = ex.iter().map(|r| r.map(|v| v as f32)).collect();
        let (sh32, ft32, ht32) = (narrow4(&shifts), narrow4(&ftab), narrow4(&htab));
        let inp32 = inp.narrowed(&ps32, &ex32, (&sh32, &ft32, &ht32));
        let pairs = list.entries.len();
        println!("{n} atoms, {:.1} pairs/atom", pairs as f64 / n as f64);
        for kinds in [
            (false, true, false, false),
            (false, true, true, false),
            (false, false, false, false),
            (false, false, true, true),
        ] {
            for isa in Isa::all_here() {
                for mixed in [false, true] {
                    let mut acc = vec![SphAcc::default(); n];
                    let mut best = f64::MAX;
                    for _ in 0..15 {
                        let t = std::time::Instant::now();
                        if mixed {
                            dispatch(&inp32, isa, kinds, 0, n, &mut acc, &mut []);
                        } else {
                            dispatch(&inp, isa, kinds, 0, n, &mut acc, &mut []);
                        }
                        best = best.min(t.elapsed().as_secs_f64());
                    }
                    println!(
                        "{kinds:?} {isa:?} mixed {mixed}: {:.2} ns/pair",
                        best * 1e9 / pairs as f64
                    );
                }
            }
        }
    }
}
