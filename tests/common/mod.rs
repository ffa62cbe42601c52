//! Shared test harness: run a deck (with rlmp or with LAMMPS) in a fresh
//! scratch directory and compare what it wrote with a reference directory.
//!
//! The decks and the files each one reads and writes are listed in
//! `tests/decks/MANIFEST`; `reference/<deck without .in>/` holds what the reference
//! LAMMPS wrote (made by `tools/make_reference.sh`).
//!
//! # What is compared, and with which tolerance
//!
//! Every number is compared by [`numbers_close`]: two integer literals must be
//! equal; otherwise `|a - b| <= max(abs_tol, rel_tol * max(|a|,|b|), ulp)`,
//! where `ulp` is one unit in the last digit that a `%.Pg` format prints for
//! `max(|a|,|b|)`, `P` being the largest number of significant digits printed
//! in that column of the reference (so a value may differ from LAMMPS's by one
//! unit in the last printed digit, because round-off can flip a rounding).
//!
//! * **Thermo** (log.lammps, from each header line whose first word is `Step`
//!   to its `Loop time` line; lines that are not rows, such as WARNINGs, are
//!   skipped): same number of blocks, same headers, same number of rows; values
//!   agree to the digits printed (the `ulp` rule above) with an absolute floor
//!   of 1e-10 × the largest |value| of the column in the block, for values
//!   that are round-off around zero.
//! * **print lines**: the lines of log.lammps that start with `P: ` (the
//!   decks' convention for their `print` output), in order; the text between
//!   numbers must be identical, numbers agree to the digits printed (`P` = the
//!   longer of the two), and two numbers both below 1e-13 in magnitude (round-off
//!   noise such as a zeroed momentum) count as equal.
//! * **Dumps**: the same snapshots; the `ITEM:` lines identical; timestep and
//!   atom count equal; box bounds within 1e-10 × box length; rows matched by
//!   `id` (by position when there is no id column); columns x y z xu yu zu
//!   within 1e-10 × the box length of their axis, vx vy vz within 1e-10 × the
//!   largest |v| of the snapshot, scaled xs ys zs within 1e-10, other floats
//!   within 1e-10 relative (floor 1e-10 × column max), integers exact.
//! * **Data files** (write_data): the title's `timestep =` and `units =`,
//!   the header lines and the section names identical up to numbers; header
//!   numbers and Atoms coordinates within 1e-10 × the largest box length,
//!   Velocities within 1e-10 × the largest |v|, other numbers 1e-10 relative;
//!   rows of Masses, coefficient, Atoms and Velocities sections matched by
//!   their first number (PairIJ Coeffs: by the first two); Bonds compared as a sorted list of (type, atom1,
//!   atom2), since bond IDs only number the lines.
//! * **Other log files** (`*.log`, from the `log` command): like log.lammps.
//! * **Other files** (print file, fix ave/chunk, ave/time and print output): like
//!   print lines, line by line; comment lines (starting with `#`, the headers)
//!   must be identical.
//! * **Error decks**: exit status 1, a line starting with `ERROR` (`ERROR:` or
//!   `ERROR on proc N:`) on the screen, and no `panicked` anywhere; the first
//!   ERROR line must start with LAMMPS's (`error.txt`), both taken without
//!   `on proc N` and without the location LAMMPS (` (src/...)`) or rlmp
//!   (` (deck.in:N)`) appends ([`error_text`]), so rlmp may add to it; the
//!   print lines, and, for a deck that errors mid-run, the thermo rows written
//!   before the error (as for clean decks), must agree.
//!
//! In every case the output must not contain `panicked`, and a deck that
//! LAMMPS runs cleanly must exit with status 0.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Seconds a single deck may run before it is killed (a hang is a failure).
pub const DECK_TIMEOUT_S: u64 = 300;

/// Most mismatches listed in one failure report.
const MAX_REPORTED: usize = 25;

/// Root of the repository (where Cargo.toml lives).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One line of `tests/decks/MANIFEST`.
#[derive(Debug, Clone, PartialEq)]
pub struct Deck {
    /// Path relative to `tests/decks/`, e.g. `errors/unknown_command.in`.
    pub path: String,
    /// Exit status LAMMPS gives: 0 or 1.
    pub status: i32,
    /// Input files the deck reads, relative to `tests/decks/`.
    pub needs: Vec<String>,
    /// Files the deck writes besides log.lammps.
    pub writes: Vec<String>,
    /// Extra command-line arguments, given after `-in <deck>`.
    pub args: Vec<String>,
    /// The directory `path` and `needs` are relative to: `tests/decks/` for the
    /// test manifests, the repository root for the thesis decks of
    /// `inputs/MANIFEST` (which run from the root, as a user runs them).
    pub root: PathBuf,
}

impl Deck {
    /// Name of the deck's reference directory below `reference/`.
    pub fn name(&self) -> &str {
        self.path.strip_suffix(".in").unwrap_or(&self.path)
    }

    /// File name of the deck inside the scratch directory.
    pub fn file_name(&self) -> &str {
        self.path.rsplit('/').next().unwrap_or(&self.path)
    }

    /// `reference/<name>/`.
    pub fn reference_dir(&self) -> PathBuf {
        repo_root().join("reference").join(self.name())
    }
}

/// Parse the text of a manifest (see `tests/decks/MANIFEST` for the format)
/// whose paths are relative to `tests/decks/`.
pub fn parse_manifest(text: &str) -> Result<Vec<Deck>, String> {
    parse_manifest_at(text, &repo_root().join("tests/decks"))
}

/// Parse the text of a manifest whose paths are relative to `root`.
pub fn parse_manifest_at(text: &str, root: &Path) -> Result<Vec<Deck>, String> {
    let mut decks = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() < 4 {
            return Err(format!(
                "MANIFEST line {}: expected at least 4 fields: {line}",
                n + 1
            ));
        }
        let list = |s: &str| -> Vec<String> {
            if s == "-" {
                Vec::new()
            } else {
                s.split(',').map(str::to_string).collect()
            }
        };
        let status = f[1]
            .parse()
            .map_err(|_| format!("MANIFEST line {}: bad status {}", n + 1, f[1]))?;
        decks.push(Deck {
            path: f[0].to_string(),
            status,
            needs: list(f[2]),
            writes: list(f[3]),
            args: f[4..].iter().map(|s| s.to_string()).collect(),
            root: root.to_path_buf(),
        });
    }
    Ok(decks)
}

