//! 1-2, 1-3 and 1-4 special neighbour lists from the bond topology (LAMMPS's
//! `Special::build`, serial), with its screen/log report.
//!
//! The lists are built on dense slot numbers (one per distinct atom ID: local atoms
//! by index, IDs of missing partners after them) in flat arrays, and deduplicated
//! with a stamp array, so that a loop of `delete_bonds ... special` between short
//! runs costs milliseconds; the result (order included) is that of LAMMPS's
//! per-level dedup and combine.

use crate::sim::Sim;
use std::collections::HashMap;
use std::time::Instant;

/// Lists of `u32` slots in one flat array (`off[i]..off[i + 1]` is list `i`).
struct Flat {
    off: Vec<usize>,
    data: Vec<u32>,
}

impl Flat {
    /// The lists with `count[i]` entries each, filled by `fill(push)` in the order
    /// of its `push(i, v)` calls (a second pass over the same loop as the count).
    fn build(count: &[usize], fill: impl FnOnce(&mut dyn FnMut(usize, u32))) -> Self {
        let mut off = Vec::with_capacity(count.len() + 1);
        let mut s = 0;
        off.push(0);
        for &c in count {
            s += c;
            off.push(s);
        }
        let mut data = vec![0u32; s];
        let mut cur: Vec<usize> = off[..count.len()].to_vec();
        fill(&mut |i, v| {
            data[cur[i]] = v;
            cur[i] += 1;
        });
        Flat { off, data }
    }

    fn get(&self, i: usize) -> &[u32] {
        &self.data[self.off[i]..self.off[i + 1]]
    }

    fn max_len(&self) -> usize {
        self.off.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0)
    }
}

/// The special lists and the counts that `Special::build` prints, a function of the
/// atom IDs (in storage order), each atom's bond partners, `newton_bond` and which of
/// the 1-3/1-4 levels are wanted. [`build`] keeps the last result with these inputs
/// (`Atoms::special_cache`): a loop of `delete_bonds ... special` that changed no
/// bond and no atom order then costs one comparison.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SpecialCache {
    tag: Vec<i64>,
    /// Bond partners of all atoms, one after the other (`off[i]..off[i + 1]`).
    partners: Vec<i64>,
    off: Vec<usize>,
    flags: [bool; 3],
    lists: Lists,
}

/// The result of one build.
#[derive(Debug, Clone, Default, PartialEq)]
struct Lists {
    special: Vec<Vec<i64>>,
    nspecial: Vec<[usize; 3]>,
    max12: usize,
    max13: Option<usize>,
    max14: Option<usize>,
    maxunique: usize,
}

impl SpecialCache {
    /// Whether the inputs of a build are those of this cache.
    fn matches(&self, a: &crate::system::Atoms, flags: [bool; 3]) -> bool {
        self.flags == flags
            && self.tag == a.tag
            && self.off.len() == a.bonds.len() + 1
            && a.bonds.iter().enumerate().all(|(i, bl)| {
                let p = &self.partners[self.off[i]..self.off[i + 1]];
                p.len() == bl.len() && p.iter().zip(bl).all(|(&t, b)| t == b.1)
            })
    }

    fn new(a: &crate::system::Atoms, flags: [bool; 3], lists: Lists) -> Self {
        let mut off = Vec::with_capacity(a.bonds.len() + 1);
        off.push(0);
        let mut partners = Vec::new();
        for bl in &a.bonds {
            partners.extend(bl.iter().map(|b| b.1));
            off.push(partners.len());
        }
        SpecialCache {
            tag: a.tag.clone(),
            partners,
            off,
            flags,
            lists,
        }
    }
}

