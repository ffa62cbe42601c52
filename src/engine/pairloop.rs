//! The parallel half-list pair loop shared by the pair styles.
//!
//! A pair style describes one interaction as a [`PairKernel`]: given the two atoms
//! and their separation it returns a [`PairOut`] (force on i, which j gets with the
//! opposite sign, two scalar rates added to both atoms, and the `fpair` of the
//! virial), or `None` outside the cutoff. [`half_loop`] runs the kernel over the half
//! list `sim.neighbor.list`:
//!
//! * with one rayon thread (or few atoms) serially, writing straight into the output
//!   arrays in list order;
//! * with T threads, the atoms are cut into T contiguous blocks; each block sums into
//!   its own zeroed buffers, which are then added to the outputs in block order. The
//!   result depends on T only through round-off.
//!
//! Rayon's global pool chooses T: `RAYON_NUM_THREADS` (or all cores).

use super::neighbor::{NeighList, TightList};
use crate::system::Vec3;
use rayon::prelude::*;

/// What one pair contributes.
#[derive(Debug, Clone, Copy, Default)]
pub struct PairOut {
    /// Force on i (j gets `-f`).
    pub f: Vec3,
    /// Central part of the force (`f = del * fpair` for central forces); informative,
    /// the virial is tallied from `f`.
    pub fpair: f64,
    /// First scalar rate (drho in the SPH styles) of i and of j.
    pub a_i: f64,
    pub a_j: f64,
    /// Second scalar rate (desph) of i and of j.
    pub b_i: f64,
    pub b_j: f64,
    /// Pair energy (evdwl).
    pub e: f64,
}

impl PairOut {
    /// The output of a central force `del * fpair` and nothing else (the kernels of
    /// the per-atom virial passes, which compute only `fpair`).
    #[inline(always)]
    pub fn central(del: &Vec3, fpair: f64) -> PairOut {
        PairOut {
            f: del * fpair,
            fpair,
            ..Default::default()
        }
    }
}

/// One pair interaction.
pub trait PairKernel: Sync {
    /// The kernel writes forces.
    const FORCE: bool;
    /// The kernel writes the first scalar (`a`).
    const A: bool;
    /// The kernel writes the second scalar (`b`).
    const B: bool;
    /// The pair (i, j) where j is an image when `image` is true; `del = x_i - x_j'`,
    /// `special` the special_bonds level of the pair (0 = ordinary).
    fn pair(
        &self,
        i: usize,
        j: usize,
        image: bool,
        special: u8,
        del: &Vec3,
        rsq: f64,
    ) -> Option<PairOut>;
    /// The central `fpair` of the pair (what LAMMPS's `ev_tally` gets for the per-atom
    /// virial), `None` outside the cutoff; the default runs [`PairKernel::pair`].
    #[inline(always)]
    fn fpair(
        &self,
        i: usize,
        j: usize,
        image: bool,
        special: u8,
        del: &Vec3,
        rsq: f64,
    ) -> Option<f64> {
        self.pair(i, j, image, special, del, rsq).map(|o| o.fpair)
    }
}

/// Output arrays of [`half_loop`] (those the kernel does not write may be empty).
pub struct Outputs<'a> {
    pub f: &'a mut [Vec3],
    pub a: &'a mut [f64],
    pub b: &'a mut [f64],
}

/// Totals of one [`half_loop`].
#[derive(Debug, Clone, Copy, Default)]
pub struct Tallies {
    pub virial: [f64; 6],
    pub evdwl: f64,
}

impl Tallies {
    /// LAMMPS's default `virial_fdotr_compute` (Σ x·f over owned and ghost atoms)
    /// pair by pair: `del ⊗ f` with the full pair force, so non-central terms (the
    /// Morris viscous force) are included.
    #[inline]
    fn add(&mut self, del: &Vec3, o: &PairOut) {
        let f = &o.f;
        self.virial[0] += del.x * f.x;
        self.virial[1] += del.y * f.y;
        self.virial[2] += del.z * f.z;
        self.virial[3] += del.x * f.y;
        self.virial[4] += del.x * f.z;
        self.virial[5] += del.y * f.z;
        self.evdwl += o.e;
    }
    fn merge(&mut self, o: &Tallies) {
        for k in 0..6 {
            self.virial[k] += o.virial[k];
        }
        self.evdwl += o.evdwl;
    }
}

/// Below this many atoms the loop runs serially.
const PAR_MIN: usize = 4000;

