//! `-sf mixed` / `-suffix mixed` (issue 10): the SPH pair sweep in mixed precision.
//! A small two-type SPH deck (Morris + heat conduction; Monaghan + heat conduction +
//! soft: both fused plans) runs with and without the suffix: the mixed run prints its
//! setup line and stays within tolerances derived from the measured error (see
//! [`TOL`]); other suffixes do what LAMMPS does with them (checked with lmp 22 Jul
//! 2025: any unknown suffix is accepted and the plain styles run; gpu, intel and kk
//! are ERRORs without their packages), rlmp adding a WARNING for the ignored ones.

mod common;

use common::{rlmp_exe, Scratch};
use std::fs;
use std::process::Command;

/// The deck: 512 particles, two types, disordered lattice, heat conduction between
/// different esph; `-var style morris|tait`, `-var steps N`. m.dump holds the forces,
/// ρ and e of step 0 (setup, always f64) and step 1 (the first mixed sweep);
/// final.dump the state after `1 + steps` steps.
const DECK: &str = r#"# -sf mixed check: Morris (or Monaghan with soft) + heat conduction, two types
variable        style index morris
units           si
atom_style      sph
dimension       3
boundary        p p p
lattice         sc 1.0e-4
region          box block 0 8 0 8 0 8
create_box      2 box
create_atoms    1 box
set             type 1 type/fraction 2 0.3 4321
displace_atoms  all random 0.1 0.1 0.1 98765 units lattice
mass            * 1.0e-9
set             group all sph/rho 1000.0
set             type 1 sph/e 1.0
set             type 2 sph/e 2.0
velocity        all create 1.0e12 4928 dist uniform
if "${style} == morris" then &
  "pair_style hybrid/overlay sph/taitwater/morris sph/heatconduction" &
  "pair_coeff * * sph/taitwater/morris 1000.0 1.0 1.0e-3 2.4e-4" &
  "pair_coeff * * sph/heatconduction 1.0e-6 2.4e-4" &
else &
  "pair_style hybrid/overlay sph/taitwater sph/heatconduction soft 1.2e-4" &
  "pair_coeff * * sph/taitwater 1000.0 1.0 1.0 2.4e-4" &
  "pair_coeff * * sph/heatconduction 1.0e-6 2.4e-4" &
  "pair_coeff 1 2 soft 1.0e-12 1.2e-4" &
  "pair_coeff 1 1 soft 0.0 1.2e-4" &
  "pair_coeff 2 2 soft 0.0 1.2e-4"
neighbor        2.0e-5 bin
neigh_modify    every 1 delay 0 check yes
fix             1 all sph
timestep        1.0e-6
compute         rho all sph/rho/atom
compute         e all sph/e/atom
dump            d all custom 1 m.dump id fx fy fz c_rho c_e
dump_modify     d format float %.15g sort id
thermo          10
run             1
undump          d
run             ${steps}
write_dump      all custom final.dump id x y z vx vy vz c_rho c_e modify format float %.15g sort id
"#;

/// A single sph/taitwater/morris (not a hybrid): it runs through the sweep too.
const SINGLE: &str = r#"units lj
atom_style sph
dimension 3
lattice sc 1.0
region box block 0 6 0 6 0 6
create_box 1 box
create_atoms 1 box
mass 1 1.0
set group all sph/rho 1.0
velocity all create 0.1 12345
pair_style sph/taitwater/morris
pair_coeff 1 1 1.0 10.0 0.1 1.5
fix 1 all sph
timestep 0.001
thermo 10
run 20
"#;

