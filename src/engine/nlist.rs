//! Building the half pair list: periodic images within the ghost cutoff, binning with
//! bins of the neighbour cutoff, special-pair exclusion.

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
    // an atom farther than the ghost cutoff (and a margin) from every periodic face
    // has no image inside the ghost region
    let margin = cutghost * (1.0 + 1e-9);
    let inner = |p: &Vec3| {
        (0..3).all(|d| {
            n[d] == 0 || (p[d] >= domain.boxlo[d] + margin && p[d] < domain.boxhi[d] - margin)
        })
    };
    // parallel over chunks of atoms, concatenated in atom order
    use rayon::prelude::*;
    const CH: usize = 4096;
    let shifts = &g.shifts;
    let parts: Vec<Vec<(u32, u16, Vec3)>> = atoms
        .x
        .par_chunks(CH)
        .enumerate()
        .map(|(c, xs)| {
            let mut out = Vec::new();
            for (o, xi) in xs.iter().enumerate() {
                if n[0] + n[1] + n[2] > 0 && shifts.len() > 1 && inner(xi) {
                    continue;
                }
                for (k, s) in shifts.iter().enumerate().skip(1) {
                    let p = xi + s;
                    if (0..3).all(|d| n[d] == 0 || (p[d] >= lo[d] && p[d] < hi[d])) {
                        out.push(((c * CH + o) as u32, k as u16, p));
                    }
                }
            }
            out
        })
        .collect();
    let total: usize = parts.iter().map(|p| p.len()).sum();
    g.owner.reserve(total);
    g.shift.reserve(total);
    g.x.reserve(total);
    for (owner, shift, p) in parts.into_iter().flatten() {
        g.owner.push(owner);
        g.shift.push(shift);
        g.x.push(p);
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
/// `cutneighmax` the largest; `ghosts` from [`make_ghosts`]; `reuse` a list whose
/// buffers are refilled (the previous one, or an empty list).
///
/// Owned atoms and ghosts are binned separately (bins of the cutoff, each
/// bin's atoms contiguous). A pair of two owned atoms is listed under the one that
/// comes first in bin order, so each atom scans only the upper half of its stencil;
/// a pair with an image is listed under the lower index (an atom and its own image:
/// under the positive shift), scanning the ghosts of the whole stencil.
pub fn build_half(
    atoms: &Atoms,
    domain: &Domain,
    force: &Force,
    exclude: &super::neighbor::Exclusions,
    cutneighsq: &[Vec<f64>],
    cutneighmax: f64,
    ghosts: &Ghosts,
    one: usize,
    reuse: NeighList,
) -> crate::error::Result<NeighList> {
    let nlocal = atoms.len();
    // the previous list's buffers are refilled (no fresh allocation per build)
    let mut list = reuse;
    static BUILDS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    list.stamp = BUILDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    list.offsets.clear();
    list.entries.clear();
    list.shifts.clear();
    list.shifts.extend_from_slice(&ghosts.shifts);
    list.offsets.push(0);
    if nlocal == 0 || cutneighmax <= 0.0 {
        list.segments.clear();
        list.offsets.resize(nlocal + 1, 0);
        return Ok(list);
    }
    // the list holds atom indices in 32 bits
    if nlocal >= u32::MAX as usize || ghosts.x.len() >= u32::MAX as usize {
        crate::bail!(
            "Too many atoms for the neighbor list ({} owned, {} images)",
            nlocal,
            ghosts.x.len()
        );
    }
    let grid = Grid::new(domain, cutneighmax, &atoms.x, &ghosts.x);
    let typ = &atoms.typ;
    let loc = Binned::new(&grid, &atoms.x, |k| (k as u32, 0, typ[k]));
    let gho = Binned::new(&grid, &ghosts.x, |g| {
        let o = ghosts.owner[g];
        (o, ghosts.shift[g], typ[o as usize])
    });
    // binned position of each owned atom
    let mut slot = vec![0u32; nlocal];
    for (at, &j) in loc.j.iter().enumerate() {
        slot[j as usize] = at as u32;
    }
    let flags = [
        1u8,
        force.special_flag(1),
        force.special_flag(2),
        force.special_flag(3),
    ];
    let any_special = atoms.special.iter().any(|s| !s.is_empty());
    let excluding = exclude.any();
    // the one list cutoff when every type pair has the same
    let ntypes = cutneighsq.len().saturating_sub(1);
    // per type ti: the one list cutoff of ti with every type, when the row has one
    // (a fluid type beside a solid type of shorter reach still scans the plain way)
    // (only the types some atom has count: a type pair set to `none` with a type
    // that has no atoms, e.g. a gas type of a deck filled with liquid, cannot make
    // or lose a pair; ghosts are images of owned atoms, so they have the same types)
    let mut present = vec![false; ntypes + 1];
    for &t in typ {
        if let Some(p) = present.get_mut(t as usize) {
            *p = true;
        }
    }
    let uniform: Vec<Option<f64>> = (0..=ntypes)
        .map(|a| {
            let row = cutneighsq.get(a)?;
            let mut types = (1..=ntypes).filter(|&b| present[b]);
            let c = *row.get(types.next()?)?;
            (a >= 1 && types.all(|b| row.get(b) == Some(&c))).then_some(c)
        })
        .collect();
    let (nb, sten) = (grid.nb, grid.sten);
    // Stencil pruning by bin-to-bin distance (as LAMMPS's stencils): for the row at
    // bin offsets (dy, dz), how many bins along x can hold a point within the cutoff
    // (-1: none). Only candidates that cannot be listed are left out, so the list and
    // its order are the same as with the whole stencil.
    let reach: Vec<i64> = {
        let cutsq = cutneighmax * cutneighmax * (1.0 + 1e-9);
        let gap = |k: i64, b: f64| (k.abs() - 1).max(0) as f64 * b;
        let mut v = Vec::with_capacity(((2 * sten[1] + 1) * (2 * sten[2] + 1)) as usize);
        for dz in -sten[2]..=sten[2] {
            for dy in -sten[1]..=sten[1] {
                let (gy, gz) = (gap(dy, grid.bsz[1]), gap(dz, grid.bsz[2]));
                let r2 = gy * gy + gz * gz;
                v.push(if r2 > cutsq {
                    -1
                } else {
                    (((cutsq - r2).sqrt() / grid.bsz[0]).floor() as i64 + 1).min(sten[0])
                });
            }
        }
        v
    };
    let periodic = [
        domain.periodic(0),
        domain.periodic(1),
        domain.periodic(2) && domain.dimension == 3,
    ];
    // Points `from..to` of `bins` that lie within the cutoff of i, appended to `out`
    // (with `skip`: the ghosts that are not i's to list).
    let scan = |i: usize,
                xi: &Vec3,
                bins: &Binned,
                from: usize,
                to: usize,
                ghosts_of_i: bool,
                out: &mut Vec<NeighEntry>| {
        if from >= to {
            return;
        }
        let cut_row = cutneighsq
            .get(typ[i] as usize)
            .map(|r| &r[..])
            .unwrap_or(&[]);
        for at in from..to {
            let j = bins.j[at];
            let sh = bins.sh[at];
            if ghosts_of_i {
                // an image pair is listed under the lower index (an atom and its own
                // image: under the positive shift)
                let keep =
                    j as usize > i || (j as usize == i && positive(&ghosts.offsets[sh as usize]));
                if !keep {
                    continue;
                }
            }
            let (dx, dy, dz) = (xi.x - bins.x[at], xi.y - bins.y[at], xi.z - bins.z[at]);
            let rsq = dx * dx + dy * dy + dz * dz;
            let cut = cut_row.get(bins.t[at] as usize).copied().unwrap_or(0.0);
            if rsq <= cut {
                if excluding && exclude.excluded(atoms, i, j as usize) {
                    continue;
                }
                let lvl = if any_special && j as usize != i {
                    special_level(atoms, i, atoms.tag[j as usize])
                } else {
                    0
                };
                let f = flags[lvl];
                if f != 0 {
                    out.push(NeighEntry {
                        j,
                        shift: sh,
                        special: if f == 2 { lvl as u8 } else { 0 },
                    });
                }
            }
        }
    };
    // Shifts whose image of an atom is listed under the atom itself.
    let pos_shift: Vec<bool> = ghosts.offsets.iter().map(positive).collect();
    // The neighbours of one atom: owned atoms of the upper half stencil, then ghosts
    // of the whole stencil, row by row (a row's bins are contiguous).
    let neighbours_of = |i: usize, out: &mut Vec<NeighEntry>| {
        // the plain scan also serves an atom without special neighbours when others
        // have some (a fluid around a bonded solid): the special lists are
        // symmetric, so none of its pairs is special
        let fast = uniform
            .get(typ[i] as usize)
            .copied()
            .flatten()
            .filter(|_| !excluding && (!any_special || atoms.special[i].is_empty()));
        let xi = atoms.x[i];
        let c = grid.coord(&xi);
        let z0 = (c[2] as i64 - sten[2]).max(0) as usize;
        let z1 = (c[2] as i64 + sten[2]).min(nb[2] as i64 - 1) as usize;
        let y0 = (c[1] as i64 - sten[1]).max(0) as usize;
        let y1 = (c[1] as i64 + sten[1]).min(nb[1] as i64 - 1) as usize;
        // the x bins of row (by, bz) that can hold a point within the cutoff
        let xs = |by: usize, bz: usize| {
            let dy = by as i64 - c[1] as i64 + sten[1];
            let dz = bz as i64 - c[2] as i64 + sten[2];
            let r = reach[(dz * (2 * sten[1] + 1) + dy) as usize];
            (r >= 0).then(|| {
                let x0 = (c[0] as i64 - r).max(0) as usize;
                let x1 = (c[0] as i64 + r).min(nb[0] as i64 - 1) as usize;
                (x0, x1)
            })
        };
        // owned atoms: i's row after i, then the rows after i's row
        for bz in c[2]..=z1 {
            let ylo = if bz == c[2] { c[1] } else { y0 };
            for by in ylo..=y1 {
                let Some((x0, x1)) = xs(by, bz) else { continue };
                let row = (bz * nb[1] + by) * nb[0];
                let from = if (bz, by) == (c[2], c[1]) {
                    slot[i] as usize + 1
                } else {
                    loc.start[row + x0]
                };
                let to = loc.start[row + x1 + 1];
                match fast {
                    Some(cut) => scan_uniform(&xi, &loc, from, to, cut, out),
                    None => scan(i, &xi, &loc, from, to, false, out),
                }
            }
        }
        // ghosts lie outside the box in a periodic dimension: none is within the
        // cutoff of an atom farther than that from every periodic face
        let near_face = (0..3).any(|d| {
            periodic[d]
                && (xi[d] - domain.boxlo[d] <= cutneighmax
                    || domain.boxhi[d] - xi[d] <= cutneighmax)
        });
        if !near_face || gho.j.is_empty() {
            return;
        }
        for bz in z0..=z1 {
            for by in y0..=y1 {
                let Some((x0, x1)) = xs(by, bz) else { continue };
                let row = (bz * nb[1] + by) * nb[0];
                let (from, to) = (gho.start[row + x0], gho.start[row + x1 + 1]);
                match fast {
                    Some(cut) => scan_ghosts(i, &xi, &gho, from, to, cut, &pos_shift, out),
                    None => scan(i, &xi, &gho, from, to, true, out),
                }
            }
        }
    };
    // Parallel over contiguous blocks of atoms (the list's storage segments, refilled
    // in place: each block's buffer from the last build is reused and becomes the
    // segment, so every entry is held once); the order of the entries is the same for
    // any thread count.
    use rayon::prelude::*;
    const BLOCK: usize = NeighList::SEGMENT;
    let nblk = nlocal.div_ceil(BLOCK);
    let mut segs = std::mem::take(&mut list.segments);
    segs.resize_with(nblk, Vec::new);
    segs.truncate(nblk);
    // An atom with more than `one` neighbours is LAMMPS's overflow error (and keeps a
    // huge cutoff from filling memory).
    // (per block, the running count after each atom: a block's entries fit in 32
    // bits, as `one` bounds each atom's)
    let counts: Vec<Vec<u32>> = segs
        .par_iter_mut()
        .enumerate()
        .map(|(blk, ents)| {
            let lo_i = blk * BLOCK;
            let hi_i = (lo_i + BLOCK).min(nlocal);
            let mut counts = Vec::with_capacity(hi_i - lo_i);
            ents.clear();
            for i in lo_i..hi_i {
                let before = ents.len();
                neighbours_of(i, ents);
                if ents.len() - before > one || ents.len() > u32::MAX as usize {
                    crate::bail!("{}", super::lmplist::OVERFLOW);
                }
                counts.push(ents.len() as u32);
            }
            // a buffer grown by doubling holds up to twice its entries: give back what
            // is far beyond them (a reused buffer seldom grows again)
            if ents.capacity() > ents.len() + ents.len() / 4 + 64 {
                ents.shrink_to(ents.len() + ents.len() / 16);
            }
            Ok(counts)
        })
        .collect::<crate::error::Result<_>>()?;
    let mut base = 0;
    for (c, ents) in counts.iter().zip(&segs) {
        list.offsets.extend(c.iter().map(|&c| base + c as usize));
        base += ents.len();
    }
    list.entries = Vec::new();
    list.segments = segs;
    Ok(list)
}

/// Bins per cutoff length: bins of half the list cutoff (a stencil of 5 bins a side,
/// its rows pruned by distance, ~40 % fewer candidates than bins of the cutoff) when
/// such a bin holds at least 1.5 atoms on average, else bins of the cutoff (then the
/// per-bin overhead outweighs the candidates saved). Measured with callgrind on
/// tools/bench/ (tools/bench/README.md): -19 % neighbour-build instructions at
/// h = 2.4-2.5 spacings, -4 % at h = 2.0, +19 % at h = 1.5 had it used half bins.
/// `RLMP_NEIGH_BINS` (1 to 4) forces a factor (a benchmark knob).
fn bin_factor(domain: &Domain, natoms: usize, cutneighmax: f64) -> f64 {
    static F: std::sync::OnceLock<Option<f64>> = std::sync::OnceLock::new();
    let forced = *F.get_or_init(|| {
        std::env::var("RLMP_NEIGH_BINS")
            .ok()
            .and_then(|v| v.parse::<f64>().ok())
            .filter(|f| (1.0..=4.0).contains(f))
    });
    if let Some(f) = forced {
        return f;
    }
    let prd = domain.prd();
    let dim = if domain.dimension == 2 { 2 } else { 3 };
    let vol: f64 = (0..dim).map(|d| prd[d]).product();
    let per_bin = natoms as f64 / vol * (0.5 * cutneighmax).powi(dim as i32);
    if per_bin.is_finite() && per_bin >= 1.5 {
        2.0
    } else {
        1.0
    }
}

/// The bin grid: the box extended by the cutoff (and by any atom outside it), bins
/// of at least the cutoff, and the stencil reach in bins.
struct Grid {
    lo: Vec3,
    bsz: [f64; 3],
    nb: [usize; 3],
    sten: [i64; 3],
}

impl Grid {
    fn new(domain: &Domain, cutneighmax: f64, x: &[Vec3], xg: &[Vec3]) -> Grid {
        let ext = cutneighmax.max(0.0);
        let mut lo = domain.boxlo.add_scalar(-ext);
        let mut hi = domain.boxhi.add_scalar(ext);
        use rayon::prelude::*;
        let (lo0, hi0) = (lo, hi);
        let ext_of = |pts: &[Vec3]| {
            pts.par_chunks(8192)
                .map(|c| {
                    let (mut a, mut b) = (lo0, hi0);
                    for p in c {
                        a = a.inf(p);
                        b = b.sup(p);
                    }
                    (a, b)
                })
                .reduce(|| (lo0, hi0), |(a, b), (c, d)| (a.inf(&c), b.sup(&d)))
        };
        for pts in [x, xg] {
            let (a, b) = ext_of(pts);
            lo = lo.inf(&a);
            hi = hi.sup(&b);
        }
        let nall = x.len() + xg.len();
        let mut binsize = cutneighmax / bin_factor(domain, x.len(), cutneighmax);
        if !(binsize > 0.0) {
            // no cutoff: one bin (the loop below would never grow a zero bin size)
            binsize = (0..3).map(|d| hi[d] - lo[d]).fold(1.0, f64::max);
        }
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
        let mut bsz = [0.0; 3];
        let mut sten = [0i64; 3];
        for d in 0..3 {
            bsz[d] = (hi[d] - lo[d]) / nb[d] as f64;
            sten[d] = (cutneighmax / bsz[d]).ceil() as i64;
        }
        Grid { lo, bsz, nb, sten }
    }

    /// Bin coordinates of `p` (clamped to the grid).
    #[inline]
    fn coord(&self, p: &Vec3) -> [usize; 3] {
        let mut c = [0usize; 3];
        for d in 0..3 {
            // truncation is floor here: v < 0 and NaN give 0 (the casts saturate)
            let v = (p[d] - self.lo[d]) / self.bsz[d];
            c[d] = (v as usize).min(self.nb[d] - 1);
        }
        c
    }

    /// Linear bin index of `p`.
    #[inline]
    fn index(&self, p: &Vec3) -> usize {
        let c = self.coord(p);
        (c[2] * self.nb[1] + c[1]) * self.nb[0] + c[0]
    }
}

/// Points sorted by bin (counting sort, ascending input order within a bin), with
/// the owned-atom index, shift and type of each, as structure of arrays.
struct Binned {
    /// `start[b]..start[b+1]` are bin b's points.
    start: Vec<usize>,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    j: Vec<u32>,
    sh: Vec<u16>,
    t: Vec<i32>,
}

impl Binned {
    fn new(grid: &Grid, x: &[Vec3], id: impl Fn(usize) -> (u32, u16, i32)) -> Binned {
        let nbins = grid.nb[0] * grid.nb[1] * grid.nb[2];
        use rayon::prelude::*;
        let bin_of: Vec<usize> = x
            .par_iter()
            .with_min_len(4096)
            .map(|p| grid.index(p))
            .collect();
        let mut start = vec![0usize; nbins + 1];
        for &b in &bin_of {
            start[b + 1] += 1;
        }
        for b in 0..nbins {
            start[b + 1] += start[b];
        }
        let n = x.len();
        let mut out = Binned {
            x: vec![0.0; n],
            y: vec![0.0; n],
            z: vec![0.0; n],
            j: vec![0; n],
            sh: vec![0; n],
            t: vec![0; n],
            start,
        };
        let mut fill = out.start.clone();
        for (k, &b) in bin_of.iter().enumerate() {
            let at = fill[b];
            fill[b] += 1;
            out.x[at] = x[k].x;
            out.y[at] = x[k].y;
            out.z[at] = x[k].z;
            let (j, sh, t) = id(k);
            out.j[at] = j;
            out.sh[at] = sh;
            out.t[at] = t;
        }
        out
    }
}

/// The points `from..to` of `bins` within `cutsq` of `xi`, appended to `out`:
/// the common case (one cutoff, no special pairs, owned atoms), branch-free, four
/// candidates at a time with AVX2.
#[inline(always)]
fn scan_uniform(
    xi: &Vec3,
    bins: &Binned,
    from: usize,
    to: usize,
    cutsq: f64,
    out: &mut Vec<NeighEntry>,
) {
    let to = to
        .min(bins.x.len())
        .min(bins.y.len())
        .min(bins.z.len())
        .min(bins.j.len());
    if from >= to {
        return;
    }
    out.reserve(to - from);
    let m = out.len();
    let base = out.as_mut_ptr();
    #[cfg(target_arch = "x86_64")]
    let m = if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: AVX2 present; from < to <= the lengths of the binned arrays, and
        // `out` has room for to - from more entries
        unsafe { scan_avx2(xi, bins, from, to, cutsq, base, m) }
    } else {
        scan_plain(xi, bins, from, to, cutsq, base, m)
    };
    #[cfg(not(target_arch = "x86_64"))]
    let m = scan_plain(xi, bins, from, to, cutsq, base, m);
    // SAFETY: entries up to m were written
    unsafe { out.set_len(m) };
}

