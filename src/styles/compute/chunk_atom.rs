//! `compute ID group chunk/atom style args keyword value ...` (LAMMPS
//! `ComputeChunkAtom`): assigns every atom of the group a chunk index 1..Nchunk (0 for
//! an atom in no chunk). Styles `bin/1d dim origin delta`, `bin/cylinder dim origin
//! delta c1 c2 rmin rmax ncbin`, `type`, `molecule`; keywords `region`, `nchunk
//! once|every`, `compress yes|no`, `discard yes|no|mixed`, `bound dim lo hi`, `units
//! box|lattice`, `pbc yes|no`, `ids every`. Other styles (`bin/2d`, `bin/3d`,
//! `bin/sphere`, `c_`/`f_`/`v_`) and keywords (`limit`, `ids once|nfreq`, `units
//! reduced`) are refused with an ERROR naming them.
//!
//! Fixes and computes that work per chunk (`fix ave/chunk`, `compute reduce/chunk`) reach
//! the compute through [`Compute::as_chunk_atom`] and call [`ComputeChunkAtom::setup_chunks`]
//! and [`ComputeChunkAtom::compute_ichunk`], as LAMMPS's do.

use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util::{inumeric, numeric};
use std::collections::BTreeMap;

/// The chunk style.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    Bin1d,
    BinCylinder,
    Type,
    Molecule,
}

/// Where a bin origin or bound lies (LAMMPS's LOWER/CENTER/UPPER/COORD).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Origin {
    Lower,
    Center,
    Upper,
    Coord,
}

/// The discard rule for atoms outside the chunks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Discard {
    No,
    Mixed,
    Yes,
}

/// The `chunk/atom` compute.
pub struct ComputeChunkAtom {
    id: String,
    groupbit: u32,
    pub which: Which,
    region: Option<String>,
    // axis binning (bin/1d and the axis of bin/cylinder)
    dim: usize,
    originflag: Origin,
    origin: f64,
    delta: f64,
    invdelta: f64,
    minflag: [Origin; 3],
    maxflag: [Origin; 3],
    minvalue: [f64; 3],
    maxvalue: [f64; 3],
    offset: f64,
    nlayers: usize,
    // cylinder
    cdim1: usize,
    cdim2: usize,
    corigin: [f64; 3],
    cradmin: f64,
    cradmax: f64,
    ncbin: usize,
    cinvrad: f64,
    ncplane: usize,
    pbc: bool,
    // options
    nchunk_once: bool,
    nchunkset: bool,
    /// `compress yes`: chunk IDs renumbered 1..N over the populated ones.
    pub compress: bool,
    discard: Discard,
    /// Number of coordinates per chunk (1 for bin/1d, 2 for bin/cylinder, else 0).
    pub ncoord: usize,
    /// Current number of chunks.
    pub nchunk: usize,
    /// Chunk coordinates, `ncoord` per chunk (bin centres; cylinder: radius, axis).
    pub coord: Vec<f64>,
    /// Chunk index (1-based, 0 = none) of every local atom, after `compute_ichunk`.
    pub ichunk: Vec<i32>,
    exclude: Vec<bool>,
    /// With `compress yes`: the original chunk ID of each compressed chunk.
    pub chunk_id: Vec<i32>,
    hash: BTreeMap<i32, i32>,
    /// Volume of every chunk when all are alike.
    pub volume_scalar: f64,
    /// Per-chunk volumes (bin/cylinder).
    pub volume_vec: Option<Vec<f64>>,
    invoked_setup: Option<i64>,
    /// (step, run setup count) of the chunk indices held: a run's setup sorts the
    /// atoms, so indices from before it are stale even on the same step.
    invoked_ichunk: Option<(i64, u64)>,
    /// Number of fixes that may lock the chunk count (LAMMPS `lockcount`).
    pub lockcount: usize,
    /// Fix holding the lock, with its start and stop step (-1: forever).
    lockfix: Option<(String, i64, i64)>,
    molcheck: bool,
}

