//! `fix ID group ave/chunk Nevery Nrepeat Nfreq chunkID value1 value2 ... keyword args`
//! (LAMMPS `FixAveChunk`): per-chunk averages of per-atom values over the atoms of the
//! group, sampled every Nevery steps, Nrepeat times, averaged and output every Nfreq
//! steps. Values `vx vy vz fx fy fz density/number density/mass mass temp c_ID
//! c_ID[i] f_ID f_ID[i] v_name`; keywords `norm all|sample|none`, `ave
//! one|running|window M`, `adof`, `cdof`, `file`, `append`, `overwrite`, `format`,
//! `title1-3` (`bias` is refused). The file is written in LAMMPS's format; the
//! averages are the global array `f_ID[i][j]` (chunk ID/coordinates, count, values).

use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::{Error, Result};
use crate::output::format::{Arg, Format};
use crate::sim::Sim;
use crate::styles::compute::chunk_atom::with_chunk;
use crate::styles::compute::refs::Ref;
use crate::util::{inumeric, numeric};
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};

/// One averaged value.
enum Value {
    V(usize),
    F(usize),
    DensityNumber,
    DensityMass,
    Mass,
    Temp,
    Ref(Ref),
}

/// The `ave` keyword of fix ave/chunk and ave/time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ave {
    One,
    Running,
    Window,
}

/// Parse `ave one | running | window M` at `args[*iarg]` (the word after `ave`) for
/// fix `style` (ave/chunk, ave/time), advancing `iarg` past it; returns the mode and
/// the window length (0 unless window). `unknown` and `bad_window` give LAMMPS's
/// style-specific messages.
pub fn parse_ave(
    args: &[String],
    iarg: &mut usize,
    style: &str,
    unknown: impl Fn(&str) -> String,
    bad_window: impl Fn(i64) -> String,
) -> Result<(Ave, usize)> {
    let ave = match args[*iarg].as_str() {
        "one" => Ave::One,
        "running" => Ave::Running,
        "window" => Ave::Window,
        m => return Err(Error::new(unknown(m))),
    };
    *iarg += 1;
    if ave != Ave::Window {
        return Ok((ave, 0));
    }
    if *iarg >= args.len() {
        bail!("Illegal fix {style} ave window command: missing argument(s)");
    }
    let n = inumeric(&args[*iarg])?;
    if n <= 0 {
        return Err(Error::new(bad_window(n)));
    }
    if n > 1_000_000 {
        bail!("Fix {style} window of {n} is too large for rlmp");
    }
    *iarg += 1;
    Ok((ave, n as usize))
}

/// The `ave/chunk` fix.
pub struct FixAveChunk {
    id: String,
    groupbit: u32,
    nevery: i64,
    nrepeat: i64,
    nfreq: i64,
    idchunk: String,
    values: Vec<Value>,
    densityflag: bool,
    norm_all: bool,
    noscale: bool,
    ave: Ave,
    nwindow: usize,
    adof: f64,
    cdof: f64,
    fp: Option<File>,
    filepos: u64,
    overwrite: bool,
    format: Option<Format>,
    colextra: usize,
    compress: bool,
    ncoord: usize,
    irepeat: i64,
    nvalid: i64,
    iwindow: usize,
    window_limit: bool,
    normcount: usize,
    lockforever: bool,
    nchunk: usize,
    count_many: Vec<f64>,
    count_sum: Vec<f64>,
    count_total: Vec<f64>,
    count_list: Vec<Vec<f64>>,
    /// Per chunk, `nvalues` each.
    values_many: Vec<f64>,
    values_sum: Vec<f64>,
    values_total: Vec<f64>,
    values_list: Vec<Vec<f64>>,
    /// Chunk IDs and coordinates of the last output (the array's first columns).
    chunk_id: Vec<i32>,
    coord: Vec<f64>,
    allocated: bool,
}

/// LAMMPS's `force->mv2d` of a unit style.
pub fn mv2d(style: &str) -> f64 {
    match style {
        "real" | "metal" | "electron" => 1.0 / 0.602214129,
        _ => 1.0,
    }
}

