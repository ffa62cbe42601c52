//! `read_data file [keywords]`: header, Masses, Atoms (atomic, bond, sph, hybrid column
//! orders), Velocities, Bonds, Pair/PairIJ/Bond Coeffs, with LAMMPS's messages and
//! error texts. Atoms are remapped into periodic dimensions and kept only inside the
//! box (`Did not assign all atoms correctly` otherwise).

use super::create_box::{box_text, check_2d};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::atoms::{check_types, NewAtom};
use crate::system::Vec3;
use crate::util::{inumeric, numeric};
use std::time::Instant;

/// Options of the read_data command line.
struct Opts {
    add: Option<String>,
    shift: Vec3,
    toff: i64,
    boff: i64,
    extra_atom_types: usize,
    extra_bond_types: usize,
    extra_bond_per_atom: Option<usize>,
    extra_special_per_atom: Option<usize>,
    group: Option<String>,
    nocoeff: bool,
}

fn options(args: &[String]) -> Result<Opts> {
    let mut o = Opts {
        add: None,
        shift: Vec3::zeros(),
        toff: 0,
        boff: 0,
        extra_atom_types: 0,
        extra_bond_types: 0,
        extra_bond_per_atom: None,
        extra_special_per_atom: None,
        group: None,
        nocoeff: false,
    };
    let mut i = 0;
    let need = |i: usize, n: usize, kw: &str| -> Result<()> {
        if i + n >= args.len() {
            bail!("Illegal read_data {kw} command: missing argument(s)");
        }
        Ok(())
    };
    while i < args.len() {
        let kw = args[i].as_str();
        match kw {
            "add" => {
                need(i, 1, kw)?;
                let v = args[i + 1].as_str();
                if v != "append" && v != "merge" {
                    inumeric(v)?;
                }
                o.add = Some(v.to_string());
                i += 2;
            }
            "offset" => {
                need(i, 5, kw)?;
                o.toff = inumeric(&args[i + 1])?;
                o.boff = inumeric(&args[i + 2])?;
                for a in &args[i + 3..i + 6] {
                    if inumeric(a)? != 0 {
                        bail!("Read_data offsets for angles/dihedrals/impropers are not supported by rlmp");
                    }
                }
                i += 6;
            }
            "shift" => {
                need(i, 3, kw)?;
                o.shift = Vec3::new(
                    numeric(&args[i + 1])?,
                    numeric(&args[i + 2])?,
                    numeric(&args[i + 3])?,
                );
                i += 4;
            }
            "extra/atom/types" => {
                need(i, 1, kw)?;
                o.extra_atom_types = crate::util::unumeric(&args[i + 1])?;
                i += 2;
            }
            "extra/bond/types" => {
                need(i, 1, kw)?;
                o.extra_bond_types = crate::util::unumeric(&args[i + 1])?;
                i += 2;
            }
            "extra/bond/per/atom" => {
                need(i, 1, kw)?;
                o.extra_bond_per_atom = Some(crate::util::unumeric(&args[i + 1])?);
                i += 2;
            }
            "extra/special/per/atom" => {
                need(i, 1, kw)?;
                o.extra_special_per_atom = Some(crate::util::unumeric(&args[i + 1])?);
                i += 2;
            }
            "extra/angle/types"
            | "extra/dihedral/types"
            | "extra/improper/types"
            | "extra/angle/per/atom"
            | "extra/dihedral/per/atom"
            | "extra/improper/per/atom" => {
                need(i, 1, kw)?;
                if crate::util::unumeric(&args[i + 1])? != 0 {
                    bail!("Read_data keyword {kw} is not supported by rlmp");
                }
                i += 2;
            }
            "group" => {
                need(i, 1, kw)?;
                o.group = Some(args[i + 1].clone());
                i += 2;
            }
            "nocoeff" => {
                o.nocoeff = true;
                i += 1;
            }
            "fix" => bail!("Read_data keyword fix is not supported by rlmp"),
            _ => bail!("Illegal read_data command: unknown keyword {kw}"),
        }
    }
    Ok(o)
}

