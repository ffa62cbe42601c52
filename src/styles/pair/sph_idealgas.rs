//! `pair_style sph/idealgas`: ideal-gas EOS (γ = 1.4) with Monaghan's artificial
//! viscosity (semantics §4.6).

use super::sph_common::sph_pair_lifecycle;
use super::sph_common::{type_masses, SphCoeffs};
use super::{Pair, PairInit};
use crate::error::Result;
use crate::sim::Sim;

/// Pair style sph/idealgas.
#[derive(Debug, Default)]
pub struct PairSphIdealgas {
    co: SphCoeffs,
    blocks: super::sph_common::Blocks<super::sph_common::SphAcc>,
    ps: Vec<super::sph_common::SphP>,
}

/// Factory for the registry.
pub fn create() -> Box<dyn Pair> {
    Box::new(PairSphIdealgas::default())
}

impl Pair for PairSphIdealgas {
    sph_pair_lifecycle!(
        "sph/idealgas",
        "attributes energy, density, and velocity estimates",
        false,
        "Incorrect args for pair coefficients",
        true,
        super::sph_common::StabilityKind::IdealGas
    );
    fn compute(&mut self, sim: &mut Sim) -> Result<()> {
        let co = &self.co;
        let mass = type_masses(sim);
        let a = &sim.atoms;
        // f_i = 0.4 e_i / m_i / ρ_i and c_i = sqrt(0.4 e_i / m_i), LAMMPS's order
        let pr: Vec<f64> = (0..a.len())
            .map(|i| 0.4 * a.esph[i] / mass[a.typ[i] as usize] / a.rho[i])
            .collect();
        let c: Vec<f64> = (0..a.len())
            .map(|i| (0.4 * a.esph[i] / mass[a.typ[i] as usize]).sqrt())
            .collect();
        let simd =
            super::sph_taitwater::monaghan_step(sim, co, &pr, &c, &mut self.blocks, &mut self.ps);
        super::sph_taitwater::monaghan_passes(sim, co, (&mass, &pr, &c), None, simd);
        Ok(())
    }
    fn sub_style_mut(&mut self, name: &str) -> Option<&mut dyn Pair> {
        (name == self.style()).then_some(self as &mut dyn Pair)
    }
}