/// All decks of `tests/decks/MANIFEST`.
pub fn manifest() -> Vec<Deck> {
    let path = repo_root().join("tests/decks/MANIFEST");
    let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parse_manifest(&text).unwrap_or_else(|e| panic!("{e}"))
}

/// The manifest entry of one deck.
pub fn deck(path: &str) -> Deck {
    manifest()
        .into_iter()
        .find(|d| d.path == path)
        .unwrap_or_else(|| panic!("deck {path} is not listed in tests/decks/MANIFEST"))
}

/// A scratch directory, removed when dropped (kept when RLMP_KEEP_SCRATCH is set).
pub struct Scratch {
    /// The directory.
    pub path: PathBuf,
}

impl Scratch {
    /// Create a fresh, empty scratch directory whose name contains `tag`.
    pub fn new(tag: &str) -> Scratch {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::SeqCst);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.subsec_nanos())
            .unwrap_or(0);
        let clean: String = tag
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        let path = std::env::temp_dir().join(format!(
            "rlmp-test-{}-{n}-{nanos}-{clean}",
            std::process::id()
        ));
        let _ = fs::remove_dir_all(&path);
        fs::create_dir_all(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        Scratch { path }
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::env::var_os("RLMP_KEEP_SCRATCH").is_none() {
            let _ = fs::remove_dir_all(&self.path);
        }
    }
}

/// What a run of a deck left behind.
pub struct RunOutput {
    /// The scratch directory the deck ran in (holds its output files).
    pub dir: Scratch,
    /// Exit status (None when killed by a signal or by the timeout).
    pub status: Option<i32>,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
    /// True when the run was killed after [`DECK_TIMEOUT_S`].
    pub timed_out: bool,
}

impl RunOutput {
    /// Standard output and standard error together.
    pub fn screen(&self) -> String {
        format!("{}{}", self.stdout, self.stderr)
    }
}

/// The rlmp binary built by cargo for these tests.
pub fn rlmp_exe() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_rlmp"))
}

/// The reference `lmp`: `$LMP` if set, else `<repo>/.venv/bin/lmp`; None if absent.
pub fn lammps_exe() -> Option<PathBuf> {
    let p = match std::env::var_os("LMP") {
        Some(p) if !p.is_empty() => PathBuf::from(p),
        _ => repo_root().join(".venv/bin/lmp"),
    };
    if p.is_file() {
        Some(p)
    } else {
        None
    }
}

/// Run `exe -in <deck> [args]` in a fresh scratch directory holding a copy of
/// the deck and of the files it needs.
pub fn run_deck(exe: &Path, deck: &Deck, tag: &str) -> RunOutput {
    let dir = Scratch::new(&format!("{tag}-{}", deck.name()));
    let inputs = &deck.root;
    copy_file(&inputs.join(&deck.path), &dir.path.join(deck.file_name()));
    for f in &deck.needs {
        copy_file(&inputs.join(f), &dir.path.join(f));
    }
    let stdout_path = dir.path.join(".stdout");
    let stderr_path = dir.path.join(".stderr");
    let out = fs::File::create(&stdout_path).expect("create stdout file");
    let err = fs::File::create(&stderr_path).expect("create stderr file");
    let mut child = Command::new(exe)
        .arg("-in")
        .arg(deck.file_name())
        .args(&deck.args)
        .current_dir(&dir.path)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", exe.display()));
    let (status, timed_out) = wait_limited(&mut child, Duration::from_secs(DECK_TIMEOUT_S));
    let read = |p: &Path| String::from_utf8_lossy(&fs::read(p).unwrap_or_default()).into_owned();
    let stdout = read(&stdout_path);
    let stderr = read(&stderr_path);
    let _ = fs::remove_file(&stdout_path);
    let _ = fs::remove_file(&stderr_path);
    RunOutput {
        dir,
        status,
        stdout,
        stderr,
        timed_out,
    }
}

fn copy_file(from: &Path, to: &Path) {
    if let Some(parent) = to.parent() {
        fs::create_dir_all(parent).unwrap_or_else(|e| panic!("{}: {e}", parent.display()));
    }
    fs::copy(from, to)
        .unwrap_or_else(|e| panic!("copy {} -> {}: {e}", from.display(), to.display()));
}

/// A list of mismatches found while comparing one deck's outputs.
#[derive(Debug, Default)]
pub struct Report {
    /// Deck path, for the messages.
    pub deck: String,
    /// One line per mismatch.
    pub problems: Vec<String>,
}

impl Report {
    /// An empty report for `deck`.
    pub fn new(deck: &str) -> Report {
        Report {
            deck: deck.to_string(),
            problems: Vec::new(),
        }
    }

    /// Record a mismatch.
    pub fn push(&mut self, msg: String) {
        self.problems.push(msg);
    }

    /// True when nothing differed.
    pub fn is_ok(&self) -> bool {
        self.problems.is_empty()
    }

    /// A readable listing of the first mismatches.
    pub fn render(&self) -> String {
        let mut s = format!(
            "deck {}: {} mismatch(es) against the reference\n",
            self.deck,
            self.problems.len()
        );
        for p in self.problems.iter().take(MAX_REPORTED) {
            let _ = writeln!(s, "  {p}");
        }
        if self.problems.len() > MAX_REPORTED {
            let _ = writeln!(s, "  ... and {} more", self.problems.len() - MAX_REPORTED);
        }
        s
    }
}

// ---------------------------------------------------------------- numbers

/// True for an optionally signed run of decimal digits.
pub fn is_int_literal(s: &str) -> bool {
    let d = s.strip_prefix(['-', '+']).unwrap_or(s);
    !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit())
}