/// Run `k` over atoms `lo..hi` of the list, adding into `out` (indexed by atom).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn block<K: PairKernel>(
    x: &[Vec3],
    list: &NeighList,
    tight: Option<&TightList>,
    k: &K,
    lo: usize,
    hi: usize,
    f: &mut [Vec3],
    a: &mut [f64],
    b: &mut [f64],
    ev: bool,
) -> Tallies {
    let mut t = Tallies::default();
    for i in lo..hi {
        let xi = x[i];
        let mut fi = Vec3::zeros();
        let mut ai = 0.0;
        let mut bi = 0.0;
        let nbrs = list.pairs(tight, i);
        for e in nbrs {
            let j = e.j as usize;
            let image = e.shift != 0;
            let xj = if image {
                x[j] + list.shifts[e.shift as usize]
            } else {
                x[j]
            };
            let del = xi - xj;
            let rsq = del.x * del.x + del.y * del.y + del.z * del.z;
            if let Some(o) = k.pair(i, j, image, e.special, &del, rsq) {
                if K::FORCE {
                    fi += o.f;
                    f[j] -= o.f;
                }
                if K::A {
                    ai += o.a_i;
                    a[j] += o.a_j;
                }
                if K::B {
                    bi += o.b_i;
                    b[j] += o.b_j;
                }
                if ev {
                    t.add(&del, &o);
                }
            }
        }
        if K::FORCE {
            f[i] += fi;
        }
        if K::A {
            a[i] += ai;
        }
        if K::B {
            b[i] += bi;
        }
    }
    t
}

/// Run `k` over every pair of the half list and add the results to `out`. `ev`:
/// tally virial and energy. With `tight` (the in-cutoff pairs of this evaluation,
/// see [`TightList`], for a cutoff at least the kernel's) only those pairs are
/// visited.
pub fn half_loop<K: PairKernel>(
    x: &[Vec3],
    list: &NeighList,
    tight: Option<&TightList>,
    k: &K,
    out: Outputs<'_>,
    ev: bool,
) -> Tallies {
    let n = list.inum().min(x.len());
    let tight = tight.filter(|t| t.count.len() >= n);
    let nthreads = rayon::current_num_threads();
    if nthreads <= 1 || n < PAR_MIN {
        return block(x, list, tight, k, 0, n, out.f, out.a, out.b, ev);
    }
    let nall = x.len();
    let chunk = n.div_ceil(nthreads);
    let parts: Vec<(Vec<Vec3>, Vec<f64>, Vec<f64>, Tallies)> = (0..nthreads)
        .into_par_iter()
        .map(|t| {
            let lo = (t * chunk).min(n);
            let hi = ((t + 1) * chunk).min(n);
            let mut f = if K::FORCE {
                vec![Vec3::zeros(); nall]
            } else {
                Vec::new()
            };
            let mut a = if K::A { vec![0.0; nall] } else { Vec::new() };
            let mut b = if K::B { vec![0.0; nall] } else { Vec::new() };
            let tl = block(x, list, tight, k, lo, hi, &mut f, &mut a, &mut b, ev);
            (f, a, b, tl)
        })
        .collect();
    // reduce in block order, in parallel over atoms
    const RB: usize = 2048;
    if K::FORCE {
        out.f[..nall]
            .par_chunks_mut(RB)
            .enumerate()
            .for_each(|(c, fs)| {
                let base = c * RB;
                for (o, fv) in fs.iter_mut().enumerate() {
                    let mut s = *fv;
                    for p in &parts {
                        s += p.0[base + o];
                    }
                    *fv = s;
                }
            });
    }
    let red = |dst: &mut [f64],
               pick: fn(&(Vec<Vec3>, Vec<f64>, Vec<f64>, Tallies)) -> &Vec<f64>| {
        dst[..nall]
            .par_chunks_mut(RB)
            .enumerate()
            .for_each(|(c, ds)| {
                let base = c * RB;
                for (o, dv) in ds.iter_mut().enumerate() {
                    let mut s = *dv;
                    for p in &parts {
                        s += pick(p)[base + o];
                    }
                    *dv = s;
                }
            });
    };
    if K::A {
        red(out.a, |p| &p.1);
    }
    if K::B {
        red(out.b, |p| &p.2);
    }
    let mut t = Tallies::default();
    for p in &parts {
        t.merge(&p.3);
    }
    t
}

