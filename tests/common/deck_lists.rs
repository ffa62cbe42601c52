//! The deck lists of the integration tests, in one place: each macro expands to one
//! `#[test]` per deck, calling the given check with the deck's path, plus a test that
//! every deck of the manifest has a test and every listed deck exists. Included with
//! `#[macro_use] #[path = "deck_lists.rs"] mod deck_lists;` by the test files.

/// The shared shape: `deck_tests!(check, manifest_fn, deck_fn, "file.rs"; name => "path", ...)`.
macro_rules! deck_tests {
    ($check:path, $manifest:path, $deck:path, $file:literal; $($name:ident => $path:literal,)*) => {
        $(
            #[test]
            fn $name() {
                $check($path);
            }
        )*

        /// Every deck of the manifest has a test here, and every test's deck is listed.
        #[test]
        fn every_manifest_deck_is_tested() {
            let tested: Vec<&str> = vec![$($path),*];
            for d in $manifest() {
                assert!(tested.contains(&d.path.as_str()), "deck {} has no test in {}", d.path, $file);
            }
            for t in tested {
                $deck(t);
            }
        }
    };
}

/// The decks of inputs/MANIFEST (issue 2).
#[allow(unused_macros)]
macro_rules! manifest_deck_tests {
    ($check:path, $file:literal) => {
        deck_tests! {
            $check, common::manifest, common::deck, $file;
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
            utf8_bom => "utf8_bom.in",
            error_data_inf => "errors/data_inf.in",
            error_data_nan => "errors/data_nan.in",
            error_data_range => "errors/data_range.in",
            error_data_z2d => "errors/data_z2d.in",
            error_data_velocity_id => "errors/data_velocity_id.in",
            error_sort_bins => "errors/sort_bins.in",
            error_neighbor_bins => "errors/neighbor_bins.in",
            error_run_out_of_range => "errors/run_out_of_range.in",
            error_loop_out_of_range => "errors/loop_out_of_range.in",
            error_masses_not_set => "errors/masses_not_set.in",
            error_trailing_amp => "errors/trailing_amp.in",
        }
    };
}

/// The decks of inputs/sph/MANIFEST (issue 3).
#[allow(unused_macros)]
macro_rules! sph_deck_tests {
    ($check:path, $file:literal) => {
        deck_tests! {
            $check, sph::manifest, sph::deck, $file;
            step_tait => "sph/step_tait.in",
            step_gas => "sph/step_gas.in",
            step_hybrid_2d => "sph/step_hybrid_2d.in",
            step_lj => "sph/step_lj.in",
            step_images => "sph/step_images.in",
            step_uniform => "sph/step_uniform.in",
            step_uniform_images => "sph/step_uniform_images.in",
            step_uniform_2d => "sph/step_uniform_2d.in",
            water_collapse_2d => "sph/water_collapse_2d.in",
            water_collapse_3d => "sph/water_collapse_3d.in",
            cavity_2d => "sph/cavity_2d.in",
            heat_2d => "sph/heat_2d.in",
            heat_3d => "sph/heat_3d.in",
            shock_2d => "sph/shock_2d.in",
            shock_3d => "sph/shock_3d.in",
            membrane => "sph/membrane.in",
            rhosum_n => "sph/rhosum_n.in",
        }
    };
}