/// Parse a number as C's strtod would print it (inf/nan included).
pub fn parse_num(s: &str) -> Option<f64> {
    let t = s.trim();
    match t.to_ascii_lowercase().as_str() {
        "inf" | "+inf" => return Some(f64::INFINITY),
        "-inf" => return Some(f64::NEG_INFINITY),
        "nan" | "-nan" | "+nan" => return Some(f64::NAN),
        _ => {}
    }
    t.parse::<f64>().ok()
}

/// Significant digits printed in a number token (trailing zeros of an integer
/// literal and leading zeros are not counted; at least 1).
pub fn sig_digits(s: &str) -> usize {
    let t = s.trim().trim_start_matches(['-', '+']);
    let mant = t.split(['e', 'E']).next().unwrap_or("");
    let has_point = mant.contains('.');
    let digits: String = mant.chars().filter(|c| c.is_ascii_digit()).collect();
    let digits = digits.trim_start_matches('0');
    let digits = if has_point {
        digits
    } else {
        digits.trim_end_matches('0')
    };
    digits.len().max(1)
}

/// One unit in the last digit `%.{p}g` prints for a value of magnitude `scale`.
pub fn ulp_printed(scale: f64, p: usize) -> f64 {
    if scale.is_nan() || scale <= 0.0 || !scale.is_finite() {
        return 0.0;
    }
    let e = scale.log10().floor() as i32;
    10f64.powi(e - (p.max(1) as i32 - 1))
}

/// Tolerances for one comparison; see the module documentation.
#[derive(Debug, Clone, Copy)]
pub struct Tol {
    /// Absolute tolerance.
    pub abs: f64,
    /// Relative tolerance (of the larger magnitude).
    pub rel: f64,
    /// Significant digits printed in this column (for the one-ulp allowance).
    pub digits: usize,
}

/// Are the printed numbers `a` (reference) and `b` equal within `tol`?
/// Two integer literals must be identical text.
pub fn numbers_close(a: &str, b: &str, tol: Tol) -> bool {
    if is_int_literal(a) && is_int_literal(b) {
        // Integers are compared as printed (so zero padding counts too).
        return a.trim_start_matches('+') == b.trim_start_matches('+');
    }
    let (x, y) = match (parse_num(a), parse_num(b)) {
        (Some(x), Some(y)) => (x, y),
        _ => return a == b,
    };
    if x.is_nan() || y.is_nan() || x.is_infinite() || y.is_infinite() {
        return x.is_nan() && y.is_nan() || x == y;
    }
    let scale = x.abs().max(y.abs());
    let allowed = tol
        .abs
        .max(tol.rel * scale)
        .max(1.0001 * ulp_printed(scale, tol.digits));
    (x - y).abs() <= allowed
}

/// Numbers in free text: the non-numeric skeleton (each number replaced by
/// `#`) and the number tokens. A digit glued to a preceding letter, `_`, `[`
/// or `.` is text (so names like `lat_sc`, `x1`, `c_red[4]` or `f_2` stay
/// text); a sign belongs to the number when it does not follow such a
/// character either.
pub fn split_numbers(line: &str) -> (String, Vec<String>) {
    let b = line.as_bytes();
    let glue = |c: u8| c.is_ascii_alphanumeric() || c == b'_' || c == b'[' || c == b'.';
    let digit_at = |i: usize| i < b.len() && b[i].is_ascii_digit();
    let mut skeleton = String::new();
    let mut nums = Vec::new();
    let mut i = 0;
    let mut text_start = 0;
    while i < b.len() {
        let prev_glued = i > 0 && glue(b[i - 1]);
        let mut j = i;
        if !prev_glued && (b[j] == b'-' || b[j] == b'+') {
            j += 1;
        }
        let starts =
            !prev_glued && (digit_at(j) || (j < b.len() && b[j] == b'.' && digit_at(j + 1)));
        if !starts {
            i += 1;
            continue;
        }
        while digit_at(j) {
            j += 1;
        }
        if j < b.len() && b[j] == b'.' {
            j += 1;
            while digit_at(j) {
                j += 1;
            }
        }
        if j < b.len() && (b[j] == b'e' || b[j] == b'E') {
            let mut k = j + 1;
            if k < b.len() && (b[k] == b'-' || b[k] == b'+') {
                k += 1;
            }
            if digit_at(k) {
                while digit_at(k) {
                    k += 1;
                }
                j = k;
            }
        }
        // A number glued to a following letter or `_` (e.g. `2d`) is text.
        if j < b.len() && (b[j].is_ascii_alphabetic() || b[j] == b'_') {
            i = j;
            continue;
        }
        skeleton.push_str(&line[text_start..i]);
        skeleton.push('#');
        nums.push(line[i..j].to_string());
        i = j;
        text_start = j;
    }
    skeleton.push_str(&line[text_start..]);
    (skeleton, nums)
}

/// Compare two lines of free text (print output): same skeleton, numbers
/// equal to the digits printed; both below 1e-13 counts as equal.
pub fn text_line_diff(a: &str, b: &str) -> Option<String> {
    let (sa, na) = split_numbers(a);
    let (sb, nb) = split_numbers(b);
    if sa != sb || na.len() != nb.len() {
        return Some("text differs".to_string());
    }
    for (i, (x, y)) in na.iter().zip(&nb).enumerate() {
        let tiny = |s: &str| parse_num(s).is_some_and(|v| v.abs() < 1e-13);
        if !is_int_literal(x) && tiny(x) && tiny(y) {
            continue;
        }
        let tol = Tol {
            abs: 0.0,
            rel: 0.0,
            digits: sig_digits(x).max(sig_digits(y)),
        };
        if !numbers_close(x, y, tol) {
            return Some(format!("number {} differs: {x} vs {y}", i + 1));
        }
    }
    None
}

// ---------------------------------------------------------------- log files

/// One thermo block of a log file.
#[derive(Debug, Clone, PartialEq)]
pub struct ThermoBlock {
    /// Line number (1-based) of the header.
    pub line: usize,
    /// Column names.
    pub header: Vec<String>,
    /// Rows: (line number, tokens).
    pub rows: Vec<(usize, Vec<String>)>,
}

