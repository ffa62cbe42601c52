//! Single-step forces, drho and desph of every pair style against the reference
//! LAMMPS (22 Jul 2025) on a disordered 64-atom periodic configuration with two
//! types, random velocities, rho and esph (testdata/base.data, written by LAMMPS).
//! The deck, identical for both programs:
//!
//! ```text
//! units lj / atom_style sph / boundary p p p / read_data base.data
//! pair_style ... / pair_coeff ... / fix 1 all sph / run 0
//! ```
//!
//! `fix sph` sets vest = v at setup for the owned atoms while the ghosts keep vest
//! = 0 (P3), so the viscous terms are exercised, including the stale-ghost rule.
//! The references (testdata/*.ref) are LAMMPS's `dump custom` of fx fy fz and
//! `compute property/atom drho desph rho` with `%.17g`.

use crate::output::{console::Console, Output};
use crate::sim::Sim;

fn run_deck(pair: &[&str]) -> Sim {
    let mut sim = Sim::new(Output::new(Console::silent()));
    let mut lines = vec![
        "units lj".to_string(),
        "atom_style sph".to_string(),
        "boundary p p p".to_string(),
        "read_data src/styles/pair/testdata/base.data".to_string(),
    ];
    lines.extend(pair.iter().map(|s| s.to_string()));
    lines.push("fix 1 all sph".into());
    lines.push("run 0".into());
    for l in &lines {
        crate::input::execute(&mut sim, l).unwrap_or_else(|e| panic!("{l}: {e}"));
    }
    sim
}

/// Largest deviation of f, drho, desph, rho from the reference, relative to each
/// column's largest magnitude.
fn worst(sim: &Sim, reference: &str) -> f64 {
    let text = std::fs::read_to_string(format!("src/styles/pair/testdata/{reference}.ref"))
        .expect("reference file");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split_whitespace().map(|w| w.parse().unwrap()).collect())
        .collect();
    let mut scale = [0.0f64; 6];
    for r in &rows {
        for c in 0..6 {
            scale[c] = scale[c].max(r[c + 1].abs());
        }
    }
    let a = &sim.atoms;
    let mut w = 0.0f64;
    for r in &rows {
        let i = a.index_of(r[0] as i64).expect("atom");
        let got = [
            a.f[i].x, a.f[i].y, a.f[i].z, a.drho[i], a.desph[i], a.rho[i],
        ];
        for c in 0..6 {
            if scale[c] > 0.0 {
                w = w.max((got[c] - r[c + 1]).abs() / scale[c]);
            }
        }
    }
    w
}

const TAIT: [&str; 3] = [
    "pair_coeff 1 1 1.0 10.0 0.3 1.6",
    "pair_coeff 2 2 1.05 12.0 0.2 1.5",
    "pair_coeff 1 2 1.02 11.0 0.25 1.55",
];
const HEAT: [&str; 3] = [
    "pair_coeff 1 1 0.3 1.6",
    "pair_coeff 2 2 0.2 1.5",
    "pair_coeff 1 2 0.25 1.55",
];

fn check(style: &str, coeffs: &[&str], reference: &str) {
    let mut deck = vec![format!("pair_style {style}")];
    deck.extend(coeffs.iter().map(|s| s.to_string()));
    let d: Vec<&str> = deck.iter().map(|s| s.as_str()).collect();
    let sim = run_deck(&d);
    let w = worst(&sim, reference);
    assert!(w < 1e-12, "{style}: deviation {w:e}");
}

#[test]
fn taitwater_matches_lammps() {
    check("sph/taitwater", &TAIT, "tait");
}

#[test]
fn taitwater_morris_matches_lammps() {
    check("sph/taitwater/morris", &TAIT, "morris");
}

#[test]
fn heatconduction_matches_lammps() {
    check("sph/heatconduction", &HEAT, "heat");
}

#[test]
fn soft_matches_lammps() {
    check(
        "soft 1.4",
        &["pair_coeff 1 1 3.0 1.6", "pair_coeff 2 2 2.0"],
        "soft",
    );
}

