//! Restart files (issue 8): the continuation guarantee, `restart N` output, and
//! the refusal of foreign, truncated and corrupt files.
//!
//! The decks live in tests/decks/restart/ and include their shared parts as
//! `restart/<file>.in`, so they run from a directory holding a copy of
//! tests/decks/restart/ under `restart/` (as here).
//!
//! * **Guarantee**: `run N; write_restart F` (`*_part1.in`), then in a new process
//!   `read_restart F` plus the settings LAMMPS does not store and `run N`
//!   (`*_part2.in`), writes the same dump to the last bit as `run N; run N` in one
//!   process (`*_full.in`) for every snapshot after step N; at step N itself the
//!   continuation's snapshot is written at run setup, so only its velocities are
//!   compared (positions are wrapped into the box there, forces recomputed in
//!   another order). Checked on an SPH deck (hybrid sph bond, Morris fluid, bonded
//!   membrane, fix sph, nve, spring/self, move, sph/stationary) and on a bonded
//!   deck (pair soft and bond harmonic from the file, shrink-wrapped z, spring/self,
//!   move, viscous, neigh_modify every 2), a rigid-body deck (fix rigid and
//!   rigid/nve, bodystyle molecule, a body across the boundary; no velocities at
//!   step N), a bond/break deck (prob < 1, spring/self), an averaging deck
//!   (compute displace/atom, fix ave/time running and window, ave/chunk running:
//!   dump, thermo rows and the ave files) and an SPH fix rigid/meso deck; the
//!   thermo rows after step N are compared too.
//! * **LAMMPS** (when `$LMP` or `.venv/bin/lmp` exists): the reference LAMMPS runs
//!   the same decks, restarting from its own binary file; rlmp's continuation
//!   dump agrees with LAMMPS's continuation within the trajectory tolerances of
//!   tests/common/sph.rs (SPH deck) or tests/common/mod.rs (bonded deck);
//!   the new decks agree with LAMMPS's continuation where it is exact (rigid,
//!   rigid/meso, displace/atom, bond/break with prob 1), else with LAMMPS's
//!   uninterrupted run (bond/break with prob < 1, the ave files);
//!   LAMMPS writes the same `restart N` files; both refuse a run whose pair style
//!   stored nothing without its re-specification, with the same message.
//! * **Errors**: a LAMMPS binary restart file, truncated and corrupted rlmp files,
//!   a file of another kind and a missing file end with an ERROR, never a panic.

mod common;
#[path = "common/sph.rs"]
mod sph;

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

/// A scratch directory with tests/decks/restart/ copied to `restart/`.
fn scratch(tag: &str) -> common::Scratch {
    let s = common::Scratch::new(tag);
    let src = common::repo_root().join("tests/decks/restart");
    let dst = s.path.join("restart");
    fs::create_dir_all(&dst).unwrap();
    for e in fs::read_dir(&src).unwrap().flatten() {
        fs::copy(e.path(), dst.join(e.file_name())).unwrap();
    }
    s
}

/// Run `exe -in restart/<deck>` in `dir`; (status, screen).
fn run(exe: &Path, dir: &Path, deck: &str) -> (Option<i32>, String) {
    run_args(exe, dir, deck, &[])
}

