//! `fix ID group adapt N pair PSTYLE PARAM I J v_name [reset yes|no] [scale yes|no]
//! [mass yes|no]` (LAMMPS's `FixAdapt`, semantics §5.2), for pair parameters.
//!
//! At `setup_pre_force` and at `pre_force` on steps that are multiples of N (N = 0:
//! setup only) the equal-style variable is evaluated and written to the pair
//! parameter of every type pair (i, j), i in I, j in max(jlo, i)..J (times the
//! original value with `scale yes`); then the pair style is re-initialised, which
//! re-mixes the pairs never set explicitly. `reset yes` restores the original
//! values at the end of each run.

use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::input::variable::{self, VarKind};
use crate::sim::Sim;
use crate::util;

/// One `pair` attribute of fix adapt.
#[derive(Debug, Clone)]
struct PairAttr {
    pstyle: String,
    param: String,
    ilo: usize,
    ihi: usize,
    jlo: usize,
    jhi: usize,
    var: String,
    /// Original values `[(i, j, value)]`, stored at init.
    orig: Vec<(usize, usize, f64)>,
}

/// Fix adapt (pair attributes).
pub struct FixAdapt {
    nevery: i64,
    attrs: Vec<PairAttr>,
    reset: bool,
    scale: bool,
}

/// Factory for `fix ID group adapt N attribute args ... keyword value ...`.
pub fn create(sim: &mut Sim, _info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.is_empty() {
        bail!("Illegal fix adapt command: missing argument(s)");
    }
    let nevery = util::inumeric(&args[0])?;
    if nevery < 0 {
        bail!("Illegal fix adapt every value {nevery}");
    }
    let n = sim.atoms.ntypes as i64;
    let mut attrs = Vec::new();
    let mut k = 1;
    while k < args.len() {
        match args[k].as_str() {
            "pair" => {
                if k + 6 > args.len() {
                    bail!("Illegal fix adapt pair command: missing argument(s)");
                }
                let (ilo, ihi) = util::bounds(&args[k + 3], 1, n)?;
                let (jlo, jhi) = util::bounds(&args[k + 4], 1, n)?;
                let Some(var) = args[k + 5].strip_prefix("v_") else {
                    bail!(
                        "Argument #{} must be variable not {}",
                        k + 6 + 3,
                        args[k + 5]
                    );
                };
                attrs.push(PairAttr {
                    pstyle: args[k + 1].clone(),
                    param: args[k + 2].clone(),
                    ilo: ilo as usize,
                    ihi: ihi as usize,
                    jlo: jlo as usize,
                    jhi: jhi as usize,
                    var: var.to_string(),
                    orig: Vec::new(),
                });
                k += 6;
            }
            "bond" | "angle" | "kspace" | "atom" => {
                bail!("Fix adapt attribute {} is not supported by rlmp", args[k])
            }
            _ => break,
        }
    }
    if attrs.is_empty() {
        bail!("Illegal fix adapt command: no attributes");
    }
    let (mut reset, mut scale) = (false, false);
    while k < args.len() {
        let key = args[k].as_str();
        let Some(val) = args.get(k + 1) else {
            bail!("Illegal fix adapt command: missing argument(s)");
        };
        match key {
            "reset" => reset = util::logical(val)?,
            "scale" => scale = util::logical(val)?,
            "mass" => {
                util::logical(val)?;
            }
            _ => bail!("Unknown fix adapt keyword: {key}"),
        }
        k += 2;
    }
    Ok(Box::new(FixAdapt {
        nevery,
        attrs,
        reset,
        scale,
    }))
}

impl FixAdapt {
    /// `change_settings()`: evaluate the variables, set the parameters, reinit.
    fn change_settings(&mut self, sim: &mut Sim) -> Result<()> {
        let mut values = Vec::with_capacity(self.attrs.len());
        for a in &self.attrs {
            values.push(variable::evaluate_equal(sim, &a.var)?);
        }
        let Some(mut pair) = sim.force.pair.take() else {
            bail!("Fix adapt pair style does not exist");
        };
        let r = (|| -> Result<()> {
            for (a, &value) in self.attrs.iter().zip(&values) {
                let Some(p) = pair.sub_style_mut(&a.pstyle) else {
                    bail!("Fix adapt pair style {} not found", a.pstyle);
                };
                for &(i, j, o) in &a.orig {
                    p.set_param(&a.param, i, j, if self.scale { value * o } else { value })?;
                }
            }
            pair.reinit(sim)
        })();
        sim.force.pair = Some(pair);
        r
    }
}

impl Fix for FixAdapt {
    fn mask(&self) -> u32 {
        mask::PRE_FORCE | mask::POST_RUN
    }

    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        let Some(mut pair) = sim.force.pair.take() else {
            bail!("Fix adapt pair style does not exist");
        };
        let r = (|| -> Result<()> {
            for a in self.attrs.iter_mut() {
                match variable::kind(sim, &a.var) {
                    None => bail!("Variable name {} for fix adapt does not exist", a.var),
                    Some(VarKind::Equal) => {}
                    Some(_) => bail!("Variable {} for fix adapt is invalid style", a.var),
                }
                let Some(p) = pair.sub_style_mut(&a.pstyle) else {
                    bail!("Fix adapt pair style {} not found", a.pstyle);
                };
                if !p.has_param(&a.param) {
                    bail!("Fix adapt pair style param {} not supported", a.param);
                }
                a.orig.clear();
                for i in a.ilo..=a.ihi {
                    for j in a.jlo.max(i)..=a.jhi {
                        let v = p.get_param(&a.param, i, j).unwrap_or(0.0);
                        a.orig.push((i, j, v));
                    }
                }
            }
            Ok(())
        })();
        sim.force.pair = Some(pair);
        r
    }

    fn setup_pre_force(&mut self, sim: &mut Sim) -> Result<()> {
        self.change_settings(sim)
    }

    fn pre_force(&mut self, sim: &mut Sim) -> Result<()> {
        if self.nevery == 0 || sim.update.ntimestep % self.nevery != 0 {
            return Ok(());
        }
        self.change_settings(sim)
    }

    fn post_run(&mut self, sim: &mut Sim) -> Result<()> {
        if !self.reset {
            return Ok(());
        }
        let Some(mut pair) = sim.force.pair.take() else {
            return Ok(());
        };
        let r = (|| -> Result<()> {
            for a in &self.attrs {
                if let Some(p) = pair.sub_style_mut(&a.pstyle) {
                    for &(i, j, o) in &a.orig {
                        p.set_param(&a.param, i, j, o)?;
                    }
                }
            }
            pair.reinit(sim)
        })();
        sim.force.pair = Some(pair);
        r
    }
}
