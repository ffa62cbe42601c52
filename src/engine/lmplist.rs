//! A full neighbour list in LAMMPS's exact order (serial): ghosts created in
//! `CommBrick::borders` order ([`super::comm::Comm`]), atoms binned as `NBinStandard`, neighbours of each atom
//! visited in stencil (bin index) order, owned atoms before ghosts within a bin.
//! `create_bonds many` uses it so that bonds are stored in LAMMPS's order (which is the
//! order `write_data` lists them in).

use crate::engine::force::Force;
use crate::system::{Atoms, Domain, Vec3};

/// `NBinStandard` bin coordinates.
pub struct Bins {
    lo: Vec3,
    hi: Vec3,
    nbin: [i64; 3],
    bininv: Vec3,
}

impl Bins {
    /// LAMMPS's bins for the neighbour cutoff `cutneighmax` (binsize = half of it).
    pub fn new(domain: &Domain, cutneighmax: f64) -> Bins {
        let bbox = domain.prd();
        let mut binsize = 0.5 * cutneighmax;
        if binsize == 0.0 {
            binsize = bbox.x;
        }
        let inv = 1.0 / binsize;
        let mut nbin = [1i64; 3];
        let mut bininv = Vec3::zeros();
        for d in 0..3 {
            let mut n = (bbox[d] * inv) as i64;
            if d == 2 && domain.dimension == 2 {
                n = 1;
            }
            nbin[d] = n.max(1);
            bininv[d] = 1.0 / (bbox[d] / nbin[d] as f64);
        }
        Bins {
            lo: domain.boxlo,
            hi: domain.boxhi,
            nbin,
            bininv,
        }
    }

    /// Global bin coordinates of a point (`NBinStandard::coord2bin`).
    pub fn coord(&self, p: &Vec3) -> [i64; 3] {
        let mut c = [0i64; 3];
        for d in 0..3 {
            c[d] = if p[d] >= self.hi[d] {
                ((p[d] - self.hi[d]) * self.bininv[d]) as i64 + self.nbin[d]
            } else if p[d] >= self.lo[d] {
                (((p[d] - self.lo[d]) * self.bininv[d]) as i64).min(self.nbin[d] - 1)
            } else {
                ((p[d] - self.lo[d]) * self.bininv[d]) as i64 - 1
            };
        }
        c
    }
}

/// One full-list neighbour: the owning local atom and the image position.
pub struct FullNeighbor {
    pub j: usize,
    pub x: Vec3,
}

