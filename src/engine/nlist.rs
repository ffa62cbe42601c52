//! Building the half pair list: periodic images within the ghost cutoff, binning with
//! bins of the neighbour cutoff, one vector scan of the candidates (per-type cutoffs),
//! special-pair exclusion on the candidates inside the cutoff.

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
    // Shifts whose image of an atom is listed under the atom itself.
    let pos_shift: Vec<bool> = ghosts.offsets.iter().map(positive).collect();
    let loc = Binned::new(&grid, &atoms.x, |k| (k as u32, 0, typ[k]), None);
    let gho = Binned::new(
        &grid,
        &ghosts.x,
        |g| {
            let o = ghosts.owner[g];
            (o, ghosts.shift[g], typ[o as usize])
        },
        Some(&pos_shift),
    );
    // binned position of each owned atom
    let mut slot = vec![0u32; nlocal];
    for (at, &e) in loc.e.iter().enumerate() {
        slot[e as u32 as usize] = at as u32;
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
    // (else the scan reads each candidate's cutoff from ti's row of the table below)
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
    // The list cutoffs as one table, `ntypes + 1` per row: a row is a type's cutoffs
    // with every type, read by the candidates' types (`rows_ok`: every atom's type
    // indexes it, so the vector scans may read a row without bounds checks).
    // (rows of at most 8 are padded to 8 with zeros: one vector register each)
    let width = if ntypes < 8 { 8 } else { ntypes + 1 };
    let table: Vec<f64> = (0..=ntypes)
        .flat_map(|a| (0..width).map(move |b| super::neighbor::type_pair_cutsq(cutneighsq, a, b)))
        .collect();
    let rows_ok = typ.iter().all(|&t| t >= 0 && (t as usize) <= ntypes);
    let kernel = if rows_ok {
        Kernel::detect()
    } else {
        Kernel::Plain
    };
    // Drops the entries `from..` of `out` that are not i's pairs (an excluded pair,
    // a special pair of weight 0) and marks the special pairs of fractional weight,
    // keeping the order (the cutoff test comes first, as in LAMMPS's builds).
    // (a bitmap of i's special tags, by their low 10 bits, passes over most of the
    // candidates without searching i's special list: a tag not in the map is not
    // special)
    let filter = |i: usize, out: &mut Vec<NeighEntry>, from: usize| {
        let mut map = [0u64; 16];
        for &t in atoms.special.get(i).map_or(&[][..], |s| &s[..]) {
            map[(t as usize >> 6) & 15] |= 1 << (t & 63);
        }
        let maybe = |t: i64| map[(t as usize >> 6) & 15] >> (t & 63) & 1 != 0;
        let mut m = from;
        for k in from..out.len() {
            let mut e = out[k];
            let j = e.j as usize;
            if excluding && exclude.excluded(atoms, i, j) {
                continue;
            }
            let lvl = if any_special && j != i && maybe(atoms.tag[j]) {
                special_level(atoms, i, atoms.tag[j])
            } else {
                0
            };
            let f = flags[lvl];
            if f != 0 {
                e.special = if f == 2 { lvl as u8 } else { 0 };
                out[m] = e;
                m += 1;
            }
        }
        out.truncate(m);
    };
    // The neighbours of one atom: owned atoms of the upper half stencil, then ghosts
    // of the whole stencil, row by row (a row's bins are contiguous): the candidates
    // within the cutoff of their type pair, then (for an atom with special neighbours
    // or under neigh_modify exclude) without the pairs that are not listed.
    let neighbours_of = |i: usize, out: &mut Vec<NeighEntry>, spans: &mut [(usize, usize); 32]| {
        let ti = (typ[i].max(0) as usize).min(ntypes);
        // one cutoff for all candidates, or the row read by their types
        let cut = match uniform.get(ti).copied().flatten() {
            Some(c) => Cut::One(c),
            None => Cut::Row(&table[ti * width..(ti + 1) * width]),
        };
        // an atom without special neighbours has no special pair, as the special
        // lists are symmetric (a fluid atom around a bonded solid)
        let filtered = excluding || (any_special && !atoms.special[i].is_empty());
        let first = out.len();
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
        // the rows' candidates, scanned in batches of up to 32 rows (`spans`: the
        // caller's scratch)
        let mut ns = 0;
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
                if to > from {
                    if ns == spans.len() {
                        kernel.scan(&xi, &loc, spans, cut, None, out);
                        ns = 0;
                    }
                    spans[ns] = (from, to);
                    ns += 1;
                }
            }
        }
        kernel.scan(&xi, &loc, &mut spans[..ns], cut, None, out);
        ns = 0;
        // ghosts lie outside the box in a periodic dimension: none is within the
        // cutoff of an atom farther than that from every periodic face
        let near_face = (0..3).any(|d| {
            periodic[d]
                && (xi[d] - domain.boxlo[d] <= cutneighmax
                    || domain.boxhi[d] - xi[d] <= cutneighmax)
        });
        if near_face && gho.n > 0 {
            for bz in z0..=z1 {
                for by in y0..=y1 {
                    let Some((x0, x1)) = xs(by, bz) else { continue };
                    let row = (bz * nb[1] + by) * nb[0];
                    let (from, to) = (gho.start[row + x0], gho.start[row + x1 + 1]);
                    if to > from {
                        if ns == spans.len() {
                            kernel.scan(&xi, &gho, spans, cut, Some(i), out);
                            ns = 0;
                        }
                        spans[ns] = (from, to);
                        ns += 1;
                    }
                }
            }
            kernel.scan(&xi, &gho, &mut spans[..ns], cut, Some(i), out);
        }
        if filtered {
            filter(i, out, first);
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
            let mut spans = [(0, 0); 32];
            for i in lo_i..hi_i {
                let before = ents.len();
                neighbours_of(i, ents, &mut spans);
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
/// the list entry (owned-atom index and shift) and type of each, as structure of
/// arrays.
struct Binned {
    /// Number of points: every array below (but `start`, and `key` where empty)
    /// has this length.
    n: usize,
    /// `start[b]..start[b+1]` are bin b's points.
    start: Vec<usize>,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    /// The point's list entry packed as `j | shift << 32` (see [`PACKED_ENTRY`]).
    e: Vec<u64>,
    t: Vec<i32>,
    /// Ghosts only (else empty): `2 j + 1` where the shift is positive, else `2 j`:
    /// the ghost is atom i's to list (an image pair under the lower index, an atom
    /// and its own image under the positive shift) exactly when its key is above
    /// `2 i`.
    key: Vec<i64>,
}

impl Binned {
    /// The points `x` binned; `id(k)`: point k's owned atom, shift and type;
    /// `pos_shift` (ghosts) gives the keys, by shift.
    fn new(
        grid: &Grid,
        x: &[Vec3],
        id: impl Fn(usize) -> (u32, u16, i32),
        pos_shift: Option<&[bool]>,
    ) -> Binned {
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
            n,
            x: vec![0.0; n],
            y: vec![0.0; n],
            z: vec![0.0; n],
            e: vec![0; n],
            t: vec![0; n],
            key: vec![0; if pos_shift.is_some() { n } else { 0 }],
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
            out.e[at] = j as u64 | (sh as u64) << 32;
            out.t[at] = t;
            if let Some(pos) = pos_shift {
                let p = pos.get(sh as usize).copied().unwrap_or(false);
                out.key[at] = 2 * j as i64 + p as i64;
            }
        }
        out
    }
}

/// The list cutoff² of i's candidates: one for all, or i's row of the cutoff table
/// read by each candidate's type.
#[derive(Clone, Copy)]
enum Cut<'a> {
    One(f64),
    Row(&'a [f64]),
}

impl Cut<'_> {
    /// The cutoff² with a candidate of type `t` (0 beyond the row: no pair).
    #[inline(always)]
    fn of(self, t: i32) -> f64 {
        match self {
            Cut::One(c) => c,
            Cut::Row(r) => r.get(t as usize).copied().unwrap_or(0.0),
        }
    }
}

