//! `bond_style zero [nocoeff]`: bonds exist (topology, special lists) but give no force.

use super::{type_list, Bond};
use crate::bail;
use crate::error::Result;
use crate::util::numeric;

/// Bond style zero.
#[derive(Debug, Default)]
pub struct BondZero {
    nocoeff: bool,
    r0: Vec<f64>,
    setflag: Vec<bool>,
}

/// Factory for the registry.
pub fn create() -> Box<dyn Bond> {
    Box::new(BondZero::default())
}

impl Bond for BondZero {
    fn style(&self) -> &str {
        "zero"
    }

    fn settings(&mut self, args: &[String]) -> Result<()> {
        match args {
            [] => self.nocoeff = false,
            [a] if a == "nocoeff" => self.nocoeff = true,
            _ => bail!("Illegal bond_style command"),
        }
        Ok(())
    }

    fn coeff(&mut self, n: usize, args: &[String]) -> Result<()> {
        if args.is_empty() || (!self.nocoeff && args.len() > 2) {
            bail!("Incorrect args for bond coefficients");
        }
        let range = type_list(n, &args[0])?;
        let r0 = if args.len() == 2 && !self.nocoeff {
            numeric(&args[1])?
        } else {
            0.0
        };
        if self.r0.len() < n + 1 {
            self.r0.resize(n + 1, 0.0);
            self.setflag.resize(n + 1, false);
        }
        for t in range {
            self.r0[t] = r0;
            self.setflag[t] = true;
        }
        Ok(())
    }

    fn init(&mut self, n: usize) -> Result<()> {
        if self.setflag.len() < n + 1 {
            self.r0.resize(n + 1, 0.0);
            self.setflag.resize(n + 1, false);
        }
        if (1..=n).any(|t| !self.setflag[t]) {
            bail!("{}", super::coeff_status(&self.setflag, n));
        }
        Ok(())
    }

    fn single(&self, _t: usize, _rsq: f64) -> (f64, f64) {
        (0.0, 0.0)
    }

    fn equilibrium_distance(&self, t: usize) -> f64 {
        self.r0.get(t).copied().unwrap_or(0.0)
    }
}