/// The largest chunk count rlmp accepts (per-chunk arrays are allocated from it).
pub const MAX_CHUNKS: usize = 10_000_000;

fn illegal() -> crate::error::Error {
    crate::err!("Illegal compute chunk/atom command")
}

/// Parse `dim origin delta` (LAMMPS's `readdim`).
fn readdim(sim: &Sim, args: &[String], i: usize) -> Result<(usize, Origin, f64, f64)> {
    if args.len() < i + 3 {
        return Err(illegal());
    }
    let dim = match args[i].as_str() {
        "x" => 0,
        "y" => 1,
        "z" => 2,
        _ => return Err(illegal()),
    };
    if dim == 2 && sim.domain.dimension == 2 {
        bail!("Cannot use compute chunk/atom bin z for 2d model");
    }
    let (flag, origin) = match args[i + 1].as_str() {
        "lower" => (Origin::Lower, 0.0),
        "center" => (Origin::Center, 0.0),
        "upper" => (Origin::Upper, 0.0),
        s => (Origin::Coord, numeric(s)?),
    };
    let delta = numeric(&args[i + 2])?;
    Ok((dim, flag, origin, delta))
}

/// Factory.
pub fn create(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if args.is_empty() {
        return Err(illegal());
    }
    let mut c = ComputeChunkAtom {
        id: info.id.clone(),
        groupbit: info.groupbit,
        which: Which::Type,
        region: None,
        dim: 0,
        originflag: Origin::Lower,
        origin: 0.0,
        delta: 0.0,
        invdelta: 0.0,
        minflag: [Origin::Lower; 3],
        maxflag: [Origin::Upper; 3],
        minvalue: [0.0; 3],
        maxvalue: [0.0; 3],
        offset: 0.0,
        nlayers: 0,
        cdim1: 1,
        cdim2: 2,
        corigin: [0.0; 3],
        cradmin: 0.0,
        cradmax: 0.0,
        ncbin: 0,
        cinvrad: 0.0,
        ncplane: 0,
        pbc: false,
        nchunk_once: false,
        nchunkset: false,
        compress: false,
        discard: Discard::Mixed,
        ncoord: 0,
        nchunk: 0,
        coord: Vec::new(),
        ichunk: Vec::new(),
        exclude: Vec::new(),
        chunk_id: Vec::new(),
        hash: BTreeMap::new(),
        volume_scalar: 1.0,
        volume_vec: None,
        invoked_setup: None,
        invoked_ichunk: None,
        lockcount: 0,
        lockfix: None,
        molcheck: false,
    };
    let mut iarg;
    let binflag;
    match args[0].as_str() {
        "bin/1d" => {
            c.which = Which::Bin1d;
            c.ncoord = 1;
            let (d, f, o, delta) = readdim(sim, args, 1)?;
            (c.dim, c.originflag, c.origin, c.delta) = (d, f, o, delta);
            iarg = 4;
            binflag = true;
        }
        "bin/cylinder" => {
            c.which = Which::BinCylinder;
            c.ncoord = 2;
            let (d, f, o, delta) = readdim(sim, args, 1)?;
            (c.dim, c.originflag, c.origin, c.delta) = (d, f, o, delta);
            (c.cdim1, c.cdim2) = match d {
                0 => (1, 2),
                1 => (0, 2),
                _ => (0, 1),
            };
            iarg = 4;
            if args.len() < iarg + 5 {
                return Err(illegal());
            }
            c.corigin[c.cdim1] = numeric(&args[iarg])?;
            c.corigin[c.cdim2] = numeric(&args[iarg + 1])?;
            c.cradmin = numeric(&args[iarg + 2])?;
            c.cradmax = numeric(&args[iarg + 3])?;
            let n = inumeric(&args[iarg + 4])?;
            c.ncbin = n.clamp(0, i32::MAX as i64) as usize;
            if n < 1 {
                c.ncbin = 0;
            }
            iarg += 5;
            binflag = true;
        }
        "type" => {
            c.which = Which::Type;
            iarg = 1;
            binflag = false;
        }
        "molecule" => {
            c.which = Which::Molecule;
            iarg = 1;
            binflag = false;
        }
        s @ ("bin/2d" | "bin/3d" | "bin/sphere") => {
            bail!("Compute chunk/atom style {s} is not supported by rlmp")
        }
        s if s.starts_with("c_") || s.starts_with("f_") || s.starts_with("v_") => {
            bail!("Compute chunk/atom style {s} (compute, fix or variable chunks) is not supported by rlmp")
        }
        _ => return Err(illegal()),
    }
    let mut scale_lattice = true;
    let mut discardset = false;
    while iarg < args.len() {
        let key = args[iarg].as_str();
        let val = |k: usize| -> Result<&str> {
            args.get(iarg + k).map(|s| s.as_str()).ok_or_else(illegal)
        };
        match key {
            "region" => {
                let r = val(1)?;
                if sim.regions.find(r).is_none() {
                    bail!("Region ID for compute chunk/atom does not exist");
                }
                c.region = Some(r.to_string());
                iarg += 2;
            }
            "nchunk" => {
                c.nchunk_once = match val(1)? {
                    "once" => true,
                    "every" => false,
                    _ => return Err(illegal()),
                };
                c.nchunkset = true;
                iarg += 2;
            }
            "compress" => {
                c.compress = match val(1)? {
                    "no" => false,
                    "yes" => true,
                    _ => return Err(illegal()),
                };
                iarg += 2;
            }
            "discard" => {
                c.discard = match val(1)? {
                    "mixed" => Discard::Mixed,
                    "no" => Discard::No,
                    "yes" => Discard::Yes,
                    _ => return Err(illegal()),
                };
                discardset = true;
                iarg += 2;
            }
            "bound" => {
                if args.len() < iarg + 4 {
                    return Err(illegal());
                }
                let d = match args[iarg + 1].as_str() {
                    "x" => 0,
                    "y" => 1,
                    "z" => 2,
                    _ => return Err(illegal()),
                };
                if args[iarg + 2] == "lower" {
                    c.minflag[d] = Origin::Lower;
                } else {
                    c.minflag[d] = Origin::Coord;
                    c.minvalue[d] = numeric(&args[iarg + 2])?;
                }
                if args[iarg + 3] == "upper" {
                    c.maxflag[d] = Origin::Upper;
                } else {
                    c.maxflag[d] = Origin::Coord;
                    c.maxvalue[d] = numeric(&args[iarg + 3])?;
                }
                iarg += 4;
            }
            "units" => {
                scale_lattice = match val(1)? {
                    "box" => false,
                    "lattice" => true,
                    "reduced" => bail!("Compute chunk/atom units reduced is not supported by rlmp"),
                    _ => return Err(illegal()),
                };
                iarg += 2;
            }
            "pbc" => {
                c.pbc = match val(1)? {
                    "no" => false,
                    "yes" => true,
                    _ => return Err(illegal()),
                };
                iarg += 2;
            }
            "ids" => {
                match val(1)? {
                    "every" => {}
                    s @ ("once" | "nfreq") => {
                        bail!("Compute chunk/atom ids {s} is not supported by rlmp")
                    }
                    _ => return Err(illegal()),
                }
                iarg += 2;
            }
            "limit" => bail!("Compute chunk/atom keyword limit is not supported by rlmp"),
            _ => return Err(illegal()),
        }
    }
    // defaults that depend on the style (LAMMPS's constructor); a static box makes bins
    // `nchunk once` (init()): rlmp has no fix that changes the box size
    if !c.nchunkset {
        c.nchunk_once = match c.which {
            Which::Type => true,
            Which::Molecule => c.region.is_none(),
            _ => true,
        };
        if c.compress {
            c.nchunk_once = false;
        }
    }
    if !discardset {
        c.discard = if binflag {
            Discard::Mixed
        } else {
            Discard::Yes
        };
    }
    if c.which == Which::Molecule && !sim.atoms.style.molecular {
        bail!("Compute chunk/atom molecule for non-molecular system");
    }
    if !binflag && c.discard == Discard::Mixed {
        bail!("Compute chunk/atom without bins cannot use discard mixed");
    }
    if binflag && !(c.delta > 0.0) {
        return Err(illegal());
    }
    if c.which == Which::BinCylinder {
        if sim.domain.dimension == 2 && c.dim != 2 {
            bail!("Compute chunk/atom cylinder axis must be z for 2d");
        }
        if !(c.cradmin >= 0.0) || c.cradmin >= c.cradmax || c.ncbin < 1 {
            return Err(illegal());
        }
    }
    if binflag {
        // lattice scaling of the axis (LAMMPS leaves the cylinder's radii and centre
        // unscaled: its BINCYLINDER branch for them is never reached)
        let scale = if scale_lattice {
            let l = &sim.lattice;
            [l.xlattice, l.ylattice, l.zlattice][c.dim]
        } else {
            1.0
        };
        c.delta *= scale;
        c.invdelta = 1.0 / c.delta;
        if c.originflag == Origin::Coord {
            c.origin *= scale;
        }
        // LAMMPS scales the bound of the bin list's index (0 here), not of the bin's
        // dimension: a `bound y` of a `bin/1d y` stays unscaled, as there
        if c.minflag[0] == Origin::Coord {
            c.minvalue[0] *= scale;
        }
        if c.maxflag[0] == Origin::Coord {
            c.maxvalue[0] *= scale;
        }
    }
    c.molcheck = c.which == Which::Molecule;
    Ok(Box::new(c))
}

