//! The thesis decks (issue 9): the short variant of every deck of inputs/MANIFEST,
//! rlmp against the stored LAMMPS output in reference/inputs/ and, when the
//! reference LAMMPS is installed (`$LMP` or `<repo>/.venv/bin/lmp`), against a
//! fresh LAMMPS run of the same deck. What is compared and with which tolerances:
//! tests/common/sph.rs (LAMMPS's own envelope, reference/inputs/ENVELOPE, printed
//! beside; `cargo test --release --test thesis -- --nocapture` shows it).
//!
//! Model-specific checks of a deck (its schedule, its geometry) follow the deck list.

mod common;
#[macro_use]
#[path = "common/deck_lists.rs"]
mod deck_lists;
#[path = "common/sph.rs"]
mod sph;

/// Decks still being written: their tests print the result and pass.
const PENDING: &[&str] = &[];

fn check(path: &str) {
    let deck = sph::thesis_deck(path);
    let got = common::run_deck(&common::rlmp_exe(), &deck, "rlmp");
    let out = sph::compare(
        &deck,
        &format!("{path} (stored)"),
        &deck.reference_dir(),
        &got,
    );
    sph::report(path, &out, PENDING);
    let Some(reference) = sph::live_lammps(&deck, "lmp") else {
        return;
    };
    let live = sph::compare(&deck, &format!("{path} (live)"), &reference.dir.path, &got);
    sph::report(path, &live, PENDING);
}

thesis_deck_tests!(check, "tests/thesis.rs");

// ---------------------------------------------------------------------------
// Dynamic Colon Model digital twin (inputs/dcm.in, chapter 6)
// ---------------------------------------------------------------------------

/// The rows of a fix ave/time file (comment lines skipped).
fn ave_time_rows(path: &std::path::Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect()
}

/// The short DCM variant starts segment 1 at u = 0.5 of its schedule (contracting
/// from 0 % towards 60 %: target 100 (-0.2 + 2 (u - 0.4)) % with u = 0.5 + t / 6 s):
/// the radial force must carry segment 1 to within 0.5 % + 15 % of that target at
/// every output, leave the other segments near 0 and give the three
/// measured segments a non-empty bottom-wall layer.
#[test]
fn dcm_short_wall_follows_the_schedule() {
    let deck = sph::thesis_deck("inputs/dcm.in");
    let got = common::run_deck(&common::rlmp_exe(), &deck, "rlmp");
    assert_eq!(got.status, Some(0), "{}", sph::tail(&got.screen(), 10));
    let wall = ave_time_rows(&got.dir.path.join("dcm_wall.txt"));
    assert_eq!(wall.len(), 6, "dcm_wall.txt: 6 outputs in 300 steps");
    for r in &wall {
        // each output averages 10 samples, 0.0025 s apart, ending at t: the schedule
        // is taken at the samples' middle, and the drive spring lags (0.5 % slack)
        let t = r[0] * 5.0e-4 - 0.01125;
        let u = 0.5 + t / 6.0;
        let target = 100.0 * (-0.2 + 2.0 * (u - 0.4));
        let d1 = r[1];
        assert!(
            (d1 - target).abs() <= 0.5 + 0.15 * target.abs(),
            "segment 1 occlusion {d1} % at t = {t} s, schedule {target} %"
        );
        for (k, d) in r[2..].iter().enumerate() {
            assert!(d.abs() < 0.1, "segment {} moved: {d} %", k + 2);
        }
    }
    let shear = ave_time_rows(&got.dir.path.join("dcm_shear.txt"));
    for r in &shear {
        for n in &r[4..7] {
            assert!(*n > 10.0, "bottom-wall layer nearly empty: {n} particles");
        }
    }
}

// ---------------------------------------------------------------------------
// colon_tablet
//
// The chapter-5 deck's motility schedules (inputs/colon_tablet.in, written by
// tools/thesis/colon_tablet_schedule.py): per pattern, between `label pat_NAME` and the
// next `jump SELF pat_done`, `variable nsec equal N` and per section K the lines
// `variable odK equal OD*(v_tt>=START)*(v_tt<END)+...` and `variable voK equal
// V*(v_tt>=START)*(v_tt<END)+...` (same windows). The motility index is
// MI = sum over windows of (END - START) x 1 section (eq. 5.13 with t_iv -> 0), the
// specific motility index SMI = MI / N; both must be Table 5.5's.