/// Rebuild `sim.atoms.special`/`nspecial` from the bonds (turned-off bonds count, as
/// in LAMMPS) and print the `Finding 1-2 1-3 1-4 neighbors ...` block.
pub fn build(sim: &mut Sim) {
    let t0 = Instant::now();
    let lj = sim.force.special_lj;
    let coul = sim.force.special_coul;
    let g = |v: f64| format!("{:<8}", short(v));
    sim.message(&format!(
        "Finding 1-2 1-3 1-4 neighbors ...\n  special bond factors lj:    {} {} {}\n  special bond factors coul:  {} {} {}",
        g(lj[1]), g(lj[2]), g(lj[3]), g(coul[1]), g(coul[2]), g(coul[3])
    ));
    let all_one = |a: f64, b: f64| a == 1.0 && b == 1.0;
    let want13 = !(all_one(lj[2], coul[2]) && all_one(lj[3], coul[3]));
    let want14 = want13 && !all_one(lj[3], coul[3]);
    let flags = [sim.force.newton_bond, want13, want14];
    let cache = sim.atoms.special_cache.take();
    let cache = match cache {
        Some(c) if c.matches(&sim.atoms, flags) => c,
        _ => Box::new(SpecialCache::new(
            &sim.atoms,
            flags,
            lists(&sim.atoms, flags),
        )),
    };
    let l = &cache.lists;
    sim.message(&format!("{:>6} = max # of 1-2 neighbors", l.max12));
    if let Some(m) = l.max13 {
        sim.message(&format!("{m:>6} = max # of 1-3 neighbors"));
    }
    if let Some(m) = l.max14 {
        sim.message(&format!("{m:>6} = max # of 1-4 neighbors"));
    }
    let maxunique = l.maxunique;
    // LAMMPS: create_box/read_data already added the extra count to atom->maxspecial,
    // and the first build adds force->special_extra once more.
    let maxspecial = if sim.force.special_extra_used {
        sim.force.maxspecial.max(maxunique)
    } else {
        let extra = sim.atoms.extra_special_per_atom;
        sim.force.special_extra_used = true;
        (sim.force.maxspecial + extra).max(maxunique) + extra
    };
    sim.force.maxspecial = maxspecial;
    // fix bond/break and delete_atoms edit the lists in place: copy them back
    // unless they are still those of the cache
    if sim.atoms.special != l.special {
        sim.atoms.special.clone_from(&l.special);
    }
    if sim.atoms.nspecial != l.nspecial {
        sim.atoms.nspecial.clone_from(&l.nspecial);
    }
    sim.atoms.special_cache = Some(cache);
    sim.message(&format!("{maxspecial:>6} = max # of special neighbors"));
    sim.message(&format!(
        "  special bonds CPU = {:.3} seconds",
        t0.elapsed().as_secs_f64()
    ));
}

