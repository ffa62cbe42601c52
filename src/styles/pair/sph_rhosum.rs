//! `pair_style sph/rhosum N`: density by kernel summation every N steps, with the
//! quartic kernel (semantics §3.2, §4.4). It overwrites rho of the atoms whose type
//! takes part in it; periodic images read the owners' rho, so they see the new value
//! at once (LAMMPS's forward comm right after the summation).

use super::sph_common::{require_sph, type_masses, Blocks, SphCoeffs};
use super::{Pair, PairInit};
use crate::bail;
use crate::engine::neighbor::NeighList;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use crate::util::{inumeric, numeric};

/// Pair style sph/rhosum.
#[derive(Debug, Default)]
pub struct PairSphRhosum {
    nstep: i64,
    co: SphCoeffs,
    /// Per type pair constants, flattened `(n+1)^2`.
    qk: Vec<RhoTab>,
    /// Per-thread density accumulators.
    blocks: Blocks<f64>,
    /// Positions padded to four doubles (kept to reuse the allocation).
    xs: Vec<[f64; 4]>,
}

/// Constants of one type pair of the density summation.
#[derive(Debug, Clone, Copy, Default)]
struct RhoTab {
    /// Cutoff squared (0: the pair takes no part).
    cutsq: f64,
    /// 1/h².
    ihsq: f64,
    /// C'/h³ (3D) or C'/h² (2D).
    c: f64,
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

/// The inputs of the general density loop [`rho_block`].
struct RhoScalar<'a> {
    x: &'a [Vec3],
    typ: &'a [i32],
    /// Per type pair constants, `(n+1)^2`, and n + 1.
    qk: &'a [RhoTab],
    n1: usize,
    mass: &'a [f64],
    list: &'a NeighList,
}

/// Density sums of atoms `lo..hi` over the half list: `acc[i]` and `acc[j]` get the
/// other atom's mass times the quartic kernel. Branch-free: a candidate outside the
/// cutoff adds an exact zero (the hot loop of SPH decks pays no mispredictions).
#[inline(always)]
fn rho_block(inp: &RhoScalar, lo: usize, hi: usize, acc: &mut [f64]) {
    let RhoScalar {
        x,
        typ,
        qk,
        n1,
        mass,
        list,
    } = *inp;
    let nall = x.len().min(typ.len()).min(acc.len());
    for i in lo..hi.min(nall) {
        let xi = x[i];
        let ti = typ[i] as usize;
        let Some(row) = qk.get(ti * n1..(ti + 1) * n1) else {
            continue;
        };
        let Some(&mi) = mass.get(ti) else {
            continue;
        };
        let mut ai = 0.0;
        for e in list.neighbors(i) {
            let j = e.j as usize;
            if j >= nall {
                continue;
            }
            // SAFETY: j < nall <= x.len(), typ.len(), acc.len()
            let (xj, tj) = unsafe { (*x.get_unchecked(j), *typ.get_unchecked(j) as usize) };
            let (Some(t), Some(&mj)) = (row.get(tj), mass.get(tj)) else {
                continue;
            };
            let d = xi - (xj + list.shifts[e.shift as usize]);
            let rsq = d.x * d.x + d.y * d.y + d.z * d.z;
            let mut wf = 1.0 - rsq * t.ihsq;
            wf *= wf;
            wf *= wf;
            wf *= t.c;
            let wf = if rsq < t.cutsq { wf } else { 0.0 };
            ai += mj * wf;
            unsafe { *acc.get_unchecked_mut(j) += mi * wf };
        }
        acc[i] += ai;
    }
}

/// [`rho_block`] compiled for AVX2 (same arithmetic, no FMA contraction).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rho_block_avx2(inp: &RhoScalar, lo: usize, hi: usize, acc: &mut [f64]) {
    rho_block(inp, lo, hi, acc)
}

/// [`rho_block`] in the best build this CPU runs.
fn rho_block_best(inp: &RhoScalar, lo: usize, hi: usize, acc: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked just above)
        return unsafe { rho_block_avx2(inp, lo, hi, acc) };
    }
    rho_block(inp, lo, hi, acc)
}

/// The one set of density constants when every type pair and every type share them.
fn uniform(qk: &[RhoTab], n1: usize, mass: &[f64]) -> Option<super::sph_simd::RhoConst> {
    if n1 < 2 || mass.len() < n1 || qk.len() < n1 * n1 {
        return None;
    }
    let t0 = qk[n1 + 1];
    if !(t0.cutsq > 0.0) {
        return None;
    }
    for i in 1..n1 {
        if mass[i] != mass[1] {
            return None;
        }
        for j in 1..n1 {
            let t = qk[i * n1 + j];
            if (t.cutsq, t.ihsq, t.c) != (t0.cutsq, t0.ihsq, t0.c) {
                return None;
            }
        }
    }
    Some(super::sph_simd::RhoConst {
        cutsq: t0.cutsq,
        ihsq: t0.ihsq,
        c: t0.c,
        m: mass[1],
    })
}