/// One pattern's schedule: number of sections and, per section, its windows
/// (start, end, occlusion degree, occlusion velocity).
struct Schedule {
    nsec: usize,
    windows: Vec<Vec<(f64, f64, f64, f64)>>,
}

/// `OD*(v_tt>=S)*(v_tt<E)+...` -> [(S, E, OD)]; `0` -> [].
fn parse_windows(formula: &str) -> Vec<(f64, f64, f64)> {
    let f = formula.trim().trim_matches('"');
    if f == "0" {
        return Vec::new();
    }
    f.split('+')
        .map(|term| {
            let parts: Vec<&str> = term.split('*').collect();
            assert_eq!(parts.len(), 3, "schedule term {term:?}");
            let w: f64 = parts[0]
                .parse()
                .unwrap_or_else(|_| panic!("weight in {term:?}"));
            let s = parts[1]
                .strip_prefix("(v_tt>=")
                .and_then(|x| x.strip_suffix(')'))
                .unwrap_or_else(|| panic!("start in {term:?}"));
            let e = parts[2]
                .strip_prefix("(v_tt<")
                .and_then(|x| x.strip_suffix(')'))
                .unwrap_or_else(|| panic!("end in {term:?}"));
            (s.parse().unwrap(), e.parse().unwrap(), w)
        })
        .collect()
}

fn colon_tablet_schedule(pattern: &str) -> Schedule {
    let path = common::repo_root().join("inputs/colon_tablet.in");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text
        .lines()
        .skip_while(|l| {
            l.split_whitespace().collect::<Vec<_>>() != ["label", &format!("pat_{pattern}")]
        })
        .skip(1)
        .take_while(|l| !l.starts_with("jump"));
    let mut nsec = 0;
    let mut od: Vec<Vec<(f64, f64, f64)>> = vec![Vec::new(); 10];
    let mut vo: Vec<Vec<(f64, f64, f64)>> = vec![Vec::new(); 10];
    for l in lines.by_ref() {
        let w: Vec<&str> = l.split_whitespace().collect();
        assert!(
            w.len() == 4 && w[0] == "variable" && w[2] == "equal",
            "pat_{pattern}: unexpected line {l:?}"
        );
        if w[1] == "nsec" {
            nsec = w[3].parse().unwrap();
        } else if let Some(k) = w[1].strip_prefix("od") {
            od[k.parse::<usize>().unwrap()] = parse_windows(w[3]);
        } else if let Some(k) = w[1].strip_prefix("vo") {
            vo[k.parse::<usize>().unwrap()] = parse_windows(w[3]);
        } else {
            panic!("pat_{pattern}: unexpected variable {l:?}");
        }
    }
    assert!(
        nsec > 0,
        "pattern {pattern}: no schedule in {}",
        path.display()
    );
    let mut windows = Vec::new();
    for k in 1..=9 {
        assert_eq!(
            od[k].len(),
            vo[k].len(),
            "{pattern} section {k}: od/vo windows differ"
        );
        if k > nsec {
            assert!(
                od[k].is_empty(),
                "{pattern}: section {k} > {nsec} is scheduled"
            );
            continue;
        }
        let mut w: Vec<(f64, f64, f64, f64)> = od[k]
            .iter()
            .zip(&vo[k])
            .map(|(&(s, e, d), &(s2, e2, v))| {
                assert!(
                    s == s2 && e == e2,
                    "{pattern} section {k}: od/vo windows differ"
                );
                assert!(
                    0.0 <= s && s < e && e <= 120.0,
                    "{pattern} section {k}: window {s}-{e}"
                );
                (s, e, d, v)
            })
            .collect();
        w.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
        for p in w.windows(2) {
            assert!(
                p[0].1 <= p[1].0 + 1e-9,
                "{pattern} section {k}: windows overlap"
            );
        }
        windows.push(w);
    }
    Schedule { nsec, windows }
}