/// The full list in LAMMPS order for every local atom. Pairs are kept when
/// `rsq <= cutneighsq[ti][tj]` and not excluded by special_bonds weights of 0.
/// Only the atoms with `keep(i)` get their neighbours stored (the others an empty
/// list: `create_bonds` needs those of its groups only, so a solid in a large fluid
/// does not hold a full list of the whole box); every atom's count is still checked
/// against `one` (LAMMPS's overflow error).
#[allow(clippy::too_many_arguments)]
pub fn full_list(
    atoms: &Atoms,
    domain: &Domain,
    force: &Force,
    cutneighsq: &[Vec<f64>],
    cutneighmax: f64,
    cutghost: f64,
    one: usize,
    keep: impl Fn(usize) -> bool + Sync,
) -> crate::error::Result<Vec<Vec<FullNeighbor>>> {
    let nlocal = atoms.len();
    let g = super::comm::Comm::borders(atoms, domain, cutghost, false);
    let bins = Bins::new(domain, cutneighmax);
    let nall = nlocal + g.x.len();
    let pos = |k: usize| {
        if k < nlocal {
            atoms.x[k]
        } else {
            g.x[k - nlocal]
        }
    };
    let own = |k: usize| if k < nlocal { k } else { g.owner[k - nlocal] };
    // sort all atoms by (bin z, y, x, index): within a bin, owned atoms (lower
    // indices) come before ghosts, as in LAMMPS's linked bin lists
    let coords: Vec<[i64; 3]> = (0..nall).map(|k| bins.coord(&pos(k))).collect();
    let mut order: Vec<usize> = (0..nall).collect();
    order.sort_by_key(|&k| (coords[k][2], coords[k][1], coords[k][0], k));
    let bins_of = BinIndex::new(&coords, &order);
    let mut sten = [0i64; 3];
    for d in 0..3 {
        let binsize = 1.0 / bins.bininv[d];
        let mut sx = (cutneighmax * bins.bininv[d]) as i64;
        if (sx as f64) * binsize < cutneighmax {
            sx += 1;
        }
        sten[d] = sx;
    }
    if domain.dimension == 2 {
        sten[2] = 0;
    }
    let flags = [
        1u8,
        force.special_flag(1),
        force.special_flag(2),
        force.special_flag(3),
    ];
    let one_atom = |i: usize| -> crate::error::Result<Vec<FullNeighbor>> {
        let xi = atoms.x[i];
        let ti = atoms.typ[i] as usize;
        let c = coords[i];
        let mut list = Vec::new();
        let store = keep(i);
        let stencil = || {
            (-sten[2]..=sten[2]).flat_map(move |dz| {
                (-sten[1]..=sten[1]).flat_map(move |dy| {
                    (-sten[0]..=sten[0]).map(move |dx| [c[0] + dx, c[1] + dy, c[2] + dz])
                })
            })
        };
        // an atom whose list is not stored is only counted against `one`: where its
        // stencil holds no more than `one` other atoms, it cannot overflow
        if !store {
            let candidates: usize = stencil()
                .filter_map(|key| bins_of.get(key))
                .map(|(s, e)| e - s)
                .sum();
            if candidates <= one + 1 {
                return Ok(list);
            }
        }
        let mut counted = 0usize;
        for key in stencil() {
            let Some((s, e)) = bins_of.get(key) else {
                continue;
            };
            for &k in &order[s..e] {
                if k == i {
                    continue;
                }
                let j = own(k);
                let xj = pos(k);
                let tj = atoms.typ[j] as usize;
                let cut = super::neighbor::type_pair_cutsq(cutneighsq, ti, tj);
                if (xi - xj).norm_squared() > cut {
                    continue;
                }
                let lvl = special_level(atoms, i, atoms.tag[j]);
                if flags[lvl] == 0 {
                    continue;
                }
                if store {
                    list.push(FullNeighbor { j, x: xj });
                } else {
                    counted += 1;
                }
            }
            // the counts only grow: checked per bin, the error is the final count's
            if list.len() + counted > one {
                crate::bail!("{OVERFLOW}");
            }
        }
        Ok(list)
    };
    use rayon::prelude::*;
    (0..nlocal).into_par_iter().map(one_atom).collect()
}

/// Where each bin's atoms lie in the bin-sorted order: a dense grid over the bins the
/// atoms (ghosts included) occupy when that grid is not much larger than the atom
/// count, else a hash map (a few atoms spread over a huge box).
enum BinIndex {
    Dense {
        lo: [i64; 3],
        n: [i64; 3],
        ranges: Vec<(usize, usize)>,
    },
    Sparse(std::collections::HashMap<[i64; 3], (usize, usize)>),
}

