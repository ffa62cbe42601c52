//! What the SPH pair styles share: the coefficient table (`pair_coeff I J ... h`, no
//! mixing, per-type EOS arrays written for every i of the I range), the per-type-pair
//! kernel constants, the atom-style check and the hybrid skip mask.

use super::{coeff_status, type_pairs, PairInit};
use crate::bail;
use crate::engine::pairloop::lucy_coeff;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use crate::util::numeric;

/// Constants of one type pair, precomputed at init.
#[derive(Debug, Clone, Copy, Default)]
pub struct PairTab {
    /// Cutoff squared (0: the pair does not interact, e.g. not assigned under hybrid).
    pub cutsq: f64,
    /// Cutoff h.
    pub h: f64,
    /// Lucy constant: `wfd = (h - r)^2 * kw`.
    pub kw: f64,
    /// Per-pair coefficient (alpha, mu or D).
    pub visc: f64,
    /// `0.01 h^2`, the artificial-viscosity regulariser.
    pub reg: f64,
}

/// Coefficients of an SPH style: per-pair `visc` and `cut`, per-type EOS values.
#[derive(Debug, Clone, Default)]
pub struct SphCoeffs {
    pub n: usize,
    pub setflag: Vec<Vec<bool>>,
    pub cut: Vec<Vec<f64>>,
    pub visc: Vec<Vec<f64>>,
    /// Per-type reference density, sound speed and Tait B (taitwater styles).
    pub rho0: Vec<f64>,
    pub c0: Vec<f64>,
    pub b: Vec<f64>,
    /// Hybrid skip mask (`None`: every type pair belongs to this style).
    pub assigned: Option<Vec<Vec<bool>>>,
    /// Flattened `(n+1)^2` table built by [`SphCoeffs::init`].
    pub tab: Vec<PairTab>,
    /// The same table as `[cutsq, h, kw, visc]` rows, the layout the 4-lane loops of
    /// [`super::sph_simd`] load per lane (built with `tab`).
    pub lanes: Vec<[f64; 4]>,
    /// LAMMPS's sph/idealgas `init_one` does not copy `viscosity[i][j]` to `[j][i]`:
    /// a pair seen from the higher type gets its never-set (zero) viscosity.
    pub visc_upper_only: bool,
}

impl SphCoeffs {
    /// Size the arrays for `n` types (keeps values when the size is unchanged).
    pub fn allocate(&mut self, n: usize) {
        if self.n != n || self.setflag.len() != n + 1 {
            self.n = n;
            self.setflag = vec![vec![false; n + 1]; n + 1];
            self.cut = vec![vec![0.0; n + 1]; n + 1];
            self.visc = vec![vec![0.0; n + 1]; n + 1];
            self.rho0 = vec![0.0; n + 1];
            self.c0 = vec![0.0; n + 1];
            self.b = vec![0.0; n + 1];
        }
    }

    /// Parse one `pair_coeff I J [rho0 c0] visc h` line; `eos` says whether rho0 and
    /// c0 are present. `nargs` is the exact count LAMMPS requires; `msg` its error.
    pub fn coeff(&mut self, sim: &Sim, args: &[String], eos: bool, msg: &str) -> Result<()> {
        let nargs = if eos { 6 } else { 4 };
        if args.len() != nargs {
            bail!("{msg}");
        }
        self.allocate(sim.atoms.ntypes);
        let pairs = type_pairs(sim, &args[0], &args[1])?;
        let mut k = 2;
        let (mut rho0, mut c0) = (0.0, 0.0);
        if eos {
            rho0 = numeric(&args[2])?;
            c0 = numeric(&args[3])?;
            k = 4;
        }
        let visc = numeric(&args[k])?;
        let cut = numeric(&args[k + 1])?;
        let b = c0 * c0 * rho0 / 7.0;
        if eos {
            // written for every i of the I range, even where its J range is empty
            let (ilo, ihi) = super::type_range(&args[0], self.n as i64)?;
            for i in ilo as usize..=ihi as usize {
                self.rho0[i] = rho0;
                self.c0[i] = c0;
                self.b[i] = b;
            }
        }
        for (i, j) in pairs {
            self.visc[i][j] = visc;
            self.cut[i][j] = cut;
            self.setflag[i][j] = true;
        }
        Ok(())
    }