impl ComputeChunkAtom {
    fn binflag(&self) -> bool {
        matches!(self.which, Which::Bin1d | Which::BinCylinder)
    }

    /// Set the lock: the chunk count stays fixed from `start` to `stop` (-1: forever).
    pub fn lock(&mut self, fix: &str, start: i64, stop: i64) -> Result<()> {
        if let Some((_, s0, s1)) = &self.lockfix {
            if start != *s0 || stop != *s1 {
                bail!(
                    "Two fix commands using same compute chunk/atom command in incompatible ways"
                );
            }
        }
        self.lockfix = Some((fix.to_string(), start, stop));
        Ok(())
    }

    /// Release the lock if `fix` holds it.
    pub fn unlock(&mut self, fix: &str) {
        if self.lockfix.as_ref().is_some_and(|(f, _, _)| f == fix) {
            self.lockfix = None;
        }
    }

    /// LAMMPS's `setup_chunks()`: the number of chunks (bins, types, molecule IDs).
    pub fn setup_chunks(&mut self, sim: &mut Sim) -> Result<usize> {
        let step = sim.update.ntimestep;
        if self.invoked_setup == Some(step) {
            return Ok(self.nchunk);
        }
        if self.lockfix.is_some() || (self.nchunk_once && self.invoked_setup.is_some()) {
            return Ok(self.nchunk);
        }
        self.invoked_setup = Some(step);
        if self.binflag() {
            self.nchunk = match self.which {
                Which::Bin1d => self.setup_xyz_bins(sim)?,
                _ => self.setup_cylinder_bins(sim)?,
            };
            self.bin_volumes(sim);
        } else {
            let p = sim.domain.prd();
            self.volume_scalar = p[0] * p[1];
            if sim.domain.dimension == 3 {
                self.volume_scalar *= p[2];
            }
        }
        self.assign_chunk_ids(sim)?;
        if self.which == Which::Type {
            self.nchunk = sim.atoms.ntypes;
        } else if !self.binflag() {
            let hi = (0..self.ichunk.len())
                .filter(|&i| !self.exclude[i])
                .map(|i| self.ichunk[i])
                .max()
                .unwrap_or(-1);
            self.nchunk = if hi <= 0 { 1 } else { hi as usize };
        }
        if self.compress {
            self.compress_chunk_ids();
        }
        // the per-chunk arrays of the fixes and computes that use the chunks are
        // allocated from this count
        if self.nchunk > MAX_CHUNKS {
            bail!(
                "Compute chunk/atom {} has {} chunks, more than rlmp allows ({MAX_CHUNKS})",
                self.id,
                self.nchunk
            );
        }
        Ok(self.nchunk)
    }

