//! Restart files: `write_restart`, `read_restart`, `restart N file [file2]` and
//! `restart 0` (LAMMPS's WriteRestart / ReadRestart / Output restart settings), in
//! rlmp's own versioned text format. OWNER: restart helper.
//!
//! # Format (version 1)
//!
//! A line-oriented ASCII file. The first line is the magic line
//! `rlmp restart file, format 1`; every later line is a keyword and its values, in a
//! fixed order. Every floating-point value is written as the 16 hexadecimal digits of
//! its IEEE-754 bit pattern (`3ff0000000000000` is 1.0), so doubles round-trip bit for
//! bit; integers are decimal; command words (pair/bond coefficients, group names) are
//! written with bytes outside `!`..`~` and `%` as `%XX` (an empty word is `%`).
//!
//! ```text
//! rlmp restart file, format 1
//! version 22 Jul 2025                       (LAMMPS version rlmp follows)
//! units lj
//! atom_style hybrid sph bond                (name, then sub-styles for hybrid)
//! dimension 3
//! boundary p p p p p p                      (xlo xhi ylo yhi zlo zhi)
//! box LO.x HI.x LO.y HI.y LO.z HI.z
//! minbox MINLO.x MINHI.x ... (6)
//! small S.x S.y S.z                         (shrink-wrap margin)
//! box0 none | 6 values
//! ntimestep N
//! dt DT
//! atime ATIME ATIMESTEP
//! newton PAIR BOND                          (0/1)
//! special_lj W1 W2 W3 / special_coul W1 W2 W3
//! maxspecial N USED
//! types NTYPES NBONDTYPES
//! extra BOND_PER_ATOM SPECIAL_PER_ATOM
//! sort FREQ BINSIZE / map STYLE|none / comm CUTOFF VEL
//! mass T M SET                               (one line per type)
//! groups N, then N lines: group INDEX NAME
//! pair none | pair STYLE restart|norestart, then `cmds N` and N command lines
//! bond none | bond STYLE, then `cmds N` and N command lines
//! atoms N, then N lines:
//!   TAG TYPE MASK IX IY IZ X Y Z VX VY VZ [MOL NB (BTYPE PARTNER)*NB]
//!   [RHO DRHO ESPH DESPH CV VESTX VESTY VESTZ]
//! fixes N, then per fix with state: `fix ID STYLE none` or `fix ID STYLE global N
//!   G1..GN`, then `peratom NATOMS` and NATOMS lines TAG NVALUES V...
//! end
//! ```
//!
//! Counts in the file never size an allocation: lines are read one by one and a file
//! that ends early is an error. A LAMMPS binary restart file (its magic string
//! `LammpS RestartT`) and any other file are refused with an ERROR.
//!
//! # What is stored
//!
//! What LAMMPS stores: units, atom style, dimension, box and boundaries, timestep
//! number, dt and elapsed time, newton flags, special_bonds weights, per-type masses,
//! groups, atom_modify sort/map, comm_modify cutoff/vel, per-atom data (IDs, types,
//! group masks, image flags, x, v, molecule IDs, bonds, SPH fields), the pair style and
//! coefficients of styles that store them in LAMMPS (`restartinfo`: soft, zero; not
//! the SPH styles, nor a hybrid with an SPH sub-style), the bond style and
//! coefficients, and the state of fixes (their `pack_global` / `pack_atom`). Special
//! lists are rebuilt on reading, as LAMMPS does. Not stored, as in LAMMPS: fixes
//! themselves, computes, variables, thermo and dump settings, neighbor settings, and
//! the pair style of a style without restart info (`Must re-specify ...`).

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::atoms::NewAtom;
use crate::system::domain::Bound;
use crate::system::Vec3;
use std::collections::HashMap;
use std::fmt::Write as _;

/// The first line of every rlmp restart file.
pub const MAGIC: &str = "rlmp restart file, format 1";
/// The start of LAMMPS's binary restart files (its `MAGIC_STRING`).
const LAMMPS_MAGIC: &[u8] = b"LammpS RestartT";
/// Pair styles whose coefficients LAMMPS keeps in restart files (`restartinfo = 1`).
const PAIR_RESTART: &[&str] = &["soft", "zero"];

/// Fix state read from a restart file, waiting for a fix with the same ID and style
/// (LAMMPS's `Modify::*_restart_global/peratom`).
#[derive(Debug, Clone, Default)]
pub struct RestartFix {
    pub id: String,
    pub style: String,
    /// Global state (`None`: the fix stored none).
    pub global: Option<Vec<f64>>,
    /// Per-atom state by atom ID (`None`: the fix stored none).
    pub peratom: Option<HashMap<i64, Vec<f64>>>,
    pub used_global: bool,
    pub used_peratom: bool,
}

/// `restart N file [file2]` settings (LAMMPS's Output restart fields): a single-file
/// and a two-file (toggled) setting may be active at once; `restart 0` clears both.
#[derive(Debug, Clone, Default)]
pub struct Periodic {
    /// `restart N root`: every N steps, `*` in the name → the step.
    pub single: Option<(i64, String)>,
    /// `restart N file1 file2`: every N steps, the two files in turn.
    pub double: Option<(i64, [String; 2])>,
    /// Which of the two files is next.
    pub toggle: usize,
    /// Next step each setting is due (LAMMPS's next_restart_single/double).
    pub next_single: i64,
    pub next_double: i64,
    /// Step of the last file written.
    pub last: Option<i64>,
}