/// [`run`] with extra command-line arguments.
fn run_args(exe: &Path, dir: &Path, deck: &str, args: &[&str]) -> (Option<i32>, String) {
    let out = dir.join(format!(".{deck}.out"));
    let f = fs::File::create(&out).unwrap();
    let mut child = Command::new(exe)
        .arg("-in")
        .arg(format!("restart/{deck}"))
        .arg("-log")
        .arg(format!("{deck}.log"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(f.try_clone().unwrap())
        .stderr(f)
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", exe.display()));
    let (status, timed_out) = common::wait_limited(&mut child, Duration::from_secs(300));
    assert!(!timed_out, "{deck} timed out");
    let screen = String::from_utf8_lossy(&fs::read(&out).unwrap()).into_owned();
    assert!(!screen.contains("panicked"), "{deck} panicked:\n{screen}");
    (status, screen)
}

/// Run a deck that must succeed.
fn run_ok(exe: &Path, dir: &Path, deck: &str) {
    run_ok_args(exe, dir, deck, &[]);
}

/// [`run_ok`] with extra command-line arguments.
fn run_ok_args(exe: &Path, dir: &Path, deck: &str, args: &[&str]) {
    let (status, screen) = run_args(exe, dir, deck, args);
    assert_eq!(
        status,
        Some(0),
        "{} failed on {deck}:\n{}",
        exe.display(),
        sph::tail(&screen, 30)
    );
}

/// Run a deck (written to `dir/restart/<name>`) that must end with an ERROR; the
/// ERROR line.
fn run_error(exe: &Path, dir: &Path, name: &str, text: &str) -> String {
    fs::write(dir.join("restart").join(name), text).unwrap();
    let (status, screen) = run(exe, dir, name);
    assert_eq!(status, Some(1), "{name}: exit status\n{screen}");
    common::error_line(&screen)
        .unwrap_or_else(|| panic!("{name}: no ERROR line:\n{screen}"))
        .to_string()
}

/// Snapshots of a dump: step → text.
fn snapshots(path: &Path) -> Vec<(i64, String)> {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.split("ITEM: TIMESTEP\n")
        .skip(1)
        .map(|s| {
            let step = s.lines().next().unwrap().trim().parse().unwrap();
            (step, s.to_string())
        })
        .collect()
}

/// Column `names` of the atom rows of a snapshot.
fn columns(snap: &str, names: &[&str]) -> Vec<Vec<String>> {
    let (_, atoms) = snap.split_once("ITEM: ATOMS ").unwrap();
    let mut lines = atoms.lines();
    let head: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| head.iter().position(|h| h == n).unwrap())
        .collect();
    lines
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            idx.iter().map(|&k| w[k].to_string()).collect()
        })
        .collect()
}

/// The guarantee: the continuation's dump equals the one-process dump bit for bit
/// after step `n` (and in velocities at step `n`).
fn check_bit_exact(full: &Path, part: &Path, n: i64, expect_steps: &[i64]) {
    check_bit_exact_cols(
        full,
        part,
        n,
        expect_steps,
        &["id", "type", "vx", "vy", "vz"],
    );
}

/// [`check_bit_exact`] comparing columns `at_n` at step `n` (the rigid-body decks
/// compare no velocities there: the continuation's setup sets the body atoms'
/// velocities from vcm and ω, the one-process snapshot is the end of the first run).
fn check_bit_exact_cols(full: &Path, part: &Path, n: i64, expect_steps: &[i64], at_n: &[&str]) {
    let f = snapshots(full);
    let p = snapshots(part);
    let steps: Vec<i64> = p.iter().map(|s| s.0).collect();
    assert_eq!(steps, expect_steps, "snapshots of {}", part.display());
    for (step, snap) in &p {
        let (_, reference) = f
            .iter()
            .find(|s| s.0 == *step)
            .unwrap_or_else(|| panic!("step {step} missing in {}", full.display()));
        if *step == n {
            assert_eq!(
                columns(snap, at_n),
                columns(reference, at_n),
                "velocities at step {step}"
            );
        } else {
            assert_eq!(snap, reference, "snapshot at step {step} differs");
        }
    }
}

/// One restart file's timestep (its `ntimestep` line).
fn restart_step(path: &Path) -> i64 {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(text.starts_with("rlmp restart file, format 1\n"));
    text.lines()
        .find_map(|l| l.strip_prefix("ntimestep "))
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn sph_continuation_is_bit_exact() {
    let s = scratch("restart-sph");
    let exe = common::rlmp_exe();
    for d in ["sph_full.in", "sph_part1.in", "sph_part2.in"] {
        run_ok(&exe, &s.path, d);
    }
    check_bit_exact(
        &s.path.join("full.dump"),
        &s.path.join("part.dump"),
        100,
        &[100, 125, 150, 175, 200],
    );
    let log = fs::read_to_string(s.path.join("sph_part2.in.log")).unwrap();
    for l in [
        "  pair style hybrid/overlay stores no restart info",
        "  restoring bond style harmonic from restart",
        "Resetting peratom fix info from restart file:\n  fix style: spring/self, fix ID: tether",
        "Resetting global fix info from restart file:\n  fix style: move, fix ID: wallmove",
        "Resetting peratom fix info from restart file:\n  fix style: move, fix ID: wallmove",
        "All restart file global fix info was re-assigned",
        "All restart file peratom fix info was re-assigned",
    ] {
        assert!(log.contains(l), "sph_part2 log lacks {l:?}");
    }
}

#[test]
fn bonds_continuation_is_bit_exact() {
    let s = scratch("restart-bonds");
    let exe = common::rlmp_exe();
    for d in ["bonds_full.in", "bonds_part1.in", "bonds_part2.in"] {
        run_ok(&exe, &s.path, d);
    }
    assert_eq!(restart_step(&s.path.join("b.60.restart")), 60);
    check_bit_exact(
        &s.path.join("bfull.dump"),
        &s.path.join("bpart.dump"),
        60,
        &[60, 80, 100, 120],
    );
    let log = fs::read_to_string(s.path.join("bonds_part2.in.log")).unwrap();
    assert!(log.contains("  restoring pair style soft from restart"));
    assert!(log.contains("  restoring bond style harmonic from restart"));
}

/// Names of the restart files in `dir`, sorted.
fn restart_files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".restart"))
        .collect();
    v.sort();
    v
}

