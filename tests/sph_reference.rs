//! SPH agreement (issue 3): rlmp against the stored LAMMPS output in
//! reference/sph/ (no LAMMPS needed).
//!
//! One test per deck of tests/decks/sph/MANIFEST, plus the heat-conduction decks
//! against their erf solution and the pre-2020 ("meso") names. What is
//! compared and with which tolerances: tests/common/sph.rs. Each test prints
//! rlmp's deviation per dump column next to LAMMPS's own envelope
//! (reference/sph/ENVELOPE, from tools/sph_envelope.sh); run with
//! `cargo test --release --test sph_reference -- --nocapture` to see it.

mod common;
#[macro_use]
#[path = "common/deck_lists.rs"]
mod deck_lists;
#[path = "common/sph.rs"]
mod sph;

use std::fs;

/// Decks whose styles are still being written: their tests print the result
/// and pass (set RLMP_SPH_STRICT=1 to assert them anyway). Remove a deck from
/// here once it passes.
const PENDING: &[&str] = &[];

fn check(path: &str) {
    let deck = sph::deck(path);
    let got = common::run_deck(&common::rlmp_exe(), &deck, "rlmp");
    let out = sph::compare(&deck, path, &deck.reference_dir(), &got);
    sph::report(path, &out, PENDING);
}

sph_deck_tests!(check, "tests/sph_reference.rs");

/// Largest error of SPH heat conduction against the erf solution that we
/// accept: LAMMPS's own error is 3e-3 (2D) and 2e-3 (3D) of the unit jump, from
/// the kernel discretisation with h = 2 lattice spacings.
const ERF_TOL: f64 = 1e-2;

fn heat_erf(path: &str, file: &str) {
    // The decks: interface at x = 0.295, D = 1e-4, t = 320 x 0.0125 = 4.
    let (x0, d, t) = (0.295, 1e-4, 4.0);
    let deck = sph::deck(path);
    let reference = fs::read_to_string(deck.reference_dir().join(file)).expect("reference dump");
    let lmp_err = sph::heat_erf_error(&reference, x0, d, t).expect("reference dump parses");
    assert!(
        lmp_err < ERF_TOL,
        "{path}: LAMMPS's own error {lmp_err:.3e} against erf (reference broken?)"
    );
    let got = common::run_deck(&common::rlmp_exe(), &deck, "rlmp");
    let mut out = sph::Outcome::default();
    match fs::read_to_string(got.dir.path.join(file)) {
        Ok(text) => match sph::heat_erf_error(&text, x0, d, t) {
            Ok(e) => {
                out.lines.push(format!(
                    "  {path} {file}: |esph - erf solution| rlmp {e:.3e}, LAMMPS {lmp_err:.3e}, tol {ERF_TOL:.0e}"
                ));
                if e >= ERF_TOL {
                    out.problems
                        .push(format!("error against erf {e:.3e} >= {ERF_TOL:.0e}"));
                }
            }
            Err(e) => out.problems.push(format!("{file}: {e}")),
        },
        Err(e) => out.problems.push(format!(
            "{file} not written: {e}\n{}",
            sph::tail(&got.screen(), 8)
        )),
    }
    sph::report(path, &out, PENDING);
}

#[test]
fn heat_2d_erf_solution() {
    heat_erf("sph/heat_2d.in", "heat2d_last.dump");
}

#[test]
fn heat_3d_erf_solution() {
    heat_erf("sph/heat_3d.in", "heat3d_last.dump");
}

/// The pre-2020 names (atom_style meso, fix meso, fix meso/stationary, compute
/// meso_rho/atom and meso/e/atom, set meso/rho), which LAMMPS 2025 rejects,
/// give in rlmp the output LAMMPS gives for the same deck with sph names, and
/// exactly what rlmp gives for that deck.
#[test]
fn meso_names() {
    let label = "sph/meso/cavity_2d_meso.in";
    let sph_deck = sph::deck("sph/cavity_2d.in");
    let mut meso_deck = sph_deck.clone();
    meso_deck.path = "sph/meso/cavity_2d_meso.in".into();
    let meso = common::run_deck(&common::rlmp_exe(), &meso_deck, "rlmp-meso");
    let mut out = sph::compare(&sph_deck, label, &sph_deck.reference_dir(), &meso);
    if out.problems.is_empty() {
        let plain = common::run_deck(&common::rlmp_exe(), &sph_deck, "rlmp-sph");
        for f in &sph_deck.writes {
            let a = fs::read_to_string(meso.dir.path.join(f)).unwrap_or_default();
            let b = fs::read_to_string(plain.dir.path.join(f)).unwrap_or_default();
            if a != b || a.is_empty() {
                out.problems.push(format!(
                    "{f}: the meso deck's output differs from the sph deck's in rlmp"
                ));
            }
        }
    }
    sph::report(label, &out, PENDING);
}

/// Results do not depend on the number of threads beyond round-off: rlmp
/// with 1 and with 3 threads, each against the reference and against each
/// other (same tolerances). The thesis deck mini_usp2 (14k atoms) is large
/// enough for the SPH sweeps to split into blocks (one per thread, of equal
/// pair counts) and for the step loop's pollers to run (see
/// `rlmp::engine::workers`).
#[test]
fn thread_count_independence() {
    for path in [
        "sph/step_tait.in",
        "sph/water_collapse_2d.in",
        "sph/membrane.in",
        "inputs/mini_usp2.in",
    ] {
        let deck = if path.starts_with("inputs/") {
            sph::thesis_deck(path)
        } else {
            sph::deck(path)
        };
        let exe = common::rlmp_exe();
        let one = sph::run_deck_env(&exe, &deck, "rlmp-t1", &[("RAYON_NUM_THREADS", "1")]);
        let three = sph::run_deck_env(&exe, &deck, "rlmp-t3", &[("RAYON_NUM_THREADS", "3")]);
        for (label, got) in [("1 thread", &one), ("3 threads", &three)] {
            let out = sph::compare(
                &deck,
                &format!("{path} [{label}]"),
                &deck.reference_dir(),
                got,
            );
            sph::report(path, &out, PENDING);
        }
        let out = sph::compare(
            &deck,
            &format!("{path} [3 vs 1 threads]"),
            &one.dir.path,
            &three,
        );
        sph::report(path, &out, PENDING);
    }
}