    /// Is (i, j) one of this style's pairs?
    pub fn is_assigned(&self, i: usize, j: usize) -> bool {
        match &self.assigned {
            None => true,
            Some(m) => m[i.min(j)][i.max(j)],
        }
    }

    /// Is type `t` in this style's atom list (some assigned pair involves it)?
    pub fn type_active(&self, t: usize) -> bool {
        (1..=self.n).any(|u| self.is_assigned(t, u))
    }

    /// LAMMPS's `init` + `init_one`: every assigned pair must be set; returns the
    /// cutoffs and builds [`SphCoeffs::tab`].
    pub fn init(&mut self, sim: &Sim, style: &str) -> Result<PairInit> {
        let n = sim.atoms.ntypes;
        self.allocate(n);
        if self.assigned.is_none() && (1..=n).any(|i| !self.setflag[i][i]) {
            bail!("{}", coeff_status(&self.setflag, n));
        }
        for i in 1..=n {
            for j in i..=n {
                if self.is_assigned(i, j) && !self.setflag[i][j] {
                    let s = coeff_status(&self.setflag, n);
                    bail!(
                        "{}",
                        s.replacen("All pair coeffs", &format!("All pair {style} coeffs"), 1)
                    );
                }
            }
        }
        let mut cut = vec![vec![0.0; n + 1]; n + 1];
        self.tab = vec![PairTab::default(); (n + 1) * (n + 1)];
        let dim = sim.domain.dimension;
        for i in 1..=n {
            for j in i..=n {
                if !self.is_assigned(i, j) {
                    continue;
                }
                let h = self.cut[i][j];
                cut[i][j] = h;
                cut[j][i] = h;
                let t = PairTab {
                    cutsq: h * h,
                    h,
                    kw: lucy_coeff(h, dim),
                    visc: self.visc[i][j],
                    reg: 0.01 * h * h,
                };
                self.tab[i * (n + 1) + j] = t;
                let mut tl = t;
                if self.visc_upper_only && i != j {
                    tl.visc = 0.0;
                }
                self.tab[j * (n + 1) + i] = tl;
            }
        }
        self.lanes = self
            .tab
            .iter()
            .map(|t| [t.cutsq, t.h, t.kw, t.visc])
            .collect();
        Ok(PairInit {
            cut,
            mixed: if self.assigned.is_none() {
                Some((0, n * n.saturating_sub(1) / 2))
            } else {
                None
            },
        })
    }