impl Periodic {
    /// The next step a file is due (LAMMPS's `next_restart`).
    fn next(&self) -> Option<i64> {
        let a = self.single.as_ref().map(|_| self.next_single);
        let b = self.double.as_ref().map(|_| self.next_double);
        match (a, b) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
}

// ---------------------------------------------------------------- encoding

fn hex(v: f64) -> String {
    format!("{:016x}", v.to_bits())
}

fn enc_word(w: &str) -> String {
    if w.is_empty() {
        return "%".into();
    }
    let mut s = String::new();
    for b in w.bytes() {
        if (b'!'..=b'~').contains(&b) && b != b'%' {
            s.push(b as char);
        } else {
            let _ = write!(s, "%{b:02X}");
        }
    }
    s
}

fn dec_word(w: &str) -> Option<String> {
    if w == "%" {
        return Some(String::new());
    }
    let b = w.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let h = w.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(h, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

fn bound_letter(b: Bound) -> char {
    b.letter()
}

fn bound_of(c: &str) -> Option<Bound> {
    Some(match c {
        "p" => Bound::Periodic,
        "f" => Bound::Fixed,
        "s" => Bound::Shrink,
        "m" => Bound::ShrinkMin,
        _ => return None,
    })
}

// ---------------------------------------------------------------- writing

/// The restart file text of the current state (atoms as they are: the caller wraps
/// them first for `write_restart`).
pub fn restart_text(sim: &Sim) -> Result<String> {
    let mut s = String::new();
    let a = &sim.atoms;
    let d = &sim.domain;
    let f = &sim.force;
    let u = &sim.update;
    let version = crate::VERSION.split(" - ").next().unwrap_or(crate::VERSION);
    let _ = writeln!(s, "{MAGIC}");
    let _ = writeln!(s, "version {version}");
    let _ = writeln!(s, "units {}", sim.units.style);
    let _ = writeln!(s, "atom_style {}", a.style.name);
    if a.style.name == "hybrid" {
        let _ = writeln!(s, "substyles {}", a.style.substyles.join(" "));
    }
    let _ = writeln!(s, "dimension {}", d.dimension);
    let b: Vec<String> = d
        .boundary
        .iter()
        .flat_map(|p| p.iter().map(|&x| bound_letter(x).to_string()))
        .collect();
    let _ = writeln!(s, "boundary {}", b.join(" "));
    let v3 = |v: &Vec3| format!("{} {} {}", hex(v.x), hex(v.y), hex(v.z));
    let lohi = |lo: &Vec3, hi: &Vec3| {
        format!(
            "{} {} {} {} {} {}",
            hex(lo.x),
            hex(hi.x),
            hex(lo.y),
            hex(hi.y),
            hex(lo.z),
            hex(hi.z)
        )
    };
    let _ = writeln!(s, "box {}", lohi(&d.boxlo, &d.boxhi));
    let _ = writeln!(s, "minbox {}", lohi(&d.minlo, &d.minhi));
    let _ = writeln!(s, "small {}", v3(&d.small));
    match &sim.neighbor.box0 {
        Some((lo, hi)) => {
            let _ = writeln!(s, "box0 {}", lohi(lo, hi));
        }
        None => {
            let _ = writeln!(s, "box0 none");
        }
    }
    let _ = writeln!(s, "ntimestep {}", u.ntimestep);
    let _ = writeln!(s, "dt {}", hex(u.dt));
    let _ = writeln!(s, "atime {} {}", hex(u.atime), u.atimestep);
    let _ = writeln!(
        s,
        "newton {} {}",
        f.newton_pair as i32, f.newton_bond as i32
    );
    let w3 = |w: &[f64; 4]| format!("{} {} {}", hex(w[1]), hex(w[2]), hex(w[3]));
    let _ = writeln!(s, "special_lj {}", w3(&f.special_lj));
    let _ = writeln!(s, "special_coul {}", w3(&f.special_coul));
    let _ = writeln!(
        s,
        "maxspecial {} {}",
        f.maxspecial, f.special_extra_used as i32
    );
    let _ = writeln!(s, "types {} {}", a.ntypes, a.nbondtypes);
    let _ = writeln!(
        s,
        "extra {} {}",
        a.extra_bond_per_atom, a.extra_special_per_atom
    );
    let _ = writeln!(s, "sort {} {}", a.sortfreq, hex(a.userbinsize));
    let _ = writeln!(
        s,
        "map {}",
        a.map_style
            .as_deref()
            .map(enc_word)
            .unwrap_or("none".into())
    );
    let _ = writeln!(
        s,
        "comm {} {}",
        hex(sim.neighbor.comm_cutoff),
        sim.neighbor.comm_vel as i32
    );
    for t in 1..=a.ntypes {
        let _ = writeln!(s, "mass {t} {} {}", hex(a.mass[t]), a.mass_set[t] as i32);
    }
    let groups: Vec<(usize, &String)> = sim
        .groups
        .names
        .iter()
        .enumerate()
        .filter_map(|(k, n)| n.as_ref().map(|n| (k, n)))
        .collect();
    let _ = writeln!(s, "groups {}", groups.len());
    for (k, n) in groups {
        let _ = writeln!(s, "group {k} {}", enc_word(n));
    }
    let cmds = |s: &mut String, c: &[Vec<String>]| {
        let _ = writeln!(s, "cmds {}", c.len());
        for l in c {
            let w: Vec<String> = l.iter().map(|x| enc_word(x)).collect();
            let _ = writeln!(s, "{}", w.join(" "));
        }
    };
    if f.pair.is_some() {
        let keep = pair_stores_restart(&f.pair_cmds);
        let _ = writeln!(
            s,
            "pair {} {}",
            enc_word(&f.pair_style),
            if keep { "restart" } else { "norestart" }
        );
        // LAMMPS's hybrid styles store their sub-styles and settings but not which
        // sub-style serves which type pair: their pair_coeff lines are not kept
        let hybrid = f.pair_style.starts_with("hybrid");
        let kept: Vec<Vec<String>> = if !keep {
            Vec::new()
        } else if hybrid {
            f.pair_cmds
                .iter()
                .filter(|c| c[0] == "pair_style")
                .cloned()
                .collect()
        } else {
            f.pair_cmds.clone()
        };
        cmds(&mut s, &kept);
    } else {
        let _ = writeln!(s, "pair none");
    }
    if f.bond.is_some() && a.style.molecular {
        let _ = writeln!(s, "bond {}", enc_word(&f.bond_style));
        cmds(&mut s, &f.bond_cmds);
    } else {
        let _ = writeln!(s, "bond none");
    }
    let _ = writeln!(s, "atoms {}", a.len());
    for i in 0..a.len() {
        let im = a.image[i];
        let _ = write!(
            s,
            "{} {} {} {} {} {} {} {}",
            a.tag[i],
            a.typ[i],
            a.mask[i],
            im[0],
            im[1],
            im[2],
            v3(&a.x[i]),
            v3(&a.v[i])
        );
        if a.style.molecular {
            let _ = write!(s, " {} {}", a.molecule[i], a.bonds[i].len());
            for &(t, p) in &a.bonds[i] {
                let _ = write!(s, " {t} {p}");
            }
        }
        if a.style.sph {
            let _ = write!(
                s,
                " {} {} {} {} {} {}",
                hex(a.rho[i]),
                hex(a.drho[i]),
                hex(a.esph[i]),
                hex(a.desph[i]),
                hex(a.cv[i]),
                v3(&a.vest[i])
            );
        }
        s.push('\n');
    }
    // fixes: global state, then per-atom state keyed by atom ID
    let mut fixes = String::new();
    let mut nfix = 0;
    for slot in &sim.modify.fixes {
        let Some(fx) = slot.fix.as_ref() else {
            continue;
        };
        let g = fx.pack_global(sim);
        let mut rows = Vec::new();
        let mut buf = Vec::new();
        for i in 0..a.len() {
            buf.clear();
            fx.pack_atom(i, &mut buf);
            if !buf.is_empty() {
                let mut r = format!("{} {}", a.tag[i], buf.len());
                for v in &buf {
                    r.push(' ');
                    r.push_str(&hex(*v));
                }
                rows.push(r);
            }
        }
        if g.is_empty() && rows.is_empty() {
            continue;
        }
        nfix += 1;
        let gs: Vec<String> = g.iter().map(|v| hex(*v)).collect();
        let _ = writeln!(
            fixes,
            "fix {} {} {}{}{}",
            enc_word(&slot.info.id),
            enc_word(&slot.info.style),
            if g.is_empty() { "none" } else { "global" },
            if g.is_empty() { "" } else { " " },
            if g.is_empty() {
                String::new()
            } else {
                format!("{} {}", g.len(), gs.join(" "))
            }
        );
        let _ = writeln!(fixes, "peratom {}", rows.len());
        for r in rows {
            let _ = writeln!(fixes, "{r}");
        }
    }
    let _ = writeln!(s, "fixes {nfix}");
    s.push_str(&fixes);
    s.push_str("end\n");
    Ok(s)
}

/// True when LAMMPS keeps the pair style's coefficients in a restart file: the style
/// (or every hybrid sub-style) has `restartinfo`.
fn pair_stores_restart(cmds: &[Vec<String>]) -> bool {
    // the last pair_style command holds the current settings
    let Some(first) = cmds.iter().rev().find(|c| c[0] == "pair_style") else {
        return false;
    };
    let Some(style) = first.get(1) else {
        return false;
    };
    if style == "hybrid" || style == "hybrid/overlay" || style == "hybrid/scaled" {
        let subs: Vec<&String> = first[2..]
            .iter()
            .filter(|w| crate::styles::pair::factory(w).is_some())
            .collect();
        !subs.is_empty() && subs.iter().all(|w| PAIR_RESTART.contains(&w.as_str()))
    } else {
        PAIR_RESTART.contains(&style.as_str())
    }
}

fn io_reason(e: &std::io::Error) -> String {
    let msg = e.to_string();
    msg.split(" (os error").next().unwrap_or(&msg).to_string()
}

/// Write the restart file `file` (no wrapping, no init: LAMMPS's `WriteRestart::write`).
pub fn write_file(sim: &Sim, file: &str) -> Result<()> {
    let text = restart_text(sim)?;
    let mut f = match std::fs::File::create(file) {
        Ok(f) => f,
        Err(e) => bail!("Cannot open restart file {file}: {}", io_reason(&e)),
    };
    use std::io::Write;
    if let Err(e) = f.write_all(text.as_bytes()).and_then(|_| f.flush()) {
        bail!("Error writing restart file {file}: {}", io_reason(&e));
    }
    Ok(())
}

/// `write_restart file`: system init, wrap atoms into the box, write.
pub fn write_restart(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Write_restart command before simulation box is defined");
    }
    if args.is_empty() {
        bail!("Illegal write_restart command: missing argument(s)");
    }
    match args.get(1).map(String::as_str) {
        None => {}
        Some("noinit") if args.len() == 2 => {}
        Some(k @ ("fileper" | "nfile")) => {
            bail!("Write_restart keyword {k} is not supported by rlmp")
        }
        Some(k) => bail!("Illegal write_restart command: unknown keyword {k}"),
    }
    let noinit = args.len() == 2;
    let file = args[0].replacen('*', &sim.update.ntimestep.to_string(), 1);
    if file.contains('%') {
        bail!("Write_restart file names with % (one file per processor) are not supported by rlmp");
    }
    if !noinit {
        sim.message("System init for write_restart ...");
        check_pair_restart(sim)?;
        crate::engine::build::init(sim)?;
        crate::styles::modify::call_fixes(sim, 0, |f, s| f.init(s))?;
    }
    // the file keeps the positions and image flags as they were before the wrap: the
    // next run's init sees them unwrapped, as the second run of `run N; run N` does
    // (fix rigid sets its bodies up there from x and the image flags, before the
    // setup wraps them); wrapping x - k L then unwrapping it with image + k is not
    // bit-identical
    let raw = (
        sim.atoms.tag.clone(),
        sim.atoms.x.clone(),
        sim.atoms.image.clone(),
    );
    crate::engine::build::pbc(sim)?;
    let x = std::mem::take(&mut sim.atoms.x);
    let r = sim.domain.reset_box(&x);
    sim.atoms.x = x;
    r?;
    crate::engine::build::comm_setup(sim, false);
    crate::engine::build::remove_lost(sim);
    if raw.0 != sim.atoms.tag {
        // atoms were lost: write the wrapped state
        return write_file(sim, &file);
    }
    let wrapped_x = std::mem::replace(&mut sim.atoms.x, raw.1);
    let wrapped_image = std::mem::replace(&mut sim.atoms.image, raw.2);
    let r = write_file(sim, &file);
    sim.atoms.x = wrapped_x;
    sim.atoms.image = wrapped_image;
    r
}

/// `restart 0`, `restart N root`, `restart N file1 file2`.
pub fn restart_cmd(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal restart command: missing argument(s)");
    }
    if args[0].starts_with("v_") {
        bail!("Restart every variable is not supported by rlmp");
    }
    let every = crate::util::inumeric(&args[0])?;
    if every == 0 {
        if args.len() != 1 {
            bail!("Illegal restart command");
        }
        sim.output.restart = None;
        return Ok(());
    }
    if every < 0 {
        bail!("Illegal restart command");
    }
    let files: Vec<String> = args[1..]
        .iter()
        .take_while(|a| !matches!(a.as_str(), "fileper" | "nfile"))
        .cloned()
        .collect();
    if files.len() + 1 < args.len() {
        bail!(
            "Restart keyword {} is not supported by rlmp",
            args[files.len() + 1]
        );
    }
    match files.len() {
        1 => {}
        2 => {
            if files.iter().any(|f| f.contains('*')) {
                bail!("Illegal restart command: toggled restart files cannot contain '*'");
            }
        }
        _ => bail!("Illegal restart command"),
    }
    if files.iter().any(|f| f.contains('%')) {
        bail!("Restart file names with % (one file per processor) are not supported by rlmp");
    }
    let p = sim.output.restart.get_or_insert_with(Periodic::default);
    if files.len() == 1 {
        p.single = Some((every, files[0].clone()));
    } else {
        p.double = Some((every, [files[0].clone(), files[1].clone()]));
    }
    Ok(())
}

/// Run setup: the next step each periodic restart setting is due (LAMMPS's
/// Output::setup).
pub fn setup(sim: &mut Sim) {
    let step = sim.update.ntimestep;
    if let Some(p) = sim.output.restart.as_mut() {
        if let Some((n, _)) = &p.single {
            p.next_single = (step / n) * n + n;
        }
        if let Some((n, _)) = &p.double {
            p.next_double = (step / n) * n + n;
        }
    }
}

/// True when a periodic restart file is due at this step: LAMMPS's
/// `Neighbor::decide` then forces a rebuild (atoms wrapped into the box) before the
/// file is written.
pub fn due(sim: &Sim) -> bool {
    sim.output
        .restart
        .as_ref()
        .and_then(|p| p.next())
        .is_some_and(|n| n == sim.update.ntimestep)
}

/// End of a step: write the periodic restart files that are due (the single file,
/// then the toggled one, as LAMMPS's Output::write).
pub fn write_step(sim: &mut Sim) -> Result<()> {
    if !due(sim) {
        return Ok(());
    }
    let step = sim.update.ntimestep;
    let Some(p) = sim.output.restart.clone() else {
        return Ok(());
    };
    let fresh = p.last != Some(step);
    let mut toggle = p.toggle;
    if let Some((_, f)) = p.single.as_ref().filter(|_| p.next_single == step) {
        if fresh {
            write_file(sim, &f.replacen('*', &step.to_string(), 1))?;
        }
    }
    if let Some((_, f)) = p.double.as_ref().filter(|_| p.next_double == step) {
        if fresh {
            write_file(sim, &f[toggle])?;
            toggle = 1 - toggle;
        }
    }
    if let Some(q) = sim.output.restart.as_mut() {
        if let Some((n, _)) = &q.single {
            if q.next_single == step {
                q.next_single += n;
            }
        }
        if let Some((n, _)) = &q.double {
            if q.next_double == step {
                q.next_double += n;
            }
        }
        q.toggle = toggle;
        q.last = Some(step);
    }
    Ok(())
}

// ---------------------------------------------------------------- reading

/// LAMMPS's Force::init check: a pair style that stored no restart info must be given
/// again before the run.
pub fn check_pair_restart(sim: &Sim) -> Result<()> {
    if let Some(style) = &sim.force.pair_restart {
        if sim.force.pair.is_none() {
            bail!("Must re-specify non-restarted pair style ({style}) after read_restart");
        }
    }
    Ok(())
}

/// Lines of a restart file with the position, for error messages.
struct Reader<'a> {
    file: &'a str,
    lines: std::str::Lines<'a>,
    lineno: usize,
}