/// The thermo blocks of a log: from each line whose first word is `Step` to
/// the next `Loop time` line; lines in between that are not rows of as many
/// numbers as the header has columns (WARNINGs, messages) are skipped.
pub fn parse_thermo_blocks(log: &str) -> Vec<ThermoBlock> {
    let mut blocks = Vec::new();
    let mut cur: Option<ThermoBlock> = None;
    for (i, line) in log.lines().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if let Some(b) = cur.as_mut() {
            if line.starts_with("Loop time") {
                blocks.push(cur.take().expect("block"));
                continue;
            }
            if words.len() == b.header.len() && words.iter().all(|w| parse_num(w).is_some()) {
                b.rows
                    .push((i + 1, words.iter().map(|w| w.to_string()).collect()));
            }
            continue;
        }
        if words.first() == Some(&"Step") {
            cur = Some(ThermoBlock {
                line: i + 1,
                header: words.iter().map(|w| w.to_string()).collect(),
                rows: Vec::new(),
            });
        }
    }
    if let Some(b) = cur {
        blocks.push(b); // unterminated block (run ended in an error)
    }
    blocks
}

/// Columns counted as integers (compared exactly).
const INT_COLUMNS: &[&str] = &[
    "Step",
    "Elapsed",
    "Elaplong",
    "Atoms",
    "Bonds",
    "Angles",
    "Dihedrals",
    "Impropers",
    "Nbuild",
    "Ndanger",
];

/// Compare the thermo blocks of two logs.
pub fn compare_thermo(file: &str, reference: &str, got: &str, rep: &mut Report) {
    let rb = parse_thermo_blocks(reference);
    let gb = parse_thermo_blocks(got);
    if rb.len() != gb.len() {
        rep.push(format!(
            "{file}: {} thermo blocks, reference has {}",
            gb.len(),
            rb.len()
        ));
    }
    for (k, (r, g)) in rb.iter().zip(&gb).enumerate() {
        if r.header != g.header {
            rep.push(format!(
                "{file}: thermo block {} (line {}): header `{}`, reference (line {}) `{}`",
                k + 1,
                g.line,
                g.header.join(" "),
                r.line,
                r.header.join(" ")
            ));
            continue;
        }
        if r.rows.len() != g.rows.len() {
            rep.push(format!(
                "{file}: thermo block {} (line {}): {} rows, reference (line {}) has {}",
                k + 1,
                g.line,
                g.rows.len(),
                r.line,
                r.rows.len()
            ));
        }
        for c in 0..r.header.len() {
            let digits = r
                .rows
                .iter()
                .map(|(_, t)| sig_digits(&t[c]))
                .max()
                .unwrap_or(1);
            let colmax = r
                .rows
                .iter()
                .filter_map(|(_, t)| parse_num(&t[c]))
                .filter(|v| v.is_finite())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let int_col = INT_COLUMNS.contains(&r.header[c].as_str());
            let tol = Tol {
                abs: 1e-10 * colmax,
                rel: 0.0,
                digits,
            };
            for ((rl, rt), (gl, gt)) in r.rows.iter().zip(&g.rows) {
                let ok = if int_col {
                    rt[c] == gt[c]
                } else {
                    numbers_close(&rt[c], &gt[c], tol)
                };
                if !ok {
                    rep.push(format!(
                        "{file}: thermo line {gl} (reference line {rl}), step {}, column {}: {} vs reference {}",
                        gt[0], r.header[c], gt[c], rt[c]
                    ));
                }
            }
        }
    }
}

/// Lines of `print` output: lines starting with `P: `.
pub fn print_lines(log: &str) -> Vec<(usize, String)> {
    log.lines()
        .enumerate()
        .filter(|(_, l)| l.starts_with("P: "))
        .map(|(i, l)| (i + 1, l.to_string()))
        .collect()
}

/// Compare the print lines of two logs.
pub fn compare_print_lines(file: &str, reference: &str, got: &str, rep: &mut Report) {
    let r = print_lines(reference);
    let g = print_lines(got);
    if r.len() != g.len() {
        rep.push(format!(
            "{file}: {} print lines (P: ...), reference has {}",
            g.len(),
            r.len()
        ));
    }
    for ((rl, rt), (gl, gt)) in r.iter().zip(&g) {
        if let Some(why) = text_line_diff(rt, gt) {
            rep.push(format!(
                "{file}: print line {gl} (reference line {rl}): {why}\n      got: {gt}\n      ref: {rt}"
            ));
        }
    }
}

/// Compare two text files line by line like print lines.
pub fn compare_text_file(file: &str, reference: &str, got: &str, rep: &mut Report) {
    let r: Vec<&str> = reference.lines().collect();
    let g: Vec<&str> = got.lines().collect();
    if r.len() != g.len() {
        rep.push(format!(
            "{file}: {} lines, reference has {}",
            g.len(),
            r.len()
        ));
    }
    for (i, (a, b)) in r.iter().zip(&g).enumerate() {
        // comment lines (the headers of fix ave/* and print files) must be identical
        if a.starts_with('#') || b.starts_with('#') {
            if a != b {
                rep.push(format!(
                    "{file}: line {}: header differs\n      got: {b}\n      ref: {a}",
                    i + 1
                ));
            }
            continue;
        }
        if let Some(why) = text_line_diff(a, b) {
            rep.push(format!(
                "{file}: line {}: {why}\n      got: {b}\n      ref: {a}",
                i + 1
            ));
        }
    }
}

// ---------------------------------------------------------------- dumps

/// One snapshot of a dump file.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Line number of its `ITEM: TIMESTEP`.
    pub line: usize,
    /// Timestep token.
    pub timestep: String,
    /// Atom count token.
    pub natoms: String,
    /// The `ITEM: BOX BOUNDS ...` line.
    pub box_item: String,
    /// Box bound lines, as tokens.
    pub bounds: Vec<Vec<String>>,
    /// Column names from `ITEM: ATOMS ...`.
    pub columns: Vec<String>,
    /// Atom rows: (line number, tokens).
    pub rows: Vec<(usize, Vec<String>)>,
}