    /// rlmp's stability report for this style (see [`crate::engine::stability`]):
    /// the smallest h, rho0 per type (Tait styles), and per assigned pair of types
    /// that have atoms the acoustic (Tait), viscous (Morris: `visc` is mu) or
    /// diffusion (heat conduction: `visc` is D) limit.
    pub fn stability(
        &self,
        sim: &Sim,
        style: &str,
        kind: StabilityKind,
        info: &mut crate::engine::stability::Info,
    ) {
        use crate::engine::stability as st;
        let n = self.n.min(self.cut.len().saturating_sub(1));
        let mut present = vec![false; n + 1];
        for &t in &sim.atoms.typ {
            if let Some(p) = present.get_mut(t as usize) {
                *p = true;
            }
        }
        let tait = matches!(kind, StabilityKind::Tait | StabilityKind::Morris);
        if tait {
            info.rho0.resize(info.rho0.len().max(n + 1), 0.0);
        }
        let g = |x: f64| crate::util::fmt_g(x, 6);
        let mut cgas = vec![0.0f64; n + 1];
        if kind == StabilityKind::IdealGas {
            let a = &sim.atoms;
            for (k, &t) in a.typ.iter().enumerate() {
                let t = t as usize;
                let (Some(m), Some(e)) = (a.mass.get(t), a.esph.get(k)) else {
                    continue;
                };
                if t <= n && *m > 0.0 && *e > 0.0 {
                    cgas[t] = cgas[t].max((0.4 * e / m).sqrt());
                }
            }
        }
        for i in 1..=n {
            for j in i..=n {
                if !present[i] || !present[j] || !self.is_assigned(i, j) || !self.setflag[i][j] {
                    continue;
                }
                let h = self.cut[i][j];
                if h > 0.0 {
                    info.h_min = info.h_min.min(h);
                }
                let src = format!("pair {style} types {i} {j}: h {}", g(h));
                if tait {
                    for t in [i, j] {
                        if self.rho0[t] > 0.0 {
                            info.rho0[t] = self.rho0[t];
                        }
                    }
                    let c0 = self.c0[i].max(self.c0[j]);
                    info.add(
                        "acoustic",
                        "0.25 h/c0 (Monaghan)",
                        st::acoustic_dt(h, c0),
                        format!("{src}, c0 {}", g(c0)),
                    );
                }
                match kind {
                    StabilityKind::IdealGas => {
                        let c = cgas[i].max(cgas[j]);
                        info.add(
                            "acoustic",
                            "0.25 h/c (ideal gas)",
                            st::acoustic_dt(h, c),
                            format!("{src}, c = sqrt(0.4 e/m) {}", g(c)),
                        );
                    }
                    StabilityKind::Morris => {
                        let rho = self.rho0[i].min(self.rho0[j]);
                        let mu = self.visc[i][j];
                        info.add(
                            "viscous",
                            "0.125 h^2 rho0/mu (Morris)",
                            st::viscous_dt(h, rho, mu),
                            format!("{src}, rho0 {}, mu {}", g(rho), g(mu)),
                        );
                    }
                    StabilityKind::Heat => {
                        let d = self.visc[i][j];
                        info.add(
                            "diffusion",
                            "0.125 h^2/D",
                            st::diffusion_dt(h, d),
                            format!("{src}, D {}", g(d)),
                        );
                    }
                    _ => {}
                }
            }
        }
    }

    /// True when a pair's viscosity depends on which atom LAMMPS's list holds first
    /// ([`Self::visc_upper_only`] with more than one type).
    pub fn one_sided(&self) -> bool {
        self.visc_upper_only && self.n > 1
    }

    /// The table entry of types (ti, tj).
    #[inline]
    pub fn get(&self, ti: usize, tj: usize) -> &PairTab {
        &self.tab[ti * (self.n + 1) + tj]
    }
}

/// The atom-style check of the 2025 constructors: `what` lists the attributes
/// (e.g. "attributes energy, density, and velocity estimates").
pub fn require_sph(sim: &Sim, style: &str, what: &str) -> Result<()> {
    if !sim.atoms.style.sph {
        bail!("Pair {style} requires atom {what}, e.g. in atom_style sph");
    }
    Ok(())
}

/// The velocity estimates as a pair sees them. During steps every atom and image has
/// the owners' current vest. During run setup LAMMPS's ghost atoms still hold the
/// vest of the last borders() (P3): for a pair with a periodic image, the side that
/// LAMMPS stores as the ghost gets that stale copy.
pub struct VestView<'a> {
    pub own: &'a [Vec3],
    /// The ghosts' copy, when it differs from `own` (run setup).
    pub ghost: Option<&'a [Vec3]>,
    x: &'a [Vec3],
    bins: Option<crate::engine::lmplist::Bins>,
}

impl<'a> VestView<'a> {
    /// Build from the current state.
    pub fn new(sim: &'a Sim) -> Self {
        let own = &sim.atoms.vest[..];
        let ghost = match &sim.neighbor.vest_ghost {
            Some(g) if g.len() == own.len() && g[..] != own[..] => Some(&g[..]),
            _ => None,
        };
        let bins = (ghost.is_some() && !sim.neighbor.halffull)
            .then(|| crate::engine::lmplist::Bins::new(&sim.domain, sim.neighbor.cutneighmax));
        VestView {
            own,
            ghost,
            x: &sim.atoms.x,
            bins,
        }
    }

