//! `fix ID group bond/break Nevery bondtype Rmax [prob fraction seed]` (LAMMPS MC
//! package, `FixBondBreak`): every `Nevery` steps, at `post_integrate`, each atom of
//! the group picks its longest bond of type `bondtype` that is longer than `Rmax`
//! (both atoms in the group); a bond is broken when both of its atoms picked it (and,
//! with `prob`, when the uniform deviate of the atom with the smaller ID is below
//! `fraction`). The bond is removed from the atom that stores it (later bonds move up
//! one place), the partner leaves both 1-2 special lists, and every atom the break
//! touches (one of its atoms, or both IDs in its special list) gets its 1-3 and 1-4
//! lists rebuilt from the 1-2 lists, LAMMPS's `rebuild_special_one`. A break forces
//! a neighbour-list rebuild on the same step.
//!
//! `f_ID[1]`: bonds broken on the last check step; `f_ID[2]`: bonds broken since the
//! fix was defined (intensive: thermo does not normalise them). The fix keeps no
//! per-atom state between steps. LAMMPS writes no restart data for it (its counts and
//! random generator start afresh after read_restart, so its continuation with `prob`
//! < 1 draws other numbers); rlmp's restart file holds both counts and the RanMars
//! state, so a continuation breaks the same bonds as one uninterrupted run. Angles, dihedrals and impropers do not
//! exist in rlmp, so there is nothing to break besides bonds.

use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::random::RanMars;
use crate::util;

/// Breaks over-stretched bonds.
pub struct FixBondBreak {
    groupbit: u32,
    nevery: i64,
    btype: i32,
    cutsq: f64,
    fraction: f64,
    random: RanMars,
    /// Bonds broken on the last check step and since the fix was defined.
    breakcount: i64,
    breakcounttotal: i64,
}

/// Factory for `fix ID group bond/break Nevery bondtype Rmax [prob fraction seed]`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.len() < 3 {
        bail!("Illegal fix bond/break command: missing argument(s)");
    }
    let nevery = util::inumeric32(&args[0])?;
    if nevery <= 0 {
        bail!("Illegal fix bond/break command: Nevery must be > 0");
    }
    let btype = util::inumeric32(&args[1])?;
    let cutoff = util::numeric(&args[2])?;
    if btype < 1 || btype > sim.atoms.nbondtypes as i64 {
        bail!("Invalid bond type {btype} in fix bond/break command");
    }
    if cutoff < 0.0 {
        bail!("Illegal fix bond/break command: cutoff must be >= 0");
    }
    let mut fraction = 1.0;
    let mut seed = 12345;
    let mut i = 3;
    while i < args.len() {
        match args[i].as_str() {
            "prob" => {
                if i + 3 > args.len() {
                    bail!("Illegal fix bond/break prob command: missing argument(s)");
                }
                fraction = util::numeric(&args[i + 1])?;
                seed = util::inumeric32(&args[i + 2])?;
                if !(0.0..=1.0).contains(&fraction) {
                    bail!("Illegal fix bond/break prob value: {}", args[i + 1]);
                }
                if seed <= 0 {
                    bail!("Illegal fix bond/break seed value: {}", args[i + 2]);
                }
                i += 3;
            }
            kw => bail!("Unknown fix bond/break keyword: {kw}"),
        }
    }
    if !sim.atoms.style.molecular {
        bail!("Cannot use fix bond/break with non-molecular systems");
    }
    Ok(Box::new(FixBondBreak {
        groupbit: info.groupbit,
        nevery,
        btype: btype as i32,
        cutsq: cutoff * cutoff,
        fraction,
        random: RanMars::new(seed)?,
        breakcount: 0,
        breakcounttotal: 0,
    }))
}

/// LAMMPS's `FixBondBreak::dedup(nstart, nstop, copy)`: drop entries from `nstart`
/// on that occur earlier in the list, moving the last entry into the hole.
fn dedup(copy: &mut Vec<i64>, nstart: usize) {
    let mut nstop = copy.len();
    let mut m = nstart;
    while m < nstop {
        if copy[..m].contains(&copy[m]) {
            copy[m] = copy[nstop - 1];
            nstop -= 1;
        } else {
            m += 1;
        }
    }
    copy.truncate(nstop);
}

