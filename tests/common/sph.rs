//! SPH agreement checks (issue 3): rlmp against LAMMPS on the decks of
//! `tests/decks/sph/MANIFEST`, with the tolerances and LAMMPS's own
//! envelope printed alongside.
//!
//! Included by tests/sph_reference.rs and tests/sph_live.rs with
//! `#[path = "common/sph.rs"] mod sph;` next to `mod common;`.
//!
//! # Metric (the same as tools/sph_envelope.sh)
//! Dump snapshots are matched in order, atoms by `id`. For each column the
//! largest deviation over all snapshots and atoms is:
//! * `x y z` (and `xu yu zu`): `|a - b|` / box length of that axis, after
//!   removing whole box lengths (an atom remapped at another step);
//! * `vx vy vz`: `|a - b|` / the largest |v| of the reference snapshot;
//! * `fx fy fz`: `|a - b|` / `max(|a|, |b|, 1e-3 * largest |f| of the snapshot)`;
//! * other floats (rho, drho, esph, desph, cv, T, ...):
//!   `|a - b| / max(|a|, |b|, 1e-3 * largest |value| of the column in all
//!   snapshots)`.
//!
//! # Tolerances
//! * single-step dumps (decks `sph/step_*`, except their trajectory dump
//!   `img_run.dump`): every float column within [`TOL_STEP`] (1e-12);
//! * trajectories: positions, velocities and all per-atom scalars (rho,
//!   esph, ...) within [`TOL_TRAJ`] (1e-9); forces, whose relative error grows
//!   where they nearly cancel, within [`TOL_TRAJ_FORCE`];
//! * where LAMMPS's own envelope (reference/sph/ENVELOPE, the largest change
//!   of LAMMPS when its neighbour skin grows by 30 % or 2x) is above a tenth of
//!   the tolerance, the tolerance becomes 10x the envelope (at most
//!   [`TOL_WIDENED_MAX`], 1e-5), and the test says so;
//! * files written at the setup of a deck's first run (`*_a.dump`) see ghost
//!   atoms with vest = 0 (what read_data left) while owned atoms have vest = v,
//!   so LAMMPS's result depends on which image of a pair its neighbour list
//!   holds (in step_hybrid_2d the envelope shows it). rlmp builds its lists as
//!   LAMMPS does and matches them, so they are asserted like the others; set
//!   `RLMP_SPH_LAX_SETUP=1` to only print their deviation;
//! * the test output gives, per dump, rlmp's largest deviation and LAMMPS's
//!   envelope (the larger of the two skins) for positions, velocities, forces
//!   and the other columns; `RLMP_SPH_VERBOSE=1` lists every column;
//! * thermo rows: each value within the deck's trajectory tolerance (or
//!   1e-11 for single-step decks), relative with a floor of 1e-3 x the column's
//!   largest |value| and of 1e-10 x the largest |value| of the block outside
//!   the Step column (so round-off around zero, such as the bond energy of
//!   bonds at rest length, is not measured against itself); the numbers of
//!   blocks and rows and the headers must agree.
#![allow(dead_code)]

use crate::common::{self, Deck, RunOutput, Scratch};
use std::collections::BTreeMap;
use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Tolerance on single-step forces, drho, desph (and everything else in them).
pub const TOL_STEP: f64 = 1e-12;
/// Tolerance on positions, velocities, rho and esph over a trajectory.
pub const TOL_TRAJ: f64 = 1e-9;
/// Tolerance on forces in trajectory dumps.
pub const TOL_TRAJ_FORCE: f64 = 1e-8;
/// The most a tolerance is widened by LAMMPS's envelope: issue 8's bar for the
/// threshold-driven decks (LAMMPS's own spread is about 1e-5 after 300 steps there),
/// so a deck whose envelope is larger still holds rlmp to 1e-5.
pub const TOL_WIDENED_MAX: f64 = 1e-5;
/// Tolerance of thermo values of single-step decks.
pub const TOL_STEP_THERMO: f64 = 1e-11;

/// Dump and thermo columns where the reference LAMMPS reads memory it never set, so
/// its values are not a specification: (deck, column). In LAMMPS's cavity_flow
/// example, `pair_coeff 2 3 none` under `pair_style hybrid sph/taitwater/morris`
/// leaves the 2-3 pairs in the sub-style's list (PairHybrid keeps a `none` pair
/// whose i,i and j,j belong to the one sub-style) while PairHybrid::init_one never
/// sets the sub-style's cutsq[2][3]: LAMMPS 22 Jul 2025 then couples the few
/// wall/driver particles that sit on top of each other (5e-8 apart) and no other
/// 2-3 pair; rlmp couples none. Positions, velocities and densities are unaffected
/// and asserted; these columns are printed, not asserted.
pub const LAMMPS_UNDEFINED: &[(&str, &str)] = &[
    ("sph/examples/in.cavity_flow", "c_e_peratom"),
    ("sph/examples/in.cavity_flow", "c_esph"),
    ("sph/examples/in.cavity_flow", "v_etot"),
];

