//! One force evaluation in LAMMPS's order: pair compute, then bond compute (molecular
//! atom styles only). Forces are added to `sim.atoms.f` (cleared by the caller).

use crate::bail;
use crate::engine::neighbor::BondEntry;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;

/// Bonds from which the per-bond terms are computed in parallel (below, the work is
/// smaller than the cost of sharing it: at 4,140 bonds, mini_usp2's, two threads took
/// twice the time of one).
const PAR_BONDS: usize = 16384;

/// Pair then bond forces, energies and virial of the current configuration.
pub fn compute(sim: &mut Sim) -> Result<()> {
    sim.force.clear_tallies();
    sim.force.neval += 1;
    sim.force.clear_vatom(sim.atoms.len(), sim.update.ntimestep);
    // as in LAMMPS's Verlet: a section is stamped only when it ran; otherwise its
    // time goes to the next stamp
    sim.timer.stamp();
    // the inner list, filtered again when needed, for a pair style that used it in the
    // last evaluation (it asks again each time it uses it)
    if std::mem::take(&mut sim.neighbor.inner.wanted) {
        let nb = &mut sim.neighbor;
        nb.inner.refresh(
            &nb.list,
            &sim.atoms.x,
            &sim.atoms.typ,
            &nb.cutneighsq,
            nb.skin_used,
            sim.force.neval,
        );
    }
    if let Some(mut pair) = sim.force.pair.take() {
        let r = pair.compute(sim);
        sim.force.pair = Some(pair);
        r?;
        sim.timer.stamp_to(crate::engine::timer::Section::Pair);
    }
    if sim.atoms.style.molecular {
        bonds(sim)?;
        sim.timer.stamp_to(crate::engine::timer::Section::Bond);
    }
    Ok(())
}

/// The bond compute over `sim.neighbor.bondlist`: each partner is the image the list
/// chose at the last build (LAMMPS's bond list and `bond_harmonic::compute`).
pub fn bonds(sim: &mut Sim) -> Result<()> {
    let Some(bond) = sim.force.bond.take() else {
        return Ok(());
    };
    let r = bonds_with(sim, bond.as_ref());
    sim.force.bond = Some(bond);
    r
}

fn bonds_with(sim: &mut Sim, bond: &dyn crate::styles::bond::Bond) -> Result<()> {
    let list = std::mem::take(&mut sim.neighbor.bondlist);
    let mut comm = std::mem::take(&mut sim.neighbor.comm);
    let mut terms = std::mem::take(&mut sim.neighbor.bond_terms);
    let r = bonds_in(sim, bond, &list, &mut comm, &mut terms);
    sim.neighbor.bondlist = list;
    sim.neighbor.comm = comm;
    sim.neighbor.bond_terms = terms;
    r
}

/// [`bonds`] with the list, ghosts and scratch taken out of `sim`. As in LAMMPS's
/// Verlet, the ghost partners' `forward_comm()` and the `reverse_comm()` of their
/// forces are charged to the Comm section, the loop over the bonds to Bond.
fn bonds_in(
    sim: &mut Sim,
    bond: &dyn crate::styles::bond::Bond,
    list: &[BondEntry],
    comm: &mut super::comm::Comm,
    terms: &mut Vec<Option<(Vec3, f64, f64)>>,
) -> Result<()> {
    use crate::engine::timer::Section;
    let nlocal = sim.atoms.len();
    let Some(ghosts) = comm.bond_ghosts(list, nlocal) else {
        bail!("Bond list is out of date at step {}", sim.update.ntimestep);
    };
    let uses_ghosts = !ghosts.need.is_empty();
    if uses_ghosts {
        // forward_comm(): the partners' positions follow their sources
        sim.timer.stamp_to(Section::Bond);
        comm.forward_bonds(&sim.atoms, &sim.domain);
        sim.timer.stamp_to(Section::Comm);
    }
    let super::comm::Comm {
        x: gx,
        owner,
        bonds,
        ..
    } = &mut *comm;
    let fg: &mut [Vec3] = match bonds {
        Some(g) => &mut g.fg,
        None => &mut [],
    };
    let vflag_atom = sim.force.vflag_atom;
    let mut job = BondJob {
        list,
        nlocal,
        x: &sim.atoms.x,
        gx: gx.as_slice(),
        f: &mut sim.atoms.f,
        fg,
        owner: owner.as_slice(),
        vatom: vflag_atom.then_some(&mut sim.force.vatom_bond[..]),
        virial: sim.force.evflag,
        ends: &sim.neighbor.bond_ends,
        terms,
        energy: 0.0,
        v: [0.0; 6],
    };
    bond.compute(&mut job);
    let (ebond, v) = (job.energy, job.v);
    if sim.force.evflag {
        for k in 0..6 {
            sim.force.virial[k] += v[k];
        }
    }
    if uses_ghosts {
        // reverse_comm(): ghost forces back to their owners, LAMMPS's order
        sim.timer.stamp_to(Section::Bond);
        comm.reverse_bonds(&mut sim.atoms.f);
        sim.timer.stamp_to(Section::Comm);
    }
    sim.force.eng_bond = ebond;
    if !ebond.is_finite() {
        bail!(
            "Non-numeric bond energy at step {} - simulation unstable",
            sim.update.ntimestep
        );
    }
    Ok(())
}

