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
    keep: impl Fn(usize) -> bool,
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
    // bin lookup: key -> range in `order`
    let mut starts: std::collections::HashMap<[i64; 3], (usize, usize)> =
        std::collections::HashMap::new();
    let mut s = 0;
    while s < order.len() {
        let c = coords[order[s]];
        let mut e = s;
        while e < order.len() && coords[order[e]] == c {
            e += 1;
        }
        starts.insert(c, (s, e));
        s = e;
    }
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
    let mut out = Vec::with_capacity(nlocal);
    for i in 0..nlocal {
        let xi = atoms.x[i];
        let ti = atoms.typ[i] as usize;
        let c = coords[i];
        let mut list = Vec::new();
        let store = keep(i);
        let mut counted = 0usize;
        for dz in -sten[2]..=sten[2] {
            for dy in -sten[1]..=sten[1] {
                for dx in -sten[0]..=sten[0] {
                    let key = [c[0] + dx, c[1] + dy, c[2] + dz];
                    let Some(&(s, e)) = starts.get(&key) else {
                        continue;
                    };
                    for &k in &order[s..e] {
                        if k == i {
                            continue;
                        }
                        let j = own(k);
                        let xj = pos(k);
                        let tj = atoms.typ[j] as usize;
                        let cut = cutneighsq
                            .get(ti)
                            .and_then(|r| r.get(tj))
                            .copied()
                            .unwrap_or(0.0);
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
                }
            }
            if list.len() + counted > one {
                crate::bail!("{OVERFLOW}");
            }
        }
        out.push(list);
    }
    Ok(out)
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