/// Tolerances, relative to the largest magnitude of the column (positions: to the
/// lattice spacing), about 5x the largest deviation measured between the f64 and the
/// mixed run of [`DECK`] over both styles (measured: step-1 force 4.3e-7, step-1 ρ
/// 3.2e-10, e 1.4e-11; after 201 steps x 3.0e-8, v 1.9e-7, ρ 5.1e-8, e 4.0e-9; f32's
/// unit round-off is 6.0e-8).
const TOL: &[(&str, &str, f64)] = &[
    ("m.dump", "fx", 2e-6),
    ("m.dump", "fy", 2e-6),
    ("m.dump", "fz", 2e-6),
    ("m.dump", "c_rho", 1.5e-9),
    ("m.dump", "c_e", 7e-11),
    ("final.dump", "x", 1.5e-7),
    ("final.dump", "y", 1.5e-7),
    ("final.dump", "z", 1.5e-7),
    ("final.dump", "vx", 1e-6),
    ("final.dump", "vy", 1e-6),
    ("final.dump", "vz", 1e-6),
    ("final.dump", "c_rho", 2.5e-7),
    ("final.dump", "c_e", 2e-8),
];

/// Run rlmp with `args` in `dir` (one thread); returns (exit code, screen output).
fn rlmp(dir: &Scratch, args: &[&str]) -> (Option<i32>, String) {
    let o = Command::new(rlmp_exe())
        .args(args)
        .current_dir(&dir.path)
        .env("RAYON_NUM_THREADS", "1")
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("start rlmp");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!text.contains("panicked"), "{text}");
    (o.status.code(), text)
}

/// The last snapshot of a LAMMPS text dump: column names and rows.
fn last_snapshot(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let lines: Vec<&str> = text.lines().collect();
    let at = lines
        .iter()
        .rposition(|l| l.starts_with("ITEM: ATOMS"))
        .expect("ITEM: ATOMS");
    let cols = lines[at]
        .split_whitespace()
        .skip(2)
        .map(String::from)
        .collect();
    let rows = lines[at + 1..]
        .iter()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|w| w.parse().unwrap()).collect())
        .collect();
    (cols, rows)
}

#[test]
fn mixed_stays_within_its_tolerance_of_double() {
    for style in ["morris", "tait"] {
        let (dbl, mix) = (Scratch::new("mixed-f64"), Scratch::new("mixed-f32"));
        let mut worst = 0.0f64;
        for (dir, sf) in [(&dbl, None), (&mix, Some("mixed"))] {
            fs::write(dir.path.join("m.in"), DECK).unwrap();
            let mut args = vec![
                "-in", "m.in", "-var", "style", style, "-var", "steps", "200",
            ];
            if let Some(s) = sf {
                args.splice(0..0, ["-sf", s]);
            }
            let (code, text) = rlmp(dir, &args);
            assert_eq!(code, Some(0), "{text}");
            let line = text.lines().find(|l| l.contains("in mixed precision"));
            if sf.is_some() {
                let want = if style == "morris" {
                    "rlmp: pair hybrid/overlay (sph/taitwater/morris + sph/heatconduction) in \
                     mixed precision (f32 lanes, f64 accumulation)"
                } else {
                    "rlmp: pair hybrid/overlay (sph/taitwater + sph/heatconduction + soft) in \
                     mixed precision (f32 lanes, f64 accumulation)"
                };
                assert_eq!(line, Some(want), "{text}");
                let log = fs::read_to_string(dir.path.join("log.lammps")).unwrap();
                assert!(log.contains(want), "the setup line is not in the log");
            } else {
                assert_eq!(line, None, "{text}");
            }
        }
        for &(file, col, tol) in TOL {
            let (ca, a) = last_snapshot(&dbl.path.join(file));
            let (cb, b) = last_snapshot(&mix.path.join(file));
            assert_eq!(ca, cb);
            assert_eq!(a.len(), b.len());
            let k = ca.iter().position(|c| c == col).expect(col);
            let scale = if ["x", "y", "z"].contains(&col) {
                1.0e-4
            } else {
                a.iter().map(|r| r[k].abs()).fold(0.0, f64::max)
            };
            let dev = a
                .iter()
                .zip(&b)
                .map(|(p, q)| (p[k] - q[k]).abs())
                .fold(0.0, f64::max)
                / scale;
            assert!(
                dev <= tol,
                "{style} {file} {col}: mixed deviates {dev:.2e} > {tol:.1e}"
            );
            worst = worst.max(dev);
        }
        // the mixed run did run in f32: it is not the f64 run
        assert!(
            worst > 1e-12,
            "{style}: the -sf mixed run equals the f64 run"
        );
    }
}