/// Parse a LAMMPS text dump (atom or custom style).
pub fn parse_dump(text: &str) -> Result<Vec<Snapshot>, String> {
    let lines: Vec<&str> = text.lines().collect();
    let mut snaps = Vec::new();
    let mut i = 0;
    let get = |i: usize| -> Result<&str, String> {
        lines
            .get(i)
            .copied()
            .ok_or_else(|| format!("unexpected end of dump at line {}", i + 1))
    };
    while i < lines.len() {
        if lines[i].trim().is_empty() {
            i += 1;
            continue;
        }
        let start = i;
        if get(i)? != "ITEM: TIMESTEP" {
            return Err(format!(
                "line {}: expected `ITEM: TIMESTEP`, found `{}`",
                i + 1,
                lines[i]
            ));
        }
        let timestep = get(i + 1)?.trim().to_string();
        if get(i + 2)? != "ITEM: NUMBER OF ATOMS" {
            return Err(format!("line {}: expected `ITEM: NUMBER OF ATOMS`", i + 3));
        }
        let natoms = get(i + 3)?.trim().to_string();
        let n: usize = natoms
            .parse()
            .map_err(|_| format!("line {}: bad atom count `{natoms}`", i + 4))?;
        let box_item = get(i + 4)?.to_string();
        if !box_item.starts_with("ITEM: BOX BOUNDS") {
            return Err(format!("line {}: expected `ITEM: BOX BOUNDS`", i + 5));
        }
        let mut bounds = Vec::new();
        for k in 0..3 {
            bounds.push(
                get(i + 5 + k)?
                    .split_whitespace()
                    .map(str::to_string)
                    .collect(),
            );
        }
        let atoms_item = get(i + 8)?;
        let columns: Vec<String> = atoms_item
            .strip_prefix("ITEM: ATOMS")
            .ok_or_else(|| format!("line {}: expected `ITEM: ATOMS`", i + 9))?
            .split_whitespace()
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for k in 0..n {
            let l = i + 9 + k;
            let toks: Vec<String> = get(l)?.split_whitespace().map(str::to_string).collect();
            if toks.len() != columns.len() {
                return Err(format!(
                    "line {}: {} values for {} columns",
                    l + 1,
                    toks.len(),
                    columns.len()
                ));
            }
            rows.push((l + 1, toks));
        }
        snaps.push(Snapshot {
            line: start + 1,
            timestep,
            natoms,
            box_item,
            bounds,
            columns,
            rows,
        });
        i += 9 + n;
    }
    Ok(snaps)
}

fn index_rows<'a>(
    columns: &[String],
    rows: &'a [(usize, Vec<String>)],
) -> Vec<(String, &'a (usize, Vec<String>))> {
    let id_col = columns.iter().position(|c| c == "id");
    rows.iter()
        .enumerate()
        .map(|(k, r)| {
            let key = match id_col {
                Some(c) => r.1[c].clone(),
                None => format!("row{k}"),
            };
            (key, r)
        })
        .collect()
}

/// Compare two dump files.
pub fn compare_dump(file: &str, reference: &str, got: &str, rep: &mut Report) {
    let rs = match parse_dump(reference) {
        Ok(s) => s,
        Err(e) => return rep.push(format!("{file}: reference dump unreadable: {e}")),
    };
    let gs = match parse_dump(got) {
        Ok(s) => s,
        Err(e) => return rep.push(format!("{file}: dump unreadable: {e}")),
    };
    if rs.len() != gs.len() {
        rep.push(format!(
            "{file}: {} snapshots (timesteps {}), reference has {} (timesteps {})",
            gs.len(),
            gs.iter()
                .map(|s| s.timestep.as_str())
                .collect::<Vec<_>>()
                .join(" "),
            rs.len(),
            rs.iter()
                .map(|s| s.timestep.as_str())
                .collect::<Vec<_>>()
                .join(" ")
        ));
    }
    for (r, g) in rs.iter().zip(&gs) {
        let at = format!(
            "{file}: snapshot at line {} (timestep {})",
            g.line, r.timestep
        );
        if r.timestep != g.timestep {
            rep.push(format!(
                "{at}: timestep {} vs reference {}",
                g.timestep, r.timestep
            ));
        }
        if r.natoms != g.natoms {
            rep.push(format!(
                "{at}: {} atoms vs reference {}",
                g.natoms, r.natoms
            ));
        }
        if r.box_item != g.box_item {
            rep.push(format!(
                "{at}: `{}` vs reference `{}`",
                g.box_item, r.box_item
            ));
        }
        let mut lengths = [0.0f64; 3];
        for (len, b) in lengths.iter_mut().zip(&r.bounds) {
            let lo = b.first().and_then(|s| parse_num(s)).unwrap_or(0.0);
            let hi = b.get(1).and_then(|s| parse_num(s)).unwrap_or(0.0);
            *len = (hi - lo).abs();
        }
        let lmax = lengths.iter().cloned().fold(0.0, f64::max);
        for d in 0..3 {
            if r.bounds[d].len() != g.bounds[d].len() {
                rep.push(format!(
                    "{at}: box bounds line {} has a different number of values",
                    d + 1
                ));
                continue;
            }
            for (a, b) in r.bounds[d].iter().zip(&g.bounds[d]) {
                let tol = Tol {
                    abs: 1e-10 * lmax,
                    rel: 1e-10,
                    digits: 17,
                };
                if !numbers_close(a, b, tol) {
                    rep.push(format!(
                        "{at}: box bound {b} vs reference {a} (axis {})",
                        d + 1
                    ));
                }
            }
        }
        if r.columns != g.columns {
            rep.push(format!(
                "{at}: columns `{}` vs reference `{}`",
                g.columns.join(" "),
                r.columns.join(" ")
            ));
            continue;
        }
        compare_rows(&at, &r.columns, &r.rows, &g.rows, lengths, rep);
    }
}

