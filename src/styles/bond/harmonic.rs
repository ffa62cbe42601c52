//! `bond_style harmonic`: E = K (r - r0)^2 (no factor 1/2), F = -2 K (r - r0).

use super::{type_list, Bond};
use crate::bail;
use crate::error::Result;
use crate::util::numeric;

/// Harmonic bonds.
#[derive(Debug, Default)]
pub struct BondHarmonic {
    k: Vec<f64>,
    r0: Vec<f64>,
    setflag: Vec<bool>,
}

/// Factory for the registry.
pub fn create() -> Box<dyn Bond> {
    Box::new(BondHarmonic::default())
}

impl BondHarmonic {
    fn allocate(&mut self, n: usize) {
        if self.k.len() < n + 1 {
            self.k.resize(n + 1, 0.0);
            self.r0.resize(n + 1, 0.0);
            self.setflag.resize(n + 1, false);
        }
    }
}

/// `(energy, fbond)` of a harmonic bond with coefficients `k`, `r0` and squared
/// length `rsq` (LAMMPS's `BondHarmonic::compute`).
#[inline(always)]
fn harmonic(k: f64, r0: f64, rsq: f64) -> (f64, f64) {
    let r = rsq.sqrt();
    let dr = r - r0;
    let rk = k * dr;
    let fbond = if r > 0.0 { -2.0 * rk / r } else { 0.0 };
    (rk * dr, fbond)
}

impl Bond for BondHarmonic {
    fn stability(&self, sim: &crate::sim::Sim, info: &mut crate::engine::stability::Info) {
        let a = &sim.atoms;
        for bt in 1..self.k.len() {
            if !self.setflag[bt] || self.k[bt] <= 0.0 {
                continue;
            }
            let in_bond = |i: usize| {
                a.bonds
                    .get(i)
                    .is_some_and(|b| b.iter().any(|&(t, _)| t == bt as i32))
            };
            let Some(m) = crate::engine::stability::lightest(sim, in_bond) else {
                continue;
            };
            info.add(
                "bond",
                "(pi/20) sqrt(m/K)",
                crate::engine::stability::bond_dt(m, self.k[bt]),
                format!(
                    "bond harmonic type {bt}: K {}, m {}",
                    crate::util::fmt_g(self.k[bt], 6),
                    crate::util::fmt_g(m, 6)
                ),
            );
        }
    }

    fn style(&self) -> &str {
        "harmonic"
    }

    fn settings(&mut self, args: &[String]) -> Result<()> {
        if !args.is_empty() {
            bail!("Illegal bond_style command");
        }
        Ok(())
    }

    fn coeff(&mut self, nbondtypes: usize, args: &[String]) -> Result<()> {
        if args.len() != 3 {
            bail!("Incorrect args for bond coefficients");
        }
        let range = type_list(nbondtypes, &args[0])?;
        let k = numeric(&args[1])?;
        let r0 = numeric(&args[2])?;
        self.allocate(nbondtypes);
        for t in range {
            self.k[t] = k;
            self.r0[t] = r0;
            self.setflag[t] = true;
        }
        Ok(())
    }

    fn init(&mut self, nbondtypes: usize) -> Result<()> {
        self.allocate(nbondtypes);
        if (1..=nbondtypes).any(|t| !self.setflag[t]) {
            bail!("{}", super::coeff_status(&self.setflag, nbondtypes));
        }
        Ok(())
    }

    fn single(&self, t: usize, rsq: f64) -> (f64, f64) {
        harmonic(self.k[t], self.r0[t], rsq)
    }

    fn compute(&self, job: &mut crate::engine::forces::BondJob<'_>) {
        use crate::engine::forces::{BondBlock, BOND_BLOCK};
        let (k, r0) = (self.k.as_slice(), self.r0.as_slice());
        job.run_blocks(|blk: &mut BondBlock| {
            // each bond's coefficients, then one loop of arithmetic (vectorised)
            let (mut kb, mut rb) = ([0.0f64; BOND_BLOCK], [0.0f64; BOND_BLOCK]);
            for n in 0..blk.len {
                (kb[n], rb[n]) = (k[blk.typ[n]], r0[blk.typ[n]]);
            }
            for n in 0..BOND_BLOCK {
                (blk.energy[n], blk.fbond[n]) = harmonic(kb[n], rb[n], blk.rsq[n]);
            }
        });
    }

    fn equilibrium_distance(&self, t: usize) -> f64 {
        self.r0.get(t).copied().unwrap_or(0.0)
    }

    /// LAMMPS writes `%d %g %g`.
    fn write_data(&self, n: usize) -> Option<Vec<String>> {
        Some(
            (1..=n)
                .map(|t| {
                    format!(
                        "{} {} {}",
                        t,
                        crate::util::fmt_g(self.k.get(t).copied().unwrap_or(0.0), 6),
                        crate::util::fmt_g(self.r0.get(t).copied().unwrap_or(0.0), 6)
                    )
                })
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }
    #[test]
    fn harmonic_energy_has_no_half() {
        let mut b = BondHarmonic::default();
        b.coeff(2, &s(&["*", "2.0", "1.0"])).unwrap();
        b.init(2).unwrap();
        let (e, f) = b.single(1, 1.2 * 1.2);
        assert!((e - 0.08).abs() < 1e-14);
        assert!((f - (-2.0 * 2.0 * 0.2 / 1.2)).abs() < 1e-14);
        assert!(b.coeff(2, &s(&["3", "1", "1"])).is_err());
    }
}
