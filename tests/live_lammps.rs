//! rlmp against a fresh run of the reference LAMMPS on the same decks.
//!
//! Runs when `$LMP` or `<repo>/.venv/bin/lmp` exists (tools/install_lammps.sh
//! installs it; CI does); otherwise each test prints `LAMMPS not installed: live
//! comparison skipped` and passes. One test per deck of tests/decks/MANIFEST; see
//! tests/common/mod.rs for what is
//! compared and with which tolerances.

mod common;
#[macro_use]
#[path = "common/deck_lists.rs"]
mod deck_lists;

manifest_deck_tests!(common::check_against_live_lammps, "tests/live_lammps.rs");