#[test]
fn periodic_restart_files() {
    let s = scratch("restart-periodic");
    let exe = common::rlmp_exe();
    run_ok(&exe, &s.path, "bonds_periodic.in");
    assert_eq!(
        restart_files(&s.path),
        [
            "p.100.restart",
            "p.25.restart",
            "p.50.restart",
            "p.75.restart",
            "t1.restart",
            "t2.restart"
        ]
    );
    for n in [25, 50, 75, 100] {
        assert_eq!(restart_step(&s.path.join(format!("p.{n}.restart"))), n);
    }
    // toggled: t1 at 80 and 120, t2 at 100; `restart 0` wrote nothing after 120
    assert_eq!(restart_step(&s.path.join("t1.restart")), 120);
    assert_eq!(restart_step(&s.path.join("t2.restart")), 100);
    // a `*` in read_restart picks the largest timestep (100, not 25 or 50); the
    // file runs on
    fs::write(
        s.path.join("restart/wild.in"),
        "read_restart p.*.restart\ninclude restart/bonds_settings.in\nrun 5\n",
    )
    .unwrap();
    run_ok(&exe, &s.path, "wild.in");
    let log = fs::read_to_string(s.path.join("wild.in.log")).unwrap();
    assert!(
        log.contains("\n       100 "),
        "wild.in did not start at step 100:\n{log}"
    );
    // LAMMPS writes the same files (its own binary format)
    if let Some(lmp) = common::lammps_exe() {
        let l = scratch("restart-periodic-lmp");
        run_ok(&lmp, &l.path, "bonds_periodic.in");
        assert_eq!(restart_files(&l.path), restart_files(&s.path));
        // and, since a restart step forces a rebuild in both, the same thermo
        let mut rep = common::Report::new("restart/bonds_periodic.in");
        common::compare_thermo(
            "log",
            &fs::read_to_string(l.path.join("bonds_periodic.in.log")).unwrap(),
            &fs::read_to_string(s.path.join("bonds_periodic.in.log")).unwrap(),
            &mut rep,
        );
        assert!(rep.is_ok(), "{}", rep.render());
    }
}

