//! Time-step stability limits and the density monitor (rlmp's own output; LAMMPS
//! says nothing). At run setup [`report`] prints, for the criteria that apply to the
//! scene, the largest stable time step each allows, in lines starting `rlmp:`, and a
//! `WARNING: rlmp: ...` line for each limit the deck's time step exceeds. During the
//! run [`density_check`] warns once when an SPH density leaves its rho0 by more than
//! 1 %. None of these lines is a thermo row or a `P:` line, so the comparison with
//! LAMMPS's log is not disturbed.
//!
//! The criteria (h is LAMMPS's SPH cutoff, the support of the Lucy kernel):
//! * acoustic (Monaghan's CFL): `0.25 h / c0`, per type pair of the Tait styles, and
//!   `0.25 h / c` for sph/idealgas with LAMMPS's sound speed c = sqrt(0.4 e/m) (the
//!   largest of the type's atoms at run setup);
//! * viscous (Morris): `0.125 h^2 rho0 / mu`, sph/taitwater/morris;
//! * diffusion: `0.125 h^2 / D`, sph/heatconduction;
//! * bond: `(pi/20) sqrt(m/K)` for bond harmonic (E = K (r - r0)^2, two atoms of mass
//!   m oscillate with period pi sqrt(m/K); 20 steps per period), m the lightest atom
//!   type in a bond of that type;
//! * spring: `(pi/10) sqrt(m/K)` for fix spring/self (E = K dx^2 / 2, period
//!   2 pi sqrt(m/K), 20 steps per period);
//! * body force: `0.25 sqrt(h / |a|)` for fix gravity and constant fix addforce
//!   (a = F/m of the lightest type), only where an SPH h exists.

use crate::sim::Sim;

/// One stability limit: the largest stable time step by one criterion, and where it
/// comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct Limit {
    /// Criterion name, e.g. `acoustic`.
    pub name: &'static str,
    /// The formula, e.g. `0.25 h/c0 (Monaghan CFL)`.
    pub formula: &'static str,
    /// The largest stable time step.
    pub dt: f64,
    /// What set it, e.g. `pair sph/taitwater types 1 1: h 0.00471, c0 0.1`.
    pub source: String,
}

/// What the styles report at run setup.
#[derive(Debug, Default)]
pub struct Info {
    /// Limits, several per criterion (the smallest of each is printed).
    pub limits: Vec<Limit>,
    /// Smallest SPH kernel length of the pair style (infinite without SPH).
    pub h_min: f64,
    /// Largest body acceleration and its source (fix gravity, constant addforce).
    pub accel: Option<(f64, String)>,
    /// Per-type SPH reference density (index = type; 0: none).
    pub rho0: Vec<f64>,
    /// Types whose density sph/rhosum sums (not monitored: a free surface's sum is
    /// short of rho0 by construction).
    pub summed: Vec<usize>,
    /// Group bits of the fixes that integrate rho (fix sph, sph/stationary): only
    /// their atoms are monitored.
    pub integrated: u32,
}

impl Info {
    /// An empty report.
    pub fn new() -> Info {
        Info {
            h_min: f64::INFINITY,
            ..Default::default()
        }
    }

    /// Record a body acceleration (the largest one is kept).
    pub fn add_accel(&mut self, a: f64, source: String) {
        if a.is_finite() && a > 0.0 && self.accel.as_ref().is_none_or(|(b, _)| a > *b) {
            self.accel = Some((a, source));
        }
    }

    /// Record a limit (ignored unless positive and finite).
    pub fn add(&mut self, name: &'static str, formula: &'static str, dt: f64, source: String) {
        if dt.is_finite() && dt > 0.0 {
            self.limits.push(Limit {
                name,
                formula,
                dt,
                source,
            });
        }
    }
}

/// Monaghan's acoustic CFL limit `0.25 h / c0`.
pub fn acoustic_dt(h: f64, c0: f64) -> f64 {
    0.25 * h / c0
}