/// The data file as lines, with a cursor.
struct Lines<'a> {
    lines: Vec<&'a str>,
    pos: usize,
}

impl<'a> Lines<'a> {
    fn next(&mut self) -> Result<&'a str> {
        if self.pos >= self.lines.len() {
            bail!("Unexpected end of data file");
        }
        self.pos += 1;
        Ok(self.lines[self.pos - 1])
    }
    /// Next non-blank line (comment stripped), or None at end of file.
    fn next_keyword(&mut self) -> Option<(&'a str, &'a str)> {
        while self.pos < self.lines.len() {
            let raw = self.lines[self.pos];
            self.pos += 1;
            let (body, comment) = match raw.find('#') {
                Some(p) => (&raw[..p], raw[p + 1..].trim()),
                None => (raw, ""),
            };
            if !body.trim().is_empty() {
                return Some((body.trim(), comment));
            }
        }
        None
    }
    /// `n` data lines with comments stripped (blank lines are an error in LAMMPS'
    /// fixed-count sections, they count as lines).
    fn take(&mut self, n: usize) -> Result<Vec<&'a str>> {
        // the count comes from the file's header: never allocate from it
        let mut v = Vec::with_capacity(n.min(self.lines.len() - self.pos));
        for _ in 0..n {
            let l = self.next()?;
            let l = match l.find('#') {
                Some(p) => &l[..p],
                None => l,
            };
            v.push(l.trim());
        }
        Ok(v)
    }
}

#[derive(Default)]
struct Header {
    natoms: usize,
    nbonds: usize,
    ntypes: usize,
    nbondtypes: usize,
    extra_bond: usize,
    extra_special: usize,
    lo: Option<Vec3>,
    hi: Option<Vec3>,
}

/// A count of the header (LAMMPS `bigint`: atoms, bonds ...); `w` is all digits.
fn parse_count(w: &str) -> Result<usize> {
    match w.parse::<i64>() {
        Ok(v) if v < i64::MAX => Ok(v as usize),
        Ok(_) => bail!("System in data file is too big"),
        Err(_) => bail!("Integer {w} in input script or data file is out of range"),
    }
}

/// A per-type count of the header (LAMMPS `int`: atom types, bond types ...).
fn parse_types(w: &str) -> Result<usize> {
    Ok(crate::util::inumeric32(w)? as usize)
}

/// The header's count lines rlmp reads.
const COUNT_LINES: &[&str] = &[
    "atoms",
    "bonds",
    "atom types",
    "bond types",
    "extra bond per atom",
    "extra special per atom",
];

/// Count lines of topology the atom styles of rlmp do not have (allowed when 0).
const NO_TOPOLOGY: &[&str] = &[
    "angles",
    "dihedrals",
    "impropers",
    "angle types",
    "dihedral types",
    "improper types",
    "extra angle per atom",
    "extra dihedral per atom",
    "extra improper per atom",
];

/// Count lines of bonus data (never allowed).
const NO_BONUS: &[&str] = &["ellipsoids", "lines", "triangles", "bodies"];

