//! rlmp against Debian's LAMMPS (`apt-get install lammps`: 29 Sep 2021, no SPH package,
//! but RIGID, MOLECULE, EXTRA-PAIR and MC), the second reference the user asked for.
//!
//! Runs when `$LMP_DEBIAN` or `/usr/bin/lmp` is a LAMMPS 29 Sep 2021 (`.ci/run`
//! installs it); otherwise the test prints `Debian LAMMPS not installed: 2021
//! comparison skipped` and passes. The decks are those of tests/decks/MANIFEST on which
//! the 2021 and 2025 builds agree (the comparison of tests/common/mod.rs, with the
//! same tolerances); README's "Debian's LAMMPS" lists the decks left out and why.

mod common;

use std::path::PathBuf;
use std::process::{Command, Stdio};

/// The decks of tests/decks/MANIFEST compared with Debian's LAMMPS.
const DECKS: &[&str] = &[
    "variables.in",
    "units_styles.in",
    "lattices.in",
    "regions_groups.in",
    "velocity_boundaries.in",
    "control.in",
    "cli_vars.in",
    "thermo_run.in",
    "utf8_bom.in",
    "bonds_missing_warn.in",
    "stiff/bond_k100.in",
    "stiff/rings_meet.in",
    "stiff/lost_error.in",
    "stiff/lost_warn.in",
    "stiff/lost_ignore.in",
    "errors/unknown_command.in",
    "errors/unknown_style.in",
    "errors/unknown_region_style.in",
    "errors/malformed_args.in",
    "errors/malformed_number.in",
    "errors/missing_data_file.in",
    "errors/missing_restart.in",
    "restart/bonds_full.in",
    "errors/missing_include.in",
    "errors/neigh_overflow.in",
    "errors/undefined_variable.in",
    "errors/undefined_variable_formula.in",
    "errors/divide_by_zero.in",
    "errors/include_recursion.in",
    "errors/atomvar_group_divide.in",
    "errors/atomvar_set_all.in",
    "errors/sort_bins.in",
    "errors/neighbor_bins.in",
    "errors/run_out_of_range.in",
    "errors/masses_not_set.in",
    "errors/data_nan.in",
    "errors/data_inf.in",
    "errors/displace_rotate_2d.in",
    "errors/dt_reset_fix_move.in",
    "dmp/stress_ave.in",
    "dmp/soft_write_data.in",
    "dmp/rigid_single.in",
    // not dmp/delete_overlap.in: the 2021 delete_overlap deletes far fewer atoms in
    // a bonded system (1 instead of 18 here) and crashes on `overlap 0.8 one three`
    "dmp/group_ops.in",
    "dmp/bond_break.in",
    "dmp/wall_reflect.in",
    "dmp/region_dynamic.in",
    "dmp/neigh_exclude.in",
    "errors/neigh_exclude_type.in",
    "dmp/stress_bonded_2021.in",
    "errors/chunk_discard_mixed.in",
    // run in both builds since the decks set `neigh_modify delay 0` and the data-file
    // comparison asks only for the title parts the reference has (2021: no `units =`)
    "bonds_fast_partner.in",
    "bonds_periodic_lid.in",
    "fix_dt_reset.in",
    "dmp/chunk_shrink.in",
    "bonded_lattice.in",
    "enforce2d_si.in",
    "data_roundtrip.in",
    "bonds_hot_misc.in",
    "bonds_fixes_misc.in",
];

/// Debian's `lmp`, when it is the 29 Sep 2021 build.
fn debian_lmp() -> Option<PathBuf> {
    let p = match std::env::var_os("LMP_DEBIAN") {
        Some(p) if !p.is_empty() => PathBuf::from(p),
        _ => PathBuf::from("/usr/bin/lmp"),
    };
    if !p.is_file() {
        return None;
    }
    let out = Command::new(&p)
        .args(["-log", "none", "-nocite"])
        .current_dir(std::env::temp_dir())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .and_then(|mut c| {
            use std::io::Write;
            let _ = c.stdin.take().map(|mut i| i.write_all(b"quit\n"));
            c.wait_with_output()
        })
        .ok()?;
    String::from_utf8_lossy(&out.stdout)
        .starts_with("LAMMPS (29 Sep 2021")
        .then_some(p)
}

#[test]
fn decks_agree_with_debian_lammps() {
    let Some(lmp) = debian_lmp() else {
        common::say("Debian LAMMPS not installed: 2021 comparison skipped (apt-get install lammps, or set LMP_DEBIAN)");
        return;
    };
    let manifest: Vec<String> = common::manifest().into_iter().map(|d| d.path).collect();
    let mut failed = Vec::new();
    for d in DECKS {
        assert!(
            manifest.iter().any(|m| m == d),
            "{d} is not in tests/decks/MANIFEST"
        );
        let r = std::panic::catch_unwind(|| common::check_against_lammps(&lmp, d));
        if r.is_err() {
            failed.push(*d);
        }
    }
    assert!(
        failed.is_empty(),
        "rlmp differs from Debian's LAMMPS 29 Sep 2021 on {failed:?}"
    );
}