/// One build of the lists (`flags`: newton_bond, 1-3 wanted, 1-4 wanted).
fn lists(a: &crate::system::Atoms, flags: [bool; 3]) -> Lists {
    let [newton, want13, want14] = flags;
    let n = a.len();
    // slots: an ID's slot is the (last) local index holding it, the IDs of partners
    // that are not local get slots n, n+1, ... (`local(s)` is `s < n`)
    let mut slot_of: HashMap<i64, u32> = HashMap::with_capacity(n);
    for (i, &t) in a.tag.iter().enumerate() {
        slot_of.insert(t, i as u32);
    }
    let mut slot_tag: Vec<i64> = a.tag.clone();
    let me: Vec<u32> = a.tag.iter().map(|t| slot_of[t]).collect();
    let partner: Vec<Vec<u32>> = a
        .bonds
        .iter()
        .map(|bl| {
            bl.iter()
                .map(|&(_, p)| {
                    *slot_of.entry(p).or_insert_with(|| {
                        slot_tag.push(p);
                        (slot_tag.len() - 1) as u32
                    })
                })
                .collect()
        })
        .collect();
    let local = |s: u32| ((s as usize) < n).then_some(s as usize);

    // 1-2: with newton_bond a bond is stored once, so each partner gets the owner too
    let mut c12: Vec<usize> = partner.iter().map(|p| p.len()).collect();
    if newton {
        for p in &partner {
            for &s in p {
                if let Some(m) = local(s) {
                    c12[m] += 1;
                }
            }
        }
    }
    let onetwo = Flat::build(&c12, |push| {
        for i in 0..n {
            for &s in &partner[i] {
                push(i, s);
                if newton {
                    if let Some(m) = local(s) {
                        push(m, me[i]);
                    }
                }
            }
        }
    });
    let max12 = onetwo.max_len();
    let (mut max13, mut max14) = (None, None);

    // 1-3: the other 1-2 partners of each 1-2 partner's atom
    let mut onethree = Flat {
        off: vec![0; n + 1],
        data: Vec::new(),
    };
    // for 1-4: for each atom m, the atoms i (in order, with repeats) whose 1-3 list
    // holds m; m's 1-4 list is their 1-2 lists one after the other
    let mut inv14 = Flat {
        off: vec![0; n + 1],
        data: Vec::new(),
    };
    if want13 {
        let mut c13 = vec![0usize; n];
        for i in 0..n {
            let l = onetwo.get(i);
            for &s in l {
                if let Some(m) = local(s) {
                    c13[m] += l.len() - 1;
                }
            }
        }
        onethree = Flat::build(&c13, |push| {
            for i in 0..n {
                let l = onetwo.get(i);
                for (j, &sj) in l.iter().enumerate() {
                    let Some(m) = local(sj) else { continue };
                    for (k, &sk) in l.iter().enumerate() {
                        if j != k {
                            push(m, sk);
                        }
                    }
                }
            }
        });
        max13 = Some(onethree.max_len());
        if want14 {
            let mut cinv = vec![0usize; n];
            let mut c14 = vec![0usize; n];
            for i in 0..n {
                for &s in onethree.get(i) {
                    if let Some(m) = local(s) {
                        cinv[m] += 1;
                        c14[m] += onetwo.get(i).len();
                    }
                }
            }
            inv14 = Flat::build(&cinv, |push| {
                for i in 0..n {
                    for &s in onethree.get(i) {
                        if let Some(m) = local(s) {
                            push(m, i as u32);
                        }
                    }
                }
            });
            max14 = Some(c14.iter().copied().max().unwrap_or(0));
        }
    }

    // dedup each level (first occurrences, without the atom itself) and combine the
    // levels without repeats: one pass over the three levels with a stamp per slot
    // (in parallel over atoms: each atom's list is its own, with a stamp array per
    // thread, so the result does not depend on the thread count)
    use rayon::prelude::*;
    let nslots = slot_tag.len();
    let one = |stamp: &mut Vec<u32>, m: usize| {
        let mark = m as u32;
        stamp[me[m] as usize] = mark;
        let mut s: Vec<i64> = Vec::new();
        let mut add = |s: &mut Vec<i64>, l: &[u32]| {
            for &t in l {
                let st = &mut stamp[t as usize];
                if *st != mark {
                    *st = mark;
                    s.push(slot_tag[t as usize]);
                }
            }
        };
        add(&mut s, onetwo.get(m));
        let n1 = s.len();
        add(&mut s, onethree.get(m));
        let n2 = s.len();
        for &i in inv14.get(m) {
            add(&mut s, onetwo.get(i as usize));
        }
        let n3 = s.len();
        (s, [n1, n2, n3])
    };
    let (special, nspecial): (Vec<Vec<i64>>, Vec<[usize; 3]>) = (0..n)
        .into_par_iter()
        .with_min_len(1024)
        .map_init(|| vec![u32::MAX; nslots], |stamp, m| one(stamp, m))
        .unzip();
    let maxunique = nspecial.iter().map(|c| c[2]).max().unwrap_or(0);
    Lists {
        special,
        nspecial,
        max12,
        max13,
        max14,
        maxunique,
    }
}