/// Parse one header line; false when it is not a header line (a section starts).
fn header_line(h: &mut Header, line: &str) -> Result<bool> {
    let w: Vec<&str> = line.split_whitespace().collect();
    let is_num = |s: &str| s.parse::<f64>().is_ok();
    // LAMMPS matches count lines as `^\s*\d+\s+atoms\s` ...: digits only
    let is_count = |s: &str| s.bytes().all(|b| b.is_ascii_digit());
    if w.len() >= 2 && is_num(w[0]) {
        let rest = w[1..].join(" ");
        let count_kw = COUNT_LINES.contains(&rest.as_str())
            || NO_TOPOLOGY.contains(&rest.as_str())
            || NO_BONUS.contains(&rest.as_str());
        if count_kw && !is_count(w[0]) {
            return Ok(false);
        }
        match rest.as_str() {
            "atoms" => h.natoms = parse_count(w[0])?,
            "bonds" => h.nbonds = parse_count(w[0])?,
            "atom types" => h.ntypes = check_types(parse_types(w[0])?, "atom")?,
            "bond types" => h.nbondtypes = check_types(parse_types(w[0])?, "bond")?,
            "extra bond per atom" => h.extra_bond = parse_types(w[0])?,
            "extra special per atom" => h.extra_special = parse_types(w[0])?,
            k if NO_TOPOLOGY.contains(&k) => {
                if parse_count(w[0])? != 0 {
                    bail!("No {} allowed with this atom style", w[1]);
                }
            }
            k if NO_BONUS.contains(&k) => {
                bail!("No {} allowed with this atom style", w[1])
            }
            _ => {
                if w.len() == 4 && is_num(w[1]) {
                    let d = match (w[2], w[3]) {
                        ("xlo", "xhi") => 0,
                        ("ylo", "yhi") => 1,
                        ("zlo", "zhi") => 2,
                        _ => return Ok(false),
                    };
                    let lo = h.lo.get_or_insert(Vec3::new(-0.5, -0.5, -0.5));
                    lo[d] = numeric(w[0])?;
                    let hi = h.hi.get_or_insert(Vec3::new(0.5, 0.5, 0.5));
                    hi[d] = numeric(w[1])?;
                } else if w.len() == 6 && w[3..] == ["xy", "xz", "yz"] {
                    bail!("Triclinic boxes (xy xz yz in a data file) are not supported by rlmp");
                } else {
                    return Ok(false);
                }
            }
        }
        return Ok(true);
    }
    Ok(false)
}

/// Column layout of the Atoms section for the current atom style.
#[derive(Clone, Copy, PartialEq)]
enum Col {
    Id,
    Type,
    X,
    Y,
    Z,
    Mol,
    Rho,
    Esph,
    Cv,
}

/// The Atoms-section columns of an atom style (LAMMPS's `fields_data_atom`).
pub fn atom_columns(style: &crate::system::AtomStyle) -> Vec<&'static str> {
    let cols = columns(style);
    cols.iter()
        .map(|c| match c {
            Col::Id => "id",
            Col::Type => "type",
            Col::X => "x",
            Col::Y => "y",
            Col::Z => "z",
            Col::Mol => "mol",
            Col::Rho => "rho",
            Col::Esph => "esph",
            Col::Cv => "cv",
        })
        .collect()
}

fn columns(style: &crate::system::AtomStyle) -> Vec<Col> {
    use Col::*;
    if style.name == "hybrid" {
        let mut c = vec![Id, Type, X, Y, Z];
        for s in &style.substyles {
            match s.as_str() {
                "bond" => c.push(Mol),
                "sph" => c.extend([Rho, Esph, Cv]),
                _ => {}
            }
        }
        c
    } else {
        match style.name.as_str() {
            "bond" => vec![Id, Mol, Type, X, Y, Z],
            "sph" => vec![Id, Type, Rho, Esph, Cv, X, Y, Z],
            _ => vec![Id, Type, X, Y, Z],
        }
    }
}

fn bad_atom(line: &str) -> crate::error::Error {
    crate::err!(
        "Incorrect format in Atoms section of data file: {line}\nFor more information see https://docs.lammps.org/err0002"
    )
}

/// Parse one Atoms line; `nwords` is the word count of the section's first line
/// (image flags are all or none).
fn parse_atom(cols: &[Col], line: &str, nwords: usize) -> Result<NewAtom> {
    let w: Vec<&str> = line.split_whitespace().collect();
    if (nwords != cols.len() && nwords != cols.len() + 3) || w.len() != nwords {
        return Err(bad_atom(line));
    }
    let f = |s: &str| -> Result<f64> { numeric(s) };
    let int = |s: &str| -> Result<i64> { s.parse::<i64>().map_err(|_| bad_atom(line)) };
    let mut a = NewAtom::default();
    for (c, s) in cols.iter().zip(&w) {
        match c {
            Col::Id => a.tag = int(s)?,
            Col::Type => a.typ = int(s)? as i32,
            Col::X => a.x.x = f(s)?,
            Col::Y => a.x.y = f(s)?,
            Col::Z => a.x.z = f(s)?,
            Col::Mol => a.molecule = int(s)?,
            Col::Rho => a.rho = f(s)?,
            Col::Esph => a.esph = f(s)?,
            Col::Cv => a.cv = f(s)?,
        }
    }
    if w.len() == cols.len() + 3 {
        for d in 0..3 {
            a.image[d] = int(w[cols.len() + d])? as i32;
        }
    }
    Ok(a)
}

