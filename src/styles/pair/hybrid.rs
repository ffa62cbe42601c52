//! `pair_style hybrid` and `hybrid/overlay` (semantics §4.8): sub-styles computed in
//! the order listed, each over its own type pairs only (`pair_coeff I J style args`,
//! `none` to exclude a pair). A name listed more than once is addressed as `name N`
//! in pair_coeff and `name:N` elsewhere (fix adapt).

use super::{coeff_status, factory, type_pairs, Pair, PairInit};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// Pair style hybrid or hybrid/overlay.
pub struct PairHybrid {
    overlay: bool,
    /// Sub-styles in listed order, with their names.
    styles: Vec<Box<dyn Pair>>,
    names: Vec<String>,
    /// The `:N` index of each sub-style (0 when its name is unique).
    multiple: Vec<usize>,
    n: usize,
    setflag: Vec<Vec<bool>>,
    /// Sub-styles assigned to each type pair (i <= j), in assignment order.
    map: Vec<Vec<Vec<usize>>>,
    /// Per sub-style: covers every type pair (no skip list), from the last init.
    covers_all: Vec<bool>,
    /// The only sub-style's list has the master cutoff for every type pair (`none`
    /// pairs included), from the last init.
    trimmed: bool,
    /// The sub-styles that run in one sweep ([`super::sph_fused`]), from the last init.
    fused: Option<super::sph_fused::Plan>,
    scratch: super::sph_fused::Scratch,
}

/// Factory for `hybrid`.
pub fn create_hybrid() -> Box<dyn Pair> {
    Box::new(PairHybrid::new(false))
}

/// Factory for `hybrid/overlay`.
pub fn create_overlay() -> Box<dyn Pair> {
    Box::new(PairHybrid::new(true))
}

impl PairHybrid {
    fn new(overlay: bool) -> Self {
        PairHybrid {
            overlay,
            styles: Vec::new(),
            names: Vec::new(),
            multiple: Vec::new(),
            n: 0,
            setflag: Vec::new(),
            map: Vec::new(),
            covers_all: Vec::new(),
            trimmed: false,
            fused: None,
            scratch: Default::default(),
        }
    }

    fn allocate(&mut self, n: usize) {
        if self.n != n || self.setflag.len() != n + 1 {
            self.n = n;
            self.setflag = vec![vec![false; n + 1]; n + 1];
            self.map = vec![vec![Vec::new(); n + 1]; n + 1];
        }
    }

    fn name(&self) -> &str {
        if self.overlay {
            "hybrid/overlay"
        } else {
            "hybrid"
        }
    }

    /// Run the sub-styles in listed order, or the fused sweep of [`Self::fused`]
    /// where it runs.
    fn compute_subs(&mut self, sim: &mut Sim) -> Result<()> {
        if let Some(plan) = self.fused {
            if self.compute_fused(sim, plan)? {
                return Ok(());
            }
        }
        for p in self.styles.iter_mut() {
            p.compute(sim)?;
        }
        Ok(())
    }

    /// The plan's sub-styles in one sweep ([`super::sph_fused::run`]; a sparse soft
    /// term, below [`super::sph_fused::SOFT_SHARE_MIN`], on its own after it), then
    /// their per-atom virial passes (the force style's in the sweep, where it ran
    /// there); false (nothing done) where the sweep does not run.
    fn compute_fused(&mut self, sim: &mut Sim, plan: super::sph_fused::Plan) -> Result<bool> {
        use super::sph_fused::Part;
        let styles = &self.styles;
        let part = |m: Option<usize>| m.and_then(|m| styles.get(m)?.fused_part());
        let force = match part(Some(plan.force)) {
            Some(Part::Tait(co)) => (co, false),
            Some(Part::Morris(co)) => (co, true),
            _ => return Ok(false),
        };
        let heat = match part(plan.heat) {
            Some(Part::Heat(co)) => Some(co),
            None if plan.heat.is_none() => None,
            _ => return Ok(false),
        };
        // soft in the sweep, or afterwards on its own skip list (a sparse soft term)
        let (soft, sep) = match part(plan.soft) {
            Some(Part::Soft { n, tab, share }) if share >= super::sph_fused::SOFT_SHARE_MIN => {
                (Some((n, tab)), false)
            }
            Some(Part::Soft { .. }) => (None, true),
            None if plan.soft.is_none() => (None, false),
            _ => return Ok(false),
        };
        let Some(swept) = super::sph_fused::run(sim, force, heat, soft, &mut self.scratch) else {
            return Ok(false);
        };
        if sep {
            if let Some(m) = plan.soft {
                self.styles[m].compute(sim)?;
            }
        }
        if sim.force.vflag_atom {
            for (m, p) in self.styles.iter_mut().enumerate() {
                // soft on its own skip list tallied its own; the force style's came
                // with the sweep when `swept.vatom`
                if !(sep && Some(m) == plan.soft) && !(swept.vatom && m == plan.force) {
                    p.vatom_pass(sim);
                }
            }
        }
        Ok(true)
    }