    /// `vest_i - vest_j` for the pair (i, j); j is a periodic image at `x_i - del`
    /// when `image`.
    #[inline(always)]
    pub fn dv(&self, i: usize, j: usize, image: bool, del: &Vec3) -> Vec3 {
        match self.ghost {
            Some(g) if image => {
                let xi = self.x[i];
                let xj = xi - del;
                if crate::engine::neighbor::ghost_is_j(self.bins.as_ref(), &xi, &xj) {
                    self.own[i] - g[j]
                } else {
                    g[i] - self.own[j]
                }
            }
            _ => self.own[i] - self.own[j],
        }
    }
}

/// Which way round LAMMPS's half list holds a pair, for the pair terms that are not
/// symmetric in i and j (sph/idealgas's cross-type viscosity, set for the lower type
/// first only). LAMMPS decides at the list build, from the positions of then
/// (`Neighbor::xhold` here): owned pairs from a half list derived from sph/rhosum's
/// full list (`npair_halffull`) have the lower storage index first, from
/// half/bin/newton the atom of the lower bin in (z, y, x) order, the lower index
/// within one bin; pairs with a periodic image: [`crate::engine::neighbor::ghost_is_j`].
/// rlmp's storage order is LAMMPS's (same sort), so the indices compare as LAMMPS's.
pub struct Orientation<'a> {
    /// Positions at the last list build.
    built: &'a [Vec3],
    /// Current positions (to recover a pair's periodic image).
    now: &'a [Vec3],
    prd: Vec3,
    periodic: [bool; 3],
    /// `None` for the half-from-full rule.
    bins: Option<crate::engine::lmplist::Bins>,
}

impl<'a> Orientation<'a> {
    /// The rule of the current neighbour list.
    pub fn new(sim: &'a Sim) -> Self {
        let now = &sim.atoms.x[..];
        let hold = &sim.neighbor.xhold[..];
        let bins = (!sim.neighbor.halffull)
            .then(|| crate::engine::lmplist::Bins::new(&sim.domain, sim.neighbor.cutneighmax));
        Orientation {
            built: if hold.len() == now.len() { hold } else { now },
            now,
            prd: sim.domain.prd(),
            periodic: [0, 1, 2].map(|d| sim.domain.periodic(d)),
            bins,
        }
    }

    /// True when LAMMPS's list holds the pair as (i, j) (i's list has j); j is a
    /// periodic image at `x_i - del` when `image`.
    #[inline]
    pub fn i_first(&self, i: usize, j: usize, image: bool, del: &Vec3) -> bool {
        if image {
            // the image as the build saw it: x_j then, shifted by the same periods
            let seen = self.now[i] - del - self.now[j];
            let mut xj = self.built[j];
            for d in 0..3 {
                if self.periodic[d] && self.prd[d] > 0.0 {
                    let k = (seen[d] / self.prd[d]).round();
                    // (a pair reaches a few periods at most; a non-finite position
                    // must not loop)
                    let k = if k.abs() <= 64.0 { k } else { 0.0 };
                    let mut m = 0.0;
                    while m < k.abs() {
                        xj[d] += k.signum() * self.prd[d];
                        m += 1.0;
                    }
                }
            }
            return crate::engine::neighbor::ghost_is_j(self.bins.as_ref(), &self.built[i], &xj);
        }
        self.owned_i_first(i, j)
    }

    /// [`Self::i_first`] for a pair given by its list shift (`None`: no image).
    #[inline]
    pub fn i_first_shifted(&self, i: usize, j: usize, shift: Option<&Vec3>) -> bool {
        match shift {
            Some(s) => {
                let xj = self.built[j] + s;
                crate::engine::neighbor::ghost_is_j(self.bins.as_ref(), &self.built[i], &xj)
            }
            None => self.owned_i_first(i, j),
        }
    }