/// One bond compute in progress: the list, positions and forces of owned atoms and
/// ghosts, and the energy and virial summed so far. A bond style runs it with
/// [`BondJob::run`] and its own per-bond kernel (see [`crate::styles::bond::Bond::compute`]).
pub struct BondJob<'a> {
    list: &'a [BondEntry],
    nlocal: usize,
    x: &'a [Vec3],
    gx: &'a [Vec3],
    f: &'a mut [Vec3],
    /// Forces on ghosts (reverse-communicated after the loop).
    fg: &'a mut [Vec3],
    /// The owned atom each ghost is an image of (for the per-atom virial).
    owner: &'a [usize],
    /// Per-atom bond virials, on steps that tally them.
    vatom: Option<&'a mut [[f64; 6]]>,
    /// Tally the global virial (LAMMPS's vflag): on steps whose output needs it.
    virial: bool,
    ends: &'a super::neighbor::BondEnds,
    /// Per-bond terms of the parallel path.
    terms: &'a mut Vec<Option<(Vec3, f64, f64)>>,
    energy: f64,
    v: [f64; 6],
}

impl BondJob<'_> {
    /// The loop over the bonds with `kernel(btype, rsq) -> (energy, fbond)`: for each
    /// bond `del = x_i - x_j`, `f_i += del * fbond`, `f_j -= del * fbond` (a ghost's
    /// force to the ghost), in list order; the energy summed in list order (every
    /// step, for the finite-energy check), the virial on steps that tally it.
    ///
    /// With many bonds and threads the terms are computed in parallel, each bond on
    /// its own, and then summed as the serial loop does (or, without ghost partners
    /// and per-atom virials, each atom's forces gathered in list order, atom by atom
    /// in parallel): the result is that of one loop for any thread count.
    #[inline(always)]
    pub fn run<K: Fn(usize, f64) -> (f64, f64) + Sync>(&mut self, kernel: K) {
        self.run_blocks(|blk: &mut BondBlock| {
            for n in 0..blk.len {
                (blk.energy[n], blk.fbond[n]) = kernel(blk.typ[n], blk.rsq[n]);
            }
        })
    }

    /// [`BondJob::run`] with a kernel for a block of up to [`BOND_BLOCK`] bonds at a
    /// time (`block_kernel` sets `energy[..len]` and `fbond[..len]` from `typ` and
    /// `rsq`), so that a style can compute a block in one vectorisable loop.
    #[inline(always)]
    pub fn run_blocks<K: Fn(&mut BondBlock) + Sync>(&mut self, block_kernel: K) {
        let (x, gx, nlocal) = (self.x, self.gx, self.nlocal);
        // a block's separations, then its kernel (its bonds are independent, so their
        // square roots and divisions overlap), then its terms
        let fill = |block: &[BondEntry], blk: &mut BondBlock| {
            blk.len = block.len();
            for (n, b) in block.iter().enumerate() {
                let xj = if b.j < nlocal {
                    x[b.j]
                } else {
                    gx[b.j - nlocal]
                };
                let del = x[b.i] - xj;
                (blk.del[n], blk.rsq[n], blk.typ[n]) = (del, del.norm_squared(), b.btype);
            }
            block_kernel(blk);
        };
        if self.list.len() < PAR_BONDS || rayon::current_num_threads() <= 1 {
            let mut blk = BondBlock::default();
            let list = self.list;
            for block in list.chunks(BOND_BLOCK) {
                fill(block, &mut blk);
                self.list = block;
                self.sums(&&blk);
            }
            self.list = list;
            return;
        }
        use rayon::prelude::*;
        let mut terms = std::mem::take(self.terms);
        terms.clear();
        terms.resize(self.list.len(), None);
        self.list
            .par_chunks(BOND_BLOCK)
            .zip(terms.par_chunks_mut(BOND_BLOCK))
            .with_min_len(PAR_BONDS / 4 / BOND_BLOCK)
            .for_each_init(BondBlock::default, |blk, (block, out)| {
                fill(block, blk);
                for (n, t) in out.iter_mut().enumerate() {
                    *t = Some((blk.del[n], blk.fbond[n], blk.energy[n]));
                }
            });
        let ends = self.ends;
        let gather = self.vatom.is_none()
            && self.fg.is_empty()
            && ends.nbonds == self.list.len()
            && ends.nlocal == nlocal;
        if gather {
            // energy and virial summed in list order, each atom's forces in list order
            for (del, fbond, e) in terms.iter().flatten() {
                self.energy += e;
                if self.virial {
                    add_virial(&mut self.v, del, *fbond);
                }
            }
            gather_bond_forces(self.f, ends, &terms);
        } else {
            self.sums(&terms.as_slice());
        }
        *self.terms = terms;
    }

    /// The serial sums over the list of each bond's `(del, fbond, energy)`.
    #[inline(always)]
    fn sums(&mut self, terms: &impl Terms) {
        if self.virial {
            self.sums_with::<true>(terms)
        } else {
            self.sums_with::<false>(terms)
        }
    }

    #[inline(always)]
    fn sums_with<const VIRIAL: bool>(&mut self, terms: &impl Terms) {
        (self.energy, self.v) = sum_bonds::<VIRIAL>(
            (self.energy, self.v),
            self.list,
            self.nlocal,
            self.f,
            self.fg,
            self.vatom.as_deref_mut(),
            self.owner,
            terms,
        );
    }
}