#[test]
fn continuation_agrees_with_lammps_continuation() {
    let Some(lmp) = common::lammps_exe() else {
        common::say("LAMMPS not installed: live restart comparison skipped");
        return;
    };
    let exe = common::rlmp_exe();
    // SPH deck: trajectory tolerances of tests/common/sph.rs
    let (r, l) = (scratch("rs-sph-rlmp"), scratch("rs-sph-lmp"));
    for d in ["sph_part1.in", "sph_part2.in"] {
        run_ok(&exe, &r.path, d);
        run_ok(&lmp, &l.path, d);
    }
    let read =
        |p: PathBuf| fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let dev = sph::dump_deviation(
        &read(l.path.join("part.dump")),
        &read(r.path.join("part.dump")),
    )
    .unwrap_or_else(|e| panic!("part.dump: {e}"));
    for (col, d) in &dev {
        let tol = if col.starts_with('f') {
            sph::TOL_TRAJ_FORCE
        } else {
            sph::TOL_TRAJ
        };
        assert!(
            *d <= tol,
            "sph part.dump column {col}: deviation {d:e} > {tol:e}"
        );
    }
    // bonded deck, periodic in z (LAMMPS's continuation of a shrink-wrapped box
    // takes a new margin, see README, Restarts): the tolerances of
    // tests/common/mod.rs
    let (r, l) = (scratch("rs-b-rlmp"), scratch("rs-b-lmp"));
    for d in ["bonds_part1.in", "bonds_part2.in"] {
        run_ok_args(&exe, &r.path, d, &["-var", "zb", "p"]);
        run_ok_args(&lmp, &l.path, d, &["-var", "zb", "p"]);
    }
    let mut rep = common::Report::new("restart/bonds_part2.in");
    common::compare_dump(
        "bpart.dump",
        &read(l.path.join("bpart.dump")),
        &read(r.path.join("bpart.dump")),
        &mut rep,
    );
    common::compare_thermo(
        "log",
        &read(l.path.join("bonds_part2.in.log")),
        &read(r.path.join("bonds_part2.in.log")),
        &mut rep,
    );
    assert!(rep.is_ok(), "{}", rep.render());
    // a pair style that stored nothing must be given again, in both
    let deck = "read_restart sph.100.restart\nfix 1 all nve\nrun 10\n";
    let (r, l) = (scratch("rs-np-rlmp"), scratch("rs-np-lmp"));
    run_ok(&exe, &r.path, "sph_part1.in");
    run_ok(&lmp, &l.path, "sph_part1.in");
    let a = run_error(&exe, &r.path, "nopair.in", deck);
    let b = run_error(&lmp, &l.path, "nopair.in", deck);
    assert_eq!(common::error_text(&a), common::error_text(&b));
}

#[test]
fn pair_style_must_be_given_again() {
    let s = scratch("restart-nopair");
    let exe = common::rlmp_exe();
    run_ok(&exe, &s.path, "sph_part1.in");
    let e = run_error(
        &exe,
        &s.path,
        "nopair.in",
        "read_restart sph.100.restart\nfix 1 all nve\nrun 10\n",
    );
    assert!(
        e.contains("Must re-specify non-restarted pair style (hybrid/overlay) after read_restart"),
        "{e}"
    );
    // hybrid styles keep their sub-styles, not the type-pair assignments (LAMMPS's
    // `All pair coeffs are not set` unless pair_coeff is given again)
    let make = "units lj\nlattice sc 1.0\nregion b block 0 2 0 2 0 2\ncreate_box 2 b\ncreate_atoms 1 box\nmass * 1.0\npair_style hybrid/overlay soft 1.0 zero 1.2\npair_coeff * * soft 2.0\npair_coeff 1 2 zero\nwrite_restart hy.restart\n";
    fs::write(s.path.join("restart/hy.in"), make).unwrap();
    run_ok(&exe, &s.path, "hy.in");
    let e = run_error(
        &exe,
        &s.path,
        "hy2.in",
        "read_restart hy.restart\nfix 1 all nve\nrun 0\n",
    );
    assert!(e.starts_with("ERROR: All pair coeffs are not set"), "{e}");
    fs::write(
        s.path.join("restart/hy3.in"),
        "read_restart hy.restart\npair_coeff * * soft 2.0\npair_coeff 1 2 zero\nfix 1 all nve\nrun 0\n",
    )
    .unwrap();
    run_ok(&exe, &s.path, "hy3.in");
    let log = fs::read_to_string(s.path.join("hy3.in.log")).unwrap();
    assert!(log.contains("  restoring pair style hybrid/overlay from restart"));
    let e = run_error(
        &exe,
        &s.path,
        "twice.in",
        "region b block 0 1 0 1 0 1\ncreate_box 1 b\nread_restart sph.100.restart\n",
    );
    assert!(
        e.contains("Cannot read_restart after simulation box is defined"),
        "{e}"
    );
}