/// Table 5.5 per pattern: sections, MI, SMI, the occlusion degrees of its actions
/// and its occlusion velocities (cm/s -> m/s).
const TABLE_5_5: &[(&str, usize, f64, f64, &[f64], &[f64])] = &[
    ("baseline", 9, 140.0, 16.0, &[0.25, 0.20], &[0.001]),
    (
        "peg",
        7,
        460.0,
        66.0,
        &[0.60, 0.75, 0.55, 0.40],
        &[0.023, 0.001],
    ),
    (
        "maltose",
        6,
        380.0,
        63.0,
        &[0.60, 0.75, 0.55, 0.40],
        &[0.023, 0.001],
    ),
    (
        "comparison",
        7,
        300.0,
        43.0,
        &[0.30, 0.50, 0.60, 0.40, 0.55, 0.75],
        &[0.008, 0.0025],
    ),
    ("cppw", 7, 280.0, 40.0, &[0.40], &[0.001]),
];

#[test]
fn colon_tablet_motility_index() {
    for &(pattern, nsec, mi_table, smi_table, ods, vos) in TABLE_5_5 {
        let s = colon_tablet_schedule(pattern);
        assert_eq!(s.nsec, nsec, "{pattern}: sections");
        let mi: f64 = s.windows.iter().flatten().map(|w| w.1 - w.0).sum();
        let smi = mi / nsec as f64;
        // the 20-s interval count of the thesis' example (L1163), for information
        let mut cells = 0;
        for n in 0..6 {
            let (a, b) = (20.0 * n as f64, 20.0 * (n + 1) as f64);
            cells += s
                .windows
                .iter()
                .filter(|w| w.iter().any(|x| x.0 < b && x.1 > a))
                .count();
        }
        common::say(&format!(
            "colon_tablet {pattern}: MI {mi:.6} (Table 5.5 {mi_table}), SMI {smi:.3} (Table {smi_table}); 20-s intervals would give {}",
            20 * cells
        ));
        assert!(
            (mi - mi_table).abs() < 1e-6,
            "{pattern}: MI {mi} != Table 5.5's {mi_table}"
        );
        assert_eq!(
            smi.round(),
            smi_table,
            "{pattern}: SMI {smi} does not round to {smi_table}"
        );
        let mut seen_od: Vec<f64> = Vec::new();
        let mut seen_vo: Vec<f64> = Vec::new();
        for w in s.windows.iter().flatten() {
            assert!(
                ods.iter().any(|&o| (o - w.2).abs() < 1e-12),
                "{pattern}: OD {} not in Table 5.5",
                w.2
            );
            assert!(
                vos.iter().any(|&v| (v - w.3).abs() < 1e-12),
                "{pattern}: occlusion velocity {} not in Table 5.5",
                w.3
            );
            if !seen_od.iter().any(|&o| o == w.2) {
                seen_od.push(w.2);
            }
            if !seen_vo.iter().any(|&v| v == w.3) {
                seen_vo.push(w.3);
            }
        }
        assert_eq!(
            seen_od.len(),
            ods.len(),
            "{pattern}: every OD of Table 5.5 is used"
        );
        assert_eq!(
            seen_vo.len(),
            vos.len(),
            "{pattern}: every occlusion velocity is used"
        );
    }
    // the static model moves nothing
    let s = colon_tablet_schedule("static");
    assert!(
        s.windows.iter().all(|w| w.is_empty()),
        "static: no motility"
    );
}

// ---------------------------------------------------------------------------------
// colon_peristalsis (thesis chapter 4): the gas-liquid variant with the rigid tablet,
// which inputs/MANIFEST cannot list beside the completely-filled short variant (one
// reference directory per deck), and the geometry of the stored reference.

/// Numbers of the non-comment lines of a fix ave/time or ave/chunk file.
fn colon_rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .map(|w| w.parse::<f64>().unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}