/// The loop of [`BondJob::sums`]: forces of the list's bonds in list order, the
/// energy and (with `VIRIAL`) the virial added in list order to the sums given; per-atom
/// virials into `vatom` when given. (The slices are arguments so that the compiler
/// knows the forces written do not alias the list or the positions read.)
#[inline(never)]
fn sum_bonds<const VIRIAL: bool>(
    (mut ebond, mut v): (f64, [f64; 6]),
    list: &[BondEntry],
    nlocal: usize,
    f: &mut [Vec3],
    fg: &mut [Vec3],
    mut vatom: Option<&mut [[f64; 6]]>,
    owner: &[usize],
    terms: &impl Terms,
) -> (f64, [f64; 6]) {
    for (n, b) in list.iter().enumerate() {
        let (i, j) = (b.i, b.j);
        let (del, fbond, e) = terms.term(n, b);
        let fb = del * fbond;
        f[i] += fb;
        if j < nlocal {
            f[j] -= fb;
        } else {
            fg[j - nlocal] -= fb;
        }
        ebond += e;
        if let Some(vatom) = vatom.as_deref_mut() {
            // LAMMPS's Bond::ev_tally: half to each atom, a ghost's half to its owner
            let jo = if j < nlocal {
                j
            } else {
                owner.get(j - nlocal).copied().unwrap_or(usize::MAX)
            };
            tally_vatom(vatom, i, jo, &del, fbond);
        }
        if VIRIAL {
            add_virial(&mut v, &del, fbond);
        }
    }
    (ebond, v)
}

/// The `(del, fbond, energy)` of bond `n` of the list, `b`.
trait Terms {
    fn term(&self, n: usize, b: &BondEntry) -> (Vec3, f64, f64);
}

/// Bonds per block of [`BondJob::run_blocks`].
pub const BOND_BLOCK: usize = 64;

/// One block of bonds of [`BondJob::run_blocks`]: the first `len` entries are set.
pub struct BondBlock {
    pub len: usize,
    /// Bond types (>= 1) and squared lengths: the kernel's input.
    pub typ: [usize; BOND_BLOCK],
    pub rsq: [f64; BOND_BLOCK],
    /// Force factors and energies: the kernel's output.
    pub fbond: [f64; BOND_BLOCK],
    pub energy: [f64; BOND_BLOCK],
    /// `x_i - x_j` of each bond.
    pub del: [Vec3; BOND_BLOCK],
}

impl Default for BondBlock {
    fn default() -> Self {
        BondBlock {
            len: 0,
            typ: [1; BOND_BLOCK],
            rsq: [0.0; BOND_BLOCK],
            fbond: [0.0; BOND_BLOCK],
            energy: [0.0; BOND_BLOCK],
            del: [Vec3::zeros(); BOND_BLOCK],
        }
    }
}

/// The terms of a block of the serial loop.
impl Terms for &BondBlock {
    #[inline(always)]
    fn term(&self, n: usize, _b: &BondEntry) -> (Vec3, f64, f64) {
        (self.del[n], self.fbond[n], self.energy[n])
    }
}