/// [`scan_uniform`]'s loop for candidates `from..to`: writes each candidate at
/// `base + m` and moves `m` on when it is inside the cutoff; returns the new `m`.
#[inline(always)]
fn scan_plain(
    xi: &Vec3,
    bins: &Binned,
    from: usize,
    to: usize,
    cutsq: f64,
    base: *mut NeighEntry,
    mut m: usize,
) -> usize {
    for k in from..to {
        let (dx, dy, dz) = (xi.x - bins.x[k], xi.y - bins.y[k], xi.z - bins.z[k]);
        let rsq = dx * dx + dy * dy + dz * dz;
        let e = NeighEntry {
            j: bins.j[k],
            shift: 0,
            special: 0,
        };
        // SAFETY: the caller reserved room for every candidate
        unsafe { base.add(m).write(e) };
        m += (rsq <= cutsq) as usize;
    }
    m
}

/// [`scan_plain`] four candidates at a time (same arithmetic).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn scan_avx2(
    xi: &Vec3,
    bins: &Binned,
    from: usize,
    to: usize,
    cutsq: f64,
    base: *mut NeighEntry,
    mut m: usize,
) -> usize {
    use std::arch::x86_64::*;
    let (vx, vy, vz) = (
        _mm256_set1_pd(xi.x),
        _mm256_set1_pd(xi.y),
        _mm256_set1_pd(xi.z),
    );
    let vc = _mm256_set1_pd(cutsq);
    let (px, py, pz) = (bins.x.as_ptr(), bins.y.as_ptr(), bins.z.as_ptr());
    let mut k = from;
    while k + 4 <= to {
        let dx = _mm256_sub_pd(vx, _mm256_loadu_pd(px.add(k)));
        let dy = _mm256_sub_pd(vy, _mm256_loadu_pd(py.add(k)));
        let dz = _mm256_sub_pd(vz, _mm256_loadu_pd(pz.add(k)));
        let rsq = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
            _mm256_mul_pd(dz, dz),
        );
        let bits = _mm256_movemask_pd(_mm256_cmp_pd(rsq, vc, _CMP_LE_OQ)) as usize;
        for l in 0..4 {
            let e = NeighEntry {
                j: *bins.j.get_unchecked(k + l),
                shift: 0,
                special: 0,
            };
            base.add(m).write(e);
            m += (bits >> l) & 1;
        }
        k += 4;
    }
    scan_plain(xi, bins, k, to, cutsq, base, m)
}