    /// Index of the sub-style called `name` (`name:N` or `name` + index `k`).
    fn find(&self, name: &str, k: Option<usize>) -> Option<usize> {
        let (base, idx) = match name.split_once(':') {
            Some((b, n)) => (b, n.parse::<usize>().ok()),
            None => (name, k),
        };
        (0..self.styles.len()).find(|&m| {
            self.names[m] == base && (self.multiple[m] == 0 || Some(self.multiple[m]) == idx)
        })
    }
}

impl Pair for PairHybrid {
    fn style(&self) -> &str {
        self.name()
    }

    fn settings(&mut self, sim: &Sim, args: &[String]) -> Result<()> {
        if args.is_empty() {
            bail!("Illegal pair_style command");
        }
        self.styles.clear();
        self.names.clear();
        self.multiple.clear();
        self.setflag.clear();
        self.map.clear();
        self.n = 0;
        let is_style = |w: &str| factory(w).is_some() && !w.starts_with("hybrid");
        let mut k = 0;
        while k < args.len() {
            let w = args[k].as_str();
            if w.starts_with("hybrid") {
                bail!("Pair style hybrid cannot have hybrid as a sub-style");
            }
            if w == "none" {
                bail!("Pair style hybrid cannot have none as a sub-style");
            }
            let Some(fac) = factory(w) else {
                bail!("Unrecognized pair style '{w}'");
            };
            let mut e = k + 1;
            while e < args.len() && !is_style(&args[e]) && args[e] != "none" {
                e += 1;
            }
            let mut p = fac();
            p.settings(sim, &args[k + 1..e])?;
            self.styles.push(p);
            self.names.push(w.to_string());
            k = e;
        }
        for m in 0..self.names.len() {
            let count = self.names.iter().filter(|n| **n == self.names[m]).count();
            self.multiple.push(if count > 1 {
                self.names[..=m]
                    .iter()
                    .filter(|n| **n == self.names[m])
                    .count()
            } else {
                0
            });
        }
        Ok(())
    }

    fn coeff(&mut self, sim: &Sim, args: &[String]) -> Result<()> {
        if args.len() < 3 {
            bail!("Incorrect args for pair coefficients");
        }
        self.allocate(sim.atoms.ntypes);
        let pairs = type_pairs(sim, &args[0], &args[1])?;
        let name = args[2].as_str();
        if name == "none" {
            if args.len() > 3 {
                bail!("Incorrect args for pair coefficients");
            }
            for (i, j) in pairs {
                self.map[i][j].clear();
                self.setflag[i][j] = true;
            }
            return Ok(());
        }
        // a repeated name takes its index as the next argument
        let mut rest = 3;
        let mut idx = None;
        if self.names.iter().filter(|n| *n == name).count() > 1 {
            let Some(w) = args.get(3) else {
                bail!("Pair coeff for hybrid has invalid style: {name}");
            };
            idx = w.parse::<usize>().ok();
            if idx.is_none() {
                bail!("Pair coeff for hybrid has invalid style: {name}");
            }
            rest = 4;
        }
        let Some(m) = self.find(name, idx) else {
            bail!("Pair coeff for hybrid has invalid style: {name}");
        };
        let mut sub: Vec<String> = vec![args[0].clone(), args[1].clone()];
        sub.extend_from_slice(&args[rest..]);
        self.styles[m].coeff(sim, &sub)?;
        for (i, j) in pairs {
            if self.overlay {
                if !self.map[i][j].contains(&m) {
                    self.map[i][j].push(m);
                }
            } else {
                self.map[i][j] = vec![m];
            }
            self.setflag[i][j] = true;
        }
        Ok(())
    }