/// Terms computed before (in parallel); all are `Some`.
impl Terms for &[Option<(Vec3, f64, f64)>] {
    #[inline(always)]
    fn term(&self, n: usize, _b: &BondEntry) -> (Vec3, f64, f64) {
        self[n].unwrap_or((Vec3::zeros(), 0.0, 0.0))
    }
}

/// Half of a bond's virial to each of its atoms `i` and `j` (owned indices; one out of
/// range gets nothing).
fn tally_vatom(vatom: &mut [[f64; 6]], i: usize, j: usize, del: &Vec3, fbond: f64) {
    let va = [
        del.x * del.x * fbond,
        del.y * del.y * fbond,
        del.z * del.z * fbond,
        del.x * del.y * fbond,
        del.x * del.z * fbond,
        del.y * del.z * fbond,
    ];
    for c in 0..6 {
        if let Some(a) = vatom.get_mut(i) {
            a[c] += 0.5 * va[c];
        }
        if let Some(a) = vatom.get_mut(j) {
            a[c] += 0.5 * va[c];
        }
    }
}

/// Add a bond's virial `del del fbond` (xx, yy, zz, xy, xz, yz) to `v`.
#[inline]
fn add_virial(v: &mut [f64; 6], del: &Vec3, fbond: f64) {
    v[0] += del.x * del.x * fbond;
    v[1] += del.y * del.y * fbond;
    v[2] += del.z * del.z * fbond;
    v[3] += del.x * del.y * fbond;
    v[4] += del.x * del.z * fbond;
    v[5] += del.y * del.z * fbond;
}