/// Which candidate scan runs (chosen once per build): the vector scans write the
/// candidates within the cutoff packed, eight or four at a time, as 8-byte entries.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kernel {
    Plain,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

/// Whether a [`NeighEntry`] is the 8 bytes `j | shift << 32 | special << 48`
/// (little-endian), so that the vector scans may write entries as 64-bit integers.
const PACKED_ENTRY: bool = std::mem::size_of::<NeighEntry>() == 8
    && std::mem::offset_of!(NeighEntry, j) == 0
    && std::mem::offset_of!(NeighEntry, shift) == 4
    && std::mem::offset_of!(NeighEntry, special) == 6
    && cfg!(target_endian = "little");

impl Kernel {
    /// The widest scan this CPU runs (`RLMP_NEIGH_SIMD=plain|avx2|avx512` picks one:
    /// a benchmark and test knob; one the CPU lacks falls back).
    fn detect() -> Kernel {
        static K: std::sync::OnceLock<Kernel> = std::sync::OnceLock::new();
        *K.get_or_init(|| {
            let want = std::env::var("RLMP_NEIGH_SIMD").ok();
            if !PACKED_ENTRY || want.as_deref() == Some("plain") {
                return Kernel::Plain;
            }
            #[cfg(target_arch = "x86_64")]
            {
                let popcnt = std::arch::is_x86_feature_detected!("popcnt");
                if want.as_deref() != Some("avx2")
                    && popcnt
                    && std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                {
                    return Kernel::Avx512;
                }
                if popcnt && std::arch::is_x86_feature_detected!("avx2") {
                    return Kernel::Avx2;
                }
            }
            Kernel::Plain
        })
    }

