//! Marsaglia's generator exactly as LAMMPS's `RanMars` seeds it (one warm-up draw), for
//! the `random()` and `normal()` formula functions. Checked against LAMMPS 22 Jul 2025:
//! `random(0,1,12345)` gives 0.869953095912933, then 0.0104259252548218.
//!
//! (`system::random::RanMars` currently warms up with 97 draws; once it matches LAMMPS
//! this copy can go.)

use crate::bail;
use crate::error::Result;

/// LAMMPS `RanMars`.
#[derive(Debug, Clone)]
pub struct Marsaglia {
    u: [f64; 98],
    i97: usize,
    j97: usize,
    c: f64,
    cd: f64,
    cm: f64,
    save: bool,
    second: f64,
}

impl Marsaglia {
    /// Seed must lie in 1..=900000000.
    pub fn new(seed: i64) -> Result<Marsaglia> {
        if seed <= 0 || seed > 900_000_000 {
            bail!("Invalid seed for Marsaglia random # generator");
        }
        let mut u = [0.0; 98];
        let ij = (seed - 1) / 30082;
        let kl = (seed - 1) - 30082 * ij;
        let mut i = (ij / 177) % 177 + 2;
        let mut j = ij % 177 + 2;
        let mut k = (kl / 169) % 178 + 1;
        let mut l = kl % 169;
        for slot in u.iter_mut().skip(1) {
            let mut s = 0.0;
            let mut t = 0.5;
            for _ in 0..24 {
                let m = ((i * j) % 179) * k % 179;
                i = j;
                j = k;
                k = m;
                l = (53 * l + 1) % 169;
                if (l * m) % 64 >= 32 {
                    s += t;
                }
                t *= 0.5;
            }
            *slot = s;
        }
        let mut r = Marsaglia {
            u,
            i97: 97,
            j97: 33,
            c: 362436.0 / 16777216.0,
            cd: 7654321.0 / 16777216.0,
            cm: 16777213.0 / 16777216.0,
            save: false,
            second: 0.0,
        };
        r.uniform();
        Ok(r)
    }

    /// Uniform deviate in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        let mut uni = self.u[self.i97] - self.u[self.j97];
        if uni < 0.0 {
            uni += 1.0;
        }
        self.u[self.i97] = uni;
        self.i97 -= 1;
        if self.i97 == 0 {
            self.i97 = 97;
        }
        self.j97 -= 1;
        if self.j97 == 0 {
            self.j97 = 97;
        }
        self.c -= self.cd;
        if self.c < 0.0 {
            self.c += self.cm;
        }
        uni -= self.c;
        if uni < 0.0 {
            uni += 1.0;
        }
        uni
    }

    /// Gaussian deviate (polar method, values used in pairs as LAMMPS does).
    pub fn gaussian(&mut self) -> f64 {
        if self.save {
            self.save = false;
            return self.second;
        }
        let (mut v1, mut v2, mut rsq);
        loop {
            v1 = 2.0 * self.uniform() - 1.0;
            v2 = 2.0 * self.uniform() - 1.0;
            rsq = v1 * v1 + v2 * v2;
            if rsq < 1.0 && rsq != 0.0 {
                break;
            }
        }
        let fac = (-2.0 * rsq.ln() / rsq).sqrt();
        self.second = v1 * fac;
        self.save = true;
        v2 * fac
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn matches_lammps() {
        let mut r = Marsaglia::new(12345).unwrap();
        assert_eq!(crate::util::fmt_g15(r.uniform()), "0.869953095912933");
        assert_eq!(crate::util::fmt_g15(r.uniform()), "0.0104259252548218");
        assert!(Marsaglia::new(0).is_err());
    }
}