    /// The chunk count as it would be now, for the sizes of the fixes and computes
    /// created on this compute, without fixing the bins of `nchunk once` (LAMMPS
    /// sets those up at the first run's setup, after the box is reset).
    pub fn peek_nchunk(&mut self, sim: &mut Sim) -> Result<usize> {
        if self.invoked_setup.is_some() || self.lockfix.is_some() {
            return Ok(self.nchunk);
        }
        let n = self.setup_chunks(sim)?;
        self.invoked_setup = None;
        Ok(n)
    }

    /// LAMMPS's `compute_ichunk()`: every atom's chunk index in `self.ichunk`.
    pub fn compute_ichunk(&mut self, sim: &mut Sim) -> Result<()> {
        let step = sim.update.ntimestep;
        let n = sim.atoms.len();
        let key = (step, sim.update.setup_count);
        if self.invoked_ichunk == Some(key) && self.ichunk.len() == n {
            return Ok(());
        }
        self.invoked_ichunk = Some(key);
        if self.invoked_setup.is_none_or(|s| step > s) || self.ichunk.len() != n {
            self.assign_chunk_ids(sim)?;
        }
        let nchunk = self.nchunk as i32;
        for i in 0..n {
            if self.exclude[i] {
                continue;
            }
            if self.compress {
                match self.hash.get(&self.ichunk[i]) {
                    Some(&k) => self.ichunk[i] = k,
                    None if !self.binflag() && self.discard == Discard::No => {
                        self.ichunk[i] = nchunk
                    }
                    None => self.exclude[i] = true,
                }
            } else if self.ichunk[i] < 1 || self.ichunk[i] > nchunk {
                if self.discard == Discard::No {
                    self.ichunk[i] = nchunk;
                } else {
                    self.exclude[i] = true;
                }
            }
        }
        for i in 0..n {
            if self.exclude[i] {
                self.ichunk[i] = 0;
            }
        }
        if self.molcheck {
            self.check_molecules(sim);
            self.molcheck = false;
        }
        Ok(())
    }