/// The write error of a fix output file.
pub fn write_err(what: &str, e: std::io::Error) -> Error {
    Error::new(format!("{what}: {e}"))
}

/// Open a fix output file (`append` appends).
pub fn open_file(path: &str, append: bool, style: &str) -> Result<File> {
    let f = if append {
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
    } else {
        File::create(path)
    };
    f.map_err(|e| {
        Error::new(format!(
            "Cannot open fix {style} file {path}: {}",
            crate::input::io_reason(&e)
        ))
    })
}

/// Check a user output format: one floating-point conversion.
pub fn parse_format(fmt: &str, style: &str) -> Result<Format> {
    let f =
        Format::parse(fmt).map_err(|_| Error::new(format!("Invalid fix {style} format {fmt}")))?;
    if f.nconv() != 1
        || f.specs()
            .iter()
            .any(|s| !matches!(s.conv, 'f' | 'F' | 'e' | 'E' | 'g' | 'G'))
    {
        bail!("Fix {style} format {fmt} is not supported by rlmp (one %f/%e/%g conversion)");
    }
    Ok(f)
}

/// C's `%g` with a leading space (the default value format), or the user format.
pub fn fmt_value(format: &Option<Format>, v: f64) -> String {
    match format {
        Some(f) => f.apply(&[Arg::Float(v)]).unwrap_or_default(),
        None => format!(" {}", crate::util::fmt_g(v, 6)),
    }
}

/// `%g` of C.
fn g(v: f64) -> String {
    crate::util::fmt_g(v, 6)
}

/// The step where the fix next does something (LAMMPS's `nextvalid`).
pub fn nextvalid(step: i64, nevery: i64, nrepeat: i64, nfreq: i64) -> i64 {
    nextvalid_from(step, nevery, nrepeat, nfreq, i64::MIN)
}

/// [`nextvalid`] with fix ave/time's `start`: the first Nfreq multiple is at least
/// `start` (LAMMPS's `while (nvalid < startstep) nvalid += nfreq`, in one step).
pub fn nextvalid_from(step: i64, nevery: i64, nrepeat: i64, nfreq: i64, start: i64) -> i64 {
    let mut nvalid = (step / nfreq) * nfreq + nfreq;
    if nvalid < start {
        let gap = (start as i128 - nvalid as i128 + nfreq as i128 - 1) / nfreq as i128;
        nvalid = (nvalid as i128 + gap * nfreq as i128).min(i64::MAX as i128) as i64;
    }
    if nvalid - nfreq == step && nrepeat == 1 {
        nvalid = step;
    } else {
        nvalid -= (nrepeat - 1) * nevery;
    }
    if nvalid < step {
        nvalid += nfreq;
    }
    nvalid
}

/// The Nevery/Nrepeat/Nfreq checks of fix ave/chunk and ave/time, and their
/// `overwrite` rule, with LAMMPS's messages.
pub fn check_schedule(
    style: &str,
    (nevery, nrepeat, nfreq): (i64, i64, i64),
    ave: Ave,
    overwrite: bool,
) -> Result<()> {
    if nevery <= 0 {
        bail!("Illegal fix {style} nevery value: {nevery}");
    }
    if nrepeat <= 0 {
        bail!("Illegal fix {style} nrepeat value: {nrepeat}");
    }
    if nfreq <= 0 {
        bail!("Illegal fix {style} nfreq value: {nfreq}");
    }
    if nfreq % nevery != 0 || nrepeat.saturating_mul(nevery) > nfreq {
        bail!("Inconsistent fix {style} nevery/nrepeat/nfreq values");
    }
    if ave != Ave::Running && overwrite {
        bail!("Fix {style} overwrite keyword requires ave running setting");
    }
    Ok(())
}

