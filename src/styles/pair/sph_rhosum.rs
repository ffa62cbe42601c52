//! `pair_style sph/rhosum N`: density by kernel summation every N steps, with the
//! quartic kernel (semantics §3.2, §4.4). It overwrites rho of the atoms whose type
//! takes part in it; periodic images read the owners' rho, so they see the new value
//! at once (LAMMPS's forward comm right after the summation).

use super::sph_common::{require_sph, type_masses, SphCoeffs};
use super::{Pair, PairInit};
use crate::bail;
use crate::engine::pairloop::{half_loop, Outputs, PairKernel, PairOut};
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use crate::util::{inumeric, numeric};

/// Pair style sph/rhosum.
#[derive(Debug, Default)]
pub struct PairSphRhosum {
    nstep: i64,
    co: SphCoeffs,
    /// Per type pair `(1/h², C'/h³)` (3D) or `(1/h², C'/h²)` (2D), flattened.
    qk: Vec<(f64, f64)>,
}

/// Factory for the registry.
pub fn create() -> Box<dyn Pair> {
    Box::new(PairSphRhosum::default())
}

/// Quartic-kernel constant C'·h^d of the density summation.
fn quartic_c(dim: usize) -> f64 {
    if dim == 3 {
        2.1541870227086614782
    } else {
        1.5915494309189533576
    }
}

struct RhoKernel<'a> {
    co: &'a SphCoeffs,
    qk: &'a [(f64, f64)],
    typ: &'a [i32],
    mass: &'a [f64],
}

impl PairKernel for RhoKernel<'_> {
    const FORCE: bool = false;
    const A: bool = true;
    const B: bool = false;
    #[inline(always)]
    fn pair(
        &self,
        i: usize,
        j: usize,
        _im: bool,
        _s: u8,
        _del: &Vec3,
        rsq: f64,
    ) -> Option<PairOut> {
        let ti = self.typ[i] as usize;
        let tj = self.typ[j] as usize;
        let k = ti * (self.co.n + 1) + tj;
        if !(rsq < self.co.tab[k].cutsq) {
            return None;
        }
        let (ihsq, c) = self.qk[k];
        let mut wf = 1.0 - rsq * ihsq;
        wf *= wf;
        wf *= wf;
        let wf = c * wf;
        Some(PairOut {
            a_i: self.mass[tj] * wf,
            a_j: self.mass[ti] * wf,
            ..Default::default()
        })
    }
}

impl PairSphRhosum {
    fn tables(&mut self, sim: &Sim) {
        let n = self.co.n;
        let dim = sim.domain.dimension;
        self.qk = vec![(0.0, 0.0); (n + 1) * (n + 1)];
        for i in 1..=n {
            for j in 1..=n {
                let h = self.co.cut[i.min(j)][i.max(j)];
                let ih = 1.0 / h;
                let ihsq = ih * ih;
                let c = if dim == 3 {
                    quartic_c(3) * ihsq * ih
                } else {
                    quartic_c(2) * ihsq
                };
                self.qk[i * (n + 1) + j] = (ihsq, c);
            }
        }
    }
}

impl Pair for PairSphRhosum {
    fn style(&self) -> &str {
        "sph/rhosum"
    }
    fn settings(&mut self, sim: &Sim, args: &[String]) -> Result<()> {
        require_sph(sim, "sph/rhosum", "attribute density")?;
        if args.len() != 1 {
            bail!("Illegal number of arguments for pair_style sph/rhosum");
        }
        self.nstep = inumeric(&args[0])?;
        Ok(())
    }
    fn coeff(&mut self, sim: &Sim, args: &[String]) -> Result<()> {
        if args.len() != 3 {
            bail!("Incorrect number of args for sph/rhosum coefficients");
        }
        self.co.allocate(sim.atoms.ntypes);
        let pairs = super::type_pairs(sim, &args[0], &args[1])?;
        let cut = numeric(&args[2])?;
        for (i, j) in pairs {
            self.co.cut[i][j] = cut;
            self.co.setflag[i][j] = true;
        }
        Ok(())
    }
    fn init(&mut self, sim: &Sim) -> Result<PairInit> {
        self.co.assigned = None;
        let r = self.co.init(sim, "sph/rhosum")?;
        self.tables(sim);
        Ok(r)
    }
    fn init_sub(&mut self, sim: &Sim, assigned: &[Vec<bool>]) -> Result<PairInit> {
        self.co.assigned = Some(assigned.to_vec());
        let r = self.co.init(sim, "sph/rhosum")?;
        self.tables(sim);
        Ok(r)
    }
    fn compute(&mut self, sim: &mut Sim) -> Result<()> {
        if self.nstep == 0 || sim.update.ntimestep % self.nstep != 0 {
            return Ok(());
        }
        let mass = type_masses(sim);
        let nlocal = sim.atoms.len();
        let mut acc = vec![0.0; nlocal];
        {
            let k = RhoKernel {
                co: &self.co,
                qk: &self.qk,
                typ: &sim.atoms.typ,
                mass: &mass,
            };
            half_loop(
                &sim.atoms.x,
                &sim.neighbor.list,
                &k,
                Outputs {
                    f: &mut [],
                    a: &mut acc,
                    b: &mut [],
                },
                false,
            );
        }
        let n = self.co.n;
        let active: Vec<bool> = (0..=n).map(|t| t > 0 && self.co.type_active(t)).collect();
        let dim = sim.domain.dimension;
        let a = &mut sim.atoms;
        for i in 0..nlocal {
            let t = a.typ[i] as usize;
            if !active[t] {
                continue;
            }
            let h = self.co.cut[t][t];
            let w0 = if dim == 3 {
                quartic_c(3) / (h * h * h)
            } else {
                quartic_c(2) / (h * h)
            };
            a.rho[i] = mass[t] * w0 + acc[i];
        }
        Ok(())
    }
    fn list_requests(&self) -> Vec<super::ListRequest> {
        vec![super::ListRequest {
            name: "sph/rhosum".into(),
            full: true,
            skip: false,
        }]
    }
    fn sub_style_mut(&mut self, name: &str) -> Option<&mut dyn Pair> {
        (name == self.style()).then_some(self as &mut dyn Pair)
    }
}