impl<'a> Reader<'a> {
    fn corrupt(&self, what: &str) -> crate::error::Error {
        crate::err!(
            "Incomplete or corrupted rlmp restart file {} (line {}: {what})",
            self.file,
            self.lineno
        )
    }
    fn line(&mut self) -> Result<Vec<&'a str>> {
        match self.lines.next() {
            Some(l) => {
                self.lineno += 1;
                Ok(l.split_ascii_whitespace().collect())
            }
            None => {
                self.lineno += 1;
                Err(self.corrupt("the file ends early"))
            }
        }
    }
    /// The next line, which must start with `key`; its other words.
    fn expect(&mut self, key: &str) -> Result<Vec<&'a str>> {
        let w = self.line()?;
        if w.first() != Some(&key) {
            return Err(self.corrupt(&format!("expected '{key}'")));
        }
        Ok(w[1..].to_vec())
    }
    fn expect_n(&mut self, key: &str, n: usize) -> Result<Vec<&'a str>> {
        let w = self.expect(key)?;
        if w.len() != n {
            return Err(self.corrupt(&format!("'{key}' needs {n} values")));
        }
        Ok(w)
    }
    fn f(&self, s: &str) -> Result<f64> {
        if s.len() != 16 {
            return Err(self.corrupt(&format!("bad number {s}")));
        }
        u64::from_str_radix(s, 16)
            .map(f64::from_bits)
            .map_err(|_| self.corrupt(&format!("bad number {s}")))
    }
    fn i(&self, s: &str) -> Result<i64> {
        s.parse::<i64>()
            .map_err(|_| self.corrupt(&format!("bad integer {s}")))
    }
    fn u(&self, s: &str) -> Result<usize> {
        s.parse::<usize>()
            .map_err(|_| self.corrupt(&format!("bad count {s}")))
    }
    fn b(&self, s: &str) -> Result<bool> {
        match s {
            "0" => Ok(false),
            "1" => Ok(true),
            _ => Err(self.corrupt(&format!("bad flag {s}"))),
        }
    }
    fn word(&self, s: &str) -> Result<String> {
        dec_word(s).ok_or_else(|| self.corrupt(&format!("bad word {s}")))
    }
    fn v3(&self, w: &[&str]) -> Result<Vec3> {
        Ok(Vec3::new(self.f(w[0])?, self.f(w[1])?, self.f(w[2])?))
    }
    fn lohi(&self, w: &[&str]) -> Result<(Vec3, Vec3)> {
        let v: Vec<f64> = w.iter().map(|s| self.f(s)).collect::<Result<_>>()?;
        Ok((Vec3::new(v[0], v[2], v[4]), Vec3::new(v[1], v[3], v[5])))
    }
    fn cmds(&mut self) -> Result<Vec<Vec<String>>> {
        let w = self.expect_n("cmds", 1)?;
        let n = self.u(w[0])?;
        let mut out = Vec::new();
        for _ in 0..n {
            let l = self.line()?;
            if l.is_empty() {
                return Err(self.corrupt("empty command line"));
            }
            out.push(l.iter().map(|s| self.word(s)).collect::<Result<Vec<_>>>()?);
        }
        Ok(out)
    }
}