    fn init(&mut self, sim: &Sim) -> Result<PairInit> {
        let n = sim.atoms.ntypes;
        self.allocate(n);
        if (1..=n).any(|i| !self.setflag[i][i]) {
            bail!("{}", coeff_status(&self.setflag, n));
        }
        let mut map = self.map.clone();
        let mut mixed = 0;
        for i in 1..=n {
            for j in i + 1..=n {
                if self.setflag[i][j] {
                    continue;
                }
                // mixing is possible only with one, identical style on i,i and j,j
                if map[i][i].len() == 1 && map[j][j].len() == 1 && map[i][i][0] == map[j][j][0] {
                    map[i][j] = vec![map[i][i][0]];
                    mixed += 1;
                } else {
                    bail!("{}", coeff_status(&self.setflag, n));
                }
            }
        }
        let mut cut = vec![vec![0.0f64; n + 1]; n + 1];
        self.covers_all = vec![true; self.styles.len()];
        for m in 0..self.styles.len() {
            let mut assigned = vec![vec![false; n + 1]; n + 1];
            let mut used = false;
            for i in 1..=n {
                for j in i..=n {
                    if map[i][j].contains(&m) {
                        assigned[i][j] = true;
                        assigned[j][i] = true;
                        used = true;
                    }
                }
            }
            // LAMMPS's skip rule (PairHybrid::init_style): a type pair given to no
            // sub-style (`none`) is not skipped when i,i and j,j both belong to this
            // sub-style alone
            let only_m = |k: usize| map[k][k].len() == 1 && map[k][k][0] == m;
            let kept = |i: usize, j: usize| {
                assigned[i][j] || (map[i][j].is_empty() && only_m(i) && only_m(j))
            };
            self.covers_all[m] = (1..=n).all(|i| (i..=n).all(|j| kept(i, j)));
            if !used {
                bail!("Pair hybrid sub-style {} is not used", self.names[m]);
            }
            let r = self.styles[m].init_sub(sim, &assigned)?;
            for i in 1..=n {
                for j in i..=n {
                    if assigned[i][j] {
                        let c = r.cut.get(i).and_then(|v| v.get(j)).copied().unwrap_or(0.0);
                        cut[i][j] = cut[i][j].max(c);
                        cut[j][i] = cut[i][j];
                    }
                }
            }
        }
        // A single sub-style's unskipped list is built with its largest cutoff for
        // every type pair (LAMMPS's trimmed request, `cut X` in the list info): the
        // `none` pairs are in it (the sub-style's cutoff table leaves them out)
        self.trimmed = self.styles.len() == 1 && self.covers_all[0];
        let parts: Vec<_> = self.styles.iter().map(|p| p.fused_part()).collect();
        self.fused = super::sph_fused::Plan::new(&parts);
        if self.trimmed {
            let cmax = cut.iter().flatten().copied().fold(0.0, f64::max);
            for row in cut.iter_mut().skip(1) {
                for c in row.iter_mut().skip(1) {
                    *c = cmax;
                }
            }
        }
        Ok(PairInit {
            cut,
            mixed: Some((mixed, n * n.saturating_sub(1) / 2)),
        })
    }

    fn mixed_line(&self) -> String {
        use super::sph_fused::Part;
        let all = self.names.join(" + ");
        let Some(plan) = self.fused.filter(|_| super::sph_simd::available()) else {
            // not one sweep: the sub-styles that run in mixed precision on their own
            let (mut m, mut d) = (Vec::new(), Vec::new());
            for (p, name) in self.styles.iter().zip(&self.names) {
                if p.runs_mixed() { &mut m } else { &mut d }.push(name.as_str());
            }
            let name = self.name();
            return if m.is_empty() {
                format!("rlmp: -sf mixed: pair {name} ({all}) runs in double precision")
            } else {
                format!(
                    "rlmp: pair {name} ({all}): {} in mixed precision (f32 lanes, f64 \
                     accumulation), {} in double precision",
                    m.join(" + "),
                    d.join(" + ")
                )
            };
        };
        let sparse = plan
            .soft
            .and_then(|m| match self.styles.get(m)?.fused_part() {
                Some(Part::Soft { share, .. }) if share < super::sph_fused::SOFT_SHARE_MIN => {
                    Some(self.names[m].clone())
                }
                _ => None,
            });
        let mut line = super::sph_fused::mixed_line(&format!("{} ({all})", self.name()));
        if let Some(name) = sparse {
            line.push_str(&format!(
                "; {name}, on its own skip list after the sweep, in double precision"
            ));
        }
        line
    }
    fn compute(&mut self, sim: &mut Sim) -> Result<()> {
        sim.neighbor.halffull = self.names.iter().any(|n| n == "sph/rhosum");
        let r = self.compute_subs(sim);
        sim.neighbor.halffull = false;
        r
    }

    fn reorder(&mut self, order: &[usize]) {
        for p in self.styles.iter_mut() {
            p.reorder(order);
        }
    }

    fn stability(&self, sim: &Sim, info: &mut crate::engine::stability::Info) {
        for p in &self.styles {
            p.stability(sim, info);
        }
    }

    fn reinit(&mut self, sim: &Sim) -> Result<()> {
        self.init(sim).map(|_| ())
    }

    fn list_requests(&self) -> Vec<super::ListRequest> {
        let mut v = Vec::new();
        for (m, p) in self.styles.iter().enumerate() {
            for mut r in p.list_requests() {
                r.skip = !self.covers_all.get(m).copied().unwrap_or(true);
                r.cut = self.trimmed;
                v.push(r);
            }
        }
        v
    }

    fn sub_style_mut(&mut self, name: &str) -> Option<&mut dyn Pair> {
        if name == self.name() {
            return Some(self as &mut dyn Pair);
        }
        let m = self.find(name, None)?;
        Some(self.styles[m].as_mut())
    }
}
