//! SPH agreement (issue 3): rlmp against a fresh run of the reference LAMMPS
//! on the decks of inputs/sph/MANIFEST.
//!
//! Runs when `$LMP` or `<repo>/.venv/bin/lmp` exists (tools/install_lammps.sh
//! installs it; CI does); otherwise each test prints `LAMMPS not installed:
//! live comparison skipped` and passes. What is compared and with which
//! tolerances: tests/common/sph.rs; the envelope printed next to rlmp's
//! deviation is the stored reference/sph/ENVELOPE.

mod common;
#[path = "common/sph.rs"]
mod sph;

/// Decks whose styles are still being written (see tests/sph_reference.rs).
const PENDING: &[&str] = &[];

fn check(path: &str) {
    let Some(lmp) = common::lammps_exe() else {
        common::say(&format!(
            "LAMMPS not installed: live comparison skipped ({path}; run tools/install_lammps.sh or set LMP)"
        ));
        return;
    };
    let deck = sph::deck(path);
    let reference = common::run_deck(&lmp, &deck, "lmp");
    assert_eq!(
        reference.status,
        Some(0),
        "LAMMPS ({}) failed on {path}:\n{}",
        lmp.display(),
        sph::tail(&reference.screen(), 10)
    );
    let got = common::run_deck(&common::rlmp_exe(), &deck, "rlmp");
    let out = sph::compare(&deck, path, &reference.dir.path, &got);
    sph::report(path, &out, PENDING);
}

macro_rules! deck_tests {
    ($($name:ident => $path:literal,)*) => {
        $(
            #[test]
            fn $name() {
                check($path);
            }
        )*

        /// Every deck of inputs/sph/MANIFEST has a test here, and every test's deck is listed.
        #[test]
        fn every_sph_deck_is_tested() {
            let tested: Vec<&str> = vec![$($path),*];
            for d in sph::manifest() {
                assert!(tested.contains(&d.path.as_str()), "deck {} has no test in tests/sph_live.rs", d.path);
            }
            for t in tested {
                sph::deck(t);
            }
        }
    };
}

deck_tests! {
    step_tait => "sph/step_tait.in",
    step_gas => "sph/step_gas.in",
    step_hybrid_2d => "sph/step_hybrid_2d.in",
    step_lj => "sph/step_lj.in",
    step_images => "sph/step_images.in",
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