/// Morris's viscous limit `0.125 h^2 rho / mu`.
pub fn viscous_dt(h: f64, rho: f64, mu: f64) -> f64 {
    0.125 * h * h * rho / mu
}

/// Explicit diffusion limit `0.125 h^2 / D`.
pub fn diffusion_dt(h: f64, d: f64) -> f64 {
    0.125 * h * h / d
}

/// Harmonic bond `E = K (r - r0)^2` between atoms of mass m: `(pi/20) sqrt(m/K)`.
pub fn bond_dt(m: f64, k: f64) -> f64 {
    std::f64::consts::PI / 20.0 * (m / k).sqrt()
}

/// Tether `E = K dx^2 / 2` on an atom of mass m: `(pi/10) sqrt(m/K)`.
pub fn spring_dt(m: f64, k: f64) -> f64 {
    std::f64::consts::PI / 10.0 * (m / k).sqrt()
}

/// Body force of acceleration `a` on SPH particles of kernel length h:
/// `0.25 sqrt(h / a)`.
pub fn body_dt(h: f64, a: f64) -> f64 {
    0.25 * (h / a).sqrt()
}

/// Largest relative deviation allowed between an SPH density and its rho0.
pub const DENSITY_TOL: f64 = 0.01;

/// State kept between runs.
#[derive(Debug, Default)]
pub struct Monitor {
    /// The limit lines printed last (not repeated while unchanged).
    last: String,
    /// Per-type rho0 of the current run (empty: no density check).
    rho0: Vec<f64>,
    /// Group bits of the atoms whose density is integrated.
    groups: u32,
    /// The density warning was given.
    warned: bool,
    /// The criteria whose limit the time step exceeds (last run setup).
    exceeded: Vec<&'static str>,
}

impl Monitor {
    /// The criteria (`viscous`, `acoustic and bond`) whose limit the time step of the
    /// last run setup exceeded, if any.
    pub fn exceeded(&self) -> Option<String> {
        if self.exceeded.is_empty() {
            None
        } else {
            Some(self.exceeded.join(" and "))
        }
    }
}

/// Smallest per-type mass of the atoms that `sel` picks.
pub fn lightest(sim: &Sim, sel: impl Fn(usize) -> bool) -> Option<f64> {
    let a = &sim.atoms;
    let mut m: Option<f64> = None;
    for (i, &t) in a.typ.iter().enumerate() {
        if !sel(i) {
            continue;
        }
        if let Some(&mt) = a.mass.get(t as usize) {
            if mt > 0.0 && m.is_none_or(|x| mt < x) {
                m = Some(mt);
            }
        }
    }
    m
}

/// Collect the limits of the scene from the pair, bond and fix styles.
pub fn collect(sim: &Sim) -> Info {
    let mut info = Info::new();
    if let Some(p) = sim.force.pair.as_ref() {
        p.stability(sim, &mut info);
    }
    if let Some(b) = sim.force.bond.as_ref() {
        b.stability(sim, &mut info);
    }
    for slot in &sim.modify.fixes {
        if let Some(f) = slot.fix.as_ref() {
            f.stability(sim, &slot.info, &mut info);
        }
    }
    if info.h_min.is_finite() {
        if let Some((a, src)) = info.accel.clone() {
            let h = info.h_min;
            info.add(
                "body force",
                "0.25 sqrt(h/|a|)",
                body_dt(h, a),
                format!("{src}: |a| {}, h {}", g(a), g(h)),
            );
        }
    }
    info
}

fn g(x: f64) -> String {
    crate::util::fmt_g(x, 6)
}