    /// Appends to `out` the points of `spans` (ranges of `bins`, in turn) within
    /// the cutoff of `xi`, in their order (their packed entries). `ghosts_of`: the
    /// points are ghosts, and only those that are atom i's to list are (`2 i`: see
    /// [`Binned::key`]). With `Cut::Row` every point's type indexes the row (checked
    /// by the caller for the vector scans).
    #[inline]
    fn scan(
        self,
        xi: &Vec3,
        bins: &Binned,
        spans: &mut [(usize, usize)],
        cut: Cut,
        ghosts_of: Option<usize>,
        out: &mut Vec<NeighEntry>,
    ) {
        let n = if ghosts_of.is_some() {
            bins.n.min(bins.key.len())
        } else {
            bins.n
        };
        let mut total = 0;
        for s in spans.iter_mut() {
            s.1 = s.1.min(n);
            s.0 = s.0.min(s.1);
            total += s.1 - s.0;
        }
        if total == 0 {
            return;
        }
        // the vector scans store whole vectors: room for 8 past the last candidate
        out.reserve(total + 8);
        let m = out.len();
        let base = out.as_mut_ptr();
        let two_i = ghosts_of.map_or(0, |i| 2 * i as i64);
        let spans = &spans[..];
        // SAFETY: every span lies in the binned arrays (and the keys, for ghosts);
        // `out` has room for their points and 8 more entries; the vector paths run
        // only where detected, with PACKED_ENTRY, and (Cut::Row) with every type
        // indexing the row
        let m = unsafe {
            match (self, cut, ghosts_of.is_some()) {
                (Kernel::Plain, _, false) => {
                    scan_plain::<false>(xi, bins, spans, two_i, cut, base, m)
                }
                (Kernel::Plain, _, true) => {
                    scan_plain::<true>(xi, bins, spans, two_i, cut, base, m)
                }
                #[cfg(target_arch = "x86_64")]
                (Kernel::Avx2, Cut::One(c), false) => {
                    scan_avx2::<false, false>(xi, bins, spans, two_i, c, &[], base, m)
                }
                #[cfg(target_arch = "x86_64")]
                (Kernel::Avx2, Cut::Row(r), false) => {
                    scan_avx2::<true, false>(xi, bins, spans, two_i, 0.0, r, base, m)
                }
                #[cfg(target_arch = "x86_64")]
                (Kernel::Avx2, Cut::One(c), true) => {
                    scan_avx2::<false, true>(xi, bins, spans, two_i, c, &[], base, m)
                }
                #[cfg(target_arch = "x86_64")]
                (Kernel::Avx2, Cut::Row(r), true) => {
                    scan_avx2::<true, true>(xi, bins, spans, two_i, 0.0, r, base, m)
                }
                #[cfg(target_arch = "x86_64")]
                (Kernel::Avx512, Cut::One(c), false) => {
                    scan_avx512::<false, false>(xi, bins, spans, two_i, c, &[], base, m)
                }
                #[cfg(target_arch = "x86_64")]
                (Kernel::Avx512, Cut::Row(r), false) => {
                    scan_avx512::<true, false>(xi, bins, spans, two_i, 0.0, r, base, m)
                }
                #[cfg(target_arch = "x86_64")]
                (Kernel::Avx512, Cut::One(c), true) => {
                    scan_avx512::<false, true>(xi, bins, spans, two_i, c, &[], base, m)
                }
                #[cfg(target_arch = "x86_64")]
                (Kernel::Avx512, Cut::Row(r), true) => {
                    scan_avx512::<true, true>(xi, bins, spans, two_i, 0.0, r, base, m)
                }
            }
        };
        // SAFETY: entries up to m were written
        unsafe { out.set_len(m) };
    }
}