/// The restart file to read: `*` picks the file with the largest timestep.
fn resolve_file(name: &str) -> Result<String> {
    let Some(star) = name.find('*') else {
        return Ok(name.to_string());
    };
    let path = std::path::Path::new(name);
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let base = path
        .file_name()
        .map(|b| b.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (pre, post) = match base.find('*') {
        Some(k) => (base[..k].to_string(), base[k + 1..].to_string()),
        None => bail!("Cannot open restart file {name}"),
    };
    let mut best: Option<(u64, String)> = None;
    if let Ok(rd) = std::fs::read_dir(&dir) {
        for e in rd.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            if n.len() > pre.len() + post.len() && n.starts_with(&pre) && n.ends_with(&post) {
                let mid = &n[pre.len()..n.len() - post.len()];
                if let Ok(v) = mid.parse::<u64>() {
                    if mid.bytes().all(|c| c.is_ascii_digit())
                        && best.as_ref().is_none_or(|(b, _)| v > *b)
                    {
                        best = Some((v, mid.to_string()));
                    }
                }
            }
        }
    }
    match best {
        Some((_, mid)) => Ok(format!("{}{}{}", &name[..star], mid, &name[star + 1..])),
        None => bail!("Found no restart file matching pattern {name}"),
    }
}

/// `read_restart file`.
pub fn read_restart(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal read_restart command: missing argument(s)");
    }
    if args.len() > 1 {
        if args[1] == "remap" {
            bail!("Read_restart keyword remap is not supported by rlmp");
        }
        bail!("Illegal read_restart command: unknown keyword {}", args[1]);
    }
    if sim.domain.box_exist {
        bail!("Cannot read_restart after simulation box is defined\nFor more information see https://docs.lammps.org/err0034");
    }
    let start = std::time::Instant::now();
    sim.message("Reading restart file ...");
    let file = resolve_file(&args[0])?;
    // the head first: a device or a huge foreign file is refused before it is read
    use std::io::Read;
    let mut fh = match std::fs::File::open(&file) {
        Ok(f) => f,
        Err(e) => bail!("Cannot open restart file {file}: {}", io_reason(&e)),
    };
    let mut bytes = Vec::new();
    let head = (&mut fh)
        .take(MAGIC.len() as u64 + 1)
        .read_to_end(&mut bytes);
    if let Err(e) = head {
        bail!("Cannot open restart file {file}: {}", io_reason(&e));
    }
    let magic_ok = bytes.len() == MAGIC.len() + 1
        && bytes.starts_with(MAGIC.as_bytes())
        && bytes.ends_with(b"\n");
    if magic_ok {
        if let Err(e) = fh.read_to_end(&mut bytes) {
            bail!("Error reading restart file {file}: {}", io_reason(&e));
        }
    }
    if bytes.starts_with(LAMMPS_MAGIC) {
        bail!("Restart file {file} is a LAMMPS binary restart file: rlmp reads only its own restart files (written by rlmp's write_restart or restart; see README, Restarts)");
    }
    let first = bytes.split(|&b| b == b'\n').next().unwrap_or(&[]);
    if first != MAGIC.as_bytes() {
        if first.starts_with(b"rlmp restart file") {
            bail!(
                "Restart file {file} has an unsupported rlmp restart format: {} (this rlmp reads '{MAGIC}')",
                String::from_utf8_lossy(first)
            );
        }
        bail!("Invalid restart file {file}: not an rlmp restart file");
    }
    // a file cut short anywhere lacks the closing line
    if !bytes.ends_with(b"\nend\n") {
        bail!("Incomplete or corrupted rlmp restart file {file} (it does not end with the line 'end')");
    }
    let Ok(text) = std::str::from_utf8(&bytes) else {
        bail!("Incomplete or corrupted rlmp restart file {file} (not text)");
    };
    let mut r = Reader {
        file: &file,
        lines: text.lines(),
        lineno: 0,
    };
    r.line()?; // magic
    read_body(sim, &mut r, start)
}