impl BinIndex {
    /// The index of `order` (atoms sorted by bin), `coords[k]` atom k's bin.
    fn new(coords: &[[i64; 3]], order: &[usize]) -> BinIndex {
        let runs = || {
            let mut s = 0;
            std::iter::from_fn(move || {
                if s >= order.len() {
                    return None;
                }
                let c = coords[order[s]];
                let mut e = s;
                while e < order.len() && coords[order[e]] == c {
                    e += 1;
                }
                let run = (c, s, e);
                s = e;
                Some(run)
            })
        };
        let (mut lo, mut hi) = ([i64::MAX; 3], [i64::MIN; 3]);
        for c in coords {
            for d in 0..3 {
                lo[d] = lo[d].min(c[d]);
                hi[d] = hi[d].max(c[d]);
            }
        }
        let n = [0, 1, 2].map(|d| hi[d].saturating_sub(lo[d]).saturating_add(1).max(1));
        let cells = n[0]
            .checked_mul(n[1])
            .and_then(|v| v.checked_mul(n[2]))
            .and_then(|v| usize::try_from(v).ok());
        match cells {
            Some(cells) if !coords.is_empty() && cells <= 4 * coords.len() + 4096 => {
                let mut ranges = vec![(0, 0); cells];
                for (c, s, e) in runs() {
                    let k = ((c[2] - lo[2]) * n[1] + (c[1] - lo[1])) * n[0] + (c[0] - lo[0]);
                    ranges[k as usize] = (s, e);
                }
                BinIndex::Dense { lo, n, ranges }
            }
            _ => BinIndex::Sparse(runs().map(|(c, s, e)| (c, (s, e))).collect()),
        }
    }

    /// The range of bin `key` in the sorted order (None: no atom there).
    fn get(&self, key: [i64; 3]) -> Option<(usize, usize)> {
        match self {
            BinIndex::Dense { lo, n, ranges } => {
                let mut k = 0i64;
                for d in (0..3).rev() {
                    let o = key[d] - lo[d];
                    if o < 0 || o >= n[d] {
                        return None;
                    }
                    k = k * n[d] + o;
                }
                ranges.get(k as usize).copied().filter(|r| r.1 > r.0)
            }
            BinIndex::Sparse(m) => m.get(&key).copied(),
        }
    }
}

/// LAMMPS's error when one atom has more neighbours than `neigh_modify one` allows.
pub const OVERFLOW: &str = "Neighbor list overflow, boost neigh_modify one";

fn special_level(atoms: &Atoms, i: usize, tag_j: i64) -> usize {
    let Some(sp) = atoms.special.get(i) else {
        return 0;
    };
    let ns = atoms.nspecial[i];
    match sp.iter().position(|&t| t == tag_j) {
        None => 0,
        Some(p) if p < ns[0] => 1,
        Some(p) if p < ns[1] => 2,
        Some(_) => 3,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dense grid and the hash map give every bin the same range, and a bin
    /// outside the atoms' span none.
    #[test]
    fn bin_index_dense_and_sparse_agree() {
        let coords: Vec<[i64; 3]> = (0..200)
            .map(|k| [(k * 7) % 5 - 1, (k * 3) % 4, (k * 11) % 6 - 2])
            .collect();
        let mut order: Vec<usize> = (0..coords.len()).collect();
        order.sort_by_key(|&k| (coords[k][2], coords[k][1], coords[k][0], k));
        let dense = BinIndex::new(&coords, &order);
        assert!(matches!(dense, BinIndex::Dense { .. }));
        let sparse = {
            let mut m = std::collections::HashMap::new();
            let mut s = 0;
            while s < order.len() {
                let c = coords[order[s]];
                let mut e = s;
                while e < order.len() && coords[order[e]] == c {
                    e += 1;
                }
                m.insert(c, (s, e));
                s = e;
            }
            BinIndex::Sparse(m)
        };
        for x in -3..6 {
            for y in -2..6 {
                for z in -4..6 {
                    assert_eq!(dense.get([x, y, z]), sparse.get([x, y, z]), "{x} {y} {z}");
                }
            }
        }
    }

    /// A few atoms spread over a huge span of bins take the hash map (no grid of
    /// that size is allocated).
    #[test]
    fn bin_index_sparse_for_a_huge_span() {
        let coords = vec![[0, 0, 0], [1 << 40, 5, -(1 << 40)], [3, 1 << 50, 2]];
        let order = vec![1, 0, 2];
        let ix = BinIndex::new(&coords, &order);
        assert!(matches!(ix, BinIndex::Sparse(_)));
        assert_eq!(ix.get([0, 0, 0]), Some((1, 2)));
        assert_eq!(ix.get([1, 0, 0]), None);
    }
}