#[test]
fn overlay_rhosum_morris_heat_matches_lammps() {
    check(
        "hybrid/overlay sph/rhosum 1 sph/taitwater/morris sph/heatconduction",
        &[
            "pair_coeff * * sph/rhosum 1.7",
            "pair_coeff 1 1 sph/taitwater/morris 1.0 10.0 0.3 1.6",
            "pair_coeff 2 2 sph/taitwater/morris 1.05 12.0 0.2 1.5",
            "pair_coeff 1 2 sph/taitwater/morris 1.02 11.0 0.25 1.55",
            "pair_coeff 1 2 sph/heatconduction 0.25 1.55",
        ],
        "overlay",
    );
}

/// The fused sweep (one SPH force style, heat and soft on one list) at run setup,
/// where the periodic images see the ghosts' stale vest (P3).
#[test]
fn fused_overlay_at_setup_matches_lammps() {
    check(
        "hybrid/overlay sph/taitwater/morris sph/heatconduction soft 1.4",
        &[
            "pair_coeff 1 1 sph/taitwater/morris 1.0 10.0 0.3 1.6",
            "pair_coeff 2 2 sph/taitwater/morris 1.05 12.0 0.2 1.5",
            "pair_coeff 1 2 sph/taitwater/morris 1.02 11.0 0.25 1.55",
            "pair_coeff 1 2 sph/heatconduction 0.25 1.55",
            "pair_coeff 1 2 soft 3.0 1.3",
        ],
        "fused",
    );
}

#[test]
fn hybrid_with_none_matches_lammps() {
    check(
        "hybrid sph/taitwater soft 1.5",
        &[
            "pair_coeff 1 1 sph/taitwater 1.0 10.0 0.3 1.6",
            "pair_coeff 2 2 soft 2.0 1.5",
            "pair_coeff 1 2 none",
        ],
        "hyb",
    );
}

#[test]
fn sph_styles_need_sph_atoms() {
    let mut sim = Sim::new(Output::new(Console::silent()));
    for l in ["units lj", "region b block 0 2 0 2 0 2", "create_box 1 b"] {
        crate::input::execute(&mut sim, l).unwrap();
    }
    let e = crate::input::execute(&mut sim, "pair_style sph/taitwater").unwrap_err();
    assert!(e
        .to_string()
        .contains("Pair sph/taitwater requires atom attributes energy, density, and velocity estimates, e.g. in atom_style sph"));
}

#[test]
fn batched_morris_equals_generic_loop() {
    let mut deck = vec!["pair_style sph/taitwater/morris".to_string()];
    deck.extend(TAIT.iter().map(|s| s.to_string()));
    let d: Vec<&str> = deck.iter().map(|s| s.as_str()).collect();
    let mut sim = run_deck(&d);
    // generic loop (run-setup path, images with the owners' vest)
    sim.neighbor.vest_ghost = Some(sim.atoms.vest.clone());
    sim.atoms.force_clear();
    crate::engine::forces::compute(&mut sim).unwrap();
    let (f0, r0, e0, v0) = (
        sim.atoms.f.clone(),
        sim.atoms.drho.clone(),
        sim.atoms.desph.clone(),
        sim.force.virial,
    );
    // batched loop (step path)
    sim.neighbor.vest_ghost = None;
    sim.atoms.force_clear();
    crate::engine::forces::compute(&mut sim).unwrap();
    for i in 0..sim.atoms.len() {
        assert!((sim.atoms.f[i] - f0[i]).norm() <= 1e-13 * (1.0 + f0[i].norm()));
        assert!((sim.atoms.drho[i] - r0[i]).abs() <= 1e-13 * (1.0 + r0[i].abs()));
        assert!((sim.atoms.desph[i] - e0[i]).abs() <= 1e-13 * (1.0 + e0[i].abs()));
    }
    for k in 0..6 {
        assert!((sim.force.virial[k] - v0[k]).abs() <= 1e-12 * (1.0 + v0[k].abs()));
    }
}
