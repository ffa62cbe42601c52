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
    let mut ebond = 0.0;
    let mut v = [0.0f64; 6];
    let list = std::mem::take(&mut sim.neighbor.bondlist);
    let nlocal = sim.atoms.len();
    let vflag_atom = sim.force.vflag_atom;
    let uses_ghosts = list.iter().any(|b| b.j >= nlocal);
    if uses_ghosts {
        // forward_comm(): ghost positions follow their sources
        let mut comm = std::mem::take(&mut sim.neighbor.comm);
        comm.forward(&sim.atoms, &sim.domain);
        sim.neighbor.comm = comm;
    }
    let mut fg = vec![
        Vec3::zeros();
        if uses_ghosts {
            sim.neighbor.comm.nghost()
        } else {
            0
        }
    ];
    // the partner of each bond (the image the bond list picked at the last build,
    // LAMMPS's closest_image among owned + ghost atoms; as in LAMMPS, no minimum-image
    // correction is applied between builds), its separation and force: in parallel,
    // each bond on its own; then the sums below run serially in list order, so the
    // result is that of one loop for any thread count
    let mut terms = std::mem::take(&mut sim.neighbor.bond_terms);
    terms.clear();
    let (x, gx) = (&sim.atoms.x, &sim.neighbor.comm.x);
    let term = |b: &BondEntry| -> Option<(Vec3, f64, f64)> {
        let xj = if b.j < nlocal {
            x[b.j]
        } else {
            *gx.get(b.j - nlocal)?
        };
        let del = x[b.i] - xj;
        let (e, fbond) = bond.single(b.btype, del.norm_squared());
        Some((del, fbond, e))
    };
    if list.len() >= PAR_BONDS && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        list.par_iter()
            .with_min_len(PAR_BONDS / 4)
            .map(term)
            .collect_into_vec(&mut terms);
    } else {
        terms.extend(list.iter().map(term));
    }
    let ends = &sim.neighbor.bond_ends;
    // without per-atom virials and ghost partners: energy and virial summed in list
    // order, each atom's forces in list order, atom by atom in parallel (the sums of
    // the loop below)
    let gather = !vflag_atom
        && !uses_ghosts
        && list.len() >= PAR_BONDS
        && rayon::current_num_threads() > 1
        && ends.nbonds == list.len()
        && ends.nlocal == nlocal
        && terms.iter().all(|t| t.is_some());
    let mut result = Ok(());
    if gather {
        for (del, fbond, e) in terms.iter().flatten() {
            ebond += e;
            add_virial(&mut v, del, *fbond);
        }
        gather_bond_forces(&mut sim.atoms.f, &sim.neighbor.bond_ends, &terms);
    }
    // the loop over the list, unless the forces were gathered
    let serial: &[BondEntry] = if gather { &[] } else { &list };
    for (b, t) in serial.iter().zip(&terms) {
        let Some((del, fbond, e)) = *t else {
            result = Err(crate::err!(
                "Bond list is out of date at step {}",
                sim.update.ntimestep
            ));
            break;
        };
        let f = del * fbond;
        sim.atoms.f[b.i] += f;
        if b.j < nlocal {
            sim.atoms.f[b.j] -= f;
        } else {
            fg[b.j - nlocal] -= f;
        }
        ebond += e;
        if vflag_atom {
            // LAMMPS's Bond::ev_tally: half to each atom, a ghost's half to its owner
            let jo = if b.j < nlocal {
                b.j
            } else {
                sim.neighbor
                    .comm
                    .owner
                    .get(b.j - nlocal)
                    .copied()
                    .unwrap_or(usize::MAX)
            };
            let va = [
                del.x * del.x * fbond,
                del.y * del.y * fbond,
                del.z * del.z * fbond,
                del.x * del.y * fbond,
                del.x * del.z * fbond,
                del.y * del.z * fbond,
            ];
            let vatom = &mut sim.force.vatom_bond;
            for c in 0..6 {
                if let Some(a) = vatom.get_mut(b.i) {
                    a[c] += 0.5 * va[c];
                }
                if let Some(a) = vatom.get_mut(jo) {
                    a[c] += 0.5 * va[c];
                }
            }
        }
        add_virial(&mut v, &del, fbond);
    }
    for k in 0..6 {
        sim.force.virial[k] += v[k];
    }
    if uses_ghosts && result.is_ok() {
        // reverse_comm(): ghost forces back to their owners, LAMMPS's order
        sim.neighbor.comm.reverse(&mut sim.atoms.f, &mut fg);
    }
    sim.neighbor.bondlist = list;
    sim.neighbor.bond_terms = terms;
    sim.force.eng_bond = ebond;
    if result.is_err() {
        return result;
    }
    if !ebond.is_finite() {
        bail!(
            "Non-numeric bond energy at step {} - simulation unstable",
            sim.update.ntimestep
        );
    }
    Ok(())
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
