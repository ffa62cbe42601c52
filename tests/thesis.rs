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