#[test]
fn foreign_truncated_and_corrupt_files_are_errors() {
    let s = scratch("restart-errors");
    let exe = common::rlmp_exe();
    let dir = &s.path;
    // LAMMPS's own binary restart file (written by the reference lmp)
    let e = run_error(
        &exe,
        dir,
        "lmp.in",
        "read_restart restart/lammps_binary.restart\n",
    );
    assert!(e.contains("is a LAMMPS binary restart file"), "{e}");
    // missing file: LAMMPS's words
    let e = run_error(&exe, dir, "missing.in", "read_restart nofile.restart\n");
    assert!(
        e.contains("Cannot open restart file nofile.restart: No such file or directory"),
        "{e}"
    );
    // a device that never ends is refused from its first bytes
    let e = run_error(&exe, dir, "zero.in", "read_restart /dev/zero\n");
    assert!(e.contains("not an rlmp restart file"), "{e}");
    // another kind of file
    let e = run_error(
        &exe,
        dir,
        "foreign.in",
        "read_restart restart/bonds_setup.in\n",
    );
    assert!(e.contains("not an rlmp restart file"), "{e}");
    // truncated rlmp files: cut at many places, inside lines and between them
    run_ok(&exe, dir, "bonds_part1.in");
    let good = fs::read(dir.join("b.60.restart")).unwrap();
    let n = good.len();
    let mut cuts: Vec<usize> = (1..40).map(|k| k * n / 40).collect();
    cuts.extend([27, 28, n - 4, n - 1]);
    for (k, cut) in cuts.into_iter().enumerate() {
        fs::write(dir.join("cut.restart"), &good[..cut]).unwrap();
        let e = run_error(
            &exe,
            dir,
            &format!("cut{k}.in"),
            "read_restart cut.restart\n",
        );
        assert!(
            e.contains("Incomplete or corrupted rlmp restart file cut.restart")
                || e.contains("not an rlmp restart file"),
            "cut at {cut}: {e}"
        );
    }
    // corrupted values: huge counts (no allocation from them), bad numbers, a
    // future format
    let text = String::from_utf8(good).unwrap();
    let corrupt = [
        ("atoms 288\n", "atoms 99999999999999999\n"),
        ("fixes 2\n", "fixes 18446744073709551615\n"),
        ("groups 3\n", "groups 4000000000\n"),
        ("types 2 1\n", "types 4000000000 1\n"),
        ("\ndt ", "\ndt g"),
        ("format 1\n", "format 2\n"),
        ("\nend\n", "\nend 1\n"),
    ];
    for (k, (from, to)) in corrupt.iter().enumerate() {
        assert!(text.contains(from), "restart file lacks {from:?}");
        fs::write(dir.join("bad.restart"), text.replacen(from, to, 1)).unwrap();
        let e = run_error(
            &exe,
            dir,
            &format!("bad{k}.in"),
            "read_restart bad.restart\n",
        );
        assert!(
            e.contains("bad.restart"),
            "corruption {to:?}: ERROR does not name the file: {e}"
        );
    }
}

#[test]
fn unwritable_restart_files_are_errors() {
    let s = scratch("restart-write");
    let exe = common::rlmp_exe();
    let head = "units lj\natom_style atomic\nregion b block 0 5 0 5 0 5\ncreate_box 1 b\ncreate_atoms 1 single 1 1 1\nmass 1 1.0\n";
    let e = run_error(
        &exe,
        &s.path,
        "full.in",
        &format!("{head}write_restart /dev/full\n"),
    );
    assert!(e.contains("Error writing restart file /dev/full"), "{e}");
    let e = run_error(
        &exe,
        &s.path,
        "nodir.in",
        &format!("{head}write_restart no/such/dir/x.restart\n"),
    );
    assert!(
        e.contains("Cannot open restart file no/such/dir/x.restart: No such file or directory"),
        "{e}"
    );
    let e = run_error(
        &exe,
        &s.path,
        "during.in",
        &format!("{head}fix 1 all nve\nrestart 2 /dev/full\nrun 5\n"),
    );
    assert!(e.contains("Error writing restart file /dev/full"), "{e}");
    let e = run_error(&exe, &s.path, "before.in", "write_restart x.restart\n");
    assert!(
        e.contains("Write_restart command before simulation box is defined"),
        "{e}"
    );
    for (name, cmd, msg) in [
        (
            "kw.in",
            "write_restart x fileper 2\n",
            "fileper is not supported",
        ),
        ("pct.in", "write_restart x.%\n", "are not supported"),
        ("rvar.in", "restart v_n x\n", "variable is not supported"),
        ("rtoggle.in", "restart 10 a.* b\n", "cannot contain"),
        ("rneg.in", "restart -1 a\n", "Illegal restart command"),
    ] {
        let e = run_error(&exe, &s.path, name, &format!("{head}{cmd}"));
        assert!(e.contains(msg), "{name}: {e}");
    }
}