/// [`Kernel::scan`]'s plain loop: writes each candidate of `spans` at `base + m`
/// and moves `m` on when it is a pair (`GHOST`: also when it is i's to list, its key
/// above `two_i`); returns the new `m`.
///
/// # Safety
/// The spans lie in the binned arrays (and keys, with `GHOST`) and `base` has room
/// for `m` plus their points.
#[inline(always)]
unsafe fn scan_plain<const GHOST: bool>(
    xi: &Vec3,
    bins: &Binned,
    spans: &[(usize, usize)],
    two_i: i64,
    cut: Cut,
    base: *mut NeighEntry,
    mut m: usize,
) -> usize {
    for &(from, to) in spans {
        m = scan_plain_one::<GHOST>(xi, bins, (from, to), two_i, cut, base, m);
    }
    m
}

/// [`scan_plain`] for one span.
///
/// # Safety
/// As [`scan_plain`].
#[inline(always)]
unsafe fn scan_plain_one<const GHOST: bool>(
    xi: &Vec3,
    bins: &Binned,
    (from, to): (usize, usize),
    two_i: i64,
    cut: Cut,
    base: *mut NeighEntry,
    mut m: usize,
) -> usize {
    for k in from..to {
        let (dx, dy, dz) = (xi.x - bins.x[k], xi.y - bins.y[k], xi.z - bins.z[k]);
        let rsq = dx * dx + dy * dy + dz * dz;
        let e = bins.e[k];
        base.add(m).write(NeighEntry {
            j: e as u32,
            shift: (e >> 32) as u16,
            special: 0,
        });
        let mine = !GHOST || bins.key[k] > two_i;
        m += (mine & (rsq <= cut.of(bins.t[k]))) as usize;
    }
    m
}

/// Lane selections of the AVX2 left-pack: for each 4-bit mask, the 32-bit source
/// lanes that move the selected 64-bit lanes to the front, in order.
#[cfg(target_arch = "x86_64")]
const PACK4: [[i32; 8]; 16] = {
    let mut t = [[0i32; 8]; 16];
    let mut mask = 0;
    while mask < 16 {
        let (mut n, mut l) = (0, 0);
        while l < 4 {
            if mask >> l & 1 == 1 {
                t[mask][2 * n] = 2 * l;
                t[mask][2 * n + 1] = 2 * l + 1;
                n += 1;
            }
            l += 1;
        }
        mask += 1;
    }
    t
};

/// [`scan_plain`] four candidates at a time (same arithmetic: no fused
/// multiply-add), the pairs' entries packed by a lane permutation and stored as one
/// vector. `ROW`: the cutoffs are gathered from `row` by type, else `cutsq` is every
/// candidate's.
///
/// # Safety
/// AVX2 and POPCNT present; [`scan_plain`]'s conditions with room for 4 more
/// entries; [`PACKED_ENTRY`]; with `ROW`, every type of the span indexes `row`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,popcnt")]
#[allow(clippy::too_many_arguments)]
unsafe fn scan_avx2<const ROW: bool, const GHOST: bool>(
    xi: &Vec3,
    bins: &Binned,
    spans: &[(usize, usize)],
    two_i: i64,
    cutsq: f64,
    row: &[f64],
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
    let v2i = _mm256_set1_epi64x(two_i);
    let (px, py, pz) = (bins.x.as_ptr(), bins.y.as_ptr(), bins.z.as_ptr());
    let (pe, pt, pk) = (bins.e.as_ptr(), bins.t.as_ptr(), bins.key.as_ptr());
    let cut = if ROW { Cut::Row(row) } else { Cut::One(cutsq) };
    for &(from, to) in spans {
        let mut k = from;
        while k + 4 <= to {
            let dx = _mm256_sub_pd(vx, _mm256_loadu_pd(px.add(k)));
            let dy = _mm256_sub_pd(vy, _mm256_loadu_pd(py.add(k)));
            let dz = _mm256_sub_pd(vz, _mm256_loadu_pd(pz.add(k)));
            let rsq = _mm256_add_pd(
                _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                _mm256_mul_pd(dz, dz),
            );
            let c = if ROW {
                let t = _mm_loadu_si128(pt.add(k) as *const __m128i);
                _mm256_i32gather_pd::<8>(row.as_ptr(), t)
            } else {
                vc
            };
            let mut bits = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(rsq, c)) as usize;
            if GHOST {
                let key = _mm256_loadu_si256(pk.add(k) as *const __m256i);
                let mine = _mm256_cmpgt_epi64(key, v2i);
                bits &= _mm256_movemask_pd(_mm256_castsi256_pd(mine)) as usize;
            }
            let e = _mm256_loadu_si256(pe.add(k) as *const __m256i);
            let sel = _mm256_loadu_si256(PACK4[bits].as_ptr() as *const __m256i);
            _mm256_storeu_si256(
                base.add(m) as *mut __m256i,
                _mm256_permutevar8x32_epi32(e, sel),
            );
            m += bits.count_ones() as usize;
            k += 4;
        }
        m = scan_plain_one::<GHOST>(xi, bins, (k, to), two_i, cut, base, m);
    }
    m
}