fn read_body(sim: &mut Sim, r: &mut Reader, start: std::time::Instant) -> Result<()> {
    let w = r.expect("version")?;
    let version = w.join(" ");
    let me = crate::VERSION.split(" - ").next().unwrap_or(crate::VERSION);
    sim.message(&format!("  restart file = {version}, LAMMPS = {me}"));
    let w = r.expect_n("units", 1)?;
    sim.units = crate::system::Units::new(w[0]).map_err(|_| r.corrupt("unknown units"))?;
    sim.neighbor.skin = None;
    let w = r.expect_n("atom_style", 1)?;
    let mut style_args = vec![w[0].to_string()];
    if w[0] == "hybrid" {
        let s = r.expect("substyles")?;
        style_args.extend(s.iter().map(|x| x.to_string()));
    }
    let style = crate::system::AtomStyle::from_args(&style_args)
        .map_err(|e| r.corrupt(&format!("atom style: {}", e.msg)))?;
    sim.message(&format!(
        "  restoring atom style {} from restart",
        style.name
    ));
    sim.atoms = crate::system::Atoms::new();
    sim.atoms.style = style;
    let w = r.expect_n("dimension", 1)?;
    let dim = r.u(w[0])?;
    if dim != 2 && dim != 3 {
        return Err(r.corrupt("bad dimension"));
    }
    sim.domain.dimension = dim;
    let w = r.expect_n("boundary", 6)?;
    for d in 0..3 {
        for k in 0..2 {
            sim.domain.boundary[d][k] =
                bound_of(w[2 * d + k]).ok_or_else(|| r.corrupt("bad boundary"))?;
        }
        if (sim.domain.boundary[d][0] == Bound::Periodic)
            != (sim.domain.boundary[d][1] == Bound::Periodic)
        {
            return Err(r.corrupt("bad boundary"));
        }
    }
    let w = r.expect_n("box", 6)?;
    let (lo, hi) = r.lohi(&w)?;
    if (0..3).any(|d| !(lo[d].is_finite() && hi[d].is_finite() && lo[d] < hi[d])) {
        return Err(r.corrupt("bad box"));
    }
    sim.domain.boxlo = lo;
    sim.domain.boxhi = hi;
    let w = r.expect_n("minbox", 6)?;
    let (mlo, mhi) = r.lohi(&w)?;
    sim.domain.minlo = mlo;
    sim.domain.minhi = mhi;
    let w = r.expect_n("small", 3)?;
    sim.domain.small = r.v3(&w)?;
    let w = r.expect("box0")?;
    sim.neighbor.box0 = match w.len() {
        1 if w[0] == "none" => None,
        6 => Some(r.lohi(&w)?),
        _ => return Err(r.corrupt("bad box0")),
    };
    let w = r.expect_n("ntimestep", 1)?;
    let step = r.i(w[0])?;
    if step < 0 {
        return Err(r.corrupt("negative timestep"));
    }
    let w = r.expect_n("dt", 1)?;
    let dt = r.f(w[0])?;
    let w = r.expect_n("atime", 2)?;
    let (atime, atimestep) = (r.f(w[0])?, r.i(w[1])?);
    let u = &mut sim.update;
    u.ntimestep = step;
    u.dt = dt;
    u.dt_default = false;
    u.atime = atime;
    u.atimestep = atimestep;
    u.firststep = step;
    u.laststep = step;
    u.beginstep = step;
    u.endstep = step;
    let w = r.expect_n("newton", 2)?;
    sim.force.newton_pair = r.b(w[0])?;
    sim.force.newton_bond = r.b(w[1])?;
    let w = r.expect_n("special_lj", 3)?;
    for (k, x) in w.iter().enumerate() {
        sim.force.special_lj[k + 1] = r.f(x)?;
    }
    let w = r.expect_n("special_coul", 3)?;
    for (k, x) in w.iter().enumerate() {
        sim.force.special_coul[k + 1] = r.f(x)?;
    }
    let w = r.expect_n("maxspecial", 2)?;
    sim.force.maxspecial = r.u(w[0])?;
    sim.force.special_extra_used = r.b(w[1])?;
    let w = r.expect_n("types", 2)?;
    let ntypes =
        crate::system::atoms::check_types(r.u(w[0])?, "atom").map_err(|e| r.corrupt(&e.msg))?;
    let nbondtypes =
        crate::system::atoms::check_types(r.u(w[1])?, "bond").map_err(|e| r.corrupt(&e.msg))?;
    let w = r.expect_n("extra", 2)?;
    let (eb, es) = (r.u(w[0])?, r.u(w[1])?);
    let w = r.expect_n("sort", 2)?;
    let (sortfreq, binsize) = (r.i(w[0])?, r.f(w[1])?);
    let w = r.expect_n("map", 1)?;
    let map = if w[0] == "none" {
        None
    } else {
        Some(r.word(w[0])?)
    };
    let w = r.expect_n("comm", 2)?;
    sim.neighbor.comm_cutoff = r.f(w[0])?;
    sim.neighbor.comm_vel = r.b(w[1])?;

    // the box exists from here on
    let boxmsg = crate::commands::setup::create_box::box_text(sim, "  ");
    sim.message(&boxmsg);
    sim.domain.box_exist = true;
    sim.message("  1 by 1 by 1 MPI processor grid");
    let a = &mut sim.atoms;
    a.set_ntypes(ntypes);
    a.nbondtypes = nbondtypes;
    a.extra_bond_per_atom = eb;
    a.extra_special_per_atom = es;
    a.sortfreq = sortfreq;
    a.userbinsize = binsize;
    a.map_style = map;
    for t in 1..=ntypes {
        let w = r.expect_n("mass", 3)?;
        if r.u(w[0])? != t {
            return Err(r.corrupt("bad mass type"));
        }
        sim.atoms.mass[t] = r.f(w[1])?;
        sim.atoms.mass_set[t] = r.b(w[2])?;
    }
    let w = r.expect_n("groups", 1)?;
    let ng = r.u(w[0])?;
    if ng > 32 {
        return Err(r.corrupt("too many groups"));
    }
    let mut names = vec![None; 32];
    for _ in 0..ng {
        let w = r.expect_n("group", 2)?;
        let k = r.u(w[0])?;
        if k >= 32 {
            return Err(r.corrupt("bad group index"));
        }
        names[k] = Some(r.word(w[1])?);
    }
    if names[0].as_deref() != Some("all") {
        return Err(r.corrupt("group 0 must be all"));
    }
    sim.groups.names = names;
    crate::styles::compute::ensure_defaults(sim)?;

    // force field
    let w = r.expect("pair")?;
    let mut pair_cmds = None;
    match w.as_slice() {
        ["none"] => {}
        [name, kind @ ("restart" | "norestart")] => {
            let name = r.word(name)?;
            let cmds = r.cmds()?;
            if *kind == "restart" {
                pair_cmds = Some((name, cmds));
            } else {
                sim.message(&format!("  pair style {name} stores no restart info"));
                sim.force.pair = None;
                sim.force.pair_style = "none".into();
                sim.force.pair_restart = Some(name);
            }
        }
        _ => return Err(r.corrupt("bad pair line")),
    }
    if let Some((name, cmds)) = pair_cmds {
        sim.message(&format!("  restoring pair style {name} from restart"));
        replay(sim, r, &cmds, &["pair_style", "pair_coeff"])?;
    }
    let w = r.expect("bond")?;
    match w.as_slice() {
        ["none"] => {}
        [name] => {
            let name = r.word(name)?;
            let cmds = r.cmds()?;
            sim.message(&format!("  restoring bond style {name} from restart"));
            replay(sim, r, &cmds, &["bond_style", "bond_coeff"])?;
        }
        _ => return Err(r.corrupt("bad bond line")),
    }

    // atoms
    let w = r.expect_n("atoms", 1)?;
    let natoms = r.u(w[0])?;
    let (molecular, sph) = (sim.atoms.style.molecular, sim.atoms.style.sph);
    let mut masks = Vec::new();
    let mut bonds = Vec::new();
    let mut extra = Vec::new();
    for _ in 0..natoms {
        let w = r.line()?;
        let need = 12;
        if w.len() < need {
            return Err(r.corrupt("short atom line"));
        }
        let tag = r.i(w[0])?;
        if tag <= 0 || sim.atoms.index_of(tag).is_some() {
            return Err(r.corrupt("bad or repeated atom ID"));
        }
        let typ = r.i(w[1])?;
        if typ < 1 || typ as usize > ntypes {
            return Err(r.corrupt("bad atom type"));
        }
        let mask: u32 = w[2].parse().map_err(|_| r.corrupt("bad group mask"))?;
        let img =
            |s: &str| -> Result<i32> { s.parse::<i32>().map_err(|_| r.corrupt("bad image flag")) };
        let image = [img(w[3])?, img(w[4])?, img(w[5])?];
        let x = r.v3(&w[6..9])?;
        let v = r.v3(&w[9..12])?;
        let mut k = 12;
        let mut mol = 0;
        let mut bl = Vec::new();
        if molecular {
            if w.len() < k + 2 {
                return Err(r.corrupt("short atom line"));
            }
            mol = r.i(w[k])?;
            let nb = r.u(w[k + 1])?;
            k += 2;
            if w.len() < k + 2 * nb {
                return Err(r.corrupt("short atom line"));
            }
            for _ in 0..nb {
                let t = r.i(w[k])?;
                let p = r.i(w[k + 1])?;
                if t == 0 || t.unsigned_abs() as usize > nbondtypes || p <= 0 {
                    return Err(r.corrupt("bad bond"));
                }
                bl.push((t as i32, p));
                k += 2;
            }
        }
        let mut sphv = [0.0; 8];
        if sph {
            if w.len() < k + 8 {
                return Err(r.corrupt("short atom line"));
            }
            for (j, s) in sphv.iter_mut().enumerate() {
                *s = r.f(w[k + j])?;
            }
            k += 8;
        }
        if w.len() != k {
            return Err(r.corrupt("extra values on atom line"));
        }
        sim.atoms.push(NewAtom {
            tag,
            typ: typ as i32,
            x,
            v,
            image,
            molecule: mol,
            rho: sphv[0],
            esph: sphv[2],
            cv: sphv[4],
        });
        masks.push(mask | 1);
        bonds.push(bl);
        extra.push(sphv);
    }
    let a = &mut sim.atoms;
    a.mask = masks;
    a.bonds = bonds;
    if sph {
        for (i, e) in extra.iter().enumerate() {
            a.drho[i] = e[1];
            a.desph[i] = e[3];
            a.vest[i] = Vec3::new(e[5], e[6], e[7]);
        }
    }
    // fixes
    let w = r.expect_n("fixes", 1)?;
    let nfix = r.u(w[0])?;
    let mut pending = Vec::new();
    for _ in 0..nfix {
        let w = r.expect("fix")?;
        if w.len() < 3 {
            return Err(r.corrupt("short fix line"));
        }
        let id = r.word(w[0])?;
        let style = r.word(w[1])?;
        let global = match w[2] {
            "none" if w.len() == 3 => None,
            "global" if w.len() >= 4 => {
                let n = r.u(w[3])?;
                if w.len() != 4 + n {
                    return Err(r.corrupt("bad fix global count"));
                }
                Some(w[4..].iter().map(|s| r.f(s)).collect::<Result<Vec<_>>>()?)
            }
            _ => return Err(r.corrupt("bad fix line")),
        };
        let w = r.expect_n("peratom", 1)?;
        let n = r.u(w[0])?;
        let mut per = HashMap::new();
        for _ in 0..n {
            let l = r.line()?;
            if l.len() < 2 {
                return Err(r.corrupt("short fix atom line"));
            }
            let tag = r.i(l[0])?;
            let m = r.u(l[1])?;
            if l.len() != 2 + m {
                return Err(r.corrupt("bad fix atom count"));
            }
            let vals = l[2..].iter().map(|s| r.f(s)).collect::<Result<Vec<_>>>()?;
            per.insert(tag, vals);
        }
        pending.push(RestartFix {
            id,
            style,
            global,
            peratom: (n > 0).then_some(per),
            used_global: false,
            used_peratom: false,
        });
    }
    r.expect_n("end", 0)?;
    sim.modify.restart_fixes = pending;

    sim.message(&format!("  {natoms} atoms"));
    if molecular {
        sim.message(&format!("  {} bonds", sim.atoms.nbonds()));
        crate::engine::special::build(sim);
    }
    sim.message(&format!(
        "  read_restart CPU = {:.3} seconds",
        start.elapsed().as_secs_f64()
    ));
    Ok(())
}