/// Thermo rows of a log (every `Step` block): step → row text.
fn thermo_rows(log: &str) -> Vec<(i64, String)> {
    let mut out = Vec::new();
    let mut inside = false;
    for l in log.lines() {
        if l.trim_start().starts_with("Step ") {
            inside = true;
        } else if l.starts_with("Loop time") {
            inside = false;
        } else if inside {
            if let Some(step) = l.split_whitespace().next().and_then(|w| w.parse().ok()) {
                out.push((step, l.to_string()));
            }
        }
    }
    out
}

/// Run `<base>_full.in`, `_part1.in`, `_part2.in` (extra arguments `args`) in a new
/// scratch directory and check the guarantee on `<base>full.dump` /
/// `<base>part.dump` (columns `at_n` at step `n`) and on the thermo rows after
/// step `n` (the same text); the scratch directory.
fn continuation(
    base: &str,
    n: i64,
    steps: &[i64],
    at_n: &[&str],
    args: &[&str],
) -> common::Scratch {
    let s = scratch(&format!("restart-{base}"));
    let exe = common::rlmp_exe();
    for p in ["full", "part1", "part2"] {
        run_ok_args(&exe, &s.path, &format!("{base}_{p}.in"), args);
    }
    check_bit_exact_cols(
        &s.path.join(format!("{base}full.dump")),
        &s.path.join(format!("{base}part.dump")),
        n,
        steps,
        at_n,
    );
    let read = |d: &str| fs::read_to_string(s.path.join(format!("{base}_{d}.in.log"))).unwrap();
    let full: Vec<_> = thermo_rows(&read("full"))
        .into_iter()
        .filter(|r| r.0 > n)
        .collect();
    let part: Vec<_> = thermo_rows(&read("part2"))
        .into_iter()
        .filter(|r| r.0 > n)
        .collect();
    assert!(
        !part.is_empty(),
        "{base}_part2: no thermo rows after step {n}"
    );
    assert_eq!(part, full, "{base}: thermo rows after step {n}");
    s
}

#[test]
fn rigid_continuation_is_bit_exact() {
    // fix rigid (molecules 1 and 4, a force flag off) and rigid/nve (molecule 7),
    // molecule 1 across the periodic x boundary
    let s = continuation(
        "rigid",
        200,
        &[200, 250, 300, 350, 400],
        &["id", "mol"],
        &[],
    );
    let log = fs::read_to_string(s.path.join("rigid_part2.in.log")).unwrap();
    assert!(log.contains("  2 rigid bodies with 48 atoms\n"));
    assert!(log.contains("  1 rigid bodies with 24 atoms\n"));
    // nothing stored for the rigid fixes (as LAMMPS): set up again at init
    assert!(!log.contains("fix info from restart file"), "{log}");
}

#[test]
fn bond_break_continuation_is_bit_exact() {
    // two fix bond/break with prob < 1 (RanMars state and counts in the file),
    // spring/self
    let s = continuation(
        "break",
        100,
        &[100, 125, 150, 175, 200],
        &["id", "type", "vx", "vy"],
        &[],
    );
    let log = fs::read_to_string(s.path.join("break_part2.in.log")).unwrap();
    for l in [
        "Resetting global fix info from restart file:\n  fix style: bond/break, fix ID: br\n",
        "Resetting global fix info from restart file:\n  fix style: bond/break, fix ID: br2\n",
        "Resetting peratom fix info from restart file:\n  fix style: spring/self, fix ID: tether\n",
    ] {
        assert!(log.contains(l), "break_part2 log lacks {l:?}");
    }
    // bonds were broken in both halves, by both fixes
    let rows = thermo_rows(&log);
    let last = rows
        .last()
        .unwrap()
        .1
        .split_whitespace()
        .collect::<Vec<_>>();
    let first = rows[0].1.split_whitespace().collect::<Vec<_>>();
    assert!(last[4].parse::<i64>().unwrap() < first[4].parse::<i64>().unwrap());
    assert!(last[6].parse::<f64>().unwrap() > first[6].parse::<f64>().unwrap());
    assert!(last[8].parse::<f64>().unwrap() > first[8].parse::<f64>().unwrap());
}