/// Write one output block `text` to an ave/* file; with `overwrite` it replaces what
/// was written after `filepos` (the header) and truncates the rest.
pub fn write_block(
    fp: &mut File,
    text: &str,
    overwrite: bool,
    filepos: u64,
    what: &str,
) -> Result<()> {
    let werr = |e| write_err(what, e);
    if overwrite {
        fp.seek(SeekFrom::Start(filepos)).map_err(werr)?;
    }
    fp.write_all(text.as_bytes()).map_err(werr)?;
    fp.flush().map_err(werr)?;
    if overwrite {
        let end = fp.stream_position().map_err(werr)?;
        fp.set_len(end).map_err(werr)?;
    }
    Ok(())
}

/// Factory.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.len() < 5 {
        bail!("Illegal fix ave/chunk command: missing argument(s)");
    }
    let nevery = inumeric(&args[0])?;
    let nrepeat = inumeric(&args[1])?;
    let nfreq = inumeric(&args[2])?;
    let idchunk = args[3].clone();
    let mut values = Vec::new();
    let mut names = Vec::new();
    let mut densityflag = false;
    let mut iarg = 4;
    while iarg < args.len() {
        let a = args[iarg].as_str();
        let v = match a {
            "vx" => Value::V(0),
            "vy" => Value::V(1),
            "vz" => Value::V(2),
            "fx" => Value::F(0),
            "fy" => Value::F(1),
            "fz" => Value::F(2),
            "mass" => Value::Mass,
            "density/number" => {
                densityflag = true;
                Value::DensityNumber
            }
            "density/mass" => {
                densityflag = true;
                Value::DensityMass
            }
            "temp" => Value::Temp,
            _ => match Ref::parse(a) {
                Ok(Some(r)) => {
                    if r.index2 != 0 || a.contains('*') {
                        bail!("Unknown fix ave/chunk data value: {a}");
                    }
                    Value::Ref(r)
                }
                Ok(None) => break,
                Err(_) => bail!("Unknown fix ave/chunk data value: {a}"),
            },
        };
        values.push(v);
        names.push(a.to_string());
        iarg += 1;
    }
    if values.is_empty() {
        bail!("No values in fix ave/chunk command");
    }
    let mut f = FixAveChunk {
        id: info.id.clone(),
        groupbit: info.groupbit,
        nevery,
        nrepeat,
        nfreq,
        idchunk,
        values,
        densityflag,
        norm_all: true,
        noscale: false,
        ave: Ave::One,
        nwindow: 0,
        adof: sim.domain.dimension as f64,
        cdof: 0.0,
        fp: None,
        filepos: 0,
        overwrite: false,
        format: None,
        colextra: 0,
        compress: false,
        ncoord: 0,
        irepeat: 0,
        nvalid: 0,
        iwindow: 0,
        window_limit: false,
        normcount: 0,
        lockforever: false,
        nchunk: 1,
        count_many: Vec::new(),
        count_sum: Vec::new(),
        count_total: Vec::new(),
        count_list: Vec::new(),
        values_many: Vec::new(),
        values_sum: Vec::new(),
        values_total: Vec::new(),
        values_list: Vec::new(),
        chunk_id: Vec::new(),
        coord: Vec::new(),
        allocated: false,
    };
    let mut titles: [Option<String>; 3] = [None, None, None];
    let mut file: Option<File> = None;
    while iarg < args.len() {
        let key = args[iarg].as_str();
        let need = |n: usize| -> Result<()> {
            if iarg + n >= args.len() {
                bail!("Illegal fix ave/chunk {key} command: missing argument(s)");
            }
            Ok(())
        };
        match key {
            "norm" => {
                need(1)?;
                (f.norm_all, f.noscale) = match args[iarg + 1].as_str() {
                    "all" => (true, false),
                    "sample" => (false, false),
                    "none" => (false, true),
                    m => bail!("Unknown fix ave/chunk norm mode: {m}"),
                };
                iarg += 2;
            }
            "ave" => {
                need(1)?;
                iarg += 1;
                let (ave, n) = parse_ave(
                    args,
                    &mut iarg,
                    "ave/chunk",
                    |m| format!("Unknown fix ave/chunk ave mode: {m}"),
                    |n| format!("Illegal fix ave/chunk number of windows: {n}"),
                )?;
                f.ave = ave;
                if ave == Ave::Window {
                    f.nwindow = n;
                }
            }
            "bias" => bail!("Fix ave/chunk keyword bias is not supported by rlmp"),
            "adof" => {
                need(1)?;
                f.adof = numeric(&args[iarg + 1])?;
                iarg += 2;
            }
            "cdof" => {
                need(1)?;
                f.cdof = numeric(&args[iarg + 1])?;
                iarg += 2;
            }
            "file" | "append" => {
                need(1)?;
                // opened here, as LAMMPS does (a later error leaves it empty)
                file = Some(open_file(&args[iarg + 1], key == "append", "ave/chunk")?);
                iarg += 2;
            }
            "overwrite" => {
                f.overwrite = true;
                iarg += 1;
            }
            "format" => {
                need(1)?;
                f.format = Some(parse_format(&args[iarg + 1], "ave/chunk")?);
                iarg += 2;
            }
            "title1" | "title2" | "title3" => {
                need(1)?;
                let k = (key.as_bytes()[5] - b'1') as usize;
                titles[k] = Some(args[iarg + 1].clone());
                iarg += 2;
            }
            _ => bail!("Unknown fix ave/chunk keyword: {key}"),
        }
    }
    check_schedule("ave/chunk", (nevery, nrepeat, nfreq), f.ave, f.overwrite)?;
    for v in &f.values {
        if let Value::Ref(r) = v {
            r.check_peratom(sim, "fix ave/chunk")?;
        }
    }
    let locks = nrepeat > 1 || f.ave != Ave::One;
    // the chunk count is taken now (LAMMPS starts from 1 with a variable row count;
    // rlmp's thermo checks want the array's size)
    let (compress, ncoord, nchunk) =
        with_chunk(sim, &f.idchunk.clone(), "fix ave/chunk", |c, s| {
            if locks {
                c.lockcount += 1;
            }
            let n = c.peek_nchunk(s)?;
            Ok((c.compress, c.ncoord, n))
        })?;
    f.nchunk = nchunk.max(1);
    f.compress = compress;
    f.ncoord = ncoord;
    f.colextra = compress as usize + ncoord;
    if let Some(mut fp) = file {
        let mut h = String::new();
        match &titles[0] {
            Some(t) => h.push_str(&format!("{t}\n")),
            None => h.push_str(&format!(
                "# Chunk-averaged data for fix {} and group {}\n",
                info.id,
                sim.groups.names[info.group].clone().unwrap_or_default()
            )),
        }
        match &titles[1] {
            Some(t) => h.push_str(&format!("{t}\n")),
            None => h.push_str("# Timestep Number-of-chunks Total-count\n"),
        }
        match &titles[2] {
            Some(t) => h.push_str(&format!("{t}\n")),
            None => {
                h.push_str("# Chunk");
                if compress {
                    h.push_str(" OrigID");
                }
                for k in 0..ncoord {
                    h.push_str(&format!(" Coord{}", k + 1));
                }
                h.push_str(" Ncount");
                for n in &names {
                    h.push_str(&format!(" {n}"));
                }
                h.push('\n');
            }
        }
        fp.write_all(h.as_bytes())
            .map_err(|e| write_err("Error writing file header", e))?;
        f.filepos = fp.stream_position().unwrap_or(0);
        f.fp = Some(fp);
    }
    f.allocate()?;
    f.nvalid = nextvalid(sim.update.ntimestep, nevery, nrepeat, nfreq);
    // LAMMPS's constructor: addstep_compute_all(nvalid) (which computes the values
    // invoke is not known yet)
    sim.modify.addstep(f.nvalid, true);
    Ok(Box::new(f))
}

