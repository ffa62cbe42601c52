//! Stiff and extreme cases (issue 7): rlmp's own output on the decks of
//! tests/decks/stiff/ — the time-step limits printed at run setup (`rlmp:` lines), the
//! `WARNING: rlmp:` lines for an exceeded limit and for a density more than 1 %
//! from rho0, and the diagnosed ERROR of a run that goes non-finite. The agreement
//! with LAMMPS (thermo rows, ERROR line, exit status) is tested by
//! tests/reference.rs and tests/live_lammps.rs, which list these decks too.

mod common;

use common::{deck, rlmp_exe, run_deck, Deck, RunOutput};

fn run(path: &str) -> RunOutput {
    let d = deck(path);
    let out = run_deck(&rlmp_exe(), &d, "stiff");
    assert_eq!(out.status, Some(d.status), "{path}:\n{}", out.screen());
    out
}

/// A deck that tests/decks/MANIFEST does not list (it reads and writes no other file
/// the test looks at).
fn unlisted(path: &str, status: i32) -> Deck {
    Deck {
        path: path.into(),
        status,
        needs: vec![],
        writes: vec![],
        args: vec![],
        root: common::repo_root().join("tests/decks"),
    }
}

/// The screen lines of rlmp's stability report and warnings.
fn rlmp_lines(out: &RunOutput) -> Vec<String> {
    out.screen()
        .lines()
        .filter(|l| l.starts_with("rlmp:") || l.starts_with("WARNING: rlmp:"))
        .map(str::to_string)
        .collect()
}

fn has(lines: &[String], words: &[&str]) -> bool {
    lines.iter().any(|l| words.iter().all(|w| l.contains(w)))
}

fn exceeded(lines: &[String], criterion: &str) -> bool {
    has(
        lines,
        &[
            "WARNING: rlmp: time step",
            &format!("the {criterion} limit"),
        ],
    )
}

fn density_warned(lines: &[String]) -> bool {
    has(lines, &["WARNING: rlmp: density of atom", "from rho0"])
}

#[test]
fn acoustic_limit_at_half_1x_10x_100x() {
    let half = rlmp_lines(&run("stiff/cfl_half.in"));
    assert!(
        has(&half, &["rlmp:   acoustic", "0.011775", "c0 0.1"]),
        "{half:?}"
    );
    assert!(has(&half, &["rlmp:   viscous", "mu 1e-06"]), "{half:?}");
    assert!(!has(&half, &["WARNING"]), "{half:?}");
    // at exactly the limit: no exceeded warning, but the density leaves 1 %
    let one = rlmp_lines(&run("stiff/cfl_1x.in"));
    assert!(!exceeded(&one, "acoustic"), "{one:?}");
    assert!(density_warned(&one), "{one:?}");
    for (path, factor) in [
        ("stiff/cfl_10x.in", "factor 10"),
        ("stiff/cfl_100x.in", "factor 100"),
    ] {
        let l = rlmp_lines(&run(path));
        assert!(
            exceeded(&l, "acoustic") && has(&l, &[factor]),
            "{path}: {l:?}"
        );
        assert!(!exceeded(&l, "viscous"), "{path}: {l:?}");
    }
}

#[test]
fn viscous_limit_of_1_pa_s() {
    let l = rlmp_lines(&run("stiff/visc_1pas.in"));
    assert!(
        exceeded(&l, "viscous") && has(&l, &["mu 1", "factor 2.12"]),
        "{l:?}"
    );
    assert!(!exceeded(&l, "acoustic"), "{l:?}");
}

#[test]
fn bond_limit_of_stiff_bonds() {
    let soft = rlmp_lines(&run("stiff/bond_k100.in"));
    assert!(has(&soft, &["rlmp:   bond", "K 20,"]), "{soft:?}");
    assert!(has(&soft, &["rlmp:   spring", "spring/self"]), "{soft:?}");
    assert!(!has(&soft, &["WARNING"]), "{soft:?}");
    assert!(
        !has(&soft, &["acoustic"]),
        "no acoustic line without SPH: {soft:?}"
    );
    let stiff = rlmp_lines(&run("stiff/bond_k1e6.in"));
    assert!(
        exceeded(&stiff, "bond") && has(&stiff, &["K 200000"]),
        "{stiff:?}"
    );
}

