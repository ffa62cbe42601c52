//! `pair_style soft Rc`: `E = A [1 + cos(π r/rc)]` (semantics §5.1), with geometric
//! mixing of A and `mix_distance` of rc, special_bonds lj weights, and the `a`
//! parameter for `fix adapt`.

use super::{mix_distance, type_pairs, Pair, PairInit};
use crate::bail;
use crate::engine::pairloop::{half_loop, Outputs, PairKernel, PairOut};
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use crate::util::numeric;
use std::f64::consts::PI;

/// Pair style soft.
#[derive(Debug, Default)]
pub struct PairSoft {
    cut_global: f64,
    n: usize,
    setflag: Vec<Vec<bool>>,
    prefactor: Vec<Vec<f64>>,
    cut: Vec<Vec<f64>>,
    assigned: Option<Vec<Vec<bool>>>,
    /// Flattened `(cutsq, prefactor, cut)` per type pair, built at init.
    tab: Vec<(f64, f64, f64)>,
    /// Some type pair has no soft interaction (cutoff 0: a hybrid sub-style's skip
    /// list, LAMMPS's `skip` request): the loop then runs over [`PairSoft::sub`].
    skipping: bool,
    /// The pairs of the neighbour list whose types interact, in list order; rebuilt
    /// when the list's [`crate::engine::neighbor::NeighList::stamp`] changes (a
    /// fluid around a small solid: a few % of the pairs).
    sub: crate::engine::neighbor::NeighList,
    /// The share of the list's pairs in [`PairSoft::sub`] (1 without a skip list),
    /// from the last rebuild.
    share: f64,
    /// Accumulators of the per-atom virial pass.
    vblocks: super::sph_common::Blocks<[f64; 6]>,
}

/// Factory for the registry.
pub fn create() -> Box<dyn Pair> {
    Box::new(PairSoft::default())
}

struct SoftKernel<'a> {
    n: usize,
    tab: &'a [(f64, f64, f64)],
    typ: &'a [i32],
    special_lj: [f64; 4],
}

impl SoftKernel<'_> {
    /// The pair's `fpair`, special factor, prefactor and `pi r / rc` (inside the
    /// cutoff): what [`PairKernel::pair`] and [`PairKernel::fpair`] share.
    #[inline(always)]
    fn terms(&self, i: usize, j: usize, s: u8, rsq: f64) -> Option<(f64, f64, f64, f64)> {
        let ti = self.typ[i] as usize;
        let tj = self.typ[j] as usize;
        let (cutsq, pre, cut) = self.tab[ti * (self.n + 1) + tj];
        if !(rsq < cutsq) {
            return None;
        }
        let factor = if s == 0 {
            1.0
        } else {
            self.special_lj[s as usize]
        };
        let r = rsq.sqrt();
        let arg = PI * r / cut;
        let fpair = if r > 0.0 {
            factor * pre * arg.sin() * PI / cut / r
        } else {
            0.0
        };
        Some((fpair, factor, pre, arg))
    }
}

impl PairKernel for SoftKernel<'_> {
    const FORCE: bool = true;
    const A: bool = false;
    const B: bool = false;
    #[inline(always)]
    fn pair(&self, i: usize, j: usize, _im: bool, s: u8, del: &Vec3, rsq: f64) -> Option<PairOut> {
        let (fpair, factor, pre, arg) = self.terms(i, j, s, rsq)?;
        Some(PairOut {
            f: del * fpair,
            fpair,
            e: factor * pre * (1.0 + arg.cos()),
            ..Default::default()
        })
    }
    #[inline(always)]
    fn fpair(&self, i: usize, j: usize, _im: bool, s: u8, _del: &Vec3, rsq: f64) -> Option<f64> {
        // `pair` without the energy
        self.terms(i, j, s, rsq).map(|t| t.0)
    }
}

impl PairSoft {
    /// The skip list: the entries of `list` whose type pair interacts (cutoff > 0),
    /// in list order, so the forces are summed as over the whole list.
    fn update_sub(&mut self, list: &crate::engine::neighbor::NeighList, typ: &[i32]) {
        if list.stamp != 0
            && self.sub.stamp == list.stamp
            && self.sub.offsets.len() == list.offsets.len()
        {
            return;
        }
        let n1 = self.n + 1;
        let tab = &self.tab;
        let sub = &mut self.sub;
        sub.offsets.clear();
        sub.entries.clear();
        sub.shifts.clear();
        sub.shifts.extend_from_slice(&list.shifts);
        sub.offsets.push(0);
        let interacts = |ti: usize, tj: usize| tab.get(ti * n1 + tj).is_some_and(|t| t.0 > 0.0);
        for i in 0..list.inum() {
            let ti = typ[i] as usize;
            if (1..n1).any(|tj| interacts(ti, tj)) {
                sub.entries.extend(
                    list.neighbors(i)
                        .iter()
                        .filter(|e| interacts(ti, typ[e.j as usize] as usize)),
                );
            }
            sub.offsets.push(sub.entries.len());
        }
        sub.stamp = list.stamp;
        // list.total(): a built list keeps its entries in segments, not in `entries`
        self.share = sub.entries.len() as f64 / list.total().max(1) as f64;
    }

