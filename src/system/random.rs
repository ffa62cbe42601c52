//! LAMMPS's random number generators. OWNER: setup helper.
//!
//! [`RanPark`]: Park–Miller minimal standard (IA=16807, IM=2^31-1, Schrage IQ=127773,
//! IR=2836), with Marsaglia polar gaussians, as used by `velocity create`,
//! `create_atoms random` and `set type/fraction`. [`RanMars`]: Marsaglia's RNG used by
//! thermostats and other fixes.

use crate::bail;
use crate::error::Result;

const IA: i32 = 16807;
const IM: i32 = 2147483647;
const AM: f64 = 1.0 / IM as f64;
const IQ: i32 = 127773;
const IR: i32 = 2836;

/// Park–Miller generator with LAMMPS's exact arithmetic (`RanPark`).
#[derive(Debug, Clone)]
pub struct RanPark {
    seed: i32,
    /// The second value of the last polar pair, returned by the next `gaussian`.
    spare: Option<f64>,
}

impl RanPark {
    /// A generator seeded with `seed` (must be positive, as in LAMMPS).
    pub fn new(seed: i64) -> Result<RanPark> {
        if seed <= 0 || seed > i32::MAX as i64 {
            bail!("Invalid seed for Park random # generator");
        }
        Ok(RanPark {
            seed: seed as i32,
            spare: None,
        })
    }

    /// Uniform deviate in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        let k = self.seed / IQ;
        self.seed = IA.wrapping_mul(self.seed - k * IQ) - IR * k;
        if self.seed < 0 {
            self.seed += IM;
        }
        AM * self.seed as f64
    }

    /// Gaussian deviate with zero mean and unit variance (Marsaglia polar method, the
    /// second value of each pair is saved for the next call).
    pub fn gaussian(&mut self) -> f64 {
        polar_gaussian(self)
    }

    /// Reseed with a plain seed.
    pub fn reset_seed(&mut self, seed: i64) -> Result<()> {
        if seed <= 0 || seed > i32::MAX as i64 {
            bail!("Invalid seed for Park random # generator");
        }
        self.seed = seed as i32;
        self.spare = None;
        Ok(())
    }

    /// Reseed from a base seed and a coordinate triple (Jenkins one-at-a-time hash over
    /// the bytes of the int seed and the three doubles, as LAMMPS's
    /// `RanPark::reset(int, double*)`), then warm up with 5 draws.
    pub fn reset(&mut self, ibase: i32, coord: &[f64; 3]) {
        let mut hash: u32 = 0;
        let mut mix = |b: u8| {
            // `char` is signed on the reference platform: sign-extend each byte.
            hash = hash.wrapping_add(b as i8 as i32 as u32);
            hash = hash.wrapping_add(hash << 10);
            hash ^= hash >> 6;
        };
        for b in ibase.to_ne_bytes() {
            mix(b);
        }
        for c in coord {
            for b in c.to_ne_bytes() {
                mix(b);
            }
        }
        hash = hash.wrapping_add(hash << 3);
        hash ^= hash >> 11;
        hash = hash.wrapping_add(hash << 15);
        // LAMMPS keeps 27 bits (its mask is 0x7ffffff).
        self.seed = (hash & 0x7ffffff) as i32;
        if self.seed == 0 {
            self.seed = 1;
        }
        for _ in 0..5 {
            self.uniform();
        }
        self.spare = None;
    }

    /// Current internal state.
    pub fn state(&self) -> i32 {
        self.seed
    }

    /// The whole state as numbers, for a fix's `pack_global` (restart files): the
    /// generator continues exactly after [`RanPark::unpack`].
    pub fn pack(&self) -> Vec<f64> {
        match self.spare {
            Some(g) => vec![self.seed as f64, 1.0, g],
            None => vec![self.seed as f64, 0.0, 0.0],
        }
    }

    /// A generator from what [`RanPark::pack`] wrote (an error for anything else).
    pub fn unpack(data: &[f64]) -> Result<RanPark> {
        match data {
            [s, f, g] if *s >= 1.0 && *s <= i32::MAX as f64 && s.fract() == 0.0 => Ok(RanPark {
                seed: *s as i32,
                spare: (*f == 1.0).then_some(*g),
            }),
            _ => bail!("Invalid Park random # generator state in restart file"),
        }
    }
}

/// Marsaglia random number generator (LAMMPS's `RanMars`).
#[derive(Debug, Clone)]
pub struct RanMars {
    u: [f64; 98],
    i97: usize,
    j97: usize,
    c: f64,
    cd: f64,
    cm: f64,
    /// The second value of the last polar pair, returned by the next `gaussian`.
    spare: Option<f64>,
}

impl RanMars {
    /// The whole state as numbers (101 or 104 values), for a fix's `pack_global`
    /// (restart files): the generator continues exactly after [`RanMars::unpack`].
    pub fn pack(&self) -> Vec<f64> {
        let mut v = self.u.to_vec();
        v.extend([self.i97 as f64, self.j97 as f64, self.c, self.cd, self.cm]);
        match self.spare {
            Some(g) => v.extend([1.0, g]),
            None => v.extend([0.0, 0.0]),
        }
        v
    }