/// The data lines of a fix ave/* file after step `n`, with its comment lines:
/// a line of a time step (first word an integer > n, or ≤ n) starts a block that
/// its indented chunk rows (ave/chunk) belong to.
fn ave_file_after(text: &str, n: i64) -> String {
    let mut out = String::new();
    let mut keep = false;
    for l in text.lines() {
        if l.starts_with('#') {
            out.push_str(l);
            out.push('\n');
            continue;
        }
        if !l.starts_with(' ') {
            keep = l
                .split_whitespace()
                .next()
                .and_then(|w| w.parse::<i64>().ok())
                > Some(n);
        }
        if keep {
            out.push_str(l);
            out.push('\n');
        }
    }
    out
}

#[test]
fn averages_and_displace_continuation_is_bit_exact() {
    // compute displace/atom (fix disp_COMPUTE_STORE restored), fix ave/time running
    // and window, fix ave/chunk running: the dump, thermo and the ave files
    let s = continuation(
        "ave",
        60,
        &[60, 80, 100, 120],
        &["id", "vx", "vy", "vz"],
        &[],
    );
    for f in ["ave_run", "ave_win", "ave_chunk"] {
        let read = |t: &str| fs::read_to_string(s.path.join(format!("{f}.{t}.txt"))).unwrap();
        let part = read("part");
        assert!(
            part.lines().filter(|l| !l.starts_with('#')).count() >= 2,
            "{f}.part.txt"
        );
        assert_eq!(
            part,
            ave_file_after(&read("full"), 60),
            "{f}: continuation differs"
        );
    }
    let log = fs::read_to_string(s.path.join("ave_part2.in.log")).unwrap();
    assert!(log.contains(
        "Resetting peratom fix info from restart file:\n  fix style: STORE/ATOM, fix ID: disp_COMPUTE_STORE\n"
    ));
    // the displacements continue (they are not measured from the restart positions)
    let last = snapshots(&s.path.join("avepart.dump")).pop().unwrap().1;
    let d: f64 = columns(&last, &["c_disp[4]"])[0][0].parse().unwrap();
    assert!(d > 0.0);
}

#[test]
fn rigid_meso_continuation_is_bit_exact() {
    // SPH: fix rigid/meso (vest, rho, esph of the tablet), sph, sph/stationary,
    // gravity, enforce2d; pair styles given again
    continuation(
        "rmeso",
        100,
        &[100, 125, 150, 175, 200],
        &["id", "type"],
        &[],
    );
}

/// A dump with only the atom columns `keep` (in the dump's order).
fn only_columns(text: &str, keep: &[&str]) -> String {
    let mut out = String::new();
    let mut idx: Option<Vec<usize>> = None;
    for l in text.lines() {
        if let Some(h) = l.strip_prefix("ITEM: ATOMS ") {
            let head: Vec<&str> = h.split_whitespace().collect();
            let k: Vec<usize> = (0..head.len())
                .filter(|&i| keep.contains(&head[i]))
                .collect();
            let names: Vec<&str> = k.iter().map(|&i| head[i]).collect();
            out.push_str(&format!("ITEM: ATOMS {}\n", names.join(" ")));
            idx = Some(k);
        } else if l.starts_with("ITEM:") {
            idx = None;
            out.push_str(l);
            out.push('\n');
        } else if let Some(k) = &idx {
            let w: Vec<&str> = l.split_whitespace().collect();
            let row: Vec<&str> = k.iter().map(|&i| w[i]).collect();
            out.push_str(&row.join(" "));
            out.push('\n');
        } else {
            out.push_str(l);
            out.push('\n');
        }
    }
    out
}