    /// The list a pass runs over (the skip list when some type pair has no soft term)
    /// and the kernel.
    fn pass<'a>(
        &'a self,
        sim: &'a Sim,
    ) -> (&'a crate::engine::neighbor::NeighList, SoftKernel<'a>) {
        let list = if self.skipping {
            &self.sub
        } else {
            &sim.neighbor.list
        };
        let k = SoftKernel {
            n: self.n,
            tab: &self.tab,
            typ: &sim.atoms.typ,
            special_lj: sim.force.special_lj,
        };
        (list, k)
    }

    fn allocate(&mut self, n: usize) {
        if self.n != n || self.setflag.len() != n + 1 {
            self.n = n;
            self.setflag = vec![vec![false; n + 1]; n + 1];
            self.prefactor = vec![vec![0.0; n + 1]; n + 1];
            self.cut = vec![vec![0.0; n + 1]; n + 1];
        }
    }

    fn is_assigned(&self, i: usize, j: usize) -> bool {
        self.assigned.as_ref().map_or(true, |m| m[i][j])
    }

    /// `init_one` for every (assigned) pair: mixing, symmetric copies, table.
    fn init_pairs(&mut self, sim: &Sim) -> Result<PairInit> {
        let n = sim.atoms.ntypes;
        self.allocate(n);
        let mut out = vec![vec![0.0; n + 1]; n + 1];
        let mut mixed = 0;
        self.tab = vec![(0.0, 0.0, 0.0); (n + 1) * (n + 1)];
        // the coefficients may change what interacts: derive the skip list anew
        self.sub.stamp = 0;
        for i in 1..=n {
            for j in i..=n {
                if !self.is_assigned(i, j) {
                    continue;
                }
                if !self.setflag[i][j] {
                    self.prefactor[i][j] = (self.prefactor[i][i] * self.prefactor[j][j]).sqrt();
                    self.cut[i][j] = mix_distance(self.cut[i][i], self.cut[j][j]);
                    if i != j {
                        mixed += 1;
                    }
                }
                self.prefactor[j][i] = self.prefactor[i][j];
                self.cut[j][i] = self.cut[i][j];
                let c = self.cut[i][j];
                out[i][j] = c;
                out[j][i] = c;
                let t = (c * c, self.prefactor[i][j], c);
                self.tab[i * (n + 1) + j] = t;
                self.tab[j * (n + 1) + i] = t;
            }
        }
        self.skipping = (1..=n).any(|i| (1..=n).any(|j| !(self.tab[i * (n + 1) + j].0 > 0.0)));
        self.share = if self.skipping { 0.0 } else { 1.0 };
        Ok(PairInit {
            cut: out,
            mixed: Some((mixed, n * n.saturating_sub(1) / 2)),
        })
    }
}

