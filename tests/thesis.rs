//! The thesis decks (issue 9): the short variant of every deck of inputs/MANIFEST,
//! rlmp against the stored LAMMPS output in reference/inputs/ and, when the
//! reference LAMMPS is installed (`$LMP` or `<repo>/.venv/bin/lmp`), against a
//! fresh LAMMPS run of the same deck. What is compared and with which tolerances:
//! tests/common/sph.rs (LAMMPS's own envelope, reference/inputs/ENVELOPE, printed
//! beside; `cargo test --release --test thesis -- --nocapture` shows it).
//!
//! Model-specific checks of a deck (its schedule, its geometry) follow the deck list.

mod common;
#[macro_use]
#[path = "common/deck_lists.rs"]
mod deck_lists;
#[path = "common/sph.rs"]
mod sph;

/// Decks still being written: their tests print the result and pass.
const PENDING: &[&str] = &[];

fn check(path: &str) {
    let deck = sph::thesis_deck(path);
    let got = common::run_deck(&common::rlmp_exe(), &deck, "rlmp");
    let out = sph::compare(&deck, &format!("{path} (stored)"), &deck.reference_dir(), &got);
    sph::report(path, &out, PENDING);
    let Some(lmp) = common::lammps_exe() else {
        common::say(&format!(
            "LAMMPS not installed: live comparison skipped ({path}; run tools/install_lammps.sh or set LMP)"
        ));
        return;
    };
    let reference = common::run_deck(&lmp, &deck, "lmp");
    assert_eq!(
        reference.status,
        Some(0),
        "LAMMPS ({}) failed on {path}:\n{}",
        lmp.display(),
        sph::tail(&reference.screen(), 10)
    );
    let live = sph::compare(&deck, &format!("{path} (live)"), &reference.dir.path, &got);
    sph::report(path, &live, PENDING);
}

thesis_deck_tests!(check, "tests/thesis.rs");

// ---------------------------------------------------------------------------
// Dynamic Colon Model digital twin (inputs/dcm.in, chapter 6)
// ---------------------------------------------------------------------------

/// The rows of a fix ave/time file (comment lines skipped).
fn ave_time_rows(path: &std::path::Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect()
}

/// The short DCM variant starts segment 1 at u = 0.5 of its schedule (contracting
/// from 0 % towards 60 %: target 100 (-0.2 + 2 (u - 0.4)) % with u = 0.5 + t / 6 s):
/// the radial force must carry segment 1 to within 0.5 % + 15 % of that target at
/// every output, leave the other segments near 0 and give the three
/// measured segments a non-empty bottom-wall layer.
#[test]
fn dcm_short_wall_follows_the_schedule() {
    let deck = sph::thesis_deck("inputs/dcm.in");
    let got = common::run_deck(&common::rlmp_exe(), &deck, "rlmp");
    assert_eq!(got.status, Some(0), "{}", sph::tail(&got.screen(), 10));
    let wall = ave_time_rows(&got.dir.path.join("dcm_wall.txt"));
    assert_eq!(wall.len(), 6, "dcm_wall.txt: 6 outputs in 300 steps");
    for r in &wall {
        // each output averages 10 samples, 0.0025 s apart, ending at t: the schedule
        // is taken at the samples' middle, and the drive spring lags (0.5 % slack)
        let t = r[0] * 5.0e-4 - 0.01125;
        let u = 0.5 + t / 6.0;
        let target = 100.0 * (-0.2 + 2.0 * (u - 0.4));
        let d1 = r[1];
        assert!(
            (d1 - target).abs() <= 0.5 + 0.15 * target.abs(),
            "segment 1 occlusion {d1} % at t = {t} s, schedule {target} %"
        );
        for (k, d) in r[2..].iter().enumerate() {
            assert!(d.abs() < 0.1, "segment {} moved: {d} %", k + 2);
        }
    }
    let shear = ave_time_rows(&got.dir.path.join("dcm_shear.txt"));
    for r in &shear {
        for n in &r[4..7] {
            assert!(*n > 10.0, "bottom-wall layer nearly empty: {n} particles");
        }
    }
}