    fn check_molecules(&self, sim: &mut Sim) {
        let a = &sim.atoms;
        let flag = (0..a.len()).any(|i| {
            let m = a.molecule.get(i).copied().unwrap_or(0);
            let inchunk = if self.compress {
                i32::try_from(m).is_ok_and(|m| self.hash.contains_key(&m))
            } else {
                m > 0 && m <= self.nchunk as i64
            };
            inchunk && self.ichunk[i] == 0
        });
        if flag {
            sim.warning("One or more chunks do not contain all atoms in molecule");
        }
    }

    fn compress_chunk_ids(&mut self) {
        let mut ids: Vec<i32> = (0..self.ichunk.len())
            .filter(|&i| !self.exclude[i])
            .map(|i| self.ichunk[i])
            .collect();
        ids.sort_unstable();
        ids.dedup();
        self.hash.clear();
        for (k, &id) in ids.iter().enumerate() {
            self.hash.insert(id, k as i32 + 1);
        }
        self.nchunk = ids.len();
        self.chunk_id = ids;
    }

    fn assign_chunk_ids(&mut self, sim: &Sim) -> Result<()> {
        let a = &sim.atoms;
        let n = a.len();
        self.ichunk.clear();
        self.ichunk.resize(n, 0);
        self.exclude.clear();
        self.exclude.resize(n, true);
        let region = match &self.region {
            Some(r) => match sim.regions.find(r) {
                Some(reg) => Some(reg),
                None => bail!("Region ID for compute chunk/atom does not exist"),
            },
            None => None,
        };
        for i in 0..n {
            self.exclude[i] = a.mask[i] & self.groupbit == 0
                || region.as_ref().is_some_and(|r| !r.matches(&a.x[i]));
        }
        match self.which {
            Which::Bin1d => self.atom2bin1d(sim),
            Which::BinCylinder => self.atom2bincylinder(sim),
            Which::Type => {
                for i in 0..n {
                    if !self.exclude[i] {
                        self.ichunk[i] = a.typ[i];
                    }
                }
            }
            Which::Molecule => {
                for i in 0..n {
                    let m = a.molecule.get(i).copied().unwrap_or(0);
                    if m > i32::MAX as i64 {
                        bail!("Molecule IDs too large for compute chunk/atom");
                    }
                    if !self.exclude[i] {
                        self.ichunk[i] = m as i32;
                    }
                }
            }
        }
        Ok(())
    }

