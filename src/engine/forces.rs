//! One force evaluation in LAMMPS's order: pair compute, then bond compute (molecular
//! atom styles only). Forces are added to `sim.atoms.f` (cleared by the caller).

use crate::bail;
use crate::engine::neighbor::BondEntry;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;

/// Bonds from which the per-bond terms are computed in parallel (below, the work is
/// smaller than the cost of sharing it).
const PAR_BONDS: usize = 4096;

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
        let (x, gx, nlocal) = (self.x, self.gx, self.nlocal);
        let direct = Direct {
            x,
            gx,
            nlocal,
            kernel: &kernel,
        };
        if self.list.len() < PAR_BONDS || rayon::current_num_threads() <= 1 {
            return self.sums(&direct);
        }
        use rayon::prelude::*;
        self.list
            .par_iter()
            .with_min_len(PAR_BONDS / 4)
            .map(|b| Some(direct.term(0, b)))
            .collect_into_vec(self.terms);
        let ends = self.ends;
        let gather = self.vatom.is_none()
            && self.fg.is_empty()
            && ends.nbonds == self.list.len()
            && ends.nlocal == nlocal;
        let terms = std::mem::take(self.terms);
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
/// energy and (with `VIRIAL`) the virial summed in list order from zero; per-atom
/// virials into `vatom` when given. (The slices are arguments so that the compiler
/// knows the forces written do not alias the list or the positions read.)
#[inline(never)]
fn sum_bonds<const VIRIAL: bool>(
    list: &[BondEntry],
    nlocal: usize,
    f: &mut [Vec3],
    fg: &mut [Vec3],
    mut vatom: Option<&mut [[f64; 6]]>,
    owner: &[usize],
    terms: &impl Terms,
) -> (f64, [f64; 6]) {
    let (mut ebond, mut v) = (0.0, [0.0f64; 6]);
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

/// Terms computed from the positions: `del = x_i - x_j` (a ghost partner's position
/// from `gx`) and `kernel(btype, |del|^2) -> (energy, fbond)`.
struct Direct<'a, K> {
    x: &'a [Vec3],
    gx: &'a [Vec3],
    nlocal: usize,
    kernel: &'a K,
}

impl<K: Fn(usize, f64) -> (f64, f64)> Terms for Direct<'_, K> {
    #[inline(always)]
    fn term(&self, _n: usize, b: &BondEntry) -> (Vec3, f64, f64) {
        let xj = if b.j < self.nlocal {
            self.x[b.j]
        } else {
            self.gx[b.j - self.nlocal]
        };
        let del = self.x[b.i] - xj;
        let (e, fbond) = (self.kernel)(b.btype, del.norm_squared());
        (del, fbond, e)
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

    /// The atom-by-atom sums give the bits of one loop over the bond list.
    #[test]
    fn gathered_bond_forces_match_the_list_loop() {
        let n = 3000;
        let mut list = Vec::new();
        let mut r = 12345u64;
        let mut next = |m: usize| {
            r = r
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (r >> 33) as usize % m
        };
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