    /// A generator from what [`RanMars::pack`] wrote (an error for anything else).
    pub fn unpack(data: &[f64]) -> Result<RanMars> {
        let ok_index = |x: f64| x.fract() == 0.0 && (1.0..=97.0).contains(&x);
        if data.len() != 105 || !ok_index(data[98]) || !ok_index(data[99]) {
            bail!("Invalid Marsaglia random # generator state in restart file");
        }
        let mut u = [0.0; 98];
        u.copy_from_slice(&data[..98]);
        Ok(RanMars {
            u,
            i97: data[98] as usize,
            j97: data[99] as usize,
            c: data[100],
            cd: data[101],
            cm: data[102],
            spare: (data[103] == 1.0).then_some(data[104]),
        })
    }

    /// Seed must lie in 1..=900000000.
    pub fn new(seed: i64) -> Result<RanMars> {
        if seed <= 0 || seed > 900000000 {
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
            for _ in 1..=24 {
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
        let mut r = RanMars {
            u,
            i97: 97,
            j97: 33,
            c: 362436.0 / 16777216.0,
            cd: 7654321.0 / 16777216.0,
            cm: 16777213.0 / 16777216.0,
            spare: None,
        };
        // LAMMPS's constructor draws once to warm up.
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

    /// Gaussian deviate (polar method, pairs as in LAMMPS).
    pub fn gaussian(&mut self) -> f64 {
        polar_gaussian(self)
    }
}

/// A generator with a uniform deviate and a saved spare, for [`polar_gaussian`].
trait Polar {
    fn next_uniform(&mut self) -> f64;
    fn spare(&mut self) -> &mut Option<f64>;
}

impl Polar for RanPark {
    fn next_uniform(&mut self) -> f64 {
        self.uniform()
    }
    fn spare(&mut self) -> &mut Option<f64> {
        &mut self.spare
    }
}

impl Polar for RanMars {
    fn next_uniform(&mut self) -> f64 {
        self.uniform()
    }
    fn spare(&mut self) -> &mut Option<f64> {
        &mut self.spare
    }
}

/// Gaussian deviate with zero mean and unit variance by Marsaglia's polar method, as
/// LAMMPS draws it: each accepted pair (v1, v2) returns v2·fac and saves v1·fac for the
/// next call.
fn polar_gaussian<R: Polar>(r: &mut R) -> f64 {
    if let Some(v) = r.spare().take() {
        return v;
    }
    let (mut v1, mut v2, mut rsq);
    loop {
        v1 = 2.0 * r.next_uniform() - 1.0;
        v2 = 2.0 * r.next_uniform() - 1.0;
        rsq = v1 * v1 + v2 * v2;
        if rsq < 1.0 && rsq != 0.0 {
            break;
        }
    }
    let fac = (-2.0 * rsq.ln() / rsq).sqrt();
    *r.spare() = Some(v1 * fac);
    v2 * fac
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn park_miller_known_sequence() {
        // Minimal standard: from seed 1, the 10000th state is 1043618065.
        let mut r = RanPark::new(1).unwrap();
        for _ in 0..10000 {
            r.uniform();
        }
        assert_eq!(r.state(), 1043618065);
    }

    #[test]
    fn pack_unpack_continues_exactly() {
        let mut m = RanMars::new(4711).unwrap();
        m.uniform();
        m.gaussian();
        let mut m2 = RanMars::unpack(&m.pack()).unwrap();
        for _ in 0..200 {
            assert_eq!(m.gaussian().to_bits(), m2.gaussian().to_bits());
            assert_eq!(m.uniform().to_bits(), m2.uniform().to_bits());
        }
        let mut p = RanPark::new(99).unwrap();
        p.gaussian();
        let mut p2 = RanPark::unpack(&p.pack()).unwrap();
        for _ in 0..50 {
            assert_eq!(p.gaussian().to_bits(), p2.gaussian().to_bits());
        }
        assert!(RanMars::unpack(&[1.0; 10]).is_err());
        assert!(RanPark::unpack(&[0.0, 0.0, 0.0]).is_err());
    }

    #[test]
    fn gaussian_pairs_and_bad_seed() {
        let mut r = RanPark::new(12345).unwrap();
        let a = r.gaussian();
        let b = r.gaussian();
        assert!(a.is_finite() && b.is_finite() && a != b);
        assert!(RanPark::new(0).is_err());
        assert!(RanMars::new(0).is_err());
        let mut m = RanMars::new(5).unwrap();
        let u = m.uniform();
        assert!(u > 0.0 && u < 1.0);
    }

    #[test]
    fn reset_is_deterministic() {
        let mut a = RanPark::new(1).unwrap();
        let mut b = RanPark::new(7).unwrap();
        a.reset(42, &[0.5, 1.0, 2.0]);
        b.reset(42, &[0.5, 1.0, 2.0]);
        assert_eq!(a.uniform(), b.uniform());
    }

    #[test]
    fn marsaglia_matches_lammps() {
        // $(random(0,1,12345)) in lmp 22 Jul 2025 prints these with %.15g.
        let mut r = RanMars::new(12345).unwrap();
        assert_eq!(crate::util::fmt_g15(r.uniform()), "0.869953095912933");
        assert_eq!(crate::util::fmt_g15(r.uniform()), "0.0104259252548218");
        assert!(RanMars::new(0).is_err());
    }
}