/// The `read_data` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal read_data command: missing argument(s)");
    }
    let start = Instant::now();
    let o = options(&args[1..])?;
    if o.add.is_none() && sim.domain.box_exist {
        bail!("Cannot read_data without add keyword after simulation box is defined");
    }
    if o.add.is_some() && !sim.domain.box_exist {
        bail!("Cannot use read_data add before simulation box is defined");
    }
    if o.add.is_some() && (o.extra_atom_types > 0 || o.extra_bond_types > 0) {
        bail!("Cannot use any read_data extra/*/types keyword with add keyword");
    }
    let file = &args[0];
    let text = match std::fs::read(file) {
        Ok(b) => String::from_utf8_lossy(&b).into_owned(),
        Err(e) => {
            let msg = e.to_string();
            let msg = msg.split(" (os error").next().unwrap_or(&msg).to_string();
            bail!("Cannot open file {file}: {msg}");
        }
    };
    let mut lines = Lines {
        lines: text.lines().collect(),
        pos: 0,
    };
    sim.message("Reading data file ...");
    lines.next()?; // title line
    let mut h = Header::default();
    let mut section: Option<(&str, &str)> = None;
    while let Some((body, comment)) = lines.next_keyword() {
        if !header_line(&mut h, body)? {
            section = Some((body, comment));
            break;
        }
    }
    let molecular = sim.atoms.style.molecular;
    if h.nbonds > 0 && !molecular {
        bail!("No bonds allowed with this atom style");
    }
    let adding = o.add.is_some();
    if !adding {
        sim.domain.boxlo = h.lo.unwrap_or(Vec3::new(-0.5, -0.5, -0.5));
        sim.domain.boxhi = h.hi.unwrap_or(Vec3::new(0.5, 0.5, 0.5));
        check_2d(sim, "Read_data")?;
    }
    if adding {
        let flo = h.lo.unwrap_or(Vec3::new(-0.5, -0.5, -0.5)) + o.shift;
        let fhi = h.hi.unwrap_or(Vec3::new(0.5, 0.5, 0.5)) + o.shift;
        let (oldlo, oldhi) = (sim.domain.boxlo, sim.domain.boxhi);
        sim.domain.boxlo = oldlo.inf(&flo);
        sim.domain.boxhi = oldhi.sup(&fhi);
        if sim.domain.boxlo != oldlo || sim.domain.boxhi != oldhi {
            sim.warning("Non-zero image flags with growing box can produce bad coordinates");
        }
    }
    let boxmsg = box_text(sim, "  ");
    sim.message(&boxmsg);
    sim.domain.set_initial_box(false)?;
    if !adding {
        sim.domain.box_exist = true;
        sim.atoms.set_ntypes(check_types(
            h.ntypes.saturating_add(o.extra_atom_types),
            "atom",
        )?);
        sim.atoms.nbondtypes =
            check_types(h.nbondtypes.saturating_add(o.extra_bond_types), "bond")?;
        sim.atoms.extra_bond_per_atom = o.extra_bond_per_atom.unwrap_or(h.extra_bond);
        sim.atoms.extra_special_per_atom = o.extra_special_per_atom.unwrap_or(h.extra_special);
        crate::styles::compute::ensure_defaults(sim)?;
    } else {
        if h.ntypes as i64 + o.toff > sim.atoms.ntypes as i64 {
            bail!("Read_data header atom types exceed the defined atom types");
        }
        if h.nbondtypes as i64 + o.boff > sim.atoms.nbondtypes as i64 {
            bail!("Read_data header bond types exceed the defined bond types");
        }
    }
    sim.message("  1 by 1 by 1 MPI processor grid");

    let id_offset = match o.add.as_deref() {
        Some("append") => sim.atoms.max_tag(),
        Some("merge") | None => 0,
        Some(n) => inumeric(n)?,
    };
    let nlocal_prev = sim.atoms.len();
    let cols = columns(&sim.atoms.style);
    let mut atoms_read = false;
    let mut bond_lines: Vec<&str> = Vec::new();
    let mut bonds_seen = false;
    while let Some((kw, comment)) = section {
        let kw_norm = kw.split_whitespace().collect::<Vec<_>>().join(" ");
        lines.next()?; // the blank line after a section title
        match kw_norm.as_str() {
            "Atoms" => {
                let cstyle = comment.split_whitespace().next().unwrap_or("");
                if !cstyle.is_empty() && cstyle != sim.atoms.style.name {
                    sim.warning(&format!(
                        "Atom style in data file {cstyle} differs from currently defined atom style {}",
                        sim.atoms.style.name
                    ));
                }
                sim.message("  reading atoms ...");
                let data = lines.take(h.natoms)?;
                read_atoms(sim, &cols, &data, &o, id_offset)?;
                let n = sim.atoms.len() - nlocal_prev;
                sim.message(&format!("  {n} atoms"));
                if n != h.natoms {
                    bail!("Did not assign all atoms correctly\nFor more information see https://docs.lammps.org/err0016");
                }
                atoms_read = true;
            }
            "Velocities" => {
                if !atoms_read {
                    bail!("Must read Atoms before Velocities");
                }
                sim.message("  reading velocities ...");
                let data = lines.take(h.natoms)?;
                for l in &data {
                    let w: Vec<&str> = l.split_whitespace().collect();
                    let bad =
                        || crate::err!("Incorrect format in Velocities section of data file: {l}");
                    if w.len() != 4 {
                        return Err(bad());
                    }
                    let tag = w[0].parse::<i64>().map_err(|_| bad())? + id_offset;
                    let mut v = Vec3::zeros();
                    for d in 0..3 {
                        v[d] = numeric(w[1 + d])?;
                    }
                    match sim.atoms.index_of(tag) {
                        Some(i) => sim.atoms.v[i] = v,
                        None => bail!(
                            "Invalid atom ID {} in Velocities section of data file: {l}",
                            w[0]
                        ),
                    }
                }
                sim.message(&format!("  {} velocities", h.natoms));
            }
            "Masses" => {
                let data = lines.take(h.ntypes)?;
                for l in &data {
                    let w: Vec<&str> = l.split_whitespace().collect();
                    if w.len() != 2 {
                        bail!("Incorrect format in Masses section of data file: {l}");
                    }
                    let t = inumeric(w[0])? + o.toff;
                    if t < 1 || t > sim.atoms.ntypes as i64 {
                        bail!("Invalid type for mass set");
                    }
                    super::mass::set_mass(sim, &t.to_string(), w[1])?;
                }
            }
            "Bonds" => {
                if h.nbonds == 0 {
                    bail!("Invalid data file section: Bonds");
                }
                if !atoms_read {
                    bail!("Must read Atoms before Bonds");
                }
                sim.message("  scanning bonds ...");
                bond_lines = lines.take(h.nbonds)?;
                let mut count = std::collections::HashMap::new();
                for l in &bond_lines {
                    let w: Vec<&str> = l.split_whitespace().collect();
                    if w.len() == 4 {
                        if let Ok(a1) = w[2].parse::<i64>() {
                            *count.entry(a1 + id_offset).or_insert(0usize) += 1;
                        }
                    }
                }
                let mut maxb = count.values().copied().max().unwrap_or(0);
                if !adding {
                    maxb += sim.atoms.extra_bond_per_atom;
                }
                sim.message(&format!("  {maxb} = max bonds/atom"));
                bonds_seen = true;
            }
            "Pair Coeffs" | "PairIJ Coeffs" => {
                let ij = kw_norm.starts_with("PairIJ");
                let n = sim.atoms.ntypes;
                let nl = if ij { n * (n + 1) / 2 } else { n };
                if sim.force.pair.is_none() && !o.nocoeff {
                    bail!("Must define pair_style before {kw_norm}");
                }
                let cur = sim.force.pair.as_ref().map(|p| p.style().to_string());
                style_warning(sim, "Pair", comment, cur);
                let data = lines.take(nl)?;
                if !o.nocoeff {
                    for l in &data {
                        let w: Vec<&str> = l.split_whitespace().collect();
                        if w.is_empty() {
                            bail!("Unexpected empty line in {kw_norm} section");
                        }
                        let mut cargs: Vec<String> = Vec::with_capacity(w.len() + 1);
                        if !ij {
                            cargs.push(w[0].to_string());
                        }
                        cargs.extend(w.iter().map(|x| x.to_string()));
                        run_command(sim, "pair_coeff", &cargs)?;
                    }
                }
            }
            "Bond Coeffs" => {
                if !molecular {
                    bail!("Invalid data file section: Bond Coeffs");
                }
                if sim.force.bond.is_none() && !o.nocoeff {
                    bail!("Must define bond_style before Bond Coeffs");
                }
                let cur = sim.force.bond.as_ref().map(|b| b.style().to_string());
                style_warning(sim, "Bond", comment, cur);
                let data = lines.take(h.nbondtypes)?;
                if !o.nocoeff {
                    for l in &data {
                        let cargs: Vec<String> = l.split_whitespace().map(String::from).collect();
                        run_command(sim, "bond_coeff", &cargs)?;
                    }
                }
            }
            _ => {
                if kw_norm.ends_with("Coeffs")
                    || matches!(
                        kw_norm.as_str(),
                        "Angles"
                            | "Dihedrals"
                            | "Impropers"
                            | "Ellipsoids"
                            | "Lines"
                            | "Triangles"
                            | "Bodies"
                    )
                {
                    bail!("Data file section {kw_norm} is not supported by rlmp");
                }
                bail!("Unknown identifier in data file: {kw}");
            }
        }
        section = lines.next_keyword();
    }
    if h.natoms > 0 && !atoms_read {
        bail!("No atoms in data file");
    }
    if h.nbonds > 0 && !bonds_seen {
        bail!("Needed topology not in data file");
    }
    if bonds_seen {
        let b = box_text(sim, "  ");
        sim.message(&b);
        sim.message("  1 by 1 by 1 MPI processor grid");
        sim.message("  reading bonds ...");
        read_bonds(sim, &bond_lines, id_offset, o.boff)?;
        sim.message(&format!("  {} bonds", h.nbonds));
    }
    if let Some(g) = &o.group {
        let gi = sim.groups.find_or_create(g)?;
        let bit = crate::system::Groups::bit(gi);
        for m in sim.atoms.mask[nlocal_prev..].iter_mut() {
            *m |= bit;
        }
    }
    super::grow_fixes(sim)?;
    if molecular {
        crate::engine::special::build(sim);
    }
    sim.message(&format!(
        "  read_data CPU = {:.3} seconds",
        start.elapsed().as_secs_f64()
    ));
    Ok(())
}