fn column_tols(columns: &[String], rows: &[(usize, Vec<String>)], lengths: [f64; 3]) -> Vec<Tol> {
    let colmax = |c: usize| {
        rows.iter()
            .filter_map(|(_, t)| parse_num(&t[c]))
            .filter(|v| v.is_finite())
            .fold(0.0f64, |m, v| m.max(v.abs()))
    };
    let vmax = columns
        .iter()
        .enumerate()
        .filter(|(_, c)| matches!(c.as_str(), "vx" | "vy" | "vz"))
        .map(|(c, _)| colmax(c))
        .fold(0.0f64, f64::max);
    columns
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let digits = rows
                .iter()
                .map(|(_, t)| sig_digits(&t[c]))
                .max()
                .unwrap_or(1);
            let (abs, rel) = match name.as_str() {
                "x" | "xu" => (1e-10 * lengths[0], 0.0),
                "y" | "yu" => (1e-10 * lengths[1], 0.0),
                "z" | "zu" => (1e-10 * lengths[2], 0.0),
                "xs" | "ys" | "zs" | "xsu" | "ysu" | "zsu" => (1e-10, 0.0),
                "vx" | "vy" | "vz" => (1e-10 * vmax, 0.0),
                _ => (1e-10 * colmax(c), 1e-10),
            };
            Tol { abs, rel, digits }
        })
        .collect()
}

fn compare_rows(
    at: &str,
    columns: &[String],
    rrows: &[(usize, Vec<String>)],
    grows: &[(usize, Vec<String>)],
    lengths: [f64; 3],
    rep: &mut Report,
) {
    let tols = column_tols(columns, rrows, lengths);
    let gmap: BTreeMap<String, &(usize, Vec<String>)> =
        index_rows(columns, grows).into_iter().collect();
    let rmap = index_rows(columns, rrows);
    for (key, (rl, rt)) in &rmap {
        let Some((gl, gt)) = gmap.get(key) else {
            rep.push(format!("{at}: atom {key} (reference line {rl}) missing"));
            continue;
        };
        for c in 0..columns.len() {
            if !numbers_close(&rt[c], &gt[c], tols[c]) {
                rep.push(format!(
                    "{at}: line {gl} (reference line {rl}), atom {key}, column {}: {} vs reference {}",
                    columns[c], gt[c], rt[c]
                ));
            }
        }
    }
    if grows.len() > rrows.len() {
        let rkeys: std::collections::BTreeSet<&String> = rmap.iter().map(|(k, _)| k).collect();
        for (k, (gl, _)) in index_rows(columns, grows) {
            if !rkeys.contains(&k) {
                rep.push(format!("{at}: line {gl}: atom {k} not in the reference"));
            }
        }
    }
}

// ---------------------------------------------------------------- data files

/// Numbered rows of tokens: (1-based line number, tokens).
pub type Rows = Vec<(usize, Vec<String>)>;

/// A parsed data file: title, header lines and sections.
#[derive(Debug, Clone)]
pub struct DataFile {
    /// First line.
    pub title: String,
    /// Non-empty header lines (before the first section).
    pub header: Vec<(usize, String)>,
    /// Sections in file order: (name line, rows (line, tokens)).
    pub sections: Vec<(String, Rows)>,
}

const SECTION_NAMES: &[&str] = &[
    "Atoms",
    "Velocities",
    "Masses",
    "Bonds",
    "Angles",
    "Dihedrals",
    "Impropers",
    "Pair Coeffs",
    "PairIJ Coeffs",
    "Bond Coeffs",
    "Angle Coeffs",
    "Dihedral Coeffs",
    "Improper Coeffs",
    "Ellipsoids",
    "Lines",
    "Triangles",
    "Bodies",
];

fn section_of(line: &str) -> bool {
    let head = line.split('#').next().unwrap_or("").trim();
    SECTION_NAMES.contains(&head)
}

/// Parse a LAMMPS data file (as write_data writes it).
pub fn parse_data(text: &str) -> DataFile {
    let mut lines = text.lines().enumerate();
    let title = lines.next().map(|(_, l)| l.to_string()).unwrap_or_default();
    let mut header = Vec::new();
    let mut sections: Vec<(String, Rows)> = Vec::new();
    for (i, line) in lines {
        let content = line.split('#').next().unwrap_or("").trim();
        if section_of(line) {
            sections.push((line.trim().to_string(), Vec::new()));
            continue;
        }
        if content.is_empty() {
            continue;
        }
        match sections.last_mut() {
            Some((_, rows)) => rows.push((
                i + 1,
                content.split_whitespace().map(str::to_string).collect(),
            )),
            None => header.push((i + 1, line.trim().to_string())),
        }
    }
    DataFile {
        title,
        header,
        sections,
    }
}

fn title_key(title: &str) -> String {
    // Keep `timestep = N` and `units = U`; the rest names the program version.
    let mut parts = Vec::new();
    for p in title.split(',') {
        let p = p.trim();
        if p.starts_with("timestep") || p.starts_with("units") {
            parts.push(p.to_string());
        }
    }
    parts.join(", ")
}

