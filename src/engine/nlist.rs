//! Building the half pair list: periodic images within the ghost cutoff, binning with
//! bins of half the neighbour cutoff, special-pair exclusion.

use super::neighbor::{NeighEntry, NeighList};
use crate::engine::force::Force;
use crate::system::{Atoms, Domain, Vec3};

/// Periodic images ("ghosts") of the local atoms within `cutghost` of the box.
#[derive(Debug, Default)]
pub struct Ghosts {
    /// Owner (local index) of each ghost.
    pub owner: Vec<u32>,
    /// Shift index of each ghost (into `shifts`).
    pub shift: Vec<u16>,
    /// Position of each ghost.
    pub x: Vec<Vec3>,
    /// Shift vectors; index 0 is the zero shift.
    pub shifts: Vec<Vec3>,
    /// Integer image offsets of each shift vector.
    pub offsets: Vec<[i32; 3]>,
}

/// Generate the ghosts. Several images per atom are made when the box is smaller than
/// the ghost cutoff.
pub fn make_ghosts(atoms: &Atoms, domain: &Domain, cutghost: f64) -> Ghosts {
    let prd = domain.prd();
    let mut n = [0i32; 3];
    if cutghost > 0.0 {
        for d in 0..3 {
            if domain.periodic(d) && prd[d] > 0.0 && !(d == 2 && domain.dimension == 2) {
                n[d] = (cutghost / prd[d]).ceil() as i32;
            }
        }
    }
    let mut g = Ghosts {
        shifts: vec![Vec3::zeros()],
        offsets: vec![[0, 0, 0]],
        ..Default::default()
    };
    for sx in -n[0]..=n[0] {
        for sy in -n[1]..=n[1] {
            for sz in -n[2]..=n[2] {
                if sx == 0 && sy == 0 && sz == 0 {
                    continue;
                }
                g.offsets.push([sx, sy, sz]);
                g.shifts.push(Vec3::new(
                    sx as f64 * prd.x,
                    sy as f64 * prd.y,
                    sz as f64 * prd.z,
                ));
            }
        }
    }
    if g.shifts.len() > u16::MAX as usize {
        // absurd cutoff/box ratio: keep the nearest images only
        g.shifts.truncate(u16::MAX as usize);
        g.offsets.truncate(u16::MAX as usize);
    }
    let lo = domain.boxlo.add_scalar(-cutghost);
    let hi = domain.boxhi.add_scalar(cutghost);
    for (i, xi) in atoms.x.iter().enumerate() {
        for (k, s) in g.shifts.iter().enumerate().skip(1) {
            let p = xi + s;
            if (0..3).all(|d| n[d] == 0 || (p[d] >= lo[d] && p[d] < hi[d])) {
                g.owner.push(i as u32);
                g.shift.push(k as u16);
                g.x.push(p);
            }
        }
    }
    g
}

/// True when shift offset `o` is lexicographically positive (first non-zero > 0).
fn positive(o: &[i32; 3]) -> bool {
    for &c in o {
        if c != 0 {
            return c > 0;
        }
    }
    false
}

/// Special level of `tag_j` in atom i's special list (0 when not special).
#[inline]
fn special_level(atoms: &Atoms, i: usize, tag_j: i64) -> usize {
    let sp = match atoms.special.get(i) {
        Some(s) if !s.is_empty() => s,
        _ => return 0,
    };
    let ns = atoms.nspecial[i];
    for (p, &t) in sp.iter().enumerate() {
        if t == tag_j {
            return if p < ns[0] {
                1
            } else if p < ns[1] {
                2
            } else {
                3
            };
        }
    }
    0
}

/// Build the half list. `cutneighsq[ti][tj]` gives the list cutoff per type pair;
/// `cutneighmax` the largest; `ghosts` from [`make_ghosts`].
pub fn build_half(
    atoms: &Atoms,
    domain: &Domain,
    force: &Force,
    cutneighsq: &[Vec<f64>],
    cutneighmax: f64,
    ghosts: &Ghosts,
) -> NeighList {
    build(atoms, domain, force, cutneighsq, cutneighmax, ghosts, false)
}