    /// The side of a pair of two owned atoms.
    #[inline]
    fn owned_i_first(&self, i: usize, j: usize) -> bool {
        let xi = self.built[i];
        if let Some(b) = &self.bins {
            let (ci, cj) = (b.coord(&xi), b.coord(&self.built[j]));
            let (ki, kj) = ([ci[2], ci[1], ci[0]], [cj[2], cj[1], cj[0]]);
            if ki != kj {
                return kj > ki;
            }
        }
        i < j
    }
}

/// The in-cutoff pairs that sph/rhosum found in this force evaluation, when they
/// include every pair this style's cutoffs reach (the style then skips the skin).
pub fn tight_for<'a>(
    sim: &'a Sim,
    co: &SphCoeffs,
) -> Option<&'a crate::engine::neighbor::TightList> {
    let maxsq = co.tab.iter().map(|t| t.cutsq).fold(0.0, f64::max);
    let (t, list) = (&sim.neighbor.tight, &sim.neighbor.list);
    let sized = t.count.len() >= list.inum();
    (sized && t.covers(sim.force.neval, maxsq)).then_some(t)
}

/// [`crate::engine::pairloop::half_loop`] of an SPH style: over the in-cutoff pairs
/// when [`tight_for`] finds them, else over the whole half list.
pub fn sph_half_loop<K: crate::engine::pairloop::PairKernel>(
    sim: &Sim,
    co: &SphCoeffs,
    k: &K,
    out: crate::engine::pairloop::Outputs<'_>,
    ev: bool,
) -> crate::engine::pairloop::Tallies {
    crate::engine::pairloop::half_loop(
        &sim.atoms.x,
        &sim.neighbor.list,
        tight_for(sim, co),
        k,
        out,
        ev,
    )
}

/// Per-type masses as a slice indexed by type (LAMMPS's `mass[type]`; rmass ignored).
pub fn type_masses(sim: &Sim) -> Vec<f64> {
    let mut m = sim.atoms.mass.clone();
    m.resize(sim.atoms.ntypes + 1, 0.0);
    m
}

/// Take f, drho and desph out of the atoms (so kernels may borrow the rest), run `g`,
/// and put them back.
pub fn with_outputs<R>(
    sim: &mut Sim,
    g: impl FnOnce(&Sim, crate::engine::pairloop::Outputs<'_>) -> R,
) -> R {
    let mut f = std::mem::take(&mut sim.atoms.f);
    let mut drho = std::mem::take(&mut sim.atoms.drho);
    let mut desph = std::mem::take(&mut sim.atoms.desph);
    let r = g(
        sim,
        crate::engine::pairloop::Outputs {
            f: &mut f,
            a: &mut drho,
            b: &mut desph,
        },
    );
    sim.atoms.f = f;
    sim.atoms.drho = drho;
    sim.atoms.desph = desph;
    r
}

/// Add a loop's tallies to `sim.force`.
pub fn add_tallies(sim: &mut Sim, t: &crate::engine::pairloop::Tallies) {
    for k in 0..6 {
        sim.force.virial[k] += t.virial[k];
    }
    sim.force.eng_vdwl += t.evdwl;
}

/// Packed per-particle data of the fast SPH loop (one cache line): position,
/// velocity estimate and two style-specific scalars.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct SphP {
    pub x: Vec3,
    pub v: Vec3,
    pub s0: f64,
    pub s1: f64,
}

/// Packed per-particle accumulator of the fast SPH loop.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct SphAcc {
    pub f: Vec3,
    pub drho: f64,
    pub de: f64,
}