/// The short gas-liquid variant with the tablet (`-var fill gas -var tablet 1`): rlmp
/// runs it cleanly with every atom kept (2,500 membrane + 134 probe + 5,780 liquid +
/// 552 gas), probe pressures, velocities and the tablet's path are finite, and, where
/// LAMMPS is installed, the membrane's smallest radius and the tablet's centre of mass
/// agree with LAMMPS's to 1e-6 (the gas rebuilds its neighbour list nearly every step,
/// so the mean velocities drift apart at round-off level sooner).
#[test]
fn colon_peristalsis_gas_tablet() {
    let mut deck = sph::thesis_deck("inputs/colon_peristalsis.in");
    deck.args
        .extend(["-var", "fill", "gas", "-var", "tablet", "1"].map(String::from));
    deck.writes.push("colon_peristalsis_tablet.txt".into());
    let read = |dir: &std::path::Path, f: &str| {
        std::fs::read_to_string(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"))
    };
    let got = common::run_deck(&common::rlmp_exe(), &deck, "rlmp-gas");
    assert_eq!(
        got.status,
        Some(0),
        "rlmp failed:\n{}",
        sph::tail(&got.screen(), 10)
    );
    assert!(
        got.screen().contains("for 200 steps with 8966 atoms"),
        "atoms lost or miscounted:\n{}",
        sph::tail(&got.screen(), 30)
    );
    let vel = colon_rows(&read(&got.dir.path, "colon_peristalsis_vel.txt"));
    let tab = colon_rows(&read(&got.dir.path, "colon_peristalsis_tablet.txt"));
    let probe = colon_rows(&read(&got.dir.path, "colon_peristalsis_probe.txt"));
    assert_eq!(vel.len(), 5, "vel rows");
    assert_eq!(tab.len(), 5, "tablet rows");
    for r in vel.iter().chain(&tab).chain(&probe) {
        assert!(r.iter().all(|v| v.is_finite()), "non-finite value in {r:?}");
    }
    // the wave has moved the membrane (at 0.1 s the descending inhibition, which starts at
    // full strength, has pushed every ring out), the tablet sinks
    let rmin = vel.last().unwrap()[5];
    assert!(
        rmin > 0.025 + 1e-6 && rmin < 0.026,
        "membrane radius {rmin}"
    );
    assert!(
        tab.last().unwrap()[5].abs() > 1e-4,
        "tablet vy {:?}",
        tab.last()
    );
    let Some(reference) = sph::live_lammps(&deck, "lmp-gas") else {
        return;
    };
    let lvel = colon_rows(&read(&reference.dir.path, "colon_peristalsis_vel.txt"));
    let ltab = colon_rows(&read(&reference.dir.path, "colon_peristalsis_tablet.txt"));
    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-300);
    for (a, b) in vel.iter().zip(&lvel) {
        assert!(rel(a[5], b[5]) < 1e-6, "rmin rlmp {} LAMMPS {}", a[5], b[5]);
    }
    for (a, b) in tab.iter().zip(&ltab) {
        for k in 1..=2 {
            assert!(
                rel(a[k], b[k]) < 1e-6,
                "tablet xcm[{k}] rlmp {} LAMMPS {}",
                a[k],
                b[k]
            );
        }
    }
}

/// The stored reference of the completely-filled short variant has the thesis'
/// geometry: 134 probe particles in 24 bins of 2.5 cm, and the liquid in 60 bins of
/// 1 cm (22,920 particles: the default `seal 1` fills r < 0.019 m).
#[test]
fn colon_peristalsis_geometry() {
    let dir = sph::thesis_deck("inputs/colon_peristalsis.in").reference_dir();
    let text = std::fs::read_to_string(dir.join("colon_peristalsis_probe.txt")).unwrap();
    let head: Vec<f64> = colon_rows(&text)[0].clone();
    assert_eq!(head, vec![0.0, 24.0, 134.0]);
    let text = std::fs::read_to_string(dir.join("colon_peristalsis_axial.txt")).unwrap();
    let head: Vec<f64> = colon_rows(&text)[0].clone();
    assert_eq!(head[1..], [60.0, 22920.0]);
    let log = std::fs::read_to_string(dir.join("log.lammps")).unwrap();
    assert!(log.contains("Loop time of") && log.contains("with 25554 atoms"));
}