/// True when LAMMPS's value of `column` in `deck` is undefined ([`LAMMPS_UNDEFINED`]).
pub fn lammps_undefined(deck: &str, column: &str) -> bool {
    LAMMPS_UNDEFINED
        .iter()
        .any(|&(d, c)| d == deck && c == column)
}

/// All decks of `tests/decks/sph/MANIFEST`.
pub fn manifest() -> Vec<Deck> {
    let path = common::repo_root().join("tests/decks/sph/MANIFEST");
    let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    common::parse_manifest(&text).unwrap_or_else(|e| panic!("{e}"))
}

/// The `tests/decks/sph/MANIFEST` entry of one deck.
pub fn deck(path: &str) -> Deck {
    manifest()
        .into_iter()
        .find(|d| d.path == path)
        .unwrap_or_else(|| panic!("deck {path} is not listed in tests/decks/sph/MANIFEST"))
}

/// The thesis decks of `inputs/MANIFEST` (issue 9): paths relative to the
/// repository root (`inputs/dcm.in`), run from a scratch copy of the root's
/// layout, references in `reference/inputs/<deck>/`.
pub fn thesis_manifest() -> Vec<Deck> {
    let root = common::repo_root();
    let path = root.join("inputs/MANIFEST");
    let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    common::parse_manifest_at(&text, &root).unwrap_or_else(|e| panic!("{e}"))
}

/// The `inputs/MANIFEST` entry of one thesis deck.
pub fn thesis_deck(path: &str) -> Deck {
    thesis_manifest()
        .into_iter()
        .find(|d| d.path == path)
        .unwrap_or_else(|| panic!("deck {path} is not listed in inputs/MANIFEST"))
}

/// One snapshot of a LAMMPS text dump.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// Timestep.
    pub step: i64,
    /// Box lengths (hi - lo) along x, y, z.
    pub lengths: [f64; 3],
    /// Column names of the ATOMS line.
    pub cols: Vec<String>,
    /// Rows by atom id (by row number when there is no id column).
    pub rows: BTreeMap<String, Vec<String>>,
}

/// Parse a text dump into its snapshots.
pub fn parse_dump(text: &str) -> Result<Vec<Snapshot>, String> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| format!("bad number `{s}`"))
    };
    while i < lines.len() {
        if !lines[i].starts_with("ITEM: TIMESTEP") {
            i += 1;
            continue;
        }
        if i + 8 >= lines.len() {
            return Err("truncated snapshot header".into());
        }
        let step: i64 = lines[i + 1]
            .trim()
            .parse()
            .map_err(|_| format!("bad timestep `{}`", lines[i + 1]))?;
        let n: usize = lines[i + 3]
            .trim()
            .parse()
            .map_err(|_| format!("bad atom count `{}`", lines[i + 3]))?;
        let mut lengths = [0.0; 3];
        for (d, len) in lengths.iter_mut().enumerate() {
            let t: Vec<&str> = lines[i + 5 + d].split_whitespace().collect();
            if t.len() < 2 {
                return Err(format!("bad box line `{}`", lines[i + 5 + d]));
            }
            *len = num(t[1])? - num(t[0])?;
        }
        let cols: Vec<String> = lines[i + 8]
            .split_whitespace()
            .skip(2)
            .map(str::to_string)
            .collect();
        let id = cols.iter().position(|c| c == "id");
        let mut rows = BTreeMap::new();
        if i + 9 + n > lines.len() {
            return Err(format!("snapshot at step {step}: fewer than {n} rows"));
        }
        for (k, l) in lines[i + 9..i + 9 + n].iter().enumerate() {
            let t: Vec<String> = l.split_whitespace().map(str::to_string).collect();
            if t.len() != cols.len() {
                return Err(format!("step {step}: row `{l}` has {} values", t.len()));
            }
            let key = id.map(|c| t[c].clone()).unwrap_or_else(|| k.to_string());
            rows.insert(key, t);
        }
        out.push(Snapshot {
            step,
            lengths,
            cols,
            rows,
        });
        i += 9 + n;
    }
    Ok(out)
}

fn axis(name: &str) -> Option<usize> {
    match name {
        "x" | "xu" => Some(0),
        "y" | "yu" => Some(1),
        "z" | "zu" => Some(2),
        _ => None,
    }
}

fn is_vel(name: &str) -> bool {
    matches!(name, "vx" | "vy" | "vz")
}

fn is_force(name: &str) -> bool {
    matches!(name, "fx" | "fy" | "fz")
}

fn is_int_col(name: &str) -> bool {
    matches!(name, "id" | "type" | "mol" | "ix" | "iy" | "iz" | "proc")
}