#[test]
fn body_force_and_density_in_the_gravity_column() {
    let out = run("stiff/gravity_column.in");
    let l = rlmp_lines(&out);
    assert!(
        has(&l, &["rlmp:   body force", "fix g gravity", "|a| 9.81"]),
        "{l:?}"
    );
    assert!(!exceeded(&l, "body force"), "{l:?}");
    assert!(density_warned(&l), "{l:?}");
    // once only, and in the log as well
    assert_eq!(
        l.iter().filter(|x| x.contains("density of atom")).count(),
        1
    );
    let log = std::fs::read_to_string(out.dir.path.join("log.lammps")).unwrap();
    assert!(log.contains("rlmp:   body force") && log.contains("WARNING: rlmp: density"));
}

#[test]
fn gas_liquid_density_ratio() {
    let l = rlmp_lines(&run("stiff/gas_liquid.in"));
    assert!(
        has(&l, &["rlmp:   viscous", "types 1 2", "rho0 1.2"]),
        "{l:?}"
    );
    assert!(
        has(&l, &["density of atom", "(type 2)", "rho0 = 1.2"]),
        "{l:?}"
    );
}

#[test]
fn ideal_gas_sound_speed() {
    let l = rlmp_lines(&run("stiff/gas_idealgas.in"));
    assert!(
        exceeded(&l, "acoustic") && has(&l, &["(ideal gas)", "sqrt(0.4 e/m) 7.07107", "factor 3"]),
        "{l:?}"
    );
}

#[test]
fn no_limits_without_a_criterion() {
    for path in [
        "stiff/lost_error.in",
        "stiff/lost_ignore.in",
        "stiff/lost_warn.in",
    ] {
        let l = rlmp_lines(&run(path));
        assert!(l.is_empty(), "{path}: {l:?}");
    }
    let rings = rlmp_lines(&run("stiff/rings_meet.in"));
    assert!(has(&rings, &["rlmp:   bond", "K 0.2,"]), "{rings:?}");
    assert!(
        !has(&rings, &["acoustic"]) && !has(&rings, &["body force"]),
        "{rings:?}"
    );
    let same = run("stiff/same_position.in");
    assert!(!same.screen().contains("ERROR"), "{}", same.screen());
}

/// rho never set: LAMMPS runs on with NaN (exit 0, `-nan` thermo), so the deck is
/// not in the manifest; rlmp stops at step 0 and names atom, quantity and cause.
#[test]
fn rho_zero_is_diagnosed() {
    let out = run_deck(&rlmp_exe(), &unlisted("stiff/rho_zero.in", 1), "stiff");
    assert_eq!(out.status, Some(1), "{}", out.screen());
    let e = common::error_line(&out.screen())
        .expect("an ERROR line")
        .to_string();
    for w in [
        "Non-numeric force (f) of atom 1 at step 0",
        "rho of atom 1 is 0",
        "set sph/rho",
    ] {
        assert!(e.contains(w), "`{w}` not in {e}");
    }
    assert!(!out.screen().contains("panicked"));
    // the step-0 thermo row comes first, as LAMMPS prints it
    let screen = out.screen();
    let row = screen.find("\n         0  0 0\n").expect("the step-0 row");
    assert!(row < screen.find("ERROR").unwrap(), "{screen}");
}

/// sph/rhosum's summed density is short of rho0 at a free surface by construction:
/// its types are not monitored (sph/rhosum_n.in starts 2.45 % below rho0).
#[test]
fn summed_densities_are_not_monitored() {
    let out = run_deck(&rlmp_exe(), &unlisted("sph/rhosum_n.in", 0), "stiff");
    assert_eq!(out.status, Some(0), "{}", out.screen());
    let l = rlmp_lines(&out);
    assert!(has(&l, &["rlmp:   acoustic"]), "{l:?}");
    assert!(!density_warned(&l), "{l:?}");
}