/// The lines [`report`] prints: one `rlmp:` line per criterion (its smallest limit),
/// then one `WARNING:` line per limit below `dt`.
pub fn lines(info: &Info, dt: f64) -> (Vec<String>, Vec<String>) {
    let mut best: Vec<&Limit> = Vec::new();
    for l in &info.limits {
        match best.iter_mut().find(|b| b.name == l.name) {
            Some(b) if l.dt < b.dt => *b = l,
            Some(_) => {}
            None => best.push(l),
        }
    }
    if best.is_empty() {
        return (Vec::new(), Vec::new());
    }
    let mut out = vec![format!(
        "rlmp: largest stable time step by criterion (time step {}):",
        g(dt)
    )];
    let mut warn = Vec::new();
    for b in &best {
        out.push(format!(
            "rlmp:   {:<10} {:<26} {:>12}  ({})",
            b.name,
            b.formula,
            g(b.dt),
            b.source
        ));
        if dt > b.dt * (1.0 + 1e-9) {
            warn.push(format!(
                "rlmp: time step {} exceeds the {} limit {} = {} ({}) by a factor {}: the run may go unstable",
                g(dt),
                b.name,
                b.formula,
                g(b.dt),
                b.source,
                crate::util::fmt_g(dt / b.dt, 3)
            ));
        }
    }
    (out, warn)
}

/// Print the limits at run setup (skipped when unchanged since the last run) and
/// arm the density check.
pub fn report(sim: &mut Sim) {
    let info = collect(sim);
    let (out, warn) = lines(&info, sim.update.dt);
    let dt = sim.update.dt;
    let mut exceeded: Vec<&'static str> = Vec::new();
    for l in &info.limits {
        if dt > l.dt * (1.0 + 1e-9) && !exceeded.contains(&l.name) {
            exceeded.push(l.name);
        }
    }
    sim.stability.exceeded = exceeded;
    let text = out.join("\n") + &warn.join("\n");
    if !out.is_empty() && text != sim.stability.last {
        sim.message(&out.join("\n"));
        for w in &warn {
            sim.warning(w);
        }
    }
    sim.stability.last = text;
    let mut rho0 = info.rho0;
    for &t in &info.summed {
        if let Some(r) = rho0.get_mut(t) {
            *r = 0.0;
        }
    }
    sim.stability.groups = info.integrated;
    sim.stability.rho0 = if info.integrated != 0 && rho0.iter().any(|r| *r > 0.0) {
        rho0
    } else {
        Vec::new()
    };
}

/// The first atom (storage order) in `groups` whose density leaves its type's rho0 by
/// more than [`DENSITY_TOL`]: (index, relative deviation).
pub fn density_outlier(
    typ: &[i32],
    mask: &[u32],
    groups: u32,
    rho: &[f64],
    rho0: &[f64],
) -> Option<(usize, f64)> {
    let dev = |i: usize| -> f64 {
        let r0 = rho0.get(typ[i] as usize).copied().unwrap_or(0.0);
        if r0 > 0.0 && mask[i] & groups != 0 {
            (rho[i] - r0).abs() / r0
        } else {
            0.0
        }
    };
    // a parallel scan for the largest deviation first; the atom is looked for only
    // when something is off (a NaN density counts as off)
    use rayon::prelude::*;
    let n = typ.len().min(rho.len()).min(mask.len());
    let worst = (0..n)
        .into_par_iter()
        .with_min_len(8192)
        .map(dev)
        .reduce(|| 0.0, |a, d| if d > a || d.is_nan() { d } else { a });
    if worst <= DENSITY_TOL {
        return None;
    }
    (0..n)
        .map(|i| (i, dev(i)))
        .find(|(_, d)| d.is_nan() || *d > DENSITY_TOL)
}