/// Build a list: half (each pair once) or full (each pair from both sides).
pub fn build(
    atoms: &Atoms,
    domain: &Domain,
    force: &Force,
    cutneighsq: &[Vec<f64>],
    cutneighmax: f64,
    ghosts: &Ghosts,
    full: bool,
) -> NeighList {
    let nlocal = atoms.len();
    let mut list = NeighList {
        offsets: Vec::with_capacity(nlocal + 1),
        entries: Vec::new(),
        shifts: ghosts.shifts.clone(),
    };
    list.offsets.push(0);
    if nlocal == 0 || cutneighmax <= 0.0 {
        list.offsets.resize(nlocal + 1, 0);
        return list;
    }
    let nall = nlocal + ghosts.x.len();
    let pos = |k: usize| -> &Vec3 {
        if k < nlocal {
            &atoms.x[k]
        } else {
            &ghosts.x[k - nlocal]
        }
    };
    // bin geometry over the box extended by the ghost cutoff
    let ext = cutneighmax.max(0.0);
    let mut lo = domain.boxlo.add_scalar(-ext);
    let mut hi = domain.boxhi.add_scalar(ext);
    for k in 0..nall {
        let p = pos(k);
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let mut binsize = 0.5 * cutneighmax;
    let maxbins = (8 * nall).max(1000) as f64;
    let mut nb = [1usize; 3];
    loop {
        let mut total = 1.0;
        for d in 0..3 {
            let e = hi[d] - lo[d];
            nb[d] = ((e / binsize).floor() as usize).max(1);
            total *= nb[d] as f64;
        }
        if total <= maxbins {
            break;
        }
        binsize *= 1.5;
    }
    let bsz: Vec<f64> = (0..3).map(|d| (hi[d] - lo[d]) / nb[d] as f64).collect();
    let binof = |p: &Vec3| -> [usize; 3] {
        let mut c = [0usize; 3];
        for d in 0..3 {
            let v = ((p[d] - lo[d]) / bsz[d]).floor();
            c[d] = if v < 0.0 || !v.is_finite() {
                0
            } else {
                (v as usize).min(nb[d] - 1)
            };
        }
        c
    };
    // Counting sort of all atoms and ghosts by bin, ascending index within a bin, so
    // that the stencil scan reads contiguous memory (same visiting order as a linked
    // list with head insertion in reverse index order).
    let nbins = nb[0] * nb[1] * nb[2];
    let bin_of: Vec<usize> = (0..nall)
        .map(|k| {
            let c = binof(pos(k));
            (c[2] * nb[1] + c[1]) * nb[0] + c[0]
        })
        .collect();
    let mut start = vec![0usize; nbins + 1];
    for &b in &bin_of {
        start[b + 1] += 1;
    }
    for b in 0..nbins {
        start[b + 1] += start[b];
    }
    // binned copies: position, owner index, shift index
    let mut bx_pos = vec![Vec3::zeros(); nall];
    let mut bx_j = vec![0u32; nall];
    let mut bx_sh = vec![0u16; nall];
    {
        let mut fill = start.clone();
        for k in 0..nall {
            let b = bin_of[k];
            let at = fill[b];
            fill[b] += 1;
            bx_pos[at] = *pos(k);
            if k < nlocal {
                bx_j[at] = k as u32;
                bx_sh[at] = 0;
            } else {
                let g = k - nlocal;
                bx_j[at] = ghosts.owner[g];
                bx_sh[at] = ghosts.shift[g];
            }
        }
    }
    let sten: Vec<i64> = (0..3)
        .map(|d| (cutneighmax / bsz[d]).ceil() as i64)
        .collect();
    let flags = [
        1u8,
        force.special_flag(1),
        force.special_flag(2),
        force.special_flag(3),
    ];
    let any_special = atoms.special.iter().any(|s| !s.is_empty());
    // Neighbours of one atom, in bin-stencil order.
    let neighbours_of = |i: usize, out: &mut Vec<NeighEntry>| {
        let xi = atoms.x[i];
        let ti = atoms.typ[i] as usize;
        let cut_row = cutneighsq.get(ti);
        let c = binof(&xi);
        for bz in (c[2] as i64 - sten[2]).max(0)..=(c[2] as i64 + sten[2]).min(nb[2] as i64 - 1) {
            for by in (c[1] as i64 - sten[1]).max(0)..=(c[1] as i64 + sten[1]).min(nb[1] as i64 - 1)
            {
                let row = (bz as usize * nb[1] + by as usize) * nb[0];
                let b0 = row + (c[0] as i64 - sten[0]).max(0) as usize;
                let b1 = row + (c[0] as i64 + sten[0]).min(nb[0] as i64 - 1) as usize;
                // bins b0..=b1 are contiguous in the binned arrays
                for at in start[b0]..start[b1 + 1] {
                    let j = bx_j[at] as usize;
                    let sh = bx_sh[at];
                    let keep = if full {
                        j != i || sh != 0
                    } else if sh == 0 {
                        j > i
                    } else {
                        j > i || (j == i && positive(&ghosts.offsets[sh as usize]))
                    };
                    if !keep {
                        continue;
                    }
                    let rsq = (xi - bx_pos[at]).norm_squared();
                    let tj = atoms.typ[j] as usize;
                    let cut = cut_row.and_then(|r| r.get(tj)).copied().unwrap_or(0.0);
                    if rsq <= cut {
                        let mut lvl = 0usize;
                        if any_special && j != i {
                            lvl = special_level(atoms, i, atoms.tag[j]);
                        }
                        let f = flags[lvl];
                        if f != 0 {
                            out.push(NeighEntry {
                                j: j as u32,
                                shift: sh,
                                special: if f == 2 { lvl as u8 } else { 0 },
                            });
                        }
                    }
                }
            }
        }
    };
    // Parallel over contiguous blocks of atoms; blocks are concatenated in order, so the
    // list is the same for any thread count.
    use rayon::prelude::*;
    const BLOCK: usize = 1024;
    let parts: Vec<(Vec<usize>, Vec<NeighEntry>)> = (0..nlocal.div_ceil(BLOCK))
        .into_par_iter()
        .map(|blk| {
            let lo_i = blk * BLOCK;
            let hi_i = (lo_i + BLOCK).min(nlocal);
            let mut counts = Vec::with_capacity(hi_i - lo_i);
            let mut ents = Vec::new();
            for i in lo_i..hi_i {
                neighbours_of(i, &mut ents);
                counts.push(ents.len());
            }
            (counts, ents)
        })
        .collect();
    let total: usize = parts.iter().map(|p| p.1.len()).sum();
    list.entries.reserve_exact(total);
    for (counts, ents) in parts {
        let base = list.entries.len();
        list.offsets.extend(counts.iter().map(|c| base + c));
        list.entries.extend(ents);
    }
    list
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::atoms::NewAtom;

    fn lattice(n: usize, a: f64) -> (Atoms, Domain) {
        let mut atoms = Atoms::new();
        atoms.set_ntypes(1);
        let mut tag = 0;
        for z in 0..n {
            for y in 0..n {
                for x in 0..n {
                    tag += 1;
                    atoms.push(NewAtom {
                        tag,
                        typ: 1,
                        x: Vec3::new(x as f64 * a, y as f64 * a, z as f64 * a),
                        ..Default::default()
                    });
                }
            }
        }
        let mut d = Domain::default();
        d.boxlo = Vec3::zeros();
        d.boxhi = Vec3::new(n as f64 * a, n as f64 * a, n as f64 * a);
        (atoms, d)
    }

    /// Brute force count of pairs (with all images) within rc.
    fn brute(atoms: &Atoms, d: &Domain, rc: f64) -> usize {
        let p = d.prd();
        let m = (rc / p.x).ceil() as i32 + 1;
        let mut c = 0;
        for i in 0..atoms.len() {
            for j in i..atoms.len() {
                for sx in -m..=m {
                    for sy in -m..=m {
                        for sz in -m..=m {
                            if i == j && (sx, sy, sz) <= (0, 0, 0) {
                                continue;
                            }
                            let s = Vec3::new(sx as f64 * p.x, sy as f64 * p.y, sz as f64 * p.z);
                            if (atoms.x[i] - atoms.x[j] - s).norm_squared() <= rc * rc {
                                c += 1;
                            }
                        }
                    }
                }
            }
        }
        c
    }

    #[test]
    fn half_list_counts_match_brute_force() {
        let force = Force::default();
        for &(n, rc) in &[(4usize, 1.8f64), (2, 1.8), (3, 2.5), (1, 1.5)] {
            let (atoms, d) = lattice(n, 1.0);
            let g = make_ghosts(&atoms, &d, rc);
            let cut = vec![vec![rc * rc; 2]; 2];
            let l = build_half(&atoms, &d, &force, &cut, rc, &g);
            assert_eq!(l.total(), brute(&atoms, &d, rc), "n={n} rc={rc}");
        }
    }
}
