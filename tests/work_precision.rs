//! Work–precision scenes (issue 9, report 2): rlmp's error against the exact
//! solution on the decks of tests/decks/wp/ at one or two cheap points, so a
//! change that makes rlmp less accurate fails here (no LAMMPS needed; the full
//! report with LAMMPS beside it is tools/report_wp.py). The bounds are about
//! 1.5x the error rlmp and LAMMPS both give today (they agree to round-off), and
//! where two points are run, the order of convergence is checked too.

mod common;
#[path = "common/sph.rs"]
mod sph;

use common::{parse_dump, repo_root, rlmp_exe, run_deck, Deck, RunOutput};
use std::fs;

/// Run tests/decks/wp/`file` with `-var name value` pairs.
fn run(file: &str, vars: &[(&str, String)]) -> RunOutput {
    let mut args = Vec::new();
    for (k, v) in vars {
        args.extend(["-var".to_string(), k.to_string(), v.clone()]);
    }
    let deck = Deck {
        path: format!("wp/{file}"),
        status: 0,
        needs: vec![],
        writes: vec![],
        args,
        root: repo_root().join("tests/decks"),
    };
    let out = run_deck(&rlmp_exe(), &deck, "wp");
    assert_eq!(out.status, Some(0), "wp/{file} {vars:?}:\n{}", out.screen());
    out
}

/// The columns `names` of the first and the last snapshot of a dump, rows in
/// the dump's order (sorted by id: the decks use `dump_modify sort id`).
fn columns(out: &RunOutput, dump: &str, names: &[&str]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let text = fs::read_to_string(out.dir.path.join(dump)).expect("dump written");
    let snaps = parse_dump(&text).expect("dump parses");
    assert!(snaps.len() >= 2, "{dump}: {} snapshots", snaps.len());
    let pick = |k: usize| -> Vec<Vec<f64>> {
        let s = &snaps[k];
        let idx: Vec<usize> = names
            .iter()
            .map(|n| s.columns.iter().position(|c| c == n).expect("column"))
            .collect();
        s.rows
            .iter()
            .map(|(_, r)| idx.iter().map(|&i| r[i].parse().expect("number")).collect())
            .collect()
    };
    (pick(0), pick(snaps.len() - 1))
}

/// Max |esph - erf solution| of wp/heat.in at `res` with Fourier number 0.05.
fn heat_error(res: usize) -> f64 {
    let (d, tend) = (1e-4, 4.0);
    let dx = 0.6 / res as f64;
    let dt = 0.05 * dx * dx / d;
    let out = run(
        "heat.in",
        &[("res", res.to_string()), ("dt", format!("{dt:e}"))],
    );
    let (_, last) = columns(&out, "heat.dump", &["x", "c_ie_atom"]);
    let x0 = (res as f64 / 2.0 - 0.5) * dx;
    let w = (4.0 * d * tend).sqrt();
    last.iter()
        .map(|r| (r[1] - (1.5 + 0.5 * sph::erf((r[0] - x0) / w))).abs())
        .fold(0.0, f64::max)
}

#[test]
fn heat_against_erf() {
    // rlmp = LAMMPS today: 2.50e-3 at res 60, 3.08e-4 at res 120 (h = 2 dx).
    let e60 = heat_error(60);
    let e120 = heat_error(120);
    println!("wp/heat.in: max |e - erf| res 60 {e60:.3e}, res 120 {e120:.3e}");
    assert!(e60 < 4e-3, "res 60: error {e60:.3e} >= 4e-3");
    assert!(e120 < 5e-4, "res 120: error {e120:.3e} >= 5e-4");
}

/// Start-up Poiseuille flow (Morris, Fox & Zhu 1997), walls at 0 and L = 1,
/// F = nu = 1.
fn poiseuille_exact(y: f64, t: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let mut v = 0.5 * y * (1.0 - y);
    for n in 0..200 {
        let k = (2 * n + 1) as f64;
        v -= 4.0 / (pi.powi(3) * k.powi(3)) * (k * pi * y).sin() * (-k * k * pi * pi * t).exp();
    }
    v
}