    /// LAMMPS's `setup_xyz_bins()` for one dimension.
    fn setup_xyz_bins(&mut self, sim: &Sim) -> Result<usize> {
        let d = &sim.domain;
        let idim = self.dim;
        let binlo = if self.minflag[idim] == Origin::Coord {
            self.minvalue[idim]
        } else {
            d.boxlo[idim]
        };
        let binhi = if self.maxflag[idim] == Origin::Coord {
            self.maxvalue[idim]
        } else {
            d.boxhi[idim]
        };
        match self.originflag {
            Origin::Lower => self.origin = binlo,
            Origin::Upper => self.origin = binhi,
            Origin::Center => self.origin = 0.5 * (binlo + binhi),
            Origin::Coord => {}
        }
        let (origin, delta, invdelta) = (self.origin, self.delta, self.invdelta);
        let trunc = |v: f64| -> Result<f64> {
            let t = v.trunc();
            if !(t.abs() < i32::MAX as f64) {
                bail!("Invalid bin bounds in compute chunk/atom");
            }
            Ok(t)
        };
        let lo = if origin < binlo {
            let n = trunc((binlo - origin) * invdelta)?;
            origin + n * delta
        } else {
            let n = trunc((origin - binlo) * invdelta)?;
            let mut lo = origin - n * delta;
            if lo > binlo {
                lo -= delta;
            }
            lo
        };
        let hi = if origin < binhi {
            let n = trunc((binhi - origin) * invdelta)?;
            let mut hi = origin + n * delta;
            if hi < binhi {
                hi += delta;
            }
            hi
        } else {
            let n = trunc((origin - binhi) * invdelta)?;
            origin - n * delta
        };
        if lo > hi {
            bail!("Invalid bin bounds in compute chunk/atom");
        }
        self.offset = lo;
        let nl = trunc((hi - lo) * invdelta + 0.5)?;
        // a bin count beyond what memory holds is an error, not an abort
        if nl > 1.0e8 {
            bail!("Too many bins in compute chunk/atom: {nl}");
        }
        self.nlayers = nl as usize;
        self.coord = (0..self.nlayers)
            .map(|i| self.offset + (i as f64 + 0.5) * delta)
            .collect();
        Ok(self.nlayers)
    }

