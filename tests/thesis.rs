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
    let out = sph::compare(
        &deck,
        &format!("{path} (stored)"),
        &deck.reference_dir(),
        &got,
    );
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

// ---------------------------------------------------------------------------------
// colon_peristalsis (thesis chapter 4): the gas-liquid variant with the rigid tablet,
// which inputs/MANIFEST cannot list beside the completely-filled short variant (one
// reference directory per deck), and the geometry of the stored reference.

/// Numbers of the non-comment lines of a fix ave/time or ave/chunk file.
fn colon_rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .map(|w| w.parse::<f64>().unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}

/// The short gas-liquid variant with the tablet (`-var fill gas -var tablet 1`): rlmp
/// runs it cleanly with every atom kept (2,500 membrane + 134 probe + 5,780 liquid +
/// 552 gas), probe pressures, velocities and the tablet's path are finite, and, where
/// LAMMPS is installed, the membrane's smallest radius and the tablet's centre of mass
/// agree with LAMMPS's to 1e-6 (the gas rebuilds its neighbour list nearly every step,
/// so the mean velocities drift apart at round-off level sooner).
#[test]
fn colon_peristalsis_gas_tablet() {
    let mut deck = sph::thesis_deck("inputs/colon_peristalsis.in");
    deck.args
        .extend(["-var", "fill", "gas", "-var", "tablet", "1"].map(String::from));
    deck.writes.push("colon_peristalsis_tablet.txt".into());
    let read = |dir: &std::path::Path, f: &str| {
        std::fs::read_to_string(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"))
    };
    let got = common::run_deck(&common::rlmp_exe(), &deck, "rlmp-gas");
    assert_eq!(
        got.status,
        Some(0),
        "rlmp failed:\n{}",
        sph::tail(&got.screen(), 10)
    );
    assert!(
        got.screen().contains("for 200 steps with 8966 atoms"),
        "atoms lost or miscounted:\n{}",
        sph::tail(&got.screen(), 30)
    );
    let vel = colon_rows(&read(&got.dir.path, "colon_peristalsis_vel.txt"));
    let tab = colon_rows(&read(&got.dir.path, "colon_peristalsis_tablet.txt"));
    let probe = colon_rows(&read(&got.dir.path, "colon_peristalsis_probe.txt"));
    assert_eq!(vel.len(), 5, "vel rows");
    assert_eq!(tab.len(), 5, "tablet rows");
    for r in vel.iter().chain(&tab).chain(&probe) {
        assert!(r.iter().all(|v| v.is_finite()), "non-finite value in {r:?}");
    }
    // the wave has moved the membrane (at 0.1 s the descending inhibition, which starts at
    // full strength, has pushed every ring out), the tablet sinks
    let rmin = vel.last().unwrap()[5];
    assert!(
        rmin > 0.025 + 1e-6 && rmin < 0.026,
        "membrane radius {rmin}"
    );
    assert!(
        tab.last().unwrap()[5].abs() > 1e-4,
        "tablet vy {:?}",
        tab.last()
    );
    let Some(lmp) = common::lammps_exe() else {
        common::say("LAMMPS not installed: colon_peristalsis gas variant checked in rlmp only");
        return;
    };
    let reference = common::run_deck(&lmp, &deck, "lmp-gas");
    assert_eq!(
        reference.status,
        Some(0),
        "LAMMPS failed:\n{}",
        sph::tail(&reference.screen(), 10)
    );
    let lvel = colon_rows(&read(&reference.dir.path, "colon_peristalsis_vel.txt"));
    let ltab = colon_rows(&read(&reference.dir.path, "colon_peristalsis_tablet.txt"));
    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-300);
    for (a, b) in vel.iter().zip(&lvel) {
        assert!(rel(a[5], b[5]) < 1e-6, "rmin rlmp {} LAMMPS {}", a[5], b[5]);
    }
    for (a, b) in tab.iter().zip(&ltab) {
        for k in 1..=2 {
            assert!(
                rel(a[k], b[k]) < 1e-6,
                "tablet xcm[{k}] rlmp {} LAMMPS {}",
                a[k],
                b[k]
            );
        }
    }
}

/// The stored reference of the completely-filled short variant has the thesis'
/// geometry: 134 probe particles in 24 bins of 2.5 cm, and the liquid in 60 bins of
/// 1 cm (22,920 particles: the default `seal 1` fills r < 0.019 m).
#[test]
fn colon_peristalsis_geometry() {
    let dir = sph::thesis_deck("inputs/colon_peristalsis.in").reference_dir();
    let text = std::fs::read_to_string(dir.join("colon_peristalsis_probe.txt")).unwrap();
    let head: Vec<f64> = colon_rows(&text)[0].clone();
    assert_eq!(head, vec![0.0, 24.0, 134.0]);
    let text = std::fs::read_to_string(dir.join("colon_peristalsis_axial.txt")).unwrap();
    let head: Vec<f64> = colon_rows(&text)[0].clone();
    assert_eq!(head[1..], [60.0, 22920.0]);
    let log = std::fs::read_to_string(dir.join("log.lammps")).unwrap();
    assert!(log.contains("Loop time of") && log.contains("with 25554 atoms"));
}