/// Run the stored style/coefficient commands (only the two named commands).
fn replay(sim: &mut Sim, r: &Reader, cmds: &[Vec<String>], allowed: &[&str]) -> Result<()> {
    for c in cmds {
        if !allowed.contains(&c[0].as_str()) {
            return Err(r.corrupt(&format!("unexpected command {}", c[0])));
        }
        let f = crate::commands::lookup(&c[0]).ok_or_else(|| r.corrupt("unknown command"))?;
        f(sim, &c[1..]).map_err(|e| r.corrupt(&format!("{}: {}", c[0], e.msg)))?;
    }
    Ok(())
}

/// A fix was just defined (slot `k`): give it the state stored under its ID and style
/// (LAMMPS's Modify::add_fix restart checks and messages).
pub fn restore_fix(sim: &mut Sim, k: usize) -> Result<()> {
    let (id, style) = {
        let i = &sim.modify.fixes[k].info;
        (i.id.clone(), i.style.clone())
    };
    let Some(p) = sim
        .modify
        .restart_fixes
        .iter()
        .position(|f| f.id == id && f.style == style)
    else {
        return Ok(());
    };
    if let Some(g) = sim.modify.restart_fixes[p].global.clone() {
        crate::styles::modify::with_fix(sim, k, |f, s| f.unpack_global(s, &g))?;
        sim.modify.restart_fixes[p].used_global = true;
        sim.message(&format!(
            "Resetting global fix info from restart file:\n  fix style: {style}, fix ID: {id}"
        ));
    }
    if let Some(per) = sim.modify.restart_fixes[p].peratom.take() {
        {
            let Sim { modify, atoms, .. } = sim;
            if let Some(f) = modify.fixes[k].fix.as_mut() {
                for (i, t) in atoms.tag.iter().enumerate() {
                    if let Some(v) = per.get(t) {
                        f.unpack_atom(i, v);
                    }
                }
            }
        }
        let rf = &mut sim.modify.restart_fixes[p];
        rf.peratom = Some(per);
        rf.used_peratom = true;
        sim.message(&format!(
            "Resetting peratom fix info from restart file:\n  fix style: {style}, fix ID: {id}"
        ));
    }
    Ok(())
}