impl FixBondBreak {
    /// The check of one step; returns the number of bonds broken.
    fn check(&mut self, sim: &mut Sim) -> Result<i64> {
        let nlocal = sim.atoms.len();
        // forward_comm(): ghost positions of the current step
        let mut comm = std::mem::take(&mut sim.neighbor.comm);
        comm.forward(&sim.atoms, &sim.domain);
        sim.neighbor.comm = comm;
        let comm = &sim.neighbor.comm;
        let a = &sim.atoms;
        let nall = nlocal
            + if comm.nlocal == nlocal {
                comm.x.len()
            } else {
                0
            };
        // owner of an atom index (local or ghost)
        let owner = |k: usize| {
            if k < nlocal {
                k
            } else {
                comm.owner[k - nlocal]
            }
        };
        let pos = |k: usize| {
            if k < nlocal {
                a.x[k]
            } else {
                comm.x[k - nlocal]
            }
        };
        let newton = sim.force.newton_bond;
        let mut partner = vec![0i64; nall];
        let mut distsq = vec![0.0f64; nall];
        for b in &sim.neighbor.bondlist {
            let (i1, i2) = (b.i, b.j);
            if i2 >= nall {
                continue;
            }
            if a.mask[owner(i1)] & self.groupbit == 0 || a.mask[owner(i2)] & self.groupbit == 0 {
                continue;
            }
            if b.btype as i32 != self.btype {
                continue;
            }
            let rsq = (pos(i1) - pos(i2)).norm_squared();
            if rsq <= self.cutsq {
                continue;
            }
            if rsq > distsq[i1] {
                partner[i1] = a.tag[owner(i2)];
                distsq[i1] = rsq;
            }
            if rsq > distsq[i2] {
                partner[i2] = a.tag[owner(i1)];
                distsq[i2] = rsq;
            }
            // newton_bond off: LAMMPS's bond list holds a bond across a periodic
            // boundary twice (once per owner, no reverse comm); rlmp's holds it once,
            // so the other owner's entry is played here
            if !newton && i2 >= nlocal {
                let k = owner(i2);
                if rsq > distsq[k] {
                    partner[k] = a.tag[owner(i1)];
                    distsq[k] = rsq;
                }
            }
        }
        // reverse_comm of (partner, distsq), last swap first, as LAMMPS's unpack:
        // the ghost's pick wins when it is strictly longer
        if newton && nall > nlocal {
            for &(lo, hi) in comm.swaps.iter().rev() {
                for g in lo..hi {
                    let s = comm.src[g];
                    let (k, d) = (nlocal + g, distsq[nlocal + g]);
                    if d > distsq[s] {
                        partner[s] = partner[k];
                        distsq[s] = d;
                    }
                }
            }
        }
        partner.truncate(nlocal);
        // probability overlays distsq in LAMMPS: one deviate per local atom with a
        // partner, in storage order
        let mut prob = vec![0.0f64; nlocal];
        if self.fraction < 1.0 {
            for i in 0..nlocal {
                if partner[i] != 0 {
                    prob[i] = self.random.uniform();
                }
            }
        }
        let mut finalpartner = vec![0i64; nlocal];
        let mut nbreak = 0i64;
        for i in 0..nlocal {
            if partner[i] == 0 {
                continue;
            }
            let Some(j) = sim.atoms.index_of(partner[i]) else {
                continue;
            };
            let ti = sim.atoms.tag[i];
            if partner[j] != ti {
                continue;
            }
            if self.fraction < 1.0 {
                let p = if ti < sim.atoms.tag[j] {
                    prob[i]
                } else {
                    prob[j]
                };
                if p >= self.fraction {
                    continue;
                }
            }
            let a = &mut sim.atoms;
            if let Some(m) = a.bonds[i].iter().position(|b| b.1 == partner[i]) {
                a.bonds[i].remove(m);
            }
            // remove J from I's special list (the 1-2 part; LAMMPS shifts the whole
            // list down one place and shortens the three counts)
            let ns = a.nspecial[i];
            if ns[2] > 0 && ns[0] > 0 {
                let n1 = ns[0].min(a.special[i].len());
                let m = a.special[i][..n1]
                    .iter()
                    .position(|&t| t == partner[i])
                    .unwrap_or(n1);
                if m < a.special[i].len() {
                    a.special[i].remove(m);
                }
                a.nspecial[i] = [ns[0] - 1, ns[1].saturating_sub(1), ns[2] - 1];
            }
            finalpartner[i] = a.tag[j];
            finalpartner[j] = ti;
            if ti < a.tag[j] {
                nbreak += 1;
            }
        }
        if nbreak == 0 {
            return Ok(0);
        }
        // the broken bonds (each once, smaller ID first)
        let mut broken: Vec<(i64, i64)> = Vec::new();
        for i in 0..nlocal {
            let fp = finalpartner[i];
            if fp == 0 {
                continue;
            }
            let ti = sim.atoms.tag[i];
            match sim.atoms.index_of(fp) {
                Some(_) if ti >= fp => {}
                _ => broken.push((ti, fp)),
            }
        }
        self.update_topology(sim, &broken);
        Ok(nbreak)
    }