/// LAMMPS's per-atom `ev_tally` (`vflag_atom`, newton on) over the pairs of `list`:
/// for every pair the kernel accepts ([`PairKernel::fpair`]), half of
/// `del ⊗ del · fpair` goes to each atom (an image to its owner, as LAMMPS's reverse
/// communication of the ghosts' virials). Only `fpair`, the central part, is tallied:
/// the Morris viscous force is not, as in LAMMPS. A separate pass, run only on steps
/// whose output needs per-atom virials, so the force loops stay as they are.
///
/// `list` may be the inner list ([`crate::engine::inner::Inner::get`]) when it is valid
/// for this force evaluation, `tight` sph/rhosum's in-cutoff pairs ([`vatom_pairs`]
/// chooses): both hold every pair within the cutoff, in the half list's order, so the
/// sums are those over the half list. `need` ([`vatom_need`]): the pairs with neither
/// atom in it are left out (nothing reads their atoms' virials). With one thread (or few atoms)
/// the pass adds straight into `vatom` in list order; with T threads each contiguous
/// block of atoms sums into its own zeroed accumulators of `blocks`, added to `vatom`
/// in block order (the result depends on T only through round-off).
#[allow(clippy::too_many_arguments)]
pub fn vatom_loop<K: PairKernel>(
    x: &[Vec3],
    list: &NeighList,
    tight: Option<&TightList>,
    need: Option<(&[u32], u32)>,
    k: &K,
    vatom: &mut [[f64; 6]],
    blocks: &mut crate::styles::pair::sph_common::Blocks<[f64; 6]>,
) {
    let nall = x.len().min(vatom.len());
    let n = list.inum().min(nall);
    let need = need.filter(|(m, _)| m.len() >= nall);
    vatom_drive(
        n,
        &mut vatom[..nall],
        blocks,
        &list.offsets,
        |lo, hi, acc| vatom_block(x, list, tight, need, k, lo, hi, acc),
    );
}

/// The parallel frame of a per-atom virial pass: `blk(lo, hi, acc)` adds the
/// contributions of the pairs of atoms `lo..hi` into `acc` (indexed by atom). With one
/// thread (or below 4000 atoms) one call over `0..n` adds straight into `vatom`; else
/// each contiguous block of atoms gets zeroed accumulators of `blocks`, added to
/// `vatom` in block order; the blocks are split at about equal work by `offsets` (the
/// walked list's pair prefix sums, see [`crate::styles::pair::sph_common::Blocks::run`]).
pub fn vatom_drive(
    n: usize,
    vatom: &mut [[f64; 6]],
    blocks: &mut crate::styles::pair::sph_common::Blocks<[f64; 6]>,
    offsets: &[usize],
    blk: impl Fn(usize, usize, &mut [[f64; 6]]) + Sync,
) {
    let nall = vatom.len();
    let n = n.min(nall);
    if rayon::current_num_threads() <= 1 || n < PAR_MIN {
        blk(0, n, vatom);
        return;
    }
    blocks.run_with(n, nall, offsets, &blk);
    add_vatom_blocks(vatom, blocks.bufs());
}

/// Add per-block per-atom virial accumulators (indexed by atom) to `vatom`, atom by atom in block order (in parallel over atoms: the same bits for
/// any thread count).
pub fn add_vatom_blocks(vatom: &mut [[f64; 6]], bufs: &[Vec<[f64; 6]>]) {
    use rayon::prelude::*;
    const RB: usize = 2048;
    vatom.par_chunks_mut(RB).enumerate().for_each(|(c, vs)| {
        let base = c * RB;
        for (o, v) in vs.iter_mut().enumerate() {
            for a in bufs.iter().filter_map(|b| b.get(base + o)) {
                for c in 0..6 {
                    v[c] += a[c];
                }
            }
        }
    });
}

/// The pairs a per-atom virial pass of a style with largest cutoff² `maxsq` visits:
/// the inner list when it is valid for this force evaluation, else the half list with
/// sph/rhosum's in-cutoff pairs when they cover `maxsq`, else the whole half list.
pub fn vatom_pairs(sim: &crate::sim::Sim, maxsq: f64) -> (&NeighList, Option<&TightList>) {
    let nb = &sim.neighbor;
    if let Some(l) = nb.inner.get(&nb.list, sim.force.neval) {
        return (l, None);
    }

    let (t, list) = (&nb.tight, &nb.list);
    let sized = t.count.len() >= list.inum();
    (
        list,
        (sized && t.covers(sim.force.neval, maxsq)).then_some(t),
    )
}

/// The atoms whose per-atom virial some output reads: the union of the groups of the
/// computes that need per-atom virials ([`crate::styles::compute::Compute::peratom_virial`],
/// compute stress/atom, whose values outside its group are 0), as (mask, bits); `None`
/// when that is every atom, or a group is dynamic, or a compute is not in its slot.
pub fn vatom_need(sim: &crate::sim::Sim) -> Option<(&[u32], u32)> {
    let mut bits = 0u32;
    for c in &sim.modify.computes {
        match &c.compute {
            Some(x) if !x.peratom_virial() => {}
            Some(_) if !sim.groups.is_dynamic(c.info.group) => bits |= c.info.groupbit,
            _ => return None,
        }
    }
    (bits & 1 == 0).then_some((&sim.atoms.mask[..], bits))
}

