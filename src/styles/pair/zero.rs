//! `pair_style zero CUTOFF [nocoeff]`: neighbour lists and cutoffs, no forces.

use super::{mix_distance, type_pairs, Pair, PairInit};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util::numeric;

/// Pair style zero: builds the neighbour list for its cutoffs, computes nothing.
#[derive(Debug, Default)]
pub struct PairZero {
    cut_global: f64,
    /// `nocoeff`: pair_coeff accepts and ignores extra arguments.
    nocoeff: bool,
    /// Per type pair cutoff and set flag, `[i][j]` with i <= j.
    cut: Vec<Vec<f64>>,
    setflag: Vec<Vec<bool>>,
}

/// Factory for the registry.
pub fn create() -> Box<dyn Pair> {
    Box::new(PairZero::default())
}

impl PairZero {
    fn allocate(&mut self, n: usize) {
        if self.cut.len() != n + 1 {
            self.cut = vec![vec![0.0; n + 1]; n + 1];
            self.setflag = vec![vec![false; n + 1]; n + 1];
        }
    }
}

impl Pair for PairZero {
    fn style(&self) -> &str {
        "zero"
    }

    fn settings(&mut self, sim: &Sim, args: &[String]) -> Result<()> {
        if args.is_empty() {
            bail!("Illegal pair_style zero command: missing argument(s)");
        }
        self.cut_global = numeric(&args[0])?;
        self.nocoeff = false;
        for a in &args[1..] {
            if a == "nocoeff" {
                self.nocoeff = true;
            } else {
                bail!("Unknown pair style zero option {a}");
            }
        }
        // reset the cutoffs that were explicitly set (LAMMPS does the same)
        let n = sim.atoms.ntypes;
        self.allocate(n);
        for i in 1..=n {
            for j in i..=n {
                if self.setflag[i][j] {
                    self.cut[i][j] = self.cut_global;
                }
            }
        }
        Ok(())
    }

    fn coeff(&mut self, sim: &Sim, args: &[String]) -> Result<()> {
        if args.len() < 2 || (!self.nocoeff && args.len() > 3) {
            bail!("Incorrect args for pair coefficients");
        }
        let pairs = type_pairs(sim, &args[0], &args[1])?;
        let mut cut = self.cut_global;
        if args.len() == 3 && !self.nocoeff {
            cut = numeric(&args[2])?;
        }
        self.allocate(sim.atoms.ntypes);
        for (i, j) in pairs {
            self.cut[i][j] = cut;
            self.setflag[i][j] = true;
        }
        Ok(())
    }

    fn init(&mut self, sim: &Sim) -> Result<PairInit> {
        let n = sim.atoms.ntypes;
        self.allocate(n);
        if (1..=n).any(|i| !self.setflag[i][i]) {
            bail!("{}", super::coeff_status(&self.setflag, n));
        }
        let mut out = vec![vec![0.0; n + 1]; n + 1];
        let mut mixed = 0;
        for i in 1..=n {
            for j in i..=n {
                let c = if self.setflag[i][j] {
                    self.cut[i][j]
                } else {
                    mixed += 1;
                    mix_distance(self.cut[i][i], self.cut[j][j])
                };
                out[i][j] = c;
                out[j][i] = c;
            }
        }
        Ok(PairInit {
            cut: out,
            mixed: Some((mixed, n * n.saturating_sub(1) / 2)),
        })
    }

    fn compute(&mut self, _sim: &mut Sim) -> Result<()> {
        Ok(())
    }

    fn init_sub(&mut self, sim: &Sim, assigned: &[Vec<bool>]) -> Result<PairInit> {
        let n = sim.atoms.ntypes;
        self.allocate(n);
        let mut out = vec![vec![0.0; n + 1]; n + 1];
        for i in 1..=n {
            for j in i..=n {
                if !assigned[i][j] {
                    continue;
                }
                let c = if self.setflag[i][j] {
                    self.cut[i][j]
                } else {
                    mix_distance(self.cut[i][i], self.cut[j][j])
                };
                out[i][j] = c;
                out[j][i] = c;
            }
        }
        Ok(PairInit {
            cut: out,
            mixed: None,
        })
    }

    fn sub_style_mut(&mut self, name: &str) -> Option<&mut dyn Pair> {
        (name == self.style()).then_some(self as &mut dyn Pair)
    }

    fn write_data(&self, sim: &Sim) -> Option<Vec<String>> {
        // LAMMPS's PairZero::write_data writes the type number only
        Some((1..=sim.atoms.ntypes).map(|i| i.to_string()).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{console::Console, Output};

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn zero_mixing_and_cutoffs() {
        let mut sim = Sim::new(Output::new(Console::silent()));
        sim.atoms.set_ntypes(2);
        let mut p = PairZero::default();
        p.settings(&sim, &s(&["2.0"])).unwrap();
        assert!(p.init(&sim).is_err());
        p.coeff(&sim, &s(&["1", "1"])).unwrap();
        p.coeff(&sim, &s(&["2", "2", "0.5"])).unwrap();
        let r = p.init(&sim).unwrap();
        assert_eq!(r.cut[1][1], 2.0);
        assert_eq!(r.cut[2][2], 0.5);
        assert_eq!(r.cut[1][2], 1.0);
        assert_eq!(r.mixed, Some((1, 1)));
        assert!(p.coeff(&sim, &s(&["1", "1", "1", "2"])).is_err());
    }
}