/// Largest norm of the vectors made of `names` columns over the rows.
fn max_norm(s: &Snapshot, names: &[&str]) -> f64 {
    let idx: Vec<usize> = names
        .iter()
        .filter_map(|n| s.cols.iter().position(|c| c == n))
        .collect();
    s.rows
        .values()
        .map(|r| {
            idx.iter()
                .map(|&k| r[k].parse::<f64>().unwrap_or(0.0).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max)
}

/// Largest deviation of each float column of `got` from `reference` (see the
/// module documentation for the metric); Err on a structural mismatch.
pub fn dump_deviation(reference: &str, got: &str) -> Result<BTreeMap<String, f64>, String> {
    let r = parse_dump(reference).map_err(|e| format!("reference: {e}"))?;
    let g = parse_dump(got).map_err(|e| format!("rlmp: {e}"))?;
    if r.len() != g.len() {
        return Err(format!(
            "{} snapshots (steps {:?}), reference has {} (steps {:?})",
            g.len(),
            g.iter().map(|s| s.step).collect::<Vec<_>>(),
            r.len(),
            r.iter().map(|s| s.step).collect::<Vec<_>>()
        ));
    }
    let mut worst: BTreeMap<String, f64> = BTreeMap::new();
    // Largest |value| of each column over all reference snapshots (the floor
    // of the relative metric: a column that is round-off at step 0 but real
    // later is measured against its real size).
    let mut colmax: BTreeMap<&str, f64> = BTreeMap::new();
    for rs in &r {
        for (c, name) in rs.cols.iter().enumerate() {
            let m = rs
                .rows
                .values()
                .filter_map(|row| row[c].parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let e = colmax.entry(name.as_str()).or_insert(0.0);
            *e = e.max(m);
        }
    }
    for (rs, gs) in r.iter().zip(&g) {
        if rs.step != gs.step {
            return Err(format!(
                "snapshot at step {}, reference {}",
                gs.step, rs.step
            ));
        }
        if rs.cols != gs.cols {
            return Err(format!(
                "step {}: columns {:?}, reference {:?}",
                rs.step, gs.cols, rs.cols
            ));
        }
        if rs.rows.len() != gs.rows.len() || rs.rows.keys().ne(gs.rows.keys()) {
            return Err(format!(
                "step {}: {} atoms, reference {} (or different ids)",
                rs.step,
                gs.rows.len(),
                rs.rows.len()
            ));
        }
        let vmax = max_norm(rs, &["vx", "vy", "vz"]);
        let fmax = max_norm(rs, &["fx", "fy", "fz"]);
        for (c, name) in rs.cols.iter().enumerate() {
            if is_int_col(name) {
                for (k, row) in &rs.rows {
                    if row[c] != gs.rows[k][c] {
                        return Err(format!(
                            "step {}: atom {k} has {name} {}, reference {}",
                            rs.step, gs.rows[k][c], row[c]
                        ));
                    }
                }
                continue;
            }
            let colmax = colmax.get(name.as_str()).copied().unwrap_or(0.0);
            let m = worst.entry(name.clone()).or_insert(0.0);
            for (k, row) in &rs.rows {
                let (Ok(a), Ok(b)) = (row[c].parse::<f64>(), gs.rows[k][c].parse::<f64>()) else {
                    return Err(format!(
                        "step {}: atom {k} column {name}: `{}` vs reference `{}`",
                        rs.step, gs.rows[k][c], row[c]
                    ));
                };
                if a.is_nan() || b.is_nan() {
                    if a.is_nan() != b.is_nan() {
                        *m = f64::INFINITY;
                    }
                    continue;
                }
                let mut d = (a - b).abs();
                if d == 0.0 {
                    continue;
                }
                let scale = if let Some(ax) = axis(name) {
                    let l = rs.lengths[ax];
                    if l > 0.0 {
                        d = ((a - b) - l * ((a - b) / l).round()).abs();
                    }
                    l
                } else if is_vel(name) {
                    vmax
                } else if is_force(name) {
                    a.abs().max(b.abs()).max(1e-3 * fmax)
                } else {
                    a.abs().max(b.abs()).max(1e-3 * colmax)
                };
                let dev = if scale > 0.0 {
                    d / scale
                } else {
                    f64::INFINITY
                };
                if dev > *m || dev.is_nan() {
                    *m = if dev.is_nan() { f64::INFINITY } else { dev };
                }
            }
        }
    }
    Ok(worst)
}

/// LAMMPS's envelope of one deck: (file, column) -> (skin x1.3, skin x2), from
/// reference/sph/ENVELOPE (the SPH test decks) and reference/inputs/ENVELOPE (the
/// thesis decks of inputs/MANIFEST).
pub fn envelope(deck: &str) -> BTreeMap<(String, String), (f64, f64)> {
    let mut out = BTreeMap::new();
    for file in ["reference/sph/ENVELOPE", "reference/inputs/ENVELOPE"] {
        let text = fs::read_to_string(common::repo_root().join(file)).unwrap_or_default();
        for l in text.lines() {
            let t: Vec<&str> = l.split_whitespace().collect();
            if l.starts_with('#') || t.len() < 5 || t[0] != deck {
                continue;
            }
            if let (Ok(a), Ok(b)) = (t[3].parse(), t[4].parse()) {
                out.insert((t[1].to_string(), t[2].to_string()), (a, b));
            }
        }
    }
    out
}

/// True for a deck whose dumps are single force evaluations (plus a step or two).
pub fn is_step_deck(deck: &str) -> bool {
    deck.starts_with("sph/step_")
}

/// True for a file written at the setup of the deck's first run (ghost vest = 0).
pub fn is_first_setup_file(file: &str) -> bool {
    file.ends_with("_a.dump")
}

/// The tolerance for one column of one file.
pub fn base_tolerance(deck: &str, file: &str, column: &str) -> f64 {
    if is_step_deck(deck) && !file.ends_with("_run.dump") {
        TOL_STEP
    } else if is_force(column) {
        TOL_TRAJ_FORCE
    } else {
        TOL_TRAJ
    }
}

/// Parsed thermo blocks of a log: (header words, rows of numbers).
pub fn thermo_blocks(log: &str) -> Vec<(Vec<String>, Vec<Vec<f64>>)> {
    let mut out = Vec::new();
    let mut cur: Option<(Vec<String>, Vec<Vec<f64>>)> = None;
    for l in log.lines() {
        let t: Vec<&str> = l.split_whitespace().collect();
        if t.first() == Some(&"Step") {
            if let Some(b) = cur.take() {
                out.push(b);
            }
            cur = Some((t.iter().map(|s| s.to_string()).collect(), Vec::new()));
            continue;
        }
        if l.starts_with("Loop time") {
            if let Some(b) = cur.take() {
                out.push(b);
            }
            continue;
        }
        if let Some((h, rows)) = cur.as_mut() {
            let v: Option<Vec<f64>> = t.iter().map(|s| common::parse_num(s)).collect();
            if let Some(v) = v {
                if v.len() == h.len() {
                    rows.push(v);
                }
            }
        }
    }
    if let Some(b) = cur.take() {
        out.push(b);
    }
    out
}

/// Largest relative deviation of thermo values (floor 1e-3 x column max), leaving
/// out the columns named in `skip`; Err on a structural mismatch.
pub fn thermo_deviation(reference: &str, got: &str, skip: &[&str]) -> Result<(f64, usize), String> {
    let r = thermo_blocks(reference);
    let g = thermo_blocks(got);
    let nrows = r.iter().map(|b| b.1.len()).sum();
    if r.len() != g.len() {
        return Err(format!(
            "{} thermo blocks, reference has {}",
            g.len(),
            r.len()
        ));
    }
    let mut worst = 0.0f64;
    for (n, ((rh, rr), (gh, gr))) in r.iter().zip(&g).enumerate() {
        if rh != gh {
            return Err(format!("thermo block {n}: header {gh:?}, reference {rh:?}"));
        }
        if rr.len() != gr.len() {
            return Err(format!(
                "thermo block {n}: {} rows, reference has {}",
                gr.len(),
                rr.len()
            ));
        }
        let blockmax = rr
            .iter()
            .flat_map(|row| row.iter().skip(1))
            .filter(|v| v.is_finite())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        for c in 0..rh.len() {
            if skip.contains(&rh[c].as_str()) {
                continue;
            }
            let colmax = rr.iter().map(|row| row[c].abs()).fold(0.0, f64::max);
            for (a, b) in rr.iter().zip(gr) {
                let (x, y) = (a[c], b[c]);
                if x.is_nan() && y.is_nan() {
                    continue;
                }
                let d = (x - y).abs();
                if d == 0.0 {
                    continue;
                }
                let s = x
                    .abs()
                    .max(y.abs())
                    .max(1e-3 * colmax)
                    .max(1e-10 * blockmax);
                worst = worst.max(if s > 0.0 && d.is_finite() {
                    d / s
                } else {
                    f64::INFINITY
                });
            }
        }
    }
    Ok((worst, nrows))
}

/// The lines of a log that must read as LAMMPS's: everything but the version
/// banner, the thread lines, the rows of thermo blocks (compared as numbers) and the
/// lines that report times, rates or memory; rlmp's own additions (`rlmp:` lines and
/// `WARNING: rlmp:` warnings, which LAMMPS does not print) are left out of rlmp's log.
pub fn log_text_lines(log: &str) -> Vec<&str> {
    let timing = [
        "LAMMPS (",
        "rlmp (",
        "OMP_NUM_THREADS",
        "  using ",
        "Loop time",
        "Performance:",
        "Per MPI rank memory",
        "Total wall time",
        "Section |",
        "----------",
        "Pair    |",
        "Bond    |",
        "Neigh   |",
        "Comm    |",
        "Output  |",
        "Modify  |",
        "Other   |",
    ];
    let mut out = Vec::new();
    let mut in_thermo = false;
    for l in log.lines() {
        let first = l.split_whitespace().next();
        if first == Some("Step") {
            in_thermo = true;
            out.push(l);
            continue;
        }
        if l.starts_with("Loop time") {
            in_thermo = false;
        }
        let numeric_row = l.split_whitespace().all(|t| common::parse_num(t).is_some());
        if (in_thermo && numeric_row)
            || timing.iter().any(|t| l.starts_with(t))
            || l.starts_with("rlmp:")
            || l.starts_with("WARNING: rlmp:")
            || l.contains("% CPU use with")
            || l.contains(" CPU = ")
        {
            continue;
        }
        out.push(l);
    }
    out
}

/// The first line where `got`'s log text differs from `reference`'s
/// ([`log_text_lines`]), with its neighbours, or None when they read alike.
pub fn log_text_diff(reference: &str, got: &str) -> Option<String> {
    let (r, g) = (log_text_lines(reference), log_text_lines(got));
    let k = r
        .iter()
        .zip(&g)
        .position(|(a, b)| a != b)
        .or_else(|| (r.len() != g.len()).then_some(r.len().min(g.len())))?;
    let show = |v: &[&str]| {
        v[k.saturating_sub(2)..(k + 3).min(v.len())]
            .iter()
            .map(|l| format!("      | {l}"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    Some(format!(
        "log.lammps text differs at its line {} of the compared lines:\n    LAMMPS:\n{}\n    rlmp:\n{}",
        k + 1,
        show(&r),
        show(&g)
    ))
}

/// Decks whose whole log text is compared with LAMMPS's ([`log_text_diff`]):
/// LAMMPS's published SPH examples.
pub fn compares_log_text(deck: &str) -> bool {
    deck.starts_with("sph/examples/")
}

/// Outcome of comparing one run with a reference directory.
#[derive(Debug, Default)]
pub struct Outcome {
    /// Problems that fail the test.
    pub problems: Vec<String>,
    /// Lines for the test output (deviation vs envelope).
    pub lines: Vec<String>,
}

/// Compare rlmp's run `got` of `deck` with the LAMMPS output in `ref_dir`.
/// `label` names the deck in the messages.
pub fn compare(deck: &Deck, label: &str, ref_dir: &Path, got: &RunOutput) -> Outcome {
    let mut out = Outcome::default();
    let screen = got.screen();
    if got.timed_out {
        out.problems.push("timed out".into());
    }
    if screen.contains("panicked") {
        out.problems
            .push(format!("rlmp panicked:\n{}", tail(&screen, 12)));
    }
    if got.status != Some(0) {
        out.problems.push(format!(
            "exit status {:?}, expected 0:\n{}",
            got.status,
            tail(&screen, 8)
        ));
        return out;
    }
    let env = envelope(&deck.path);
    let lax_setup = std::env::var_os("RLMP_SPH_LAX_SETUP").is_some();
    let verbose = std::env::var_os("RLMP_SPH_VERBOSE").is_some();
    let mut traj_tol = TOL_TRAJ;
    for f in &deck.writes {
        let rt = fs::read_to_string(ref_dir.join(f));
        let gt = fs::read_to_string(got.dir.path.join(f));
        let (rt, gt) = match (rt, gt) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(e), _) => {
                out.problems.push(format!("reference {f}: {e}"));
                continue;
            }
            (_, Err(e)) => {
                out.problems.push(format!("{f} not written: {e}"));
                continue;
            }
        };
        // fix ave/chunk, ave/time and print files (`*.txt`): headers identical,
        // numbers within the trajectory tolerance (relative, floor 1e-9 x the
        // column's largest |value|)
        if f.ends_with(".txt") {
            match text_deviation(&rt, &gt) {
                Ok(d) => {
                    let ok = d <= TOL_TRAJ;
                    out.lines.push(format!(
                        "  {label} {f:<18} numbers: rlmp {d:8.1e}  tol {TOL_TRAJ:8.1e}  {}",
                        if ok { "ok" } else { "FAIL" }
                    ));
                    if !ok {
                        out.problems
                            .push(format!("{f}: deviation {d:.3e} > tolerance {TOL_TRAJ:.1e}"));
                    }
                }
                Err(e) => out.problems.push(format!("{f}: {e}")),
            }
            continue;
        }
        let dev = match dump_deviation(&rt, &gt) {
            Ok(d) => d,
            Err(e) => {
                out.problems.push(format!("{f}: {e}"));
                continue;
            }
        };
        // Per-file summary by class: positions, velocities, forces, other.
        let mut classes: BTreeMap<&str, (f64, f64, f64)> = BTreeMap::new();
        let mut verdicts: Vec<&str> = Vec::new();
        for (col, d) in dev {
            let (e13, e20) = env
                .get(&(f.clone(), col.clone()))
                .copied()
                .unwrap_or((0.0, 0.0));
            let e = e13.max(e20);
            let base = base_tolerance(&deck.path, f, &col);
            let tol = base.max((10.0 * e).min(TOL_WIDENED_MAX));
            if !is_step_deck(&deck.path) && tol > traj_tol && !is_force(&col) {
                traj_tol = tol;
            }
            let first_setup = is_first_setup_file(f);
            let undefined = lammps_undefined(&deck.path, &col);
            let asserted = !(first_setup && lax_setup) && !undefined;
            let verdict = match (d <= tol, asserted, first_setup) {
                (false, false, _) if undefined => "differs (LAMMPS value undefined, not asserted)",
                (true, _, false) => "ok",
                (true, _, true) => "ok (first setup: ghost vest = 0)",
                (false, true, _) => "FAIL",
                (false, false, _) => "differs (first setup, not asserted)",
            };
            let class = if axis(&col).is_some() {
                "x"
            } else if is_vel(&col) {
                "v"
            } else if is_force(&col) {
                "f"
            } else {
                "other"
            };
            let c = classes.entry(class).or_insert((0.0, 0.0, 0.0));
            *c = (c.0.max(d), c.1.max(e13), c.2.max(e20));
            if !verdicts.contains(&verdict) {
                verdicts.push(verdict);
            }
            if verbose || d > tol || (tol > base && d > base) {
                out.lines.push(format!(
                    "    {label} {f} {col:<8} rlmp {d:9.2e}  LAMMPS envelope {e13:9.2e} (skin x1.3) {e20:9.2e} (x2)  tol {tol:8.1e}{}  {verdict}",
                    if tol > base { " (widened to 10x envelope)" } else { "" }
                ));
            }
            if d > tol && asserted {
                out.problems.push(format!(
                    "{f} column {col}: deviation {d:.3e} > tolerance {tol:.1e} (LAMMPS envelope {e:.1e})"
                ));
            }
        }
        let parts: Vec<String> = ["x", "v", "f", "other"]
            .iter()
            .filter_map(|k| {
                classes
                    .get(k)
                    .map(|(r, e1, e2)| format!("{k}: rlmp {r:8.1e} LAMMPS {:8.1e}", e1.max(*e2)))
            })
            .collect();
        out.lines.push(format!(
            "  {label} {f:<18} {}  [{}]",
            parts.join(" | "),
            verdicts.join(", ")
        ));
    }
    match (
        fs::read_to_string(ref_dir.join("log.lammps")),
        fs::read_to_string(got.dir.path.join("log.lammps")),
    ) {
        (Ok(r), Ok(g)) => {
            let tol = if is_step_deck(&deck.path) {
                TOL_STEP_THERMO
            } else {
                traj_tol
            };
            if compares_log_text(&deck.path) {
                match log_text_diff(&r, &g) {
                    Some(e) => out.problems.push(e),
                    None => out
                        .lines
                        .push(format!("  {label} log.lammps text: as LAMMPS's")),
                }
            }
            let skip: Vec<&str> = LAMMPS_UNDEFINED
                .iter()
                .filter(|(d, _)| *d == deck.path)
                .map(|(_, c)| *c)
                .collect();
            if let Ok((d, _)) = thermo_deviation(&r, &g, &[]) {
                if !skip.is_empty() {
                    out.lines.push(format!(
                        "  {label} log.lammps thermo incl. {skip:?} (LAMMPS value undefined, not asserted) rlmp {d:9.2e}"
                    ));
                }
            }
            match thermo_deviation(&r, &g, &skip) {
                Ok((d, nrows)) => {
                    out.lines.push(format!(
                        "  {label} log.lammps thermo ({nrows} rows) rlmp {d:9.2e}  tol {tol:8.1e}  {}",
                        if d <= tol { "ok" } else { "FAIL" }
                    ));
                    if nrows == 0 {
                        out.problems
                            .push("no thermo rows in the reference log".into());
                    }
                    if d > tol {
                        out.problems
                            .push(format!("thermo: deviation {d:.3e} > tolerance {tol:.1e}"));
                    }
                }
                Err(e) => out.problems.push(format!("log.lammps: {e}")),
            }
        }
        (Err(e), _) => out.problems.push(format!("reference log.lammps: {e}")),
        (_, Err(e)) => out.problems.push(format!("log.lammps not written: {e}")),
    }
    out
}

/// Run `deck` in the reference LAMMPS (tag `tag` names the scratch directory) and
/// assert that it ends cleanly; `None`, after saying so, when no LAMMPS is installed
/// (`$LMP` or `<repo>/.venv/bin/lmp`), so that the live half of a test is skipped.
pub fn live_lammps(deck: &Deck, tag: &str) -> Option<RunOutput> {
    let Some(lmp) = common::lammps_exe() else {
        common::say(&format!(
            "LAMMPS not installed: live comparison skipped ({}; run tools/install_lammps.sh or set LMP)",
            deck.path
        ));
        return None;
    };
    let reference = common::run_deck(&lmp, deck, tag);
    assert_eq!(
        reference.status,
        Some(0),
        "LAMMPS ({}) failed on {}:\n{}",
        lmp.display(),
        deck.path,
        tail(&reference.screen(), 10)
    );
    Some(reference)
}

/// Like [`common::run_deck`], with extra environment variables for the
/// program (e.g. `RAYON_NUM_THREADS`).
pub fn run_deck_env(exe: &Path, deck: &Deck, tag: &str, envs: &[(&str, &str)]) -> RunOutput {
    let dir = Scratch::new(&format!("{tag}-{}", deck.name()));
    let inputs = &deck.root;
    let copy = |from: &Path, to: &Path| {
        if let Some(p) = to.parent() {
            fs::create_dir_all(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        }
        fs::copy(from, to)
            .unwrap_or_else(|e| panic!("copy {} -> {}: {e}", from.display(), to.display()));
    };
    copy(&inputs.join(&deck.path), &dir.path.join(deck.file_name()));
    for f in &deck.needs {
        copy(&inputs.join(f), &dir.path.join(f));
    }
    let out_path = dir.path.join(".stdout");
    let err_path = dir.path.join(".stderr");
    let out = fs::File::create(&out_path).expect("create stdout file");
    let err = fs::File::create(&err_path).expect("create stderr file");
    let mut cmd = Command::new(exe);
    cmd.arg("-in")
        .arg(deck.file_name())
        .args(&deck.args)
        .current_dir(&dir.path)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err);
    for (k, v) in envs {
        cmd.env(k, v);
    }
    let mut child = cmd
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", exe.display()));
    let start = Instant::now();
    let mut timed_out = false;
    let status = loop {
        match child.try_wait() {
            Ok(Some(st)) => break st.code(),
            Ok(None) => {
                if start.elapsed() > Duration::from_secs(common::DECK_TIMEOUT_S) {
                    let _ = child.kill();
                    let _ = child.wait();
                    timed_out = true;
                    break None;
                }
                std::thread::sleep(Duration::from_millis(10));
            }
            Err(e) => panic!("waiting for {}: {e}", exe.display()),
        }
    };
    let read = |p: &Path| String::from_utf8_lossy(&fs::read(p).unwrap_or_default()).into_owned();
    let stdout = read(&out_path);
    let stderr = read(&err_path);
    let _ = fs::remove_file(&out_path);
    let _ = fs::remove_file(&err_path);
    RunOutput {
        dir,
        status,
        stdout,
        stderr,
        timed_out,
    }
}

/// The last `n` lines of `s`, indented.
pub fn tail(s: &str, n: usize) -> String {
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(n)..]
        .iter()
        .map(|l| format!("      | {l}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Decks that are allowed to fail for now (the styles they need are being
/// written): `PENDING` lists them; a pending deck's test prints its result and
/// passes, unless `RLMP_SPH_STRICT=1`. A pending deck that passes says so.
pub fn report(deck: &str, outcome: &Outcome, pending: &[&str]) {
    for l in &outcome.lines {
        common::say(l);
    }
    let strict = std::env::var_os("RLMP_SPH_STRICT").is_some();
    let is_pending = pending.contains(&deck);
    if outcome.problems.is_empty() {
        if is_pending {
            common::say(&format!(
                "{deck}: passes now; remove it from PENDING in its test file"
            ));
        }
        return;
    }
    let text = format!(
        "{deck}: {} problem(s)\n  {}",
        outcome.problems.len(),
        outcome
            .problems
            .iter()
            .take(20)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n  ")
    );
    if is_pending && !strict {
        common::say(&format!("PENDING (not asserted) {text}"));
    } else {
        panic!("{text}");
    }
}

/// `esph` of a last-snapshot heat dump against the erf solution
/// `e(x) = 1.5 + 0.5 erf((x - x0) / sqrt(4 D t))`: the largest |error|.
pub fn heat_erf_error(dump: &str, x0: f64, d: f64, t: f64) -> Result<f64, String> {
    let snaps = parse_dump(dump)?;
    let s = snaps.last().ok_or("no snapshot")?;
    let cx = s.cols.iter().position(|c| c == "x").ok_or("no x column")?;
    let ce = s
        .cols
        .iter()
        .position(|c| c.starts_with("c_"))
        .ok_or("no c_ column")?;
    let w = (4.0 * d * t).sqrt();
    let mut worst = 0.0f64;
    for row in s.rows.values() {
        let x: f64 = row[cx].parse().map_err(|_| "bad x")?;
        let e: f64 = row[ce].parse().map_err(|_| "bad e")?;
        let exact = 1.5 + 0.5 * erf((x - x0) / w);
        worst = worst.max((e - exact).abs());
    }
    Ok(worst)
}

/// The error function (Abramowitz & Stegun 7.1.26 is too coarse here; this is
/// the series / continued-fraction pair, accurate to ~1e-15).
pub fn erf(x: f64) -> f64 {
    if x < 0.0 {
        return -erf(-x);
    }
    if x < 2.5 {
        // Maclaurin series: erf x = 2/sqrt(pi) sum (-1)^n x^(2n+1) / (n! (2n+1))
        let mut term = x;
        let mut sum = x;
        let x2 = x * x;
        let mut n = 0.0;
        loop {
            n += 1.0;
            term *= -x2 / n;
            let add = term / (2.0 * n + 1.0);
            sum += add;
            if add.abs() < 1e-17 * sum.abs() {
                break;
            }
        }
        sum * 2.0 / std::f64::consts::PI.sqrt()
    } else {
        // erfc by its continued fraction (Lentz), erf = 1 - erfc
        let tiny = 1e-300;
        let mut f = x;
        let mut c = x;
        let mut dd = 0.0;
        for k in 1..200 {
            let a = k as f64 / 2.0;
            dd = x + a * dd;
            dd = if dd.abs() < tiny { tiny } else { dd };
            c = x + a / c;
            c = if c.abs() < tiny { tiny } else { c };
            dd = 1.0 / dd;
            let delta = c * dd;
            f *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        1.0 - (-x * x).exp() / (f * std::f64::consts::PI.sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erf_values() {
        assert!((erf(0.5) - 0.520_499_877_813_046_5).abs() < 1e-15);
        assert!((erf(1.0) - 0.842_700_792_949_714_9).abs() < 1e-15);
        assert!((erf(3.0) - 0.999_977_909_503_001_4).abs() < 1e-15);
        assert!((erf(-2.0) + 0.995_322_265_018_952_7).abs() < 1e-15);
    }

    const DUMP: &str = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\nITEM: ATOMS id type x y z vx vy vz c_rho\n1 1 0.5 1 1 1 0 0 1.0\n2 1 9.5 1 1 -1 0 0 2.0\n";

    #[test]
    fn deviation_metric() {
        let moved = DUMP
            .replace("9.5 1 1 -1", "9.5000001 1 1 -1.0001")
            .replace("2.0\n", "2.0002\n");
        let d = dump_deviation(DUMP, &moved).unwrap();
        assert!((d["x"] - 1e-8).abs() < 1e-12);
        assert!((d["vx"] - 1e-4).abs() < 1e-10);
        assert!((d["c_rho"] - 1e-4).abs() < 1e-6);
        assert_eq!(d["y"], 0.0);
        // a whole box length (remapped at another step) counts as nothing
        let wrapped = DUMP.replace("0.5 1 1 1", "10.5 1 1 1");
        assert!(dump_deviation(DUMP, &wrapped).unwrap()["x"] < 1e-15);
        // structural mismatches are errors
        assert!(dump_deviation(
            DUMP,
            &DUMP.replace("ITEM: ATOMS id type", "ITEM: ATOMS id typ")
        )
        .is_err());
        assert!(dump_deviation(
            DUMP,
            &DUMP.replace("\n0\nITEM: NUMBER", "\n1\nITEM: NUMBER")
        )
        .is_err());
    }

    #[test]
    fn thermo_metric() {
        let r = "x\n   Step  KinEng  Press\n 0 1.0 2.0\n 10 1.5 -2.0\nLoop time of 1\n";
        let g = "x\n   Step  KinEng  Press\n 0 1.0 2.0\n 10 1.5000015 -2.0\nLoop time of 1\n";
        let (d, n) = thermo_deviation(r, g, &[]).unwrap();
        assert_eq!(thermo_deviation(r, g, &["KinEng"]).unwrap().0, 0.0);
        assert_eq!(n, 2);
        assert!((d - 1e-6).abs() < 1e-9);
        assert!(thermo_deviation(r, "   Step  KinEng\n 0 1\nLoop time\n", &[]).is_err());
    }

    #[test]
    fn log_text_metric() {
        let r = "LAMMPS (22 Jul 2025)\n  Time step     : 5e-05\n   Step  Press\n 0 1.5\nLoop time of 0.1 on 1 procs\nTotal # of neighbors = 4\n";
        let g = "rlmp (x)\n  Time step     : 5e-05\n   Step  Press\n 0 1.6\nLoop time of 0.2 on 1 procs\nTotal # of neighbors = 4\n";
        assert_eq!(log_text_diff(r, g), None);
        assert!(log_text_diff(r, &g.replace("5e-05", "0.00005")).is_some());
        assert!(log_text_diff(r, &g.replace("= 4", "= 2")).is_some());
        assert!(log_text_diff(r, &format!("{g}WARNING: x\n")).is_some());
    }

    #[test]
    fn every_sph_deck_has_a_reference() {
        for d in manifest() {
            assert!(
                d.reference_dir().join("log.lammps").is_file(),
                "{}: no reference (tools/make_reference.sh {})",
                d.path,
                d.path
            );
        }
    }
}

/// Largest deviation between two text outputs (fix ave/chunk, ave/time, print
/// files), line by line: comment lines (`#`) and non-number words must be
/// identical; numbers differ by `|a - b| / max(|a|, |b|, 1e-9 x the largest
/// |value| of their column (word position) in the reference)`.
pub fn text_deviation(reference: &str, got: &str) -> Result<f64, String> {
    let r: Vec<&str> = reference.lines().collect();
    let g: Vec<&str> = got.lines().collect();
    if r.len() != g.len() {
        return Err(format!("{} lines, reference has {}", g.len(), r.len()));
    }
    let mut colmax: BTreeMap<usize, f64> = BTreeMap::new();
    for l in &r {
        for (k, w) in l.split_whitespace().enumerate() {
            if let Ok(v) = w.parse::<f64>() {
                let e = colmax.entry(k).or_insert(0.0);
                *e = e.max(v.abs());
            }
        }
    }
    let mut dev: f64 = 0.0;
    for (i, (a, b)) in r.iter().zip(&g).enumerate() {
        if a.starts_with('#') || b.starts_with('#') {
            if a != b {
                return Err(format!("line {}: header `{b}`, reference `{a}`", i + 1));
            }
            continue;
        }
        let wa: Vec<&str> = a.split_whitespace().collect();
        let wb: Vec<&str> = b.split_whitespace().collect();
        if wa.len() != wb.len() {
            return Err(format!("line {}: `{b}`, reference `{a}`", i + 1));
        }
        for (k, (x, y)) in wa.iter().zip(&wb).enumerate() {
            match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(p), Ok(q)) => {
                    let floor = 1e-9 * colmax.get(&k).copied().unwrap_or(0.0);
                    let scale = p.abs().max(q.abs()).max(floor);
                    if scale > 0.0 {
                        dev = dev.max((p - q).abs() / scale);
                    }
                }
                _ if x == y => {}
                _ => return Err(format!("line {}: `{b}`, reference `{a}`", i + 1)),
            }
        }
    }
    Ok(dev)
}