/// Add the per-block accumulators of the last [`Blocks::run`] to the atoms' f, drho
/// and desph, in block order (parallel over atoms), and zero them on the way, so that
/// the next run need not clear them (one pass over the buffers instead of two).
pub fn add_accumulators(sim: &mut Sim, blocks: &mut Blocks<SphAcc>) {
    use rayon::prelude::*;
    let nall = blocks
        .bufs
        .first()
        .map_or(0, |a| a.len())
        .min(sim.atoms.len());
    let a = &mut sim.atoms;
    const RB: usize = 4096;
    // per chunk of RB atoms: that chunk of every block's buffer
    let nchunks = nall.div_ceil(RB);
    let mut parts: Vec<Vec<&mut [SphAcc]>> = (0..nchunks)
        .map(|_| Vec::with_capacity(blocks.bufs.len()))
        .collect();
    for buf in &mut blocks.bufs {
        for (p, c) in parts.iter_mut().zip(buf[..nall].chunks_mut(RB)) {
            p.push(c);
        }
    }
    a.f[..nall]
        .par_chunks_mut(RB)
        .zip(a.drho[..nall].par_chunks_mut(RB))
        .zip(a.desph[..nall].par_chunks_mut(RB))
        .zip(parts.into_par_iter())
        .for_each(|(((f, dr), de), mut accs)| {
            for o in 0..f.len() {
                let mut s = SphAcc {
                    f: f[o],
                    drho: dr[o],
                    de: de[o],
                };
                for acc in accs.iter_mut() {
                    let q = std::mem::take(&mut acc[o]);
                    s.f += q.f;
                    s.drho += q.drho;
                    s.de += q.de;
                }
                f[o] = s.f;
                dr[o] = s.drho;
                de[o] = s.de;
            }
        });
    // the buffers are zero where they were added: all of them, unless they were
    // longer than the atoms (the next run then clears them)
    blocks.zeroed = blocks.bufs.iter().all(|b| b.len() == nall);
}

/// The coefficient life cycle shared by the SPH force styles that take no `pair_style`
/// arguments: `style`, `settings` (atom-style check), `coeff`, `init` and `init_sub`
/// of the [`crate::styles::pair::Pair`] impl, for a type with a `co: SphCoeffs` field.
/// Arguments: style name, the atom attributes LAMMPS says it needs, whether `pair_coeff`
/// carries EOS parameters, the coefficient error text, and whether viscosity is kept for
/// `i <= j` type pairs only (LAMMPS's sph/idealgas).
macro_rules! sph_pair_lifecycle {
    ($name:expr, $attrs:expr, $eos:expr, $coeff_msg:expr, $visc_upper:expr, $kind:expr) => {
        fn stability(&self, sim: &Sim, info: &mut $crate::engine::stability::Info) {
            self.co.stability(sim, $name, $kind, info);
        }
        fn style(&self) -> &str {
            $name
        }
        fn settings(&mut self, sim: &Sim, args: &[String]) -> Result<()> {
            $crate::styles::pair::sph_common::require_sph(sim, $name, $attrs)?;
            if !args.is_empty() {
                $crate::bail!("Illegal number of arguments for pair_style {}", $name);
            }
            Ok(())
        }
        fn coeff(&mut self, sim: &Sim, args: &[String]) -> Result<()> {
            self.co.coeff(sim, args, $eos, $coeff_msg)
        }
        fn init(&mut self, sim: &Sim) -> Result<PairInit> {
            self.co.visc_upper_only = $visc_upper;
            self.co.assigned = None;
            self.co.init(sim, $name)
        }
        fn init_sub(&mut self, sim: &Sim, assigned: &[Vec<bool>]) -> Result<PairInit> {
            self.co.visc_upper_only = $visc_upper;
            self.co.assigned = Some(assigned.to_vec());
            self.co.init(sim, $name)
        }
    };
}
pub(crate) use sph_pair_lifecycle;