/// Run a coefficient command on data-file words (no substitution, and the input
/// driver's "last input line" stays the read_data line).
fn run_command(sim: &mut Sim, name: &str, args: &[String]) -> Result<()> {
    match crate::commands::lookup(name) {
        Some(f) => f(sim, args),
        None => bail!("Unknown command: {name}"),
    }
}

/// LAMMPS's "... style in data file differs from currently defined ... style" warning
/// (an undefined style reads as `zero`, as LAMMPS 22 Jul 2025 prints it).
fn style_warning(sim: &mut Sim, what: &str, comment: &str, current: Option<String>) {
    let file_style = comment.split_whitespace().next().unwrap_or("");
    let cur = current.unwrap_or_else(|| "zero".to_string());
    if !file_style.is_empty() && file_style != cur {
        let lower = what.to_lowercase();
        sim.warning(&format!(
            "{what} style {file_style} in data file differs from currently defined {lower} style {cur}"
        ));
    }
}

fn read_atoms(sim: &mut Sim, cols: &[Col], data: &[&str], o: &Opts, id_offset: i64) -> Result<()> {
    let dom = sim.domain.clone();
    let prd = dom.prd();
    let mut lo = dom.boxlo;
    let mut hi = dom.boxhi;
    for d in 0..3 {
        if dom.periodic(d) {
            lo[d] -= prd[d] * 1.0e-6;
            hi[d] += prd[d] * 1.0e-6;
        }
    }
    let ntypes = sim.atoms.ntypes as i64;
    let sph = sim.atoms.style.sph;
    let nwords = data
        .first()
        .map(|l| l.split_whitespace().count())
        .unwrap_or(0);
    for l in data {
        let mut a = parse_atom(cols, l, nwords)?;
        if a.tag <= 0 {
            bail!("Invalid atom ID {} in Atoms section of data file", a.tag);
        }
        a.tag += id_offset;
        let t = a.typ as i64 + o.toff;
        if t <= 0 || t > ntypes {
            bail!(
                "Invalid atom type {} in Atoms section of data file: {l}",
                a.typ
            );
        }
        a.typ = t as i32;
        if !sph {
            a.cv = 0.0;
        }
        if dom.dimension == 2 {
            if a.x.z.abs() > 1.0e-12 {
                bail!("Read_data atom z coord is non-zero for 2d simulation");
            }
            if a.image[2] != 0 {
                bail!("Z-direction image flag must be 0 for 2d-systems");
            }
            a.x.z = 0.0;
        }
        a.x += o.shift;
        dom.remap(&mut a.x, &mut a.image)?;
        if (0..3).all(|d| a.x[d] >= lo[d] && a.x[d] < hi[d]) {
            if sim.atoms.index_of(a.tag).is_some() {
                bail!("Duplicate atom IDs exist");
            }
            sim.atoms.push(a);
        }
    }
    Ok(())
}