/// Add each bond's force `del * fbond` to its `i` atom and subtract it from its `j`
/// atom, atom by atom (`ends`: each atom's bonds in list order, so that every atom
/// gets the additions of one loop over the list, in the same order), in parallel
/// over chunks of the atoms with bonds.
fn gather_bond_forces(
    f: &mut [Vec3],
    ends: &super::neighbor::BondEnds,
    terms: &[Option<(Vec3, f64, f64)>],
) {
    use rayon::prelude::*;
    const CH: usize = 1024;
    // chunks of CH atoms with bonds, each with its stretch of f (the atoms ascend)
    let mut parts = Vec::with_capacity(ends.atom.len().div_ceil(CH));
    let mut rest = &mut f[..];
    let mut base = 0usize;
    for (c, atoms) in ends.atom.chunks(CH).enumerate() {
        let hi = atoms[atoms.len() - 1] as usize + 1;
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(hi - base);
        parts.push((c * CH, head, base));
        rest = tail;
        base = hi;
    }
    parts.into_par_iter().for_each(|(k0, fs, base)| {
        let n = CH.min(ends.atom.len() - k0);
        for k in k0..k0 + n {
            let fa = &mut fs[ends.atom[k] as usize - base];
            let (s, e) = (ends.start[k] as usize, ends.start[k + 1] as usize);
            for &x in &ends.ends[s..e] {
                if let Some((del, fbond, _)) = terms[(x / 2) as usize] {
                    if x % 2 == 0 {
                        *fa += del * fbond;
                    } else {
                        *fa -= del * fbond;
                    }
                }
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::neighbor::BondEnds;

    /// Pseudo-random indices below `m` (a 64-bit LCG from `seed`).
    pub(super) fn lcg(mut r: u64) -> impl FnMut(usize) -> usize {
        move |m: usize| {
            r = r
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (r >> 33) as usize % m
        }
    }

    /// The atom-by-atom sums give the bits of one loop over the bond list.
    #[test]
    fn gathered_bond_forces_match_the_list_loop() {
        let n = 3000;
        let mut list = Vec::new();
        let mut next = lcg(12345);
        for k in 0..9000 {
            let i = next(n);
            let mut j = next(n);
            if j == i {
                j = (i + 1) % n;
            }
            list.push(BondEntry {
                i,
                j,
                btype: 1 + k % 2,
            });
        }
        let terms: Vec<Option<(Vec3, f64, f64)>> = (0..list.len())
            .map(|k| {
                let a = k as f64;
                Some((
                    Vec3::new(a.sin(), a.cos(), 0.3 * a.sin()),
                    1.0 / (1.0 + a),
                    a,
                ))
            })
            .collect();
        let f0: Vec<Vec3> = (0..n).map(|i| Vec3::new(i as f64, 1e-3, -2.0)).collect();
        let mut want = f0.clone();
        for (b, t) in list.iter().zip(&terms) {
            let (del, fbond, _) = t.unwrap();
            let f = del * fbond;
            want[b.i] += f;
            want[b.j] -= f;
        }
        let ends = BondEnds::new(&list, n).unwrap();
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut got = f0.clone();
            pool.install(|| gather_bond_forces(&mut got, &ends, &terms));
            assert_eq!(got, want);
        }
        // a ghost partner: no gather
        list.push(BondEntry {
            i: 0,
            j: n,
            btype: 1,
        });
        assert!(BondEnds::new(&list, n).is_none());
    }
}

#[cfg(test)]
mod job_tests {
    use super::*;
    use crate::engine::neighbor::BondEnds;

    /// A bond list over `n` owned atoms and `ng` ghosts (every 7th partner a ghost
    /// when `ng > 0`), positions and starting forces.
    fn scene(n: usize, ng: usize, nb: usize) -> (Vec<BondEntry>, Vec<Vec3>, Vec<Vec3>, Vec<Vec3>) {
        let mut next = super::tests::lcg(987654321);
        let mut list = Vec::new();
        for k in 0..nb {
            let i = next(n);
            let mut j = if ng > 0 && k % 7 == 0 {
                n + next(ng)
            } else {
                next(n)
            };
            if j == i {
                j = (i + 1) % n;
            }
            list.push(BondEntry {
                i,
                j,
                btype: 1 + k % 2,
            });
        }
        let pos = |k: usize| {
            let a = k as f64;
            Vec3::new(a.sin(), (1.3 * a).cos(), 0.1 * a)
        };
        let x = (0..n).map(pos).collect();
        let gx = (n..n + ng).map(pos).collect();
        let f0 = (0..n).map(|i| Vec3::new(i as f64, 1e-3, -2.0)).collect();
        (list, x, gx, f0)
    }

    fn kernel(t: usize, rsq: f64) -> (f64, f64) {
        let (k, r0) = ([0.0, 2.0, 3.5][t], [0.0, 1.0, 0.7][t]);
        let r = rsq.sqrt();
        let dr = r - r0;
        let rk = k * dr;
        (rk * dr, if r > 0.0 { -2.0 * rk / r } else { 0.0 })
    }

    /// One bond compute with `threads` threads: forces, ghost forces, energy, virial
    /// and per-atom virials.
    #[allow(clippy::type_complexity)]
    fn compute(
        threads: usize,
        list: &[BondEntry],
        x: &[Vec3],
        gx: &[Vec3],
        f0: &[Vec3],
        vatom: bool,
    ) -> (Vec<Vec3>, Vec<Vec3>, f64, [f64; 6], Vec<[f64; 6]>) {
        let n = x.len();
        let ends = BondEnds::new(list, n).unwrap_or_default();
        let owner: Vec<usize> = (0..gx.len()).map(|g| g % n).collect();
        let mut f = f0.to_vec();
        let mut fg = vec![Vec3::zeros(); gx.len()];
        let mut va = vec![[0.0; 6]; n];
        let mut terms = Vec::new();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (e, v) = pool.install(|| {
            let mut job = BondJob {
                list,
                nlocal: n,
                x,
                gx,
                f: &mut f,
                fg: &mut fg,
                owner: &owner,
                vatom: vatom.then_some(&mut va[..]),
                virial: true,
                ends: &ends,
                terms: &mut terms,
                energy: 0.0,
                v: [0.0; 6],
            };
            job.run(kernel);
            (job.energy, job.v)
        });
        (f, fg, e, v, va)
    }

    /// The blocks, the parallel terms and the gathered forces give the bits of one
    /// plain loop over the list, for any thread count, with and without ghost
    /// partners and per-atom virials.
    #[test]
    fn bond_job_matches_one_loop_for_any_thread_count() {
        for (ng, vatom) in [(0, false), (0, true), (500, false), (500, true)] {
            let (list, x, gx, f0) = scene(4000, ng, PAR_BONDS + 3000);
            let (mut f, mut fg, mut e, mut v) =
                (f0.clone(), vec![Vec3::zeros(); ng], 0.0, [0.0; 6]);
            for b in &list {
                let xj = if b.j < x.len() {
                    x[b.j]
                } else {
                    gx[b.j - x.len()]
                };
                let del = x[b.i] - xj;
                let (eb, fbond) = kernel(b.btype, del.norm_squared());
                f[b.i] += del * fbond;
                if b.j < x.len() {
                    f[b.j] -= del * fbond;
                } else {
                    fg[b.j - x.len()] -= del * fbond;
                }
                e += eb;
                add_virial(&mut v, &del, fbond);
            }
            let one = compute(1, &list, &x, &gx, &f0, vatom);
            let three = compute(3, &list, &x, &gx, &f0, vatom);
            assert_eq!((&one.0, &one.1, one.2, one.3), (&f, &fg, e, v));
            assert_eq!(one, three);
        }
    }
}