impl FixAveChunk {
    /// LAMMPS's `allocate()`: per-chunk arrays for `nchunk` chunks (totals restart at
    /// zero when they grow).
    fn allocate(&mut self) -> Result<()> {
        let n = self.nchunk;
        let nv = self.values.len();
        self.count_many.resize(n, 0.0);
        self.count_sum.resize(n, 0.0);
        self.values_many.resize(n * nv, 0.0);
        self.values_sum.resize(n * nv, 0.0);
        if n > self.count_total.len() || !self.allocated {
            self.count_total = vec![0.0; n];
            self.values_total = vec![0.0; n * nv];
            if self.ave == Ave::Window {
                if self.nwindow.saturating_mul(n * (nv + 1)) > 200_000_000 {
                    bail!(
                        "Fix ave/chunk window of {} x {n} chunks is too large for rlmp",
                        self.nwindow
                    );
                }
                self.count_list = vec![vec![0.0; n]; self.nwindow];
                self.values_list = vec![vec![0.0; n * nv]; self.nwindow];
            }
        }
        self.allocated = true;
        Ok(())
    }

    fn sample(&mut self, sim: &mut Sim) -> Result<()> {
        let step = sim.update.ntimestep;
        let nv = self.values.len();
        let id = self.id.clone();
        let idchunk = self.idchunk.clone();
        let (nrepeat, nevery, ave) = (self.nrepeat, self.nevery, self.ave);
        if self.irepeat == 0 {
            let first = self.irepeat == 0;
            let lockforever = self.lockforever;
            self.nchunk = with_chunk(sim, &idchunk, "fix ave/chunk", |c, s| {
                let n = c.setup_chunks(s)?;
                if first {
                    if nrepeat > 1 && ave == Ave::One {
                        c.lock(&id, step, step + (nrepeat - 1) * nevery)?;
                    } else if ave != Ave::One && !lockforever {
                        c.lock(&id, step, -1)?;
                    }
                }
                Ok(n)
            })?;
            if ave != Ave::One {
                self.lockforever = true;
            }
            self.allocate()?;
            for m in 0..self.nchunk {
                self.count_many[m] = 0.0;
                self.count_sum[m] = 0.0;
            }
            self.values_many.iter_mut().for_each(|v| *v = 0.0);
        } else if self.densityflag {
            with_chunk(sim, &idchunk, "fix ave/chunk", |c, s| c.setup_chunks(s))?;
        }
        let nchunk = self.nchunk;
        let mut count_one = vec![0.0; nchunk];
        let mut values_one = vec![0.0; nchunk * nv];
        // chunk indices, volumes and coordinates of this sample
        let (ichunk, vol_scalar, vol_vec, chunk_id, coord) =
            with_chunk(sim, &idchunk, "fix ave/chunk", |c, s| {
                c.compute_ichunk(s)?;
                Ok((
                    c.ichunk.clone(),
                    c.volume_scalar,
                    c.volume_vec.clone(),
                    c.chunk_id.clone(),
                    c.coord.clone(),
                ))
            })?;
        self.chunk_id = chunk_id;
        self.coord = coord;
        let gb = self.groupbit;
        let slot = |i: usize, mask: &[u32]| -> Option<usize> {
            let c = ichunk[i];
            if mask[i] & gb != 0 && c > 0 && (c as usize) <= nchunk {
                Some(c as usize - 1)
            } else {
                None
            }
        };
        {
            let a = &sim.atoms;
            for i in 0..a.len() {
                if let Some(k) = slot(i, &a.mask) {
                    count_one[k] += 1.0;
                }
            }
        }
        for (m, v) in self.values.iter().enumerate() {
            let per: Option<Vec<f64>> = match v {
                Value::Ref(r) => Some(r.peratom(sim, gb)?),
                _ => None,
            };
            let a = &sim.atoms;
            for i in 0..a.len() {
                let Some(k) = slot(i, &a.mask) else { continue };
                let add = match v {
                    Value::V(d) => a.v[i][*d],
                    Value::F(d) => a.f[i][*d],
                    Value::DensityNumber => 1.0,
                    Value::DensityMass | Value::Mass => a.mass_of(i),
                    Value::Temp => a.v[i].norm_squared() * a.mass_of(i),
                    Value::Ref(_) => per.as_ref().and_then(|p| p.get(i).copied()).unwrap_or(0.0),
                };
                values_one[k * nv + m] += add;
            }
        }
        let mvv2e = sim.units.mvv2e;
        let boltz = sim.units.boltz;
        let mv2d = mv2d(&sim.units.style);
        let vol = |m: usize| match &vol_vec {
            Some(v) => v.get(m).copied().unwrap_or(1.0),
            None => vol_scalar,
        };
        if self.norm_all {
            for m in 0..nchunk {
                self.count_many[m] += count_one[m];
                for j in 0..nv {
                    self.values_many[m * nv + j] += values_one[m * nv + j];
                }
            }
        } else {
            for m in 0..nchunk {
                self.count_many[m] = count_one[m];
                if self.count_many[m] > 0.0 {
                    for j in 0..nv {
                        let one = values_one[m * nv + j];
                        let add = match self.values[j] {
                            Value::Temp => {
                                mvv2e * one / ((self.cdof + self.adof * self.count_many[m]) * boltz)
                            }
                            Value::DensityNumber => one / vol(m),
                            Value::DensityMass => mv2d * (one / vol(m)),
                            _ if self.noscale => one,
                            _ => one / self.count_many[m],
                        };
                        self.values_many[m * nv + j] += add;
                    }
                }
                self.count_sum[m] += self.count_many[m];
            }
        }
        self.irepeat += 1;
        if self.irepeat < self.nrepeat {
            self.nvalid += self.nevery;
            return Ok(());
        }
        self.irepeat = 0;
        self.nvalid = step + self.nfreq - (self.nrepeat - 1) * self.nevery;
        if self.nrepeat > 1 && self.ave == Ave::One {
            with_chunk(sim, &idchunk, "fix ave/chunk", |c, _| {
                c.unlock(&id);
                Ok(())
            })?;
        }
        let repeat = self.nrepeat as f64;
        if self.norm_all {
            self.count_sum[..nchunk].copy_from_slice(&self.count_many[..nchunk]);
            self.values_sum.copy_from_slice(&self.values_many);
            for m in 0..nchunk {
                if self.count_sum[m] > 0.0 {
                    for j in 0..nv {
                        let s = &mut self.values_sum[m * nv + j];
                        match self.values[j] {
                            Value::Temp => {
                                *s *= mvv2e
                                    / ((repeat * self.cdof + self.adof * self.count_sum[m]) * boltz)
                            }
                            Value::DensityNumber => {
                                *s /= vol(m);
                                *s /= repeat;
                            }
                            Value::DensityMass => {
                                *s /= vol(m);
                                *s *= mv2d / repeat;
                            }
                            _ if self.noscale => *s /= repeat,
                            _ => *s /= self.count_sum[m],
                        }
                    }
                }
                self.count_sum[m] /= repeat;
            }
        } else {
            self.values_sum.copy_from_slice(&self.values_many);
            for m in 0..nchunk {
                for j in 0..nv {
                    self.values_sum[m * nv + j] /= repeat;
                }
                self.count_sum[m] /= repeat;
            }
        }
        match self.ave {
            Ave::One => {
                self.values_total[..nchunk * nv].copy_from_slice(&self.values_sum[..nchunk * nv]);
                self.count_total[..nchunk].copy_from_slice(&self.count_sum[..nchunk]);
                self.normcount = 1;
            }
            Ave::Running => {
                for k in 0..nchunk * nv {
                    self.values_total[k] += self.values_sum[k];
                }
                for m in 0..nchunk {
                    self.count_total[m] += self.count_sum[m];
                }
                self.normcount += 1;
            }
            Ave::Window => {
                let w = self.iwindow;
                for k in 0..nchunk * nv {
                    self.values_total[k] += self.values_sum[k];
                    if self.window_limit {
                        self.values_total[k] -= self.values_list[w][k];
                    }
                    self.values_list[w][k] = self.values_sum[k];
                }
                for m in 0..nchunk {
                    self.count_total[m] += self.count_sum[m];
                    if self.window_limit {
                        self.count_total[m] -= self.count_list[w][m];
                    }
                    self.count_list[w][m] = self.count_sum[m];
                }
                self.iwindow += 1;
                if self.iwindow == self.nwindow {
                    self.iwindow = 0;
                    self.window_limit = true;
                }
                self.normcount = if self.window_limit {
                    self.nwindow
                } else {
                    self.iwindow
                };
            }
        }
        self.write(step)
    }