/// Compare two data files.
pub fn compare_data(file: &str, reference: &str, got: &str, rep: &mut Report) {
    let r = parse_data(reference);
    let g = parse_data(got);
    // a part the reference's title lacks (2021 writes no `units =`) is not asked for
    let gkey: Vec<&str> = g.title.split(',').map(str::trim).collect();
    let rkey = title_key(&r.title);
    let wanted: Vec<&str> = rkey
        .split(", ")
        .map(|p| p.split('=').next().unwrap_or("").trim())
        .collect();
    let gkey = gkey
        .into_iter()
        .filter(|p| wanted.iter().any(|w| !w.is_empty() && p.starts_with(w)))
        .collect::<Vec<_>>()
        .join(", ");
    if rkey != gkey {
        rep.push(format!(
            "{file}: title `{}` vs reference `{}` (timestep/units)",
            g.title, r.title
        ));
    }
    // Box lengths from the header.
    let mut lengths = [0.0f64; 3];
    for (_, l) in &r.header {
        let t: Vec<&str> = l.split_whitespace().collect();
        if t.len() >= 4 {
            let d = match t[2] {
                "xlo" => 0,
                "ylo" => 1,
                "zlo" => 2,
                _ => continue,
            };
            if let (Some(lo), Some(hi)) = (parse_num(t[0]), parse_num(t[1])) {
                lengths[d] = (hi - lo).abs();
            }
        }
    }
    let lmax = lengths.iter().cloned().fold(0.0, f64::max);
    let pos_tol = Tol {
        abs: 1e-10 * lmax,
        rel: 1e-10,
        digits: 17,
    };
    if r.header.len() != g.header.len() {
        rep.push(format!(
            "{file}: {} header lines, reference has {}",
            g.header.len(),
            r.header.len()
        ));
    }
    for ((rl, rt), (gl, gt)) in r.header.iter().zip(&g.header) {
        let (sa, na) = split_numbers(rt);
        let (sb, nb) = split_numbers(gt);
        let same = sa == sb
            && na.len() == nb.len()
            && na
                .iter()
                .zip(&nb)
                .all(|(a, b)| numbers_close(a, b, pos_tol));
        if !same {
            rep.push(format!(
                "{file}: header line {gl} `{gt}` vs reference line {rl} `{rt}`"
            ));
        }
    }
    let rnames: Vec<&str> = r.sections.iter().map(|s| s.0.as_str()).collect();
    let gnames: Vec<&str> = g.sections.iter().map(|s| s.0.as_str()).collect();
    if rnames != gnames {
        rep.push(format!(
            "{file}: sections [{}] vs reference [{}]",
            gnames.join(", "),
            rnames.join(", ")
        ));
    }
    for (name, rrows) in &r.sections {
        let Some((_, grows)) = g.sections.iter().find(|s| &s.0 == name) else {
            continue;
        };
        let at = format!("{file}: section {name}");
        if rrows.len() != grows.len() {
            rep.push(format!(
                "{at}: {} rows, reference has {}",
                grows.len(),
                rrows.len()
            ));
        }
        let base = name.split('#').next().unwrap_or("").trim();
        let vmax = |rows: &[(usize, Vec<String>)]| {
            rows.iter()
                .flat_map(|(_, t)| t.iter().skip(1).filter_map(|s| parse_num(s)))
                .filter(|v| v.is_finite())
                .fold(0.0f64, |m, v| m.max(v.abs()))
        };
        let digits = 17;
        let tol = match base {
            "Atoms" => pos_tol,
            "Velocities" => Tol {
                abs: 1e-10 * vmax(rrows),
                rel: 0.0,
                digits,
            },
            _ => Tol {
                abs: 1e-10 * vmax(rrows),
                rel: 1e-10,
                digits,
            },
        };
        if base == "Bonds" || base == "Angles" || base == "Dihedrals" || base == "Impropers" {
            // Compare (type, atoms...) as sorted lists: IDs only number the lines.
            let norm = |rows: &[(usize, Vec<String>)]| {
                let mut v: Vec<Vec<String>> = rows
                    .iter()
                    .map(|(_, t)| t.iter().skip(1).cloned().collect())
                    .collect();
                v.sort();
                v
            };
            let (rn, gn) = (norm(rrows), norm(grows));
            let missing: Vec<String> = rn
                .iter()
                .filter(|x| !gn.contains(x))
                .map(|x| x.join(" "))
                .collect();
            let extra: Vec<String> = gn
                .iter()
                .filter(|x| !rn.contains(x))
                .map(|x| x.join(" "))
                .collect();
            for m in missing.iter().take(MAX_REPORTED) {
                rep.push(format!("{at}: `type atoms = {m}` missing"));
            }
            for e in extra.iter().take(MAX_REPORTED) {
                rep.push(format!("{at}: `type atoms = {e}` not in the reference"));
            }
            continue;
        }
        // rows are keyed by their first number, by the type pair in PairIJ Coeffs
        let nkey = if base == "PairIJ Coeffs" { 2 } else { 1 };
        let key_of = |t: &[String]| t.iter().take(nkey).cloned().collect::<Vec<_>>().join(" ");
        let gmap: BTreeMap<String, &(usize, Vec<String>)> = grows
            .iter()
            .filter(|r| !r.1.is_empty())
            .map(|r| (key_of(&r.1), r))
            .collect();
        for (rl, rt) in rrows {
            let key = key_of(rt);
            let key = key.as_str();
            let Some((gl, gt)) = gmap.get(key) else {
                rep.push(format!(
                    "{at}: row with id {key} (reference line {rl}) missing"
                ));
                continue;
            };
            if rt.len() != gt.len() {
                rep.push(format!(
                    "{at}: line {gl}: {} values, reference line {rl} has {}",
                    gt.len(),
                    rt.len()
                ));
                continue;
            }
            for c in 1..rt.len() {
                if !numbers_close(&rt[c], &gt[c], tol) {
                    rep.push(format!(
                        "{at}: line {gl} (reference line {rl}), id {key}, column {}: {} vs reference {}",
                        c + 1,
                        gt[c],
                        rt[c]
                    ));
                }
            }
        }
    }
}

// ---------------------------------------------------------------- decks

/// How to compare a written file, from its name.
pub fn compare_file(file: &str, reference: &str, got: &str, rep: &mut Report) {
    if file.ends_with(".log") {
        compare_thermo(file, reference, got, rep);
        compare_print_lines(file, reference, got, rep);
    } else if file.ends_with(".data") {
        compare_data(file, reference, got, rep);
    } else if file.contains(".dump") || file.ends_with(".lammpstrj") {
        compare_dump(file, reference, got, rep);
    } else {
        compare_text_file(file, reference, got, rep);
    }
}

/// The first line of `screen` that reports an error, if any.
pub fn error_line(screen: &str) -> Option<&str> {
    screen
        .lines()
        .find(|l| l.starts_with("ERROR:") || l.starts_with("ERROR on proc"))
}

/// The text of an ERROR line without its `on proc N` and without the location
/// LAMMPS (` (src/...)`) or rlmp (` (deck.in:N)`) appends: what both must agree on.
pub fn error_text(line: &str) -> String {
    let mut t = line.trim_end().to_string();
    if let Some(rest) = t.strip_prefix("ERROR on proc ") {
        if let Some(k) = rest.find(": ") {
            t = format!("ERROR: {}", &rest[k + 2..]);
        }
    }
    if t.ends_with(')') {
        if let Some(k) = t.rfind(" (") {
            let loc = &t[k + 2..t.len() - 1];
            if loc.starts_with("src/")
                || loc.contains(".in:")
                || loc.contains(':') && !loc.contains(' ')
            {
                t.truncate(k);
            }
        }
    }
    t
}