    fn setup_cylinder_bins(&mut self, sim: &Sim) -> Result<usize> {
        self.ncplane = self.setup_xyz_bins(sim)?;
        if self.pbc {
            let d = &sim.domain;
            let half = d.prd() * 0.5;
            // LAMMPS tests `sradmax` here, which is 0 for a cylinder: never an error
            let sradmax = 0.0;
            if (d.periodic(self.cdim1) && sradmax > half[self.cdim1])
                || (d.periodic(self.cdim2) && sradmax > half[self.cdim2])
            {
                bail!("Compute chunk/atom bin/cylinder radius is too large for periodic box");
            }
        }
        let n = self.ncbin;
        if n.saturating_mul(self.ncplane) > 100_000_000 {
            bail!("Too many bins in compute chunk/atom");
        }
        self.cinvrad = n as f64 / (self.cradmax - self.cradmin);
        let rad: Vec<f64> = (0..n)
            .map(|i| {
                let (lo, hi) = self.radial_bounds(i);
                0.5 * (lo + hi)
            })
            .collect();
        let axis = std::mem::take(&mut self.coord);
        let mut coord = Vec::with_capacity(2 * n * self.ncplane);
        for r in &rad {
            for a in &axis {
                coord.push(*r);
                coord.push(*a);
            }
        }
        self.coord = coord;
        Ok(n * self.ncplane)
    }

    fn radial_bounds(&self, i: usize) -> (f64, f64) {
        let (rmin, rmax, n) = (self.cradmin, self.cradmax, self.ncbin as f64);
        let lo = rmin + i as f64 * (rmax - rmin) / n;
        let mut hi = rmin + (i + 1) as f64 * (rmax - rmin) / n;
        if i + 1 == self.ncbin {
            hi = rmax;
        }
        (lo, hi)
    }

    fn bin_volumes(&mut self, sim: &Sim) {
        let d = &sim.domain;
        let prd = d.prd();
        match self.which {
            Which::Bin1d => {
                let mut v = prd[0] * prd[1];
                if d.dimension == 3 {
                    v *= prd[2];
                }
                self.volume_scalar = v * (self.delta / prd[self.dim]);
            }
            Which::BinCylinder => {
                let slab = prd[self.dim] * self.delta / prd[self.dim];
                let vols = (0..self.nchunk)
                    .map(|i| {
                        let (rlo, rhi) = self.radial_bounds(i / self.ncplane.max(1));
                        let (alo, ahi) = (
                            std::f64::consts::PI * rlo * rlo,
                            std::f64::consts::PI * rhi * rhi,
                        );
                        (ahi - alo) * slab
                    })
                    .collect();
                self.volume_vec = Some(vols);
            }
            _ => {}
        }
    }

    /// The axis bin of coordinate `x` (1-based) or None when the atom is discarded.
    fn bin1d(&self, sim: &Sim, x: f64) -> Option<i32> {
        let d = &sim.domain;
        let idim = self.dim;
        let mut xr = x;
        if d.periodic(idim) {
            if xr < d.boxlo[idim] {
                xr += d.prd()[idim];
            }
            if xr >= d.boxhi[idim] {
                xr -= d.prd()[idim];
            }
        }
        // static_cast<int> (truncation toward zero, saturating)
        let mut ibin = ((xr - self.offset) * self.invdelta) as i32;
        if xr < self.offset {
            ibin = ibin.saturating_sub(1);
        }
        let top = self.nlayers as i32 - 1;
        match self.discard {
            Discard::Mixed => {
                if self.minflag[idim] == Origin::Lower {
                    ibin = ibin.max(0);
                } else if ibin < 0 {
                    return None;
                }
                // LAMMPS tests `!maxflag[idim]`, true only for LOWER (0), which a
                // max flag never is (UPPER is 2): above the last bin an atom is
                // discarded, bound or not
                if self.maxflag[idim] == Origin::Lower {
                    ibin = ibin.min(top);
                } else if ibin > top {
                    return None;
                }
            }
            Discard::No => ibin = ibin.max(0).min(top),
            Discard::Yes => {
                if ibin < 0 || ibin > top {
                    return None;
                }
            }
        }
        Some(ibin + 1)
    }

    fn atom2bin1d(&mut self, sim: &Sim) {
        for i in 0..sim.atoms.len() {
            if self.exclude[i] {
                continue;
            }
            match self.bin1d(sim, sim.atoms.x[i][self.dim]) {
                Some(b) => self.ichunk[i] = b,
                None => self.exclude[i] = true,
            }
        }
    }