/// First init after read_restart: report which stored fix state was used and drop it
/// (LAMMPS's Modify::restart_deallocate).
pub fn report_fix_info(sim: &mut Sim) {
    if sim.modify.restart_fixes.is_empty() {
        return;
    }
    let fixes = std::mem::take(&mut sim.modify.restart_fixes);
    let mut text = String::new();
    for (global, what) in [(true, "global"), (false, "peratom")] {
        let have: Vec<&RestartFix> = fixes
            .iter()
            .filter(|f| {
                if global {
                    f.global.is_some()
                } else {
                    f.peratom.is_some()
                }
            })
            .collect();
        if have.is_empty() {
            continue;
        }
        let unused: Vec<&&RestartFix> = have
            .iter()
            .filter(|f| {
                if global {
                    !f.used_global
                } else {
                    !f.used_peratom
                }
            })
            .collect();
        if unused.is_empty() {
            let _ = writeln!(text, "All restart file {what} fix info was re-assigned");
        } else {
            let _ = writeln!(text, "Unused restart file {what} fix info:");
            for f in unused {
                let _ = writeln!(text, "  fix style: {}, fix ID: {}", f.style, f.id);
            }
        }
    }
    if !text.is_empty() {
        text.pop();
        sim.message(&text);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_round_trip() {
        for w in ["", "a b", "%", "x\ty", "naïve", "v_a*2"] {
            assert_eq!(dec_word(&enc_word(w)).as_deref(), Some(w));
            assert!(!enc_word(w).contains(' '));
        }
        assert_eq!(dec_word("%G1"), None);
        assert_eq!(dec_word("%4"), None);
    }

    #[test]
    fn hex_round_trip() {
        for v in [0.1, -0.0, 1e-300, f64::MAX, 5e-324, 1.0 / 3.0] {
            let h = hex(v);
            assert_eq!(
                f64::from_bits(u64::from_str_radix(&h, 16).unwrap()).to_bits(),
                v.to_bits()
            );
        }
    }
}