/// [`vatom_loop`] over atoms `lo..hi`, adding into `acc` (indexed by atom, as long as
/// the atoms); with `need`, only the pairs with an atom in it.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn vatom_block<K: PairKernel>(
    x: &[Vec3],
    list: &NeighList,
    tight: Option<&TightList>,
    need: Option<(&[u32], u32)>,
    k: &K,
    lo: usize,
    hi: usize,
    acc: &mut [[f64; 6]],
) {
    let nall = acc.len();
    for i in lo..hi {
        let xi = x[i];
        // without i in `need`, only the pairs whose j is
        let filter = need.filter(|(m, b)| m[i] & b == 0);
        for e in list.pairs(tight, i) {
            let j = e.j as usize;
            if j >= nall || filter.is_some_and(|(m, b)| m[j] & b == 0) {
                continue;
            }
            let image = e.shift != 0;
            let xj = if image {
                x[j] + list.shifts[e.shift as usize]
            } else {
                x[j]
            };
            let del = xi - xj;
            let rsq = del.x * del.x + del.y * del.y + del.z * del.z;
            if let Some(fp) = k.fpair(i, j, image, e.special, &del, rsq) {
                let v = [
                    0.5 * (del.x * del.x * fp),
                    0.5 * (del.y * del.y * fp),
                    0.5 * (del.z * del.z * fp),
                    0.5 * (del.x * del.y * fp),
                    0.5 * (del.x * del.z * fp),
                    0.5 * (del.y * del.z * fp),
                ];
                for c in 0..6 {
                    acc[i][c] += v[c];
                }
                for c in 0..6 {
                    acc[j][c] += v[c];
                }
            }
        }
    }
}

/// Lucy-kernel constant of LAMMPS's SPH force styles for cutoff `h`:
/// `(dW/dr)/r = (h - r)^2 * lucy_coeff(h, dim)`.
pub fn lucy_coeff(h: f64, dim: usize) -> f64 {
    let ih = 1.0 / h;
    let ihsq = ih * ih;
    if dim == 3 {
        -25.066903536973515383 * ihsq * ihsq * ihsq * ih
    } else {
        -19.098593171027440292 * ihsq * ihsq * ihsq
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::neighbor::NeighEntry;

    struct Spring;
    impl PairKernel for Spring {
        const FORCE: bool = true;
        const A: bool = true;
        const B: bool = false;
        fn pair(
            &self,
            _i: usize,
            _j: usize,
            _im: bool,
            _s: u8,
            del: &Vec3,
            rsq: f64,
        ) -> Option<PairOut> {
            (rsq < 4.0).then(|| PairOut {
                f: del * (4.0 - rsq),
                fpair: 4.0 - rsq,
                a_i: rsq,
                a_j: 2.0 * rsq,
                ..Default::default()
            })
        }
    }

    #[test]
    fn parallel_matches_serial() {
        let n = 6000;
        let x: Vec<Vec3> = (0..n)
            .map(|k| {
                let t = k as f64;
                Vec3::new((t * 0.37).sin() * 5.0, (t * 0.11).cos() * 5.0, t * 1e-3)
            })
            .collect();
        let mut list = NeighList {
            offsets: vec![0],
            entries: Vec::new(),
            shifts: vec![Vec3::zeros()],
            ..Default::default()
        };
        for i in 0..n {
            for d in 1..12 {
                let j = (i + d * 37) % n;
                if j > i {
                    list.entries.push(NeighEntry {
                        j: j as u32,
                        shift: 0,
                        special: 0,
                    });
                }
            }
            list.offsets.push(list.entries.len());
        }
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut f = vec![Vec3::zeros(); n];
                let mut a = vec![0.0; n];
                let t = half_loop(
                    &x,
                    &list,
                    None,
                    &Spring,
                    Outputs {
                        f: &mut f,
                        a: &mut a,
                        b: &mut [],
                    },
                    true,
                );
                (f, a, t)
            })
        };
        let (f1, a1, t1) = run(1);
        let (f3, a3, t3) = run(3);
        for i in 0..n {
            assert!((f1[i] - f3[i]).norm() <= 1e-12 * (1.0 + f1[i].norm()));
            assert!((a1[i] - a3[i]).abs() <= 1e-12 * (1.0 + a1[i].abs()));
        }
        for k in 0..6 {
            assert!((t1.virial[k] - t3.virial[k]).abs() <= 1e-9 * (1.0 + t1.virial[k].abs()));
        }
    }

    #[test]
    fn lucy_constant_3d() {
        // (h - r)^2 * c equals LAMMPS's -25.0669... (h-r)^2 / h^7
        let h = 1.3;
        let c = lucy_coeff(h, 3);
        assert!((c - (-25.066903536973515383 / h.powi(7))).abs() < 1e-14 * c.abs());
    }
}