    /// LAMMPS's `update_topology`: rebuild the 1-3/1-4 lists of every atom a broken
    /// bond touches.
    fn update_topology(&self, sim: &mut Sim, broken: &[(i64, i64)]) {
        let a = &sim.atoms;
        let influenced: Vec<usize> = (0..a.len())
            .filter(|&i| {
                let sl = &a.special[i][..a.nspecial[i][2].min(a.special[i].len())];
                broken.iter().any(|&(id1, id2)| {
                    a.tag[i] == id1
                        || a.tag[i] == id2
                        || sl.iter().filter(|&&t| t == id1 || t == id2).count() == 2
                })
            })
            .collect();
        for m in influenced {
            self.rebuild_special_one(sim, m);
        }
    }

    /// LAMMPS's `rebuild_special_one(m)`: keep the 1-2 neighbours, then the 1-2
    /// neighbours of those (1-3) and of the 1-3 ones (1-4), without `m` itself,
    /// deduplicated LAMMPS's way.
    fn rebuild_special_one(&self, sim: &mut Sim, m: usize) {
        let a = &sim.atoms;
        let me = a.tag[m];
        let onetwo = |k: usize| &a.special[k][..a.nspecial[k][0].min(a.special[k].len())];
        let mut copy: Vec<i64> = onetwo(m).to_vec();
        let cn1 = copy.len();
        for i in 0..cn1 {
            if let Some(n) = a.index_of(copy[i]) {
                let add: Vec<i64> = onetwo(n).iter().copied().filter(|&t| t != me).collect();
                copy.extend(add);
            }
        }
        dedup(&mut copy, cn1);
        let cn2 = copy.len();
        for i in cn1..cn2 {
            if let Some(n) = a.index_of(copy[i]) {
                let add: Vec<i64> = onetwo(n).iter().copied().filter(|&t| t != me).collect();
                copy.extend(add);
            }
        }
        dedup(&mut copy, cn2);
        let cn3 = copy.len();
        sim.atoms.nspecial[m] = [cn1, cn2, cn3];
        sim.atoms.special[m] = copy;
    }
}

impl Fix for FixBondBreak {
    fn mask(&self) -> u32 {
        mask::POST_INTEGRATE
    }

    fn post_integrate(&mut self, sim: &mut Sim) -> Result<()> {
        if sim.update.ntimestep % self.nevery != 0 {
            return Ok(());
        }
        self.breakcount = self.check(sim)?;
        self.breakcounttotal += self.breakcount;
        if self.breakcount > 0 {
            // next_reneighbor = ntimestep: the lists reflect the new topology now
            sim.neighbor.force_rebuild_at = sim.update.ntimestep;
        }
        Ok(())
    }

    fn size_vector(&self) -> usize {
        2
    }

    fn compute_vector(&mut self, _sim: &mut Sim, i: usize) -> Result<f64> {
        Ok(if i == 0 {
            self.breakcount as f64
        } else {
            self.breakcounttotal as f64
        })
    }

    fn extensive(&self) -> bool {
        false
    }

    /// Restart (rlmp only; LAMMPS stores nothing): both counts, then the RanMars
    /// state (`RanMars::pack`).
    fn pack_global(&self, _sim: &Sim) -> Vec<f64> {
        let mut out = vec![self.breakcount as f64, self.breakcounttotal as f64];
        out.extend(self.random.pack());
        out
    }

    fn unpack_global(&mut self, _sim: &mut Sim, data: &[f64]) -> Result<()> {
        let count = |v: f64| (0.0..=9.0e15).contains(&v) && v.fract() == 0.0;
        if data.len() < 2 || !count(data[0]) || !count(data[1]) {
            bail!("Invalid fix bond/break state in restart file");
        }
        self.random = RanMars::unpack(&data[2..])?;
        self.breakcount = data[0] as i64;
        self.breakcounttotal = data[1] as i64;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::dedup;

    #[test]
    fn dedup_moves_last_into_hole() {
        let mut v = vec![1, 2, 3, 2, 4, 1, 5];
        dedup(&mut v, 2);
        // 3 stays; 2 (dup) <- 5; 5 stays; 4 stays; 1 (dup) dropped
        assert_eq!(v, vec![1, 2, 3, 5, 4]);
    }
}
