//! SPH agreement (issue 3): rlmp against a fresh run of the reference LAMMPS
//! on the decks of tests/decks/sph/MANIFEST.
//!
//! Runs when `$LMP` or `<repo>/.venv/bin/lmp` exists (tools/install_lammps.sh
//! installs it; CI does); otherwise each test prints `LAMMPS not installed:
//! live comparison skipped` and passes. What is compared and with which
//! tolerances: tests/common/sph.rs; the envelope printed next to rlmp's
//! deviation is the stored reference/sph/ENVELOPE.

mod common;
#[macro_use]
#[path = "common/deck_lists.rs"]
mod deck_lists;
#[path = "common/sph.rs"]
mod sph;

/// Decks whose styles are still being written (see tests/sph_reference.rs).
const PENDING: &[&str] = &[];

fn check(path: &str) {
    let deck = sph::deck(path);
    let Some(reference) = sph::live_lammps(&deck, "lmp") else {
        return;
    };
    let got = common::run_deck(&common::rlmp_exe(), &deck, "rlmp");
    let out = sph::compare(&deck, path, &reference.dir.path, &got);
    sph::report(path, &out, PENDING);
}

sph_deck_tests!(check, "tests/sph_live.rs");
