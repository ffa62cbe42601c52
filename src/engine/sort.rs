//! Spatial sort of atom storage, exactly as LAMMPS's `Atom::sort` (serial): bins of
//! `atom_modify sort` binsize (default half the neighbour cutoff) over the box, bin
//! index `iz*nby*nbx + iy*nbx + ix`, atoms in storage order within a bin.

use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;

/// Sort-bin geometry (LAMMPS's `Atom::setup_sort_bins`).
#[derive(Debug, Clone, PartialEq)]
pub struct SortBins {
    pub lo: Vec3,
    pub nbin: [usize; 3],
    pub bininv: Vec3,
}

/// Bin geometry for the current box, or `None` when there is no bin size (no pair
/// cutoff and no user binsize): the caller disables sorting. More than `INT_MAX`
/// bins is LAMMPS's error.
pub fn sort_bins(sim: &Sim) -> Result<Option<SortBins>> {
    let binsize = if sim.atoms.userbinsize > 0.0 {
        sim.atoms.userbinsize
    } else if sim.neighbor.cutneighmax > 0.0 {
        0.5 * sim.neighbor.cutneighmax
    } else {
        return Ok(None);
    };
    let bininv = 1.0 / binsize;
    let lo = sim.domain.boxlo;
    let prd = sim.domain.prd();
    let mut nbin = [0usize; 3];
    for d in 0..3 {
        let v = prd[d] * bininv;
        nbin[d] = if v.is_finite() && v > 0.0 {
            v as usize
        } else {
            0
        };
    }
    if sim.domain.dimension == 2 {
        nbin[2] = 1;
    }
    for n in nbin.iter_mut() {
        if *n == 0 {
            *n = 1;
        }
    }
    if nbin.iter().map(|&n| n as f64).product::<f64>() > i32::MAX as f64 {
        crate::bail!("Too many atom sorting bins");
    }
    let bininv = Vec3::new(
        nbin[0] as f64 / prd.x,
        nbin[1] as f64 / prd.y,
        nbin[2] as f64 / prd.z,
    );
    Ok(Some(SortBins { lo, nbin, bininv }))
}

/// The permutation LAMMPS's sort applies: `order[k]` is the old index of new atom `k`.
pub fn sort_order(x: &[Vec3], b: &SortBins) -> Vec<usize> {
    let nbins = b.nbin[0] * b.nbin[1] * b.nbin[2];
    let mut bin_of = Vec::with_capacity(x.len());
    for p in x {
        let mut c = [0usize; 3];
        for d in 0..3 {
            // static_cast<int> truncates toward zero; then clamp to [0, n-1]
            let v = (p[d] - b.lo[d]) * b.bininv[d];
            let t = if v.is_finite() { v.trunc() } else { 0.0 };
            c[d] = if t <= 0.0 {
                0
            } else {
                (t as usize).min(b.nbin[d] - 1)
            };
        }
        let ibin = c[2] * b.nbin[1] * b.nbin[0] + c[1] * b.nbin[0] + c[0];
        bin_of.push(ibin);
    }
    if nbins > 4 * x.len() + 1024 {
        // far more bins than atoms (a huge box): a stable sort by bin gives the same
        // order without a per-bin array (LAMMPS's needs gigabytes there)
        let mut order: Vec<usize> = (0..x.len()).collect();
        order.sort_by_key(|&i| bin_of[i]);
        return order;
    }
    let mut count = vec![0usize; nbins + 1];
    for &b in &bin_of {
        count[b + 1] += 1;
    }
    for k in 0..nbins {
        count[k + 1] += count[k];
    }
    let mut order = vec![0usize; x.len()];
    for (i, &b) in bin_of.iter().enumerate() {
        order[count[b]] = i;
        count[b] += 1;
    }
    order
}

/// LAMMPS's `Atom::sort()`: set the next sort step, then permute the atoms (and tell
/// fixes and the pair style) unless there is a single bin.
pub fn sort(sim: &mut Sim) -> Result<()> {
    let freq = sim.atoms.sortfreq;
    if freq <= 0 {
        return Ok(());
    }
    let step = sim.update.ntimestep;
    sim.neighbor.nextsort = (step / freq) * freq + freq;
    let Some(b) = sort_bins(sim)? else {
        return Ok(());
    };
    if b.nbin[0] * b.nbin[1] * b.nbin[2] == 1 {
        return Ok(());
    }
    let order = sort_order(&sim.atoms.x, &b);
    if order.iter().enumerate().all(|(k, &o)| k == o) {
        return Ok(());
    }
    sim.atoms.permute(&order);
    sim.modify.reorder(&order);
    if let Some(p) = sim.force.pair.as_mut() {
        p.reorder(&order);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_bin_major_and_stable() {
        let b = SortBins {
            lo: Vec3::zeros(),
            nbin: [2, 2, 1],
            bininv: Vec3::new(1.0, 1.0, 1.0),
        };
        let x = vec![
            Vec3::new(1.5, 1.5, 0.0),  // bin 3
            Vec3::new(0.5, 0.5, 0.0),  // bin 0
            Vec3::new(1.5, 0.5, 0.0),  // bin 1
            Vec3::new(0.2, 0.1, 0.0),  // bin 0
            Vec3::new(-0.2, 1.7, 0.0), // bin 2 (clamped)
            Vec3::new(9.0, 9.0, 0.0),  // bin 3 (clamped)
        ];
        assert_eq!(sort_order(&x, &b), vec![1, 3, 2, 4, 0, 5]);
        // many more bins than atoms: the same order without a per-bin array
        let wide = SortBins {
            lo: Vec3::zeros(),
            nbin: [2000, 2, 1],
            bininv: Vec3::new(1000.0, 1.0, 1.0),
        };
        let x: Vec<Vec3> = x.iter().map(|p| Vec3::new(p.x * 1e-3, p.y, 0.0)).collect();
        assert_eq!(sort_order(&x, &wide), vec![1, 3, 2, 4, 0, 5]);
    }
}