    fn write(&mut self, step: i64) -> Result<()> {
        let Some(fp) = self.fp.as_mut() else {
            return Ok(());
        };
        let nv = self.values.len();
        let nchunk = self.nchunk;
        let norm = self.normcount as f64;
        let count: f64 = self.count_total[..nchunk].iter().sum();
        // LAMMPS 2025 prints this line with fmt's `{}` (shortest round-trip form)
        let mut s = format!("{step} {nchunk} {count}\n");
        for m in 0..nchunk {
            s.push_str(&format!("  {}", m + 1));
            let c = if self.compress {
                let j = self.chunk_id.get(m).copied().unwrap_or(1);
                s.push_str(&format!(" {j}"));
                (j.max(1) - 1) as usize
            } else {
                m
            };
            for k in 0..self.ncoord {
                let x = self.coord.get(c * self.ncoord + k).copied().unwrap_or(0.0);
                s.push_str(&format!(" {}", g(x)));
            }
            s.push_str(&format!(" {}", g(self.count_total[m] / norm)));
            for j in 0..nv {
                s.push_str(&fmt_value(
                    &self.format,
                    self.values_total[m * nv + j] / norm,
                ));
            }
            s.push('\n');
        }
        write_block(
            fp,
            &s,
            self.overwrite,
            self.filepos,
            "Error writing averaged chunk data",
        )
    }
}