#[test]
fn single_style_and_others_name_their_precision() {
    let dir = Scratch::new("mixed-single");
    fs::write(dir.path.join("s.in"), SINGLE).unwrap();
    let (code, text) = rlmp(&dir, &["-suffix", "mixed", "-in", "s.in", "-log", "none"]);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.lines().any(|l| l
            == "rlmp: pair sph/taitwater/morris in mixed precision (f32 lanes, f64 accumulation)"),
        "{text}"
    );
    // a style without a mixed variant says that it runs in double precision
    let other = SINGLE
        .replace("pair_style sph/taitwater/morris", "pair_style zero 1.5")
        .replace("pair_coeff 1 1 1.0 10.0 0.1 1.5", "pair_coeff * *");
    fs::write(dir.path.join("z.in"), other).unwrap();
    let (code, text) = rlmp(&dir, &["-sf", "mixed", "-in", "z.in", "-log", "none"]);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.lines().any(|l| l
            == "rlmp: -sf mixed: pair zero runs in double precision (no mixed-precision \
                variant of it here)"),
        "{text}"
    );
}

#[test]
fn other_suffixes_do_what_lammps_does() {
    let dir = Scratch::new("mixed-suffix");
    fs::write(dir.path.join("s.in"), SINGLE).unwrap();
    let dump = "write_dump all custom s.dump id x y z vx vy vz modify format float %.17g sort id\n";
    fs::write(dir.path.join("s.in"), format!("{SINGLE}\n{dump}")).unwrap();
    let (code, text) = rlmp(&dir, &["-in", "s.in", "-log", "none"]);
    assert_eq!(code, Some(0), "{text}");
    let plain = fs::read_to_string(dir.path.join("s.dump")).unwrap();
    // an unknown suffix: a WARNING, then the plain styles, bit for bit
    for args in [&["-sf", "opt"][..], &["-sf", "hybrid", "omp", "foo"]] {
        let mut a = args.to_vec();
        a.extend(["-in", "s.in", "-log", "none"]);
        let (code, text) = rlmp(&dir, &a);
        assert_eq!(code, Some(0), "{text}");
        assert!(text.contains("WARNING: rlmp has no /"), "{text}");
        assert!(!text.contains("mixed precision"), "{text}");
        assert_eq!(fs::read_to_string(dir.path.join("s.dump")).unwrap(), plain);
    }
    // hybrid with mixed as the fall-back suffix runs mixed
    let (code, text) = rlmp(
        &dir,
        &[
            "-sf", "hybrid", "opt", "mixed", "-in", "s.in", "-log", "none",
        ],
    );
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("in mixed precision"), "{text}");
    // LAMMPS's ERRORs for the accelerator packages, and a missing suffix word
    for (args, want) in [
        (
            &["-sf", "gpu"][..],
            "ERROR: Using suffix gpu without GPU package installed",
        ),
        (
            &["-sf", "kk"],
            "ERROR: Using suffix kk without KOKKOS package enabled",
        ),
        (
            &["-sf", "intel"],
            "ERROR: Using suffix intel without INTEL package installed",
        ),
    ] {
        let mut a = args.to_vec();
        a.extend(["-in", "s.in", "-log", "none"]);
        let (code, text) = rlmp(&dir, &a);
        assert_eq!(code, Some(1), "{text}");
        assert!(text.lines().any(|l| l == want), "{text}");
    }
    let (code, text) = rlmp(&dir, &["-in", "s.in", "-sf"]);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("ERROR: Invalid command-line argument"),
        "{text}"
    );
}