/// A number as {fmt}'s `{}` prints a double: shortest round-trip digits, exponent form
/// (`5e-05`) below 1e-4 or from 1e16 up.
pub fn short(v: f64) -> String {
    if v == 0.0 {
        return if v.is_sign_negative() {
            "-0".into()
        } else {
            "0".into()
        };
    }
    if !v.is_finite() {
        return if v.is_nan() {
            "nan".into()
        } else if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    let e = format!("{v:e}");
    let (mant, exp) = e.split_once('e').unwrap_or((&e, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if (-4..16).contains(&exp) {
        format!("{v}")
    } else {
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{mant}e{sign}{:02}", exp.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{console::Console, Output};
    use crate::system::atoms::NewAtom;

    #[test]
    fn short_format() {
        assert_eq!(short(0.005), "0.005");
        assert_eq!(short(1e-8), "1e-08");
        assert_eq!(short(5e-5), "5e-05");
        assert_eq!(short(1e-4), "0.0001");
        assert_eq!(short(1.0), "1");
        assert_eq!(short(0.5), "0.5");
        assert_eq!(short(2e20), "2e+20");
    }

    /// LAMMPS's `Special::build` as written there: per-atom lists with repeats, then
    /// dedup of each level and combine (the reference for [`build`]).
    fn reference(sim: &Sim) -> (Vec<Vec<i64>>, Vec<[usize; 3]>) {
        use std::collections::HashSet;
        let a = &sim.atoms;
        let n = a.len();
        let index: HashMap<i64, usize> = a.tag.iter().enumerate().map(|(i, &t)| (t, i)).collect();
        let mut onetwo: Vec<Vec<i64>> = vec![Vec::new(); n];
        for i in 0..n {
            for &(_, p) in &a.bonds[i] {
                onetwo[i].push(p);
                if let Some(&m) = index.get(&p) {
                    onetwo[m].push(a.tag[i]);
                }
            }
        }
        let mut onethree: Vec<Vec<i64>> = vec![Vec::new(); n];
        for l in &onetwo {
            for (j, tj) in l.iter().enumerate() {
                let Some(&m) = index.get(tj) else { continue };
                for (k, &tk) in l.iter().enumerate() {
                    if j != k {
                        onethree[m].push(tk);
                    }
                }
            }
        }
        let mut onefour: Vec<Vec<i64>> = vec![Vec::new(); n];
        for i in 0..n {
            for tj in &onethree[i] {
                if let Some(&m) = index.get(tj) {
                    onefour[m].extend_from_slice(&onetwo[i]);
                }
            }
        }
        let mut special = Vec::new();
        let mut nspecial = Vec::new();
        for i in 0..n {
            let mut seen = HashSet::from([a.tag[i]]);
            let mut s = Vec::new();
            let mut ns = [0; 3];
            for (lvl, l) in [&onetwo[i], &onethree[i], &onefour[i]].iter().enumerate() {
                for &t in l.iter() {
                    if seen.insert(t) {
                        s.push(t);
                    }
                }
                ns[lvl] = s.len();
            }
            special.push(s);
            nspecial.push(ns);
        }
        (special, nspecial)
    }

    #[test]
    fn network_matches_reference() {
        // a dense random network on shuffled IDs, with partners that are not local
        let mut sim = Sim::new(Output::new(Console::silent()));
        sim.atoms.style.molecular = true;
        sim.force.special_lj = [1.0, 0.0, 0.5, 0.5];
        let n = 300usize;
        let tag = |i: usize| ((i * 97) % n) as i64 + 1;
        for i in 0..n {
            sim.atoms.push(NewAtom {
                tag: tag(i),
                typ: 1,
                ..Default::default()
            });
        }
        let mut r: u64 = 12345;
        for i in 0..n {
            for _ in 0..4 {
                r = r
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let p = (r >> 33) as usize % (n + 20) + 1;
                if p as i64 != tag(i) {
                    sim.atoms.bonds[i].push((1, p as i64));
                }
            }
        }
        let want = reference(&sim);
        build(&mut sim);
        assert_eq!(sim.atoms.special, want.0);
        assert_eq!(sim.atoms.nspecial, want.1);
        // the cached result: lists edited in place come back
        sim.atoms.special[3].clear();
        sim.atoms.nspecial[3] = [0; 3];
        build(&mut sim);
        assert_eq!(sim.atoms.special, want.0);
        assert_eq!(sim.atoms.nspecial, want.1);
        // a removed bond, and a new atom order, are new inputs
        let b = sim.atoms.bonds[7].pop();
        assert!(b.is_some());
        let want = reference(&sim);
        build(&mut sim);
        assert_eq!(sim.atoms.special, want.0);
        let order: Vec<usize> = (0..n).rev().collect();
        sim.atoms.permute(&order);
        let want = reference(&sim);
        build(&mut sim);
        assert_eq!(sim.atoms.special, want.0);
        assert_eq!(sim.atoms.nspecial, want.1);
    }

    #[test]
    fn chain_specials() {
        // chain 1-2-3-4-5
        let mut sim = Sim::new(Output::new(Console::silent()));
        sim.atoms.style.molecular = true;
        for t in 1..=5 {
            sim.atoms.push(NewAtom {
                tag: t,
                typ: 1,
                ..Default::default()
            });
        }
        for t in 1..5usize {
            sim.atoms.bonds[t - 1].push((1, t as i64 + 1));
        }
        build(&mut sim);
        assert_eq!(sim.atoms.special[0], vec![2, 3, 4]);
        assert_eq!(sim.atoms.nspecial[0], [1, 2, 3]);
        assert_eq!(sim.atoms.special[2], vec![2, 4, 1, 5]);
        assert_eq!(sim.atoms.nspecial[2], [2, 4, 4]);
        assert_eq!(sim.force.maxspecial, 4);
    }
}