/// [`scan_avx2`] eight candidates at a time with AVX-512 (a mask compress instead
/// of the permutation table; the row's cutoffs by a lane permute when it has 8
/// entries, else gathered).
///
/// # Safety
/// AVX-512F, AVX-512VL and POPCNT present; [`scan_plain`]'s conditions with room
/// for 8 more entries; [`PACKED_ENTRY`]; with `ROW`, every type of the span indexes
/// `row`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,popcnt")]
#[allow(clippy::too_many_arguments)]
unsafe fn scan_avx512<const ROW: bool, const GHOST: bool>(
    xi: &Vec3,
    bins: &Binned,
    spans: &[(usize, usize)],
    two_i: i64,
    cutsq: f64,
    row: &[f64],
    base: *mut NeighEntry,
    mut m: usize,
) -> usize {
    use std::arch::x86_64::*;
    let (vx, vy, vz) = (
        _mm512_set1_pd(xi.x),
        _mm512_set1_pd(xi.y),
        _mm512_set1_pd(xi.z),
    );
    let vc = _mm512_set1_pd(cutsq);
    let v2i = _mm512_set1_epi64(two_i);
    // a row of 8 cutoffs in one register
    let small = row.len() == 8;
    let vrow = if ROW && small {
        _mm512_loadu_pd(row.as_ptr())
    } else {
        vc
    };
    let (px, py, pz) = (bins.x.as_ptr(), bins.y.as_ptr(), bins.z.as_ptr());
    let (pe, pt, pk) = (bins.e.as_ptr(), bins.t.as_ptr(), bins.key.as_ptr());
    for &(from, to) in spans {
        let mut k = from;
        while k < to {
            let n = (to - k).min(8);
            let lanes: __mmask8 = if n == 8 { 0xff } else { (1u8 << n) - 1 };
            let dx = _mm512_sub_pd(vx, _mm512_maskz_loadu_pd(lanes, px.add(k)));
            let dy = _mm512_sub_pd(vy, _mm512_maskz_loadu_pd(lanes, py.add(k)));
            let dz = _mm512_sub_pd(vz, _mm512_maskz_loadu_pd(lanes, pz.add(k)));
            let rsq = _mm512_add_pd(
                _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                _mm512_mul_pd(dz, dz),
            );
            let c = if ROW {
                let t = _mm256_maskz_loadu_epi32(lanes, pt.add(k));
                if small {
                    _mm512_permutexvar_pd(_mm512_cvtepi32_epi64(t), vrow)
                } else {
                    _mm512_mask_i32gather_pd::<8>(_mm512_setzero_pd(), lanes, t, row.as_ptr())
                }
            } else {
                vc
            };
            let mut bits = _mm512_mask_cmp_pd_mask::<_CMP_LE_OQ>(lanes, rsq, c);
            if GHOST {
                let key = _mm512_maskz_loadu_epi64(lanes, pk.add(k));
                bits &= _mm512_cmpgt_epi64_mask(key, v2i);
            }
            let e = _mm512_maskz_loadu_epi64(lanes, pe.add(k) as *const i64);
            _mm512_storeu_si512(
                base.add(m) as *mut __m512i,
                _mm512_maskz_compress_epi64(bits, e),
            );
            m += bits.count_ones() as usize;
            k += n;
        }
    }
    m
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