/// [`scan_uniform`] for ghosts: an image pair is listed under the lower index, an
/// atom and its own image under the positive shift (`pos_shift`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn scan_ghosts(
    i: usize,
    xi: &Vec3,
    bins: &Binned,
    from: usize,
    to: usize,
    cutsq: f64,
    pos_shift: &[bool],
    out: &mut Vec<NeighEntry>,
) {
    if from >= to {
        return;
    }
    out.reserve(to - from);
    let mut m = out.len();
    let base = out.as_mut_ptr();
    for at in from..to {
        let (j, sh) = (bins.j[at], bins.sh[at]);
        let (dx, dy, dz) = (xi.x - bins.x[at], xi.y - bins.y[at], xi.z - bins.z[at]);
        let rsq = dx * dx + dy * dy + dz * dz;
        let mine = (j as usize > i)
            | ((j as usize == i) & pos_shift.get(sh as usize).copied().unwrap_or(false));
        // SAFETY: m < len + (to - from) <= capacity (reserved above)
        unsafe {
            base.add(m).write(NeighEntry {
                j,
                shift: sh,
                special: 0,
            })
        };
        m += (mine & (rsq <= cutsq)) as usize;
    }
    // SAFETY: entries up to m were written above
    unsafe { out.set_len(m) };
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
            let l = build_half(
                &atoms,
                &d,
                &force,
                &Default::default(),
                &cut,
                rc,
                &g,
                2000,
                NeighList::default(),
            )
            .unwrap();
            assert_eq!(l.total(), brute(&atoms, &d, rc), "n={n} rc={rc}");
        }
    }

    #[test]
    fn an_atom_with_more_than_one_neighbours_is_an_overflow_error() {
        let (atoms, d) = lattice(4, 1.0);
        let rc = 2.5;
        let g = make_ghosts(&atoms, &d, rc);
        let cut = vec![vec![rc * rc; 2]; 2];
        let run = |one| {
            build_half(
                &atoms,
                &d,
                &Force::default(),
                &Default::default(),
                &cut,
                rc,
                &g,
                one,
                NeighList::default(),
            )
        };
        let e = run(3).unwrap_err();
        assert!(e.to_string().contains("boost neigh_modify one"), "{e}");
        assert!(run(2000).is_ok());
    }
}