/// Warn once per rlmp run (the first time in the whole input) when the density of an
/// atom that fix sph or sph/stationary integrates deviates from its type's rho0 by
/// more than 1 % after a step (types summed by sph/rhosum are left out).
pub fn density_check(sim: &mut Sim) {
    if sim.stability.warned || sim.stability.rho0.is_empty() {
        return;
    }
    let a = &sim.atoms;
    let m = &sim.stability;
    let Some((i, d)) = density_outlier(&a.typ, &a.mask, m.groups, &a.rho, &m.rho0) else {
        return;
    };
    let t = a.typ[i] as usize;
    let msg = format!(
        "rlmp: density of atom {} (type {t}) is {} at step {}, {} % from rho0 = {} (more than 1 %: the fluid is no longer weakly compressible; raise c0 or lower the driving force)",
        a.tag[i],
        g(a.rho[i]),
        sim.update.ntimestep,
        crate::util::fmt_g(100.0 * d, 3),
        g(sim.stability.rho0[t])
    );
    sim.stability.warned = true;
    sim.warning(&msg);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs()
    }

    #[test]
    fn criteria() {
        // thesis water: h 4.71e-3, c0 0.1, rho0 1000
        assert!(close(acoustic_dt(4.71e-3, 0.1), 1.1775e-2));
        assert!(close(
            viscous_dt(4.71e-3, 1000.0, 1.0),
            0.125 * 4.71e-3 * 4.71e-3 * 1000.0
        ));
        assert!(close(viscous_dt(2.0, 3.0, 4.0), 0.375));
        assert!(close(diffusion_dt(2.0, 0.5), 1.0));
        // bond harmonic: period pi sqrt(m/K), 20 steps per period
        assert!(close(bond_dt(4.0, 1.0), std::f64::consts::PI / 10.0));
        assert!(close(spring_dt(4.0, 1.0), std::f64::consts::PI / 5.0));
        assert!(close(body_dt(4.0, 1.0), 0.5));
        // the thesis membrane (m 3.9e-4, K 0.2) is safe at dt 5e-4, K x 1e6 is not
        assert!(bond_dt(3.9e-4, 0.2) > 5e-4);
        assert!(bond_dt(3.9e-4, 20.0) > 5e-4);
        assert!(bond_dt(3.9e-4, 2e5) < 5e-4);
    }

    #[test]
    fn lines_pick_the_smallest_and_warn() {
        let mut info = Info::new();
        info.add("acoustic", "0.25 h/c0", 2.0, "a".into());
        info.add("acoustic", "0.25 h/c0", 1.0, "b".into());
        info.add("viscous", "0.125 h^2 rho0/mu", 0.5, "c".into());
        info.add("bond", "x", f64::INFINITY, "ignored".into());
        let (out, warn) = lines(&info, 0.75);
        assert_eq!(out.len(), 3, "{out:?}");
        assert!(
            out[1].contains("acoustic") && out[1].contains("(b)"),
            "{}",
            out[1]
        );
        assert!(out.iter().all(|l| l.starts_with("rlmp:")));
        assert_eq!(warn.len(), 1);
        assert!(
            warn[0].contains("viscous limit") && warn[0].contains("factor 1.5"),
            "{}",
            warn[0]
        );
        let (out, warn) = lines(&Info::new(), 1.0);
        assert!(out.is_empty() && warn.is_empty());
    }

    #[test]
    fn density_outliers() {
        let typ = [1, 1, 2, 3];
        let mask = [3, 3, 3, 3];
        let rho0 = [0.0, 1000.0, 1.2, 0.0];
        let out = |rho: &[f64], mask: &[u32]| density_outlier(&typ, mask, 2, rho, &rho0);
        assert_eq!(out(&[1000.0, 1009.0, 1.2, 5.0], &mask), None);
        let (i, d) = out(&[1000.0, 1011.0, 1.2, 5.0], &mask).unwrap();
        assert_eq!(i, 1);
        assert!((d - 0.011).abs() < 1e-12);
        // an atom outside the integrated groups is not looked at
        assert_eq!(out(&[1000.0, 1011.0, 1.2, 5.0], &[3, 1, 3, 3]), None);
        assert_eq!(
            out(&[1000.0, 1000.0, 1.3, 5.0], &mask).map(|x| x.0),
            Some(2)
        );
        assert_eq!(
            out(&[f64::NAN, 1000.0, 1.2, 5.0], &mask).map(|x| x.0),
            Some(0)
        );
    }
}