fn read_bonds(sim: &mut Sim, data: &[&str], id_offset: i64, boff: i64) -> Result<()> {
    let nbt = sim.atoms.nbondtypes as i64;
    let maxtag = sim.atoms.max_tag();
    let newton = sim.force.newton_bond;
    for l in data {
        let w: Vec<&str> = l.split_whitespace().collect();
        let bad = || crate::err!("Incorrect format in Bonds section of data file: {l}");
        if w.len() != 4 {
            return Err(bad());
        }
        let p = |s: &str| s.parse::<i64>().map_err(|_| bad());
        let _id = p(w[0])?;
        let btype = p(w[1])? + boff;
        let a1 = p(w[2])? + id_offset;
        let a2 = p(w[3])? + id_offset;
        if a1 <= 0 || a1 > maxtag || a2 <= 0 || a2 > maxtag || a1 == a2 {
            bail!("Invalid atom ID in Bonds section of data file: {l}");
        }
        if btype <= 0 || btype > nbt {
            bail!("Invalid bond type in Bonds section of data file: {l}");
        }
        if let Some(i) = sim.atoms.index_of(a1) {
            sim.atoms.bonds[i].push((btype as i32, a2));
        }
        if !newton {
            if let Some(j) = sim.atoms.index_of(a2) {
                sim.atoms.bonds[j].push((btype as i32, a1));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::AtomStyle;

    #[test]
    fn hybrid_columns() {
        let s = AtomStyle::from_args(&["hybrid".into(), "sph".into(), "bond".into()]).unwrap();
        assert_eq!(
            atom_columns(&s),
            ["id", "type", "x", "y", "z", "rho", "esph", "cv", "mol"]
        );
        let b = AtomStyle::from_args(&["bond".into()]).unwrap();
        assert_eq!(atom_columns(&b), ["id", "mol", "type", "x", "y", "z"]);
        let a = parse_atom(&columns(&s), "3 1 0.5 0.25 0 1000 0 1 7 1 -1 0", 12).unwrap();
        assert_eq!(a.molecule, 7);
        assert_eq!(a.image, [1, -1, 0]);
        assert!(parse_atom(&columns(&s), "3 1 0.5", 3).is_err());
    }
}