/// Compare the outputs of a finished run (`got`) with the files in `ref_dir`.
pub fn compare_run(deck: &Deck, ref_dir: &Path, got: &RunOutput) -> Report {
    let mut rep = Report::new(&deck.path);
    let screen = got.screen();
    if got.timed_out {
        rep.push(format!("timed out after {DECK_TIMEOUT_S} s"));
    }
    if screen.contains("panicked") {
        rep.push(format!("the program panicked:\n{}", tail(&screen, 15)));
    }
    let read_ref = |name: &str| fs::read_to_string(ref_dir.join(name));
    let got_log = fs::read_to_string(got.dir.path.join("log.lammps"));
    if deck.status != 0 {
        if got.status != Some(1) {
            rep.push(format!(
                "exit status {:?}, expected 1 (an ERROR deck)\n{}",
                got.status,
                tail(&screen, 10)
            ));
        }
        if error_line(&screen).is_none() {
            rep.push(format!(
                "no line starting with `ERROR:` on the screen\n{}",
                tail(&screen, 10)
            ));
        }
        if let (Ok(r), Ok(g)) = (read_ref("log.lammps"), got_log.as_ref()) {
            compare_print_lines("log.lammps", &r, g, &mut rep);
            // a deck that errors mid-run: the thermo rows written before the error
            if !parse_thermo_blocks(&r).is_empty() {
                compare_thermo("log.lammps", &r, g, &mut rep);
            }
        }
        let reference_error = read_ref("error.txt").ok();
        if let (Some(r), Some(g)) = (
            reference_error.as_deref().and_then(error_line),
            error_line(&screen),
        ) {
            let (r, g) = (error_text(r), error_text(g));
            if !g.starts_with(&r) {
                rep.push(format!("ERROR line `{g}`, LAMMPS's is `{r}`"));
            }
        }
        return rep;
    }
    if got.status != Some(0) {
        rep.push(format!(
            "exit status {:?}, expected 0\n{}",
            got.status,
            tail(&screen, 10)
        ));
    }
    match (read_ref("log.lammps"), got_log) {
        (Ok(r), Ok(g)) => {
            compare_thermo("log.lammps", &r, &g, &mut rep);
            compare_print_lines("log.lammps", &r, &g, &mut rep);
        }
        (Err(e), _) => rep.push(format!("reference log.lammps unreadable: {e}")),
        (_, Err(e)) => rep.push(format!("log.lammps not written: {e}")),
    }
    for f in &deck.writes {
        match (read_ref(f), fs::read_to_string(got.dir.path.join(f))) {
            (Ok(r), Ok(g)) => compare_file(f, &r, &g, &mut rep),
            (Err(e), _) => rep.push(format!("reference {f} unreadable: {e}")),
            (_, Err(e)) => rep.push(format!("{f} not written: {e}")),
        }
    }
    rep
}

fn tail(s: &str, n: usize) -> String {
    let lines: Vec<&str> = s.lines().collect();
    let start = lines.len().saturating_sub(n);
    lines[start..]
        .iter()
        .map(|l| format!("      | {l}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Run rlmp on `deck_path` and compare with `reference/<deck>/`; panics with
/// a readable report on any difference.
pub fn check_against_reference(deck_path: &str) {
    let deck = deck(deck_path);
    let ref_dir = deck.reference_dir();
    assert!(
        ref_dir.is_dir(),
        "{} missing: run tools/make_reference.sh",
        ref_dir.display()
    );
    if let Ok(s) = fs::read_to_string(ref_dir.join("status")) {
        assert_eq!(
            s.trim(),
            deck.status.to_string(),
            "reference/{}/status disagrees with tests/decks/MANIFEST",
            deck.name()
        );
    }
    let got = run_deck(&rlmp_exe(), &deck, "rlmp");
    let rep = compare_run(&deck, &ref_dir, &got);
    assert!(rep.is_ok(), "{}", rep.render());
}

/// Print a message to the terminal even while cargo test captures output.
pub fn say(msg: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{msg}");
}

/// Run LAMMPS and rlmp on `deck_path` and compare rlmp with LAMMPS's fresh
/// output; skips (passing, with a message) when LAMMPS is not installed.
pub fn check_against_live_lammps(deck_path: &str) {
    let Some(lmp) = lammps_exe() else {
        say(&format!(
            "LAMMPS not installed: live comparison skipped ({deck_path}; run tools/install_lammps.sh or set LMP)"
        ));
        return;
    };
    check_against_lammps(&lmp, deck_path);
}

/// Run the LAMMPS `lmp` and rlmp on `deck_path` and compare rlmp with LAMMPS's fresh
/// output (the check of [`check_against_live_lammps`], for any LAMMPS build).
pub fn check_against_lammps(lmp: &Path, deck_path: &str) {
    let deck = deck(deck_path);
    let reference = run_deck(lmp, &deck, "lmp");
    assert_eq!(
        reference.status,
        Some(deck.status),
        "LAMMPS ({}) gave exit status {:?} on {deck_path}, tests/decks/MANIFEST says {}\n{}",
        lmp.display(),
        reference.status,
        deck.status,
        tail(&reference.screen(), 10)
    );
    if let Some(e) = error_line(&reference.screen()) {
        // what tools/make_reference.sh stores as error.txt
        let _ = fs::write(reference.dir.path.join("error.txt"), format!("{e}\n"));
    }
    let got = run_deck(&rlmp_exe(), &deck, "rlmp");
    let rep = compare_run(&deck, &reference.dir.path, &got);
    assert!(rep.is_ok(), "live LAMMPS comparison\n{}", rep.render());
}

/// Wait for `child` at most `limit`, then kill it: (exit status, killed for time).
/// The status is None after a signal or the kill.
pub fn wait_limited(child: &mut std::process::Child, limit: Duration) -> (Option<i32>, bool) {
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(s)) => return (s.code(), false),
            Ok(None) => {
                if start.elapsed() > limit {
                    let _ = child.kill();
                    let _ = child.wait();
                    return (None, true);
                }
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(_) => return (None, false),
        }
    }
}
