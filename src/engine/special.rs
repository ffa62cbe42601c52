//! 1-2, 1-3 and 1-4 special neighbour lists from the bond topology (LAMMPS's
//! `Special::build`, serial), with its screen/log report.

use crate::sim::Sim;
use std::collections::{HashMap, HashSet};
use std::time::Instant;

/// Remove duplicates (and `me`) from a list, keeping first occurrences in order.
fn dedup(list: &mut Vec<i64>, me: i64) {
    let mut seen = HashSet::with_capacity(list.len());
    seen.insert(me);
    list.retain(|t| seen.insert(*t));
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
    let n = sim.atoms.len();
    let tag = sim.atoms.tag.clone();
    let index: HashMap<i64, usize> = tag.iter().enumerate().map(|(i, &t)| (t, i)).collect();

    // 1-2
    let mut onetwo: Vec<Vec<i64>> = vec![Vec::new(); n];
    if sim.force.newton_bond {
        for i in 0..n {
            for &(_, partner) in &sim.atoms.bonds[i] {
                onetwo[i].push(partner);
                if let Some(&m) = index.get(&partner) {
                    onetwo[m].push(tag[i]);
                }
            }
        }
    } else {
        for i in 0..n {
            onetwo[i] = sim.atoms.bonds[i].iter().map(|b| b.1).collect();
        }
    }
    let max12 = onetwo.iter().map(|l| l.len()).max().unwrap_or(0);
    sim.message(&format!("{max12:>6} = max # of 1-2 neighbors"));

    let mut onethree: Vec<Vec<i64>> = vec![Vec::new(); n];
    let mut onefour: Vec<Vec<i64>> = vec![Vec::new(); n];
    let all_one = |a: f64, b: f64| a == 1.0 && b == 1.0;
    if !(all_one(lj[2], coul[2]) && all_one(lj[3], coul[3])) {
        for i in 0..n {
            let l = &onetwo[i];
            for (j, &tj) in l.iter().enumerate() {
                let Some(&m) = index.get(&tj) else { continue };
                for (k, &tk) in l.iter().enumerate() {
                    if j != k {
                        onethree[m].push(tk);
                    }
                }
            }
        }
        let max13 = onethree.iter().map(|l| l.len()).max().unwrap_or(0);
        sim.message(&format!("{max13:>6} = max # of 1-3 neighbors"));
        if !all_one(lj[3], coul[3]) {
            for i in 0..n {
                for &tj in &onethree[i] {
                    let Some(&m) = index.get(&tj) else { continue };
                    onefour[m].extend_from_slice(&onetwo[i]);
                }
            }
            let max14 = onefour.iter().map(|l| l.len()).max().unwrap_or(0);
            sim.message(&format!("{max14:>6} = max # of 1-4 neighbors"));
        }
    }
    for i in 0..n {
        dedup(&mut onetwo[i], tag[i]);
        dedup(&mut onethree[i], tag[i]);
        dedup(&mut onefour[i], tag[i]);
    }
    // combine
    let mut maxunique = 0;
    let mut special = Vec::with_capacity(n);
    let mut nspecial = Vec::with_capacity(n);
    for i in 0..n {
        let mut seen: HashSet<i64> = HashSet::new();
        seen.insert(tag[i]);
        let mut s = Vec::new();
        let mut ns = [0usize; 3];
        for (lvl, l) in [&onetwo[i], &onethree[i], &onefour[i]].iter().enumerate() {
            for &t in l.iter() {
                if seen.insert(t) {
                    s.push(t);
                }
            }
            ns[lvl] = s.len();
        }
        maxunique = maxunique.max(s.len());
        special.push(s);
        nspecial.push(ns);
    }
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
    sim.atoms.special = special;
    sim.atoms.nspecial = nspecial;
    sim.message(&format!("{maxspecial:>6} = max # of special neighbors"));
    sim.message(&format!(
        "  special bonds CPU = {:.3} seconds",
        t0.elapsed().as_secs_f64()
    ));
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