    fn atom2bincylinder(&mut self, sim: &Sim) {
        self.atom2bin1d(sim);
        let d = &sim.domain;
        let prd = d.prd();
        let (c1, c2) = (self.cdim1, self.cdim2);
        let ncbin = self.ncbin as i32;
        for i in 0..sim.atoms.len() {
            if self.exclude[i] {
                continue;
            }
            let kbin = self.ichunk[i] - 1;
            let x = sim.atoms.x[i];
            let remap = |c: usize| {
                let mut r = x[c];
                if d.periodic(c) {
                    if r < d.boxlo[c] {
                        r += prd[c];
                    }
                    if r >= d.boxhi[c] {
                        r -= prd[c];
                    }
                }
                r
            };
            let mut d1 = remap(c1) - self.corigin[c1];
            let mut d2 = remap(c2) - self.corigin[c2];
            if self.pbc {
                for (dd, c) in [(&mut d1, c1), (&mut d2, c2)] {
                    if d.periodic(c) && dd.abs() > 0.5 * prd[c] {
                        if *dd < 0.0 {
                            *dd += prd[c];
                        } else {
                            *dd -= prd[c];
                        }
                    }
                }
            }
            let r = (d1 * d1 + d2 * d2).sqrt();
            let mut rbin = ((r - self.cradmin) * self.cinvrad) as i32;
            if r < self.cradmin {
                rbin = rbin.saturating_sub(1);
            }
            match self.discard {
                Discard::Mixed | Discard::No => rbin = rbin.max(0).min(ncbin - 1),
                Discard::Yes => {
                    if rbin < 0 || rbin >= ncbin {
                        self.exclude[i] = true;
                        continue;
                    }
                }
            }
            self.ichunk[i] = rbin * self.ncplane as i32 + kbin + 1;
        }
    }

    /// The compute's ID.
    pub fn id(&self) -> &str {
        &self.id
    }
}

impl Compute for ComputeChunkAtom {
    /// LAMMPS's `setup()` at a run's setup: bins of `nchunk once` are laid out
    /// on the box of the first run (rlmp calls init at run init, before the box
    /// is reset, and again at the output setup: the second one counts).
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        // LAMMPS's init(): bins are `nchunk once` unless the box size may change,
        // which for rlmp means shrink-wrapped boundaries (Domain's box_change_size)
        if self.binflag() && !self.nchunkset && !self.compress {
            let once = !sim.domain.nonperiodic_shrink();
            if once && !self.nchunk_once && self.invoked_setup.is_some() {
                self.invoked_setup = None;
            }
            self.nchunk_once = once;
        }
        if self.nchunk_once && sim.update.running {
            self.setup_chunks(sim)?;
        }
        Ok(())
    }
    fn peratom_cols(&self) -> usize {
        1
    }
    fn peratom(&mut self, sim: &mut Sim, _col: usize) -> Result<Vec<f64>> {
        self.setup_chunks(sim)?;
        self.compute_ichunk(sim)?;
        Ok(self.ichunk.iter().map(|&c| c as f64).collect())
    }
    fn as_chunk_atom(&mut self) -> Option<&mut ComputeChunkAtom> {
        Some(self)
    }
}

/// Run `hook` on the chunk/atom compute `id` (taken out of its slot while it runs);
/// `user` names the command for the error when there is no such compute.
pub fn with_chunk<R>(
    sim: &mut Sim,
    id: &str,
    user: &str,
    hook: impl FnOnce(&mut ComputeChunkAtom, &mut Sim) -> Result<R>,
) -> Result<R> {
    let Some(k) = sim.modify.find_compute(id) else {
        bail!("Chunk/atom compute {id} does not exist or is incorrect style for {user}");
    };
    crate::styles::modify::with_compute(sim, k, |c, s| match c.as_chunk_atom() {
        Some(ch) => hook(ch, s),
        None => bail!("Chunk/atom compute {id} does not exist or is incorrect style for {user}"),
    })
}