impl Pair for PairSoft {
    fn style(&self) -> &str {
        "soft"
    }
    fn settings(&mut self, sim: &Sim, args: &[String]) -> Result<()> {
        if args.len() != 1 {
            bail!("Illegal pair_style command");
        }
        self.cut_global = numeric(&args[0])?;
        // reset the cutoffs of the pairs set so far
        let n = sim.atoms.ntypes;
        if self.setflag.len() == n + 1 {
            for i in 1..=n {
                for j in i..=n {
                    if self.setflag[i][j] {
                        self.cut[i][j] = self.cut_global;
                    }
                }
            }
        }
        Ok(())
    }
    fn coeff(&mut self, sim: &Sim, args: &[String]) -> Result<()> {
        if args.len() < 3 || args.len() > 4 {
            bail!("Incorrect args for pair coefficients");
        }
        self.allocate(sim.atoms.ntypes);
        let pairs = type_pairs(sim, &args[0], &args[1])?;
        let a = numeric(&args[2])?;
        let cut = if args.len() == 4 {
            numeric(&args[3])?
        } else {
            self.cut_global
        };
        for (i, j) in pairs {
            self.prefactor[i][j] = a;
            self.cut[i][j] = cut;
            self.setflag[i][j] = true;
        }
        Ok(())
    }
    fn init(&mut self, sim: &Sim) -> Result<PairInit> {
        let n = sim.atoms.ntypes;
        self.allocate(n);
        self.assigned = None;
        if (1..=n).any(|i| !self.setflag[i][i]) {
            bail!("{}", super::coeff_status(&self.setflag, n));
        }
        self.init_pairs(sim)
    }
    fn init_sub(&mut self, sim: &Sim, assigned: &[Vec<bool>]) -> Result<PairInit> {
        self.assigned = Some(assigned.to_vec());
        let mut r = self.init_pairs(sim)?;
        r.mixed = None;
        Ok(r)
    }
    fn compute(&mut self, sim: &mut Sim) -> Result<()> {
        if self.skipping {
            self.update_sub(&sim.neighbor.list, &sim.atoms.typ);
        }
        let mut f = std::mem::take(&mut sim.atoms.f);
        let t = {
            let (list, k) = self.pass(sim);
            half_loop(
                &sim.atoms.x,
                list,
                None,
                &k,
                Outputs {
                    f: &mut f,
                    a: &mut [],
                    b: &mut [],
                },
                sim.force.evflag,
            )
        };
        sim.atoms.f = f;
        super::sph_common::add_tallies(sim, &t);
        self.vatom_pass(sim);
        Ok(())
    }
    fn fused_part(&self) -> Option<super::sph_fused::Part<'_>> {
        Some(super::sph_fused::Part::Soft {
            n: self.n,
            tab: &self.tab,
            share: self.share,
        })
    }
    fn vatom_pass(&mut self, sim: &mut Sim) {
        if !sim.force.vflag_atom {
            return;
        }
        if self.skipping {
            self.update_sub(&sim.neighbor.list, &sim.atoms.typ);
        }
        let mut va = std::mem::take(&mut sim.force.vatom_pair);
        let mut vblocks = std::mem::take(&mut self.vblocks);
        let (list, k) = self.pass(sim);
        // without a skip list, over the in-cutoff pairs where they are known
        let (list, tight) = if self.skipping {
            (list, None)
        } else {
            let maxsq = self.tab.iter().map(|t| t.0).fold(0.0, f64::max);
            crate::engine::pairloop::vatom_pairs(sim, maxsq)
        };
        let need = crate::engine::pairloop::vatom_need(sim);
        crate::engine::pairloop::vatom_loop(
            &sim.atoms.x,
            list,
            tight,
            need,
            &k,
            &mut va,
            &mut vblocks,
        );
        self.vblocks = vblocks;
        sim.force.vatom_pair = va;
    }
    fn write_data(&self, sim: &Sim) -> Option<Vec<String>> {
        let n = sim.atoms.ntypes.min(self.n);
        Some(
            (1..=n)
                .map(|i| {
                    // LAMMPS's PairSoft::write_data: the prefactor only
                    format!(
                        "{} {}",
                        i,
                        crate::output::format::format_g(self.prefactor[i][i], 6, false)
                    )
                })
                .collect(),
        )
    }
    fn write_data_all(&self, sim: &Sim) -> Option<Vec<String>> {
        let n = sim.atoms.ntypes.min(self.n);
        let g = |x: f64| crate::output::format::format_g(x, 6, false);
        let mut out = Vec::new();
        for i in 1..=n {
            for j in i..=n {
                out.push(format!(
                    "{i} {j} {} {}",
                    g(self.prefactor[i][j]),
                    g(self.cut[i][j])
                ));
            }
        }
        Some(out)
    }
    fn has_param(&self, name: &str) -> bool {
        name == "a"
    }
    fn get_param(&self, name: &str, i: usize, j: usize) -> Option<f64> {
        if name != "a" {
            return None;
        }
        self.prefactor.get(i)?.get(j).copied()
    }
    fn set_param(&mut self, name: &str, i: usize, j: usize, value: f64) -> Result<()> {
        if name != "a" {
            bail!("Fix adapt pair style param {name} not supported");
        }
        if i > self.n || j > self.n {
            bail!("Fix adapt type pair range is not valid for pair soft");
        }
        self.prefactor[i][j] = value;
        Ok(())
    }
    fn reinit(&mut self, sim: &Sim) -> Result<()> {
        self.init_pairs(sim).map(|_| ())
    }
    fn sub_style_mut(&mut self, name: &str) -> Option<&mut dyn Pair> {
        (name == self.style()).then_some(self as &mut dyn Pair)
    }
}