/// Which stability limits an SPH style has (see [`SphCoeffs::stability`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StabilityKind {
    /// Tait EOS with c0: the acoustic limit.
    Tait,
    /// Tait EOS and Morris viscosity: acoustic and viscous limits.
    Morris,
    /// Heat conduction: the diffusion limit.
    Heat,
    /// Ideal gas: the acoustic limit with LAMMPS's sound speed sqrt(0.4 e/m), the
    /// largest over each type's atoms.
    IdealGas,
    /// Only the kernel length (for the body-force limit).
    Kernel,
}

/// Per-thread accumulator buffers of the block-parallel SPH loops, kept from one
/// call to the next so that a step allocates nothing.
#[derive(Debug, Default)]
pub struct Blocks<T> {
    bufs: Vec<Vec<T>>,
    /// Every buffer holds zeros (set by [`add_accumulators`], which clears them as it
    /// adds them up; a run leaves them filled).
    zeroed: bool,
}

impl<T: Copy + Default + Send + Sync> Blocks<T> {
    /// Run `blk(lo, hi, acc)` over atoms `0..n`: serially below 4000 atoms, else one
    /// contiguous block per rayon thread, each with its own zeroed accumulators
    /// (length `nall`). Returns the summed virial; [`Blocks::bufs`] then holds the
    /// accumulators in block order.
    ///
    /// `offsets`: the prefix sums of the pairs per atom of the list the sweep walks
    /// (a [`crate::engine::neighbor::NeighList`]'s `offsets`, length at least
    /// `n + 1`): the blocks then get about equal work, a block's work being its pairs
    /// plus [`PAIRS_PER_ATOM`] per atom. Where the atoms' pair counts differ (wall
    /// atoms with few fluid neighbours, a membrane among fluid), equal atom counts
    /// leave a thread idle for most of the sweep. An empty (or short) `offsets`:
    /// equal atom counts. The split depends on the thread count only.
    pub fn run(
        &mut self,
        n: usize,
        nall: usize,
        offsets: &[usize],
        blk: impl Fn(usize, usize, &mut [T]) -> [f64; 6] + Sync,
    ) -> [f64; 6] {
        let mut vir = [0.0; 6];
        for v in &self.run_with(n, nall, offsets, blk) {
            for c in 0..6 {
                vir[c] += v[c];
            }
        }
        vir
    }

    /// [`Blocks::run`] with any per-block result, returned in block order.
    pub fn run_with<R: Send>(
        &mut self,
        n: usize,
        nall: usize,
        offsets: &[usize],
        blk: impl Fn(usize, usize, &mut [T]) -> R + Sync,
    ) -> Vec<R> {
        // a second set of zero-sized accumulators costs nothing
        self.run_with2(
            &mut Blocks::<()>::default(),
            n,
            nall,
            offsets,
            |lo, hi, a, _| blk(lo, hi, a),
        )
    }

    /// [`Blocks::run_with`] with a second kind of accumulator, `other`'s (say per-atom
    /// virials beside the forces): each block gets zeroed accumulators of both, over
    /// the same atoms; [`Blocks::bufs`] of each then holds them in block order.
    pub fn run_with2<U: Copy + Default + Send + Sync, R: Send>(
        &mut self,
        other: &mut Blocks<U>,
        n: usize,
        nall: usize,
        offsets: &[usize],
        blk: impl Fn(usize, usize, &mut [T], &mut [U]) -> R + Sync,
    ) -> Vec<R> {
        use rayon::prelude::*;
        let nthreads = rayon::current_num_threads();
        let nb = if nthreads <= 1 || n < 4000 {
            1
        } else {
            nthreads
        };
        let bounds = block_bounds(n, nb, (offsets.len() > n).then_some(offsets));
        let zeroed = (
            std::mem::take(&mut self.zeroed),
            std::mem::take(&mut other.zeroed),
        );
        self.bufs.resize_with(nb, Vec::new);
        self.bufs.truncate(nb);
        other.bufs.resize_with(nb, Vec::new);
        other.bufs.truncate(nb);
        fn fresh<X: Copy + Default>(acc: &mut Vec<X>, zeroed: bool, nall: usize) {
            if !(zeroed && acc.len() == nall) {
                acc.clear();
                acc.resize(nall, X::default());
            }
        }
        self.bufs
            .par_iter_mut()
            .zip(other.bufs.par_iter_mut())
            .enumerate()
            .map(|(t, (acc, oacc))| {
                fresh(acc, zeroed.0, nall);
                fresh(oacc, zeroed.1, nall);
                blk(bounds[t], bounds[t + 1], acc, oacc)
            })
            .collect()
    }

