//! rlmp against the stored LAMMPS output in reference/ (no LAMMPS needed).
//!
//! One test per deck of tests/decks/MANIFEST; see tests/common/mod.rs for what is
//! compared and with which tolerances.

mod common;
#[macro_use]
#[path = "common/deck_lists.rs"]
mod deck_lists;

manifest_deck_tests!(common::check_against_reference, "tests/reference.rs");