impl Fix for FixAveChunk {
    fn mask(&self) -> u32 {
        mask::END_OF_STEP
    }
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        with_chunk(sim, &self.idchunk.clone(), "fix ave/chunk", |_, _| Ok(()))?;
        for v in &self.values {
            if let Value::Ref(r) = v {
                r.check_peratom(sim, "fix ave/chunk")?;
            }
        }
        if self.nvalid < sim.update.ntimestep {
            self.irepeat = 0;
            self.nvalid = nextvalid(sim.update.ntimestep, self.nevery, self.nrepeat, self.nfreq);
            sim.modify.addstep(self.nvalid, true);
        }
        Ok(())
    }
    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        self.end_of_step(sim)
    }
    fn needs_ev(&self, step: i64) -> bool {
        step == self.nvalid
    }
    fn end_of_step(&mut self, sim: &mut Sim) -> Result<()> {
        if sim.update.ntimestep != self.nvalid {
            return Ok(());
        }
        // computes invoked while sampling are invoked again at the next sample
        // (LAMMPS's clearstep_compute / addstep_compute(nvalid))
        sim.modify.clearstep();
        let r = self.sample(sim);
        sim.modify.addstep(self.nvalid, false);
        r
    }
    fn size_array(&self) -> (usize, usize) {
        (self.nchunk, self.colextra + 1 + self.values.len())
    }
    fn array_rows_variable(&self) -> bool {
        true
    }
    fn compute_array(&mut self, _sim: &mut Sim, i: usize, j: usize) -> Result<f64> {
        if i >= self.nchunk || self.count_total.len() < self.nchunk {
            return Ok(0.0);
        }
        if j < self.colextra {
            if self.compress {
                let id = self.chunk_id.get(i).copied().unwrap_or(0);
                if j == 0 {
                    return Ok(id as f64);
                }
                // LAMMPS indexes coord by the compressed row here
                return Ok(self
                    .coord
                    .get(i * self.ncoord + j - 1)
                    .copied()
                    .unwrap_or(0.0));
            }
            return Ok(self.coord.get(i * self.ncoord + j).copied().unwrap_or(0.0));
        }
        if self.normcount == 0 {
            return Ok(0.0);
        }
        let norm = self.normcount as f64;
        let j = j - self.colextra;
        if j == 0 {
            return Ok(self.count_total[i] / norm);
        }
        let nv = self.values.len();
        Ok(self
            .values_total
            .get(i * nv + j - 1)
            .map(|v| v / norm)
            .unwrap_or(0.0))
    }
    fn extensive(&self) -> bool {
        false
    }
    fn pack_global(&self, _sim: &Sim) -> Vec<f64> {
        // counters, then the running totals and the window lists
        let mut out = vec![
            self.irepeat as f64,
            self.nvalid as f64,
            self.iwindow as f64,
            self.window_limit as u8 as f64,
            self.normcount as f64,
            self.nchunk as f64,
            self.count_total.len() as f64,
            self.values_total.len() as f64,
            self.count_list.len() as f64,
        ];
        out.extend(&self.count_total);
        out.extend(&self.values_total);
        for (c, v) in self.count_list.iter().zip(&self.values_list) {
            out.extend(c);
            out.extend(v);
        }
        out
    }
    fn unpack_global(&mut self, _sim: &mut Sim, data: &[f64]) -> Result<()> {
        let bad = || Error::new("Invalid fix ave/chunk restart data".to_string());
        if data.len() < 9 {
            return Err(bad());
        }
        let n = |k: usize| -> Result<usize> {
            let v = data[k];
            if !(v >= 0.0 && v < 1.0e9) {
                return Err(bad());
            }
            Ok(v as usize)
        };
        let (nc, nvt, nl) = (n(6)?, n(7)?, n(8)?);
        let nv = self.values.len();
        let window_ok = if self.ave == Ave::Window {
            nl == self.nwindow && n(2)? < self.nwindow.max(1)
        } else {
            nl == 0
        };
        if nvt != nc * nv
            || n(5)? > nc
            || !window_ok
            || data.len() != 9 + nc + nvt + nl * (nc + nvt)
        {
            return Err(bad());
        }
        self.irepeat = data[0] as i64;
        self.nvalid = data[1] as i64;
        self.iwindow = n(2)?;
        self.window_limit = data[3] != 0.0;
        self.normcount = n(4)?;
        self.nchunk = n(5)?;
        let mut p = 9;
        self.count_total = data[p..p + nc].to_vec();
        p += nc;
        self.values_total = data[p..p + nvt].to_vec();
        p += nvt;
        self.count_list.clear();
        self.values_list.clear();
        for _ in 0..nl {
            self.count_list.push(data[p..p + nc].to_vec());
            p += nc;
            self.values_list.push(data[p..p + nvt].to_vec());
            p += nvt;
        }
        self.allocated = true;
        self.allocate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn next_valid_steps() {
        // Nevery 2, Nrepeat 3, Nfreq 10: samples 6 8 10
        assert_eq!(nextvalid(0, 2, 3, 10), 6);
        assert_eq!(nextvalid(10, 2, 3, 10), 16);
        // Nrepeat 1 on a multiple of Nfreq: this step
        assert_eq!(nextvalid(0, 10, 1, 10), 0);
        assert_eq!(nextvalid(20, 5, 1, 10), 20);
        assert_eq!(nextvalid(7, 5, 1, 10), 10);
        assert_eq!(nextvalid(0, 5, 2, 10), 5);
        // ave/time's start: the first multiple of Nfreq at or after it, without a loop
        assert_eq!(nextvalid_from(0, 5, 1, 10, 35), 40);
        assert_eq!(nextvalid_from(0, 5, 1, 10, 40), 40);
        assert_eq!(nextvalid_from(0, 1, 1, 1, i64::MAX - 5), i64::MAX - 5);
    }
    #[test]
    fn value_formats() {
        assert_eq!(fmt_value(&None, 0.5), " 0.5");
        assert_eq!(fmt_value(&None, 1.0 / 3.0), " 0.333333");
        let f = Some(parse_format("%10.4f", "ave/chunk").unwrap());
        assert_eq!(fmt_value(&f, -0.0662), "   -0.0662");
        assert!(parse_format("%d", "ave/chunk").is_err());
        assert!(parse_format("%g %g", "ave/chunk").is_err());
    }
}