impl PairSphRhosum {
    fn tables(&mut self, sim: &Sim) {
        let n = self.co.n;
        let dim = sim.domain.dimension;
        self.qk = vec![RhoTab::default(); (n + 1) * (n + 1)];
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
                self.qk[i * (n + 1) + j] = RhoTab {
                    cutsq: self.co.tab[i * (n + 1) + j].cutsq,
                    ihsq,
                    c,
                };
            }
        }
    }
}

impl Pair for PairSphRhosum {
    fn stability(&self, _sim: &Sim, info: &mut crate::engine::stability::Info) {
        let n = self.co.n.min(self.co.setflag.len().saturating_sub(1));
        for t in 1..=n {
            if self.co.setflag[t][t] && self.co.is_assigned(t, t) {
                info.summed.push(t);
            }
        }
    }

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
        {
            sim.neighbor.tight.neval = 0;
            // the density loop reorders each atom's entries in place (see TightList):
            // pointers to them, taken before the list is borrowed for reading
            let n = sim.neighbor.list.inum().min(nlocal);
            let out = super::sph_simd::available().then(|| {
                super::sph_simd::TightOut::new(&mut sim.neighbor.tight, &mut sim.neighbor.list, n)
            });
            let (x, typ, list) = (&sim.atoms.x, &sim.atoms.typ, &sim.neighbor.list);
            let (qk, n1) = (&self.qk[..], self.co.n + 1);
            if let Some(out) = out {
                use rayon::prelude::*;
                let xs = &mut self.xs;
                x.par_iter()
                    .with_min_len(4096)
                    .map(|p| [p.x, p.y, p.z, 0.0])
                    .collect_into_vec(xs);
                let shifts = super::sph_simd::padded_shifts(list);
                let uni = uniform(qk, n1, &mass);
                // per type pair [cutsq, 1/h², C', m_j] when the pairs differ
                let tab: Vec<[f64; 4]> = if uni.is_some() {
                    Vec::new()
                } else {
                    (0..n1 * n1)
                        .map(|k| {
                            let t = qk[k];
                            [
                                t.cutsq,
                                t.ihsq,
                                t.c,
                                mass.get(k % n1).copied().unwrap_or(0.0),
                            ]
                        })
                        .collect()
                };
                let tight = &mut sim.neighbor.tight;
                let inp = super::sph_simd::RhoIn {
                    xs,
                    list,
                    shifts: &shifts,
                    k: uni.unwrap_or(super::sph_simd::RhoConst {
                        cutsq: 0.0,
                        ihsq: 0.0,
                        c: 0.0,
                        m: 0.0,
                    }),
                    typed: uni.is_none().then_some(super::sph_simd::RhoTyped {
                        typ,
                        tab: &tab,
                        mass: &mass,
                        n1,
                    }),
                    tight: &out,
                };
                self.blocks.run(n, nlocal, &list.offsets, |lo, hi, acc| {
                    super::sph_simd::rho(&inp, lo, hi, acc);
                    [0.0; 6]
                });
                // the list holds every pair within the smallest cutoff of any type pair
                tight.neval = sim.force.neval;
                tight.cutsq = (1..n1)
                    .flat_map(|i| (1..n1).map(move |j| i * n1 + j))
                    .map(|k| qk[k].cutsq)
                    .fold(f64::INFINITY, f64::min);
            } else {
                let inp = RhoScalar {
                    x,
                    typ,
                    qk,
                    n1,
                    mass: &mass,
                    list,
                };
                self.blocks.run(n, nlocal, &list.offsets, |lo, hi, acc| {
                    rho_block_best(&inp, lo, hi, acc);
                    [0.0; 6]
                });
            }
        }
        let accs = self.blocks.bufs();
        let n = self.co.n;
        let active: Vec<bool> = (0..=n).map(|t| t > 0 && self.co.type_active(t)).collect();
        let dim = sim.domain.dimension;
        let cut = &self.co.cut;
        let a = &mut sim.atoms;
        use rayon::prelude::*;
        const RB: usize = 4096;
        a.rho[..nlocal]
            .par_chunks_mut(RB)
            .zip(a.typ[..nlocal].par_chunks(RB))
            .enumerate()
            .for_each(|(c, (rho, typ))| {
                let base = c * RB;
                for (o, (r, &t)) in rho.iter_mut().zip(typ).enumerate() {
                    let t = t as usize;
                    if !active[t] {
                        continue;
                    }
                    let h = cut[t][t];
                    let w0 = if dim == 3 {
                        quartic_c(3) / (h * h * h)
                    } else {
                        quartic_c(2) / (h * h)
                    };
                    let mut s = 0.0;
                    for acc in accs {
                        s += acc[base + o];
                    }
                    *r = mass[t] * w0 + s;
                }
            });
        Ok(())
    }
    fn list_requests(&self) -> Vec<super::ListRequest> {
        vec![super::ListRequest {
            name: "sph/rhosum".into(),
            full: true,
            skip: false,
            cut: false,
        }]
    }
    fn sub_style_mut(&mut self, name: &str) -> Option<&mut dyn Pair> {
        (name == self.style()).then_some(self as &mut dyn Pair)
    }
}
