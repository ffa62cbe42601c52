//! `pair_style sph/lj`: Lennard-Jones EOS (Ree 1980 polynomial, ε = σ = 1) with
//! Monaghan's artificial viscosity (semantics §4.7).
//!
//! LAMMPS adds the long-range correction to its running `fi` once per neighbour, so
//! its `fi` grows along i's neighbour list (an order-dependent quirk); rlmp adds it
//! once per pair to both terms, which is what the source comment intends.

use super::sph_common::sph_pair_lifecycle;
use super::sph_common::{type_masses, SphCoeffs};
use super::{Pair, PairInit};
use crate::error::Result;
use crate::sim::Sim;

/// Pair style sph/lj.
#[derive(Debug, Default)]
pub struct PairSphLj {
    co: SphCoeffs,
}

/// Factory for the registry.
pub fn create() -> Box<dyn Pair> {
    Box::new(PairSphLj::default())
}

/// Ree's LJ equation of state: pressure and sound speed from ρ, e and cv.
pub fn lj_eos(rho: f64, e: f64, cv: f64) -> (f64, f64) {
    let t = e / cv;
    let beta = 1.0 / t;
    let beta_sqrt = beta.sqrt();
    let x = rho * beta_sqrt.sqrt();
    let xsq = x * x;
    let xpow3 = xsq * x;
    let xpow4 = xsq * xsq;
    let da = 3.629 + 7.264 * x
        - beta * (3.492 - 18.698 * x + 35.505 * xsq - 31.816 * xpow3 + 11.195 * xpow4)
        - beta_sqrt * (5.369 + 13.16 * x + 18.525 * xsq - 17.076 * xpow3 + 9.32 * xpow4)
        + 10.4925 * xsq
        + 11.46 * xpow3
        + 2.176 * xpow4 * xpow4 * x;
    let d2a = 7.264 + 20.985 * x + beta * (18.698 - 71.01 * x + 95.448 * xsq - 44.78 * xpow3)
        - beta_sqrt * (13.16 + 37.05 * x - 51.228 * xsq + 37.28 * xpow3)
        + 34.38 * xsq
        + 19.584 * xpow4 * xpow4;
    let p = rho * t * (1.0 + da * x);
    let csq = t * (1.0 + 2.0 * da * x + d2a * x * x);
    (p, if csq > 0.0 { csq.sqrt() } else { 0.0 })
}

/// The long-range correction for cutoff h: `−11.1701 (h⁻⁹ − 1.5 h⁻³)`.
fn lrc(h: f64) -> f64 {
    let ih = 1.0 / h;
    let ihcub = ih * ih * ih;
    -11.1701 * (ihcub * ihcub * ihcub - 1.5 * ihcub)
}

impl Pair for PairSphLj {
    sph_pair_lifecycle!(
        "sph/lj",
        "attributes energy, density, specific heat, and velocity estimates",
        false,
        "Incorrect args for pair_style sph/lj coefficients",
        false,
        super::sph_common::StabilityKind::Kernel
    );
    fn compute(&mut self, sim: &mut Sim) -> Result<()> {
        let co = &self.co;
        let mass = type_masses(sim);
        let a = &sim.atoms;
        let (pr, c): (Vec<f64>, Vec<f64>) = (0..a.len())
            .map(|i| {
                let (p, c) = lj_eos(a.rho[i], a.esph[i], a.cv[i]);
                (p / (a.rho[i] * a.rho[i]), c)
            })
            .unzip();
        super::sph_taitwater::monaghan_passes(sim, co, (&mass, &pr, &c), Some(lrc), false);
        Ok(())
    }
    fn sub_style_mut(&mut self, name: &str) -> Option<&mut dyn Pair> {
        (name == self.style()).then_some(self as &mut dyn Pair)
    }
}