    /// The accumulators of the last [`Blocks::run`], in block order.
    pub fn bufs(&self) -> &[Vec<T>] {
        &self.bufs
    }
}

/// Work of one atom of a block-parallel sweep, in pairs: loading the atom and adding
/// its lane sums, beside its pairs (see [`Blocks::run`]).
pub const PAIRS_PER_ATOM: usize = 4;

/// The `nb + 1` boundaries of `nb` contiguous blocks of atoms `0..n`: equal atom
/// counts, or with `offsets` (pair prefix sums, length > n) equal work, a block's
/// work being its pairs plus [`PAIRS_PER_ATOM`] per atom (boundary k is the first
/// atom whose work prefix reaches k/nb of the total).
pub fn block_bounds(n: usize, nb: usize, offsets: Option<&[usize]>) -> Vec<usize> {
    let nb = nb.max(1);
    let mut b = Vec::with_capacity(nb + 1);
    b.push(0);
    match offsets {
        Some(off) if off.len() > n && nb > 1 => {
            let base = off[0];
            let work = |i: usize| (off[i] - base) + PAIRS_PER_ATOM * i;
            let total = work(n);
            for k in 1..nb {
                let goal = (total as u128 * k as u128 / nb as u128) as usize;
                // first atom i in [prev, n] with work(i) >= goal (work is increasing)
                let (mut lo, mut hi) = (*b.last().unwrap(), n);
                while lo < hi {
                    let mid = lo + (hi - lo) / 2;
                    if work(mid) < goal {
                        lo = mid + 1;
                    } else {
                        hi = mid;
                    }
                }
                b.push(lo);
            }
        }
        _ => {
            let chunk = n.div_ceil(nb).max(1);
            for k in 1..nb {
                b.push((k * chunk).min(n));
            }
        }
    }
    b.push(n);
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Blocks of equal work: with pairs piled on the first atoms (wall atoms of few
    /// pairs after them) the boundaries move to where the work is half, every
    /// atom is in one block, and without offsets the counts are equal.
    #[test]
    fn block_bounds_split_the_work_evenly() {
        let n = 10_000;
        // 60 pairs an atom on the first 2000 atoms, 2 on the rest
        let mut off = vec![0usize];
        for i in 0..n {
            off.push(off[i] + if i < 2000 { 60 } else { 2 });
        }
        for nb in [1, 2, 3, 7] {
            let b = block_bounds(n, nb, Some(&off));
            assert_eq!(b.len(), nb + 1);
            assert_eq!((b[0], b[nb]), (0, n));
            assert!(b.windows(2).all(|w| w[0] <= w[1]));
            let work = |lo: usize, hi: usize| off[hi] - off[lo] + PAIRS_PER_ATOM * (hi - lo);
            let total = work(0, n);
            for k in 0..nb {
                let w = work(b[k], b[k + 1]);
                // within one atom's work of the share
                assert!(
                    w.abs_diff(total / nb) <= 64 + PAIRS_PER_ATOM,
                    "{nb} {k} {w} {total}"
                );
            }
        }
        assert_eq!(block_bounds(n, 2, Some(&off))[1], 1375);
        assert_eq!(block_bounds(n, 4, None), vec![0, 2500, 5000, 7500, n]);
        // short offsets: equal counts; no atoms
        assert_eq!(block_bounds(n, 2, Some(&off[..10])), vec![0, 5000, n]);
        assert_eq!(block_bounds(0, 3, Some(&[0])), vec![0, 0, 0, 0]);
    }
}
