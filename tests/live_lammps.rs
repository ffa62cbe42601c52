//! rlmp against a fresh run of the reference LAMMPS on the same decks.
//!
//! Runs when `$LMP` or `<repo>/.venv/bin/lmp` exists (tools/install_lammps.sh
//! installs it; CI does); otherwise each test prints `LAMMPS not installed: live
//! comparison skipped` and passes. One test per deck of inputs/MANIFEST; see
//! tests/common/mod.rs for what is
//! compared and with which tolerances.

mod common;

macro_rules! deck_tests {
    ($($name:ident => $path:literal,)*) => {
        $(
            #[test]
            fn $name() {
                common::check_against_live_lammps($path);
            }
        )*

        /// Every deck of the manifest has a test here, and every test's deck is listed.
        #[test]
        fn every_manifest_deck_is_tested() {
            let tested: Vec<&str> = vec![$($path),*];
            for d in common::manifest() {
                assert!(tested.contains(&d.path.as_str()), "deck {} has no test in tests/live_lammps.rs", d.path);
            }
            for t in tested {
                common::deck(t);
            }
        }
    };
}

deck_tests! {
    variables => "variables.in",
    units_styles => "units_styles.in",
    lattices => "lattices.in",
    regions_groups => "regions_groups.in",
    bonded_lattice => "bonded_lattice.in",
    bonds_fixes_misc => "bonds_fixes_misc.in",
    velocity_boundaries => "velocity_boundaries.in",
    fix_move => "fix_move.in",
    enforce2d_si => "enforce2d_si.in",
    data_roundtrip => "data_roundtrip.in",
    control => "control.in",
    cli_vars => "cli_vars.in",
    thermo_run => "thermo_run.in",
    error_unknown_command => "errors/unknown_command.in",
    error_unknown_style => "errors/unknown_style.in",
    error_unknown_region_style => "errors/unknown_region_style.in",
    error_malformed_quote => "errors/malformed_quote.in",
    error_malformed_args => "errors/malformed_args.in",
    error_malformed_number => "errors/malformed_number.in",
    error_missing_data_file => "errors/missing_data_file.in",
    error_missing_include => "errors/missing_include.in",
    error_truncated_data => "errors/truncated_data.in",
    error_undefined_variable => "errors/undefined_variable.in",
    error_undefined_variable_formula => "errors/undefined_variable_formula.in",
    error_divide_by_zero => "errors/divide_by_zero.in",
    error_include_recursion => "errors/include_recursion.in",
}