/// RMS of (vx - exact) / 0.125 of wp/poiseuille.in at `res`, dt = 0.2 dx^2.
fn poiseuille_error(res: usize) -> f64 {
    let dt = 0.2 / (res * res) as f64;
    let out = run(
        "poiseuille.in",
        &[("res", res.to_string()), ("dt", format!("{dt:e}"))],
    );
    let (_, last) = columns(&out, "poiseuille.dump", &["y", "vx"]);
    let sum: f64 = last
        .iter()
        .map(|r| (r[1] - poiseuille_exact(r[0], 0.2)).powi(2))
        .sum();
    (sum / last.len() as f64).sqrt() / 0.125
}

#[test]
fn poiseuille_against_series() {
    // rlmp = LAMMPS today: 0.168 at res 10, 0.0858 at res 20 (first order: the
    // zero-velocity wall particles put the no-slip plane a fraction of dx off).
    let e10 = poiseuille_error(10);
    let e20 = poiseuille_error(20);
    println!("wp/poiseuille.in: RMS vx error / vmax res 10 {e10:.3e}, res 20 {e20:.3e}");
    assert!(e20 < 0.12, "res 20: error {e20:.3e} >= 0.12");
    let order = (e10 / e20).log2();
    assert!(
        (0.8..1.3).contains(&order),
        "order {order:.2} (errors {e10:.3e}, {e20:.3e})"
    );
}

/// Rotation matrix about the unit vector `a` by `phi` (Rodrigues), applied to `v`.
fn rotate(a: [f64; 3], phi: f64, v: [f64; 3]) -> [f64; 3] {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let k = [a[0] / n, a[1] / n, a[2] / n];
    let (s, c) = phi.sin_cos();
    let kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    let cr = [
        k[1] * v[2] - k[2] * v[1],
        k[2] * v[0] - k[0] * v[2],
        k[0] * v[1] - k[1] * v[0],
    ];
    [0, 1, 2].map(|i| v[i] * c + cr[i] * s + k[i] * kv * (1.0 - c))
}

/// (centre-of-mass error / distance travelled, max orientation error / 2) of
/// wp/rigid.in at `dt` (t = 20): the deck's defaults v0 = (0.5, 0, 3),
/// w0 = (0.5, 0, 2), g = 1 along -z, I1 = I2 = 10, I3 = 4.
fn rigid_errors(dt: f64) -> (f64, f64) {
    let tend = 20.0;
    let out = run("rigid.in", &[("dt", format!("{dt:e}"))]);
    let (first, last) = columns(&out, "rigid.dump", &["xu", "yu", "zu"]);
    let mean = |rows: &[Vec<f64>]| -> [f64; 3] {
        [0, 1, 2].map(|k| rows.iter().map(|r| r[k]).sum::<f64>() / rows.len() as f64)
    };
    let (c0, c1) = (mean(&first), mean(&last));
    let v0 = [0.5, 0.0, 3.0];
    let g = [0.0, 0.0, -1.0];
    let ce = [0, 1, 2].map(|k| c0[k] + v0[k] * tend + 0.5 * g[k] * tend * tend);
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let fall = norm([0, 1, 2].map(|k| c1[k] - ce[k])) / norm([0, 1, 2].map(|k| ce[k] - c0[k]));
    let (i1, i3) = (10.0, 4.0);
    let l = [i1 * 0.5, 0.0, i3 * 2.0];
    let (wp, ws) = (norm(l) / i1, (1.0 / i3 - 1.0 / i1) * l[2]);
    let mut spin = 0.0f64;
    for (a, b) in first.iter().zip(&last) {
        let r0 = [0, 1, 2].map(|k| a[k] - c0[k]);
        let e = rotate(l, wp * tend, rotate([0.0, 0.0, 1.0], ws * tend, r0));
        spin = spin.max(norm([0, 1, 2].map(|k| b[k] - c1[k] - e[k])) / 2.0);
    }
    (fall, spin)
}