#[test]
fn new_continuations_agree_with_lammps() {
    let Some(lmp) = common::lammps_exe() else {
        common::say("LAMMPS not installed: live restart comparison skipped");
        return;
    };
    let exe = common::rlmp_exe();
    let read =
        |p: PathBuf| fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    // rlmp's continuation `dump` against LAMMPS's file `lmp_dump` (tolerances of
    // tests/common/mod.rs), both restricted to the steps after `from`
    let after = |text: &str, from: i64| -> String {
        text.split("ITEM: TIMESTEP\n")
            .skip(1)
            .filter(|s| s.lines().next().unwrap().trim().parse::<i64>().unwrap() > from)
            .map(|s| format!("ITEM: TIMESTEP\n{s}"))
            .collect()
    };
    let compare = |name: &str, lmp_dump: &str, dump: &str, from: i64| {
        let mut rep = common::Report::new(name);
        common::compare_dump(name, &after(lmp_dump, from), &after(dump, from), &mut rep);
        assert!(rep.is_ok(), "{}", rep.render());
    };
    let both = |tag: &str, decks: &[&str], args: &[&str]| {
        let (r, l) = (
            scratch(&format!("rs-{tag}-rlmp")),
            scratch(&format!("rs-{tag}-lmp")),
        );
        for d in decks {
            run_ok_args(&exe, &r.path, d, args);
            run_ok_args(&lmp, &l.path, d, args);
        }
        (r, l)
    };
    // rigid bodies: LAMMPS sets them up again at init too; its write_restart wraps
    // the atoms first, which changes the bodies' set-up at round-off only. Positions,
    // velocities and image flags: most body atoms' forces are sums that cancel to
    // ~1e-13, round-off noise against any relative tolerance
    let (r, l) = both("rigid", &["rigid_part1.in", "rigid_part2.in"], &[]);
    let keep = [
        "id", "mol", "x", "y", "z", "ix", "iy", "iz", "vx", "vy", "vz",
    ];
    compare(
        "rigidpart.dump",
        &only_columns(&read(l.path.join("rigidpart.dump")), &keep),
        &only_columns(&read(r.path.join("rigidpart.dump")), &keep),
        0,
    );
    // bond/break with prob 1 (no random numbers): LAMMPS's continuation is exact
    // but for the counts f_br[2] (not stored by LAMMPS)
    let (r, l) = both(
        "break1",
        &["break_part1.in", "break_part2.in"],
        &["-var", "p1", "1.0", "-var", "p2", "1.0"],
    );
    compare(
        "breakpart.dump",
        &read(l.path.join("breakpart.dump")),
        &read(r.path.join("breakpart.dump")),
        0,
    );
    // prob < 1: LAMMPS's continuation starts its generators afresh (another
    // trajectory); rlmp's continuation follows LAMMPS's uninterrupted run
    let (r, l) = both("break", &["break_part1.in", "break_part2.in"], &[]);
    run_ok(&lmp, &l.path, "break_full.in");
    compare(
        "breakpart.dump vs LAMMPS's breakfull.dump",
        &read(l.path.join("breakfull.dump")),
        &read(r.path.join("breakpart.dump")),
        100,
    );
    assert_ne!(
        after(&read(l.path.join("breakpart.dump")), 100),
        after(&read(l.path.join("breakfull.dump")), 100),
        "LAMMPS's bond/break continuation was expected to differ from its full run"
    );
    // displace/atom: restored in both; ave/time and ave/chunk: LAMMPS starts the
    // averages afresh, so rlmp's files are compared with LAMMPS's uninterrupted run
    let (r, l) = both("ave", &["ave_part1.in", "ave_part2.in"], &[]);
    compare(
        "avepart.dump",
        &read(l.path.join("avepart.dump")),
        &read(r.path.join("avepart.dump")),
        0,
    );
    run_ok(&lmp, &l.path, "ave_full.in");
    for f in ["ave_run", "ave_win", "ave_chunk"] {
        let mut rep = common::Report::new(f);
        common::compare_text_file(
            f,
            &ave_file_after(&read(l.path.join(format!("{f}.full.txt"))), 60),
            &read(r.path.join(format!("{f}.part.txt"))),
            &mut rep,
        );
        assert!(rep.is_ok(), "{}", rep.render());
    }
    // SPH rigid/meso: trajectory tolerances of tests/common/sph.rs
    let (r, l) = both("rmeso", &["rmeso_part1.in", "rmeso_part2.in"], &[]);
    let dev = sph::dump_deviation(
        &read(l.path.join("rmesopart.dump")),
        &read(r.path.join("rmesopart.dump")),
    )
    .unwrap_or_else(|e| panic!("rmesopart.dump: {e}"));
    for (col, d) in &dev {
        let tol = if col.starts_with('f') {
            sph::TOL_TRAJ_FORCE
        } else {
            sph::TOL_TRAJ
        };
        assert!(
            *d <= tol,
            "rmesopart.dump column {col}: deviation {d:e} > {tol:e}"
        );
    }
}
