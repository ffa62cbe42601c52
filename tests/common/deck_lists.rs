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

/// The decks of tests/decks/MANIFEST (issue 2).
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
            error_missing_restart => "errors/missing_restart.in",
            restart_bonds_full => "restart/bonds_full.in",
            error_missing_include => "errors/missing_include.in",
            error_truncated_data => "errors/truncated_data.in",
            error_undefined_variable => "errors/undefined_variable.in",
            error_undefined_variable_formula => "errors/undefined_variable_formula.in",
            error_divide_by_zero => "errors/divide_by_zero.in",
            error_include_recursion => "errors/include_recursion.in",
            atomvar_groups => "atomvar_groups.in",
            error_atomvar_group_divide => "errors/atomvar_group_divide.in",
            error_atomvar_set_all => "errors/atomvar_set_all.in",
            stiff_cfl_half => "stiff/cfl_half.in",
            stiff_cfl_1x => "stiff/cfl_1x.in",
            stiff_cfl_10x => "stiff/cfl_10x.in",
            stiff_cfl_100x => "stiff/cfl_100x.in",
            stiff_visc_1pas => "stiff/visc_1pas.in",
            stiff_bond_k100 => "stiff/bond_k100.in",
            stiff_bond_k1e6 => "stiff/bond_k1e6.in",
            stiff_same_position => "stiff/same_position.in",
            stiff_lost_error => "stiff/lost_error.in",
            stiff_lost_ignore => "stiff/lost_ignore.in",
            stiff_lost_warn => "stiff/lost_warn.in",
            stiff_gravity_column => "stiff/gravity_column.in",
            stiff_gas_liquid => "stiff/gas_liquid.in",
            stiff_rings_meet => "stiff/rings_meet.in",
            stiff_gas_idealgas => "stiff/gas_idealgas.in",
            bonds_periodic_lid => "bonds_periodic_lid.in",
            bonds_fast_partner => "bonds_fast_partner.in",
            bonds_hot_misc => "bonds_hot_misc.in",
            displace_atoms_styles => "displace_atoms_styles.in",
            displace_atoms_2d => "displace_atoms_2d.in",
            error_displace_random_seed => "errors/displace_random_seed.in",
            error_displace_rotate_2d => "errors/displace_rotate_2d.in",
            fix_dt_reset => "fix_dt_reset.in",
            error_dt_reset_fix_move => "errors/dt_reset_fix_move.in",
            bonds_missing_warn => "bonds_missing_warn.in",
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
            dmp_group_ops => "dmp/group_ops.in",
            dmp_delete_overlap => "dmp/delete_overlap.in",
            dmp_bond_break => "dmp/bond_break.in",
            error_trailing_amp => "errors/trailing_amp.in",
            dmp_rigid_single => "dmp/rigid_single.in",
            dmp_rigid_molecule => "dmp/rigid_molecule.in",
            dmp_wall_reflect => "dmp/wall_reflect.in",
            dmp_region_dynamic => "dmp/region_dynamic.in",
            dmp_neigh_exclude => "dmp/neigh_exclude.in",
            dmp_region_create_atoms => "dmp/region_create_atoms.in",
            error_region_move_variable => "errors/region_move_variable.in",
            error_wall_reflect_periodic => "errors/wall_reflect_periodic.in",
            error_neigh_exclude_type => "errors/neigh_exclude_type.in",
            dmp_stress_bonded => "dmp/stress_bonded.in",
            dmp_stress_ave => "dmp/stress_ave.in",
            dmp_soft_write_data => "dmp/soft_write_data.in",
            dmp_stress_bonded_2021 => "dmp/stress_bonded_2021.in",
            error_spring_self_virial => "errors/spring_self_virial.in",
            dmp_chunk_ave => "dmp/chunk_ave.in",
            dmp_ave_time_print => "dmp/ave_time_print.in",
            dmp_chunk_shrink => "dmp/chunk_shrink.in",
            error_ave_chunk_nfreq => "errors/ave_chunk_nfreq.in",
            error_ave_time_lengths => "errors/ave_time_lengths.in",
            error_chunk_discard_mixed => "errors/chunk_discard_mixed.in",
            error_neigh_overflow => "errors/neigh_overflow.in",
        }
    };
}

/// The decks of tests/decks/sph/MANIFEST (issue 3).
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
            example_heat_2d => "sph/examples/in.sph_heat_conduction_2d",
            example_heat_3d => "sph/examples/in.sph_heat_conduction_3d",
            example_shock2d => "sph/examples/in.shock2d",
            example_shock3d => "sph/examples/in.shock3d",
            example_cavity_flow => "sph/examples/in.cavity_flow",
            example_water_collapse => "sph/examples/in.water_collapse",
            water_collapse_dtreset => "sph/water_collapse_dtreset.in",
            rigid_meso_tablet => "sph/rigid_meso_tablet.in",
            dissolve_tablet => "sph/dissolve_tablet.in",
            erode_tablet => "sph/erode_tablet.in",
            membrane_tube => "sph/membrane_tube.in",
            paddle => "sph/paddle.in",
            meso_move_styles => "sph/meso_move_styles.in",
            wall_shear_2d => "sph/wall_shear_2d.in",
            tube_sections => "sph/tube_sections.in",
            dissolve_rigid => "sph/dissolve_rigid.in",
            usp_paddle_erode => "sph/usp_paddle_erode.in",
            dissolve_rigid_3d => "sph/dissolve_rigid_3d.in",
            membrane_tube_rigid => "sph/membrane_tube_rigid.in",
        }
    };
}

/// The thesis decks of inputs/MANIFEST (issue 9), short variants.
#[allow(unused_macros)]
macro_rules! thesis_deck_tests {
    ($check:path, $file:literal) => {
        deck_tests! {
            $check, sph::thesis_manifest, sph::thesis_deck, $file;
            mini_usp2 => "inputs/mini_usp2.in",
            colon_usp2 => "inputs/colon_usp2.in",
            dcm => "inputs/dcm.in",
            colon_tablet => "inputs/colon_tablet.in",
            colon_peristalsis => "inputs/colon_peristalsis.in",
        }
    };
}