#[test]
fn rigid_fall_and_spin() {
    // rlmp = LAMMPS today: fall 2.5e-14 (round-off: velocity Verlet is exact
    // under a constant force), spin 4.59e-4 at dt 0.01 and 1.13e-4 at 0.005.
    let (fall, s1) = rigid_errors(0.01);
    let (_, s2) = rigid_errors(0.005);
    println!("wp/rigid.in: fall {fall:.3e}; spin dt 0.01 {s1:.3e}, dt 0.005 {s2:.3e}");
    assert!(fall < 1e-12, "free fall error {fall:.3e}: not round-off");
    assert!(s1 < 7e-4, "spin error {s1:.3e} at dt 0.01");
    let order = (s1 / s2).log2();
    assert!(
        (1.8..2.3).contains(&order),
        "spin: order {order:.2} (errors {s1:.3e}, {s2:.3e})"
    );
}

/// Density of the exact ideal-gas (gamma = 1.4) Riemann solution at x/t = `s`
/// for gas at rest on both sides, density 1, pressures `pl` | `pr` (Toro ch. 4;
/// the star pressure by bisection, enough for a test).
fn riemann_density(s: f64, pl: f64, pr: f64) -> f64 {
    let g = 1.4f64;
    let (gm, gp) = (g - 1.0, g + 1.0);
    let c = |p: f64| (g * p).sqrt(); // rho = 1
    let f = |p: f64, pk: f64| {
        if p > pk {
            (p - pk) * (2.0 / (gp * (p + gm / gp * pk))).sqrt()
        } else {
            2.0 * c(pk) / gm * ((p / pk).powf(gm / (2.0 * g)) - 1.0)
        }
    };
    let (mut lo, mut hi) = (1e-12, pl.max(pr) * 2.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid, pl) + f(mid, pr) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let ps = 0.5 * (lo + hi);
    let us = 0.5 * (f(ps, pr) - f(ps, pl));
    let shock_rho = |pk: f64| (ps / pk + gm / gp) / (gm / gp * ps / pk + 1.0);
    let (cl, cr) = (c(pl), c(pr));
    if s <= us {
        if ps > pl {
            let sl = -cl * (gp / (2.0 * g) * ps / pl + gm / (2.0 * g)).sqrt();
            if s <= sl {
                1.0
            } else {
                shock_rho(pl)
            }
        } else if s <= -cl {
            1.0
        } else if s >= us - cl * (ps / pl).powf(gm / (2.0 * g)) {
            (ps / pl).powf(1.0 / g)
        } else {
            (2.0 / gp - gm / (gp * cl) * s).powf(2.0 / gm)
        }
    } else if ps > pr {
        let sr = cr * (gp / (2.0 * g) * ps / pr + gm / (2.0 * g)).sqrt();
        if s >= sr {
            1.0
        } else {
            shock_rho(pr)
        }
    } else if s >= cr {
        1.0
    } else if s <= us + cr * (ps / pr).powf(gm / (2.0 * g)) {
        (ps / pr).powf(1.0 / g)
    } else {
        (2.0 / gp + gm / (gp * cr) * s).powf(2.0 / gm)
    }
}

#[test]
fn shock_tube_against_riemann() {
    // wp/shock.in at its defaults (res 1, dt 0.05, t = 10): p = 1 | 0.25.
    // rlmp = LAMMPS today: L1 density error 4.86e-2 over |x| < 25.
    assert!((riemann_density(-20.0 / 10.0, 1.0, 0.25) - 1.0).abs() < 1e-15);
    assert!((riemann_density(0.0, 1.0, 0.25) - 0.7011).abs() < 1e-4);
    assert!((riemann_density(0.6, 1.0, 0.25) - 1.8496).abs() < 1e-4);
    let out = run("shock.in", &[]);
    let (_, last) = columns(&out, "shock.dump", &["x", "c_rhoatom"]);
    let (mut num, mut den) = (0.0, 0.0);
    for r in last.iter().filter(|r| r[0].abs() < 25.0) {
        let vol = 1.0 / r[1];
        num += (r[1] - riemann_density(r[0] / 10.0, 1.0, 0.25)).abs() * vol;
        den += vol;
    }
    let l1 = num / den;
    println!("wp/shock.in: L1 density error {l1:.3e}");
    assert!(l1 < 0.06, "L1 density error {l1:.3e} >= 0.06");
}
