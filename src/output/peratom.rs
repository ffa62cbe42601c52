//! Per-atom attributes by their LAMMPS names (`id type mol mass x y z xs xu ix vx fx ...`,
//! and the SPH fields), shared by `dump custom`, `compute property/atom` and
//! `compute reduce`.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// A per-atom attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Attr {
    Id,
    Mol,
    Proc,
    ProcP1,
    Type,
    Mass,
    X,
    Y,
    Z,
    Xs,
    Ys,
    Zs,
    Xu,
    Yu,
    Zu,
    Xsu,
    Ysu,
    Zsu,
    Ix,
    Iy,
    Iz,
    Vx,
    Vy,
    Vz,
    Fx,
    Fy,
    Fz,
    Rho,
    Drho,
    Esph,
    Desph,
    Cv,
}

impl Attr {
    /// The attribute called `name`, if there is one.
    pub fn parse(name: &str) -> Option<Attr> {
        use Attr::*;
        Some(match name {
            "id" => Id,
            "mol" => Mol,
            "proc" => Proc,
            "procp1" => ProcP1,
            "type" => Type,
            "mass" => Mass,
            "x" => X,
            "y" => Y,
            "z" => Z,
            "xs" => Xs,
            "ys" => Ys,
            "zs" => Zs,
            "xu" => Xu,
            "yu" => Yu,
            "zu" => Zu,
            "xsu" => Xsu,
            "ysu" => Ysu,
            "zsu" => Zsu,
            "ix" => Ix,
            "iy" => Iy,
            "iz" => Iz,
            "vx" => Vx,
            "vy" => Vy,
            "vz" => Vz,
            "fx" => Fx,
            "fy" => Fy,
            "fz" => Fz,
            "rho" => Rho,
            "drho" => Drho,
            "esph" => Esph,
            "desph" => Desph,
            "cv" => Cv,
            _ => return None,
        })
    }

    /// Integer-valued attributes (dumped with `%d`).
    pub fn is_int(self) -> bool {
        use Attr::*;
        matches!(self, Id | Mol | Proc | ProcP1 | Type | Ix | Iy | Iz)
    }

    /// The SPH fields (rho drho esph desph cv): compute property/atom only.
    pub fn is_sph(self) -> bool {
        use Attr::*;
        matches!(self, Rho | Drho | Esph | Desph | Cv)
    }

    /// Check that the current atom style stores this attribute.
    pub fn check(self, sim: &Sim) -> Result<()> {
        use Attr::*;
        let ok = match self {
            Mol => sim.atoms.style.molecular,
            Rho | Drho | Esph | Desph | Cv => sim.atoms.style.sph,
            _ => true,
        };
        if !ok {
            bail!("Dumping an atom property that isn't allocated");
        }
        Ok(())
    }

    /// Value of the attribute for local atom `i` (storage index).
    pub fn value(self, sim: &Sim, i: usize) -> f64 {
        use Attr::*;
        let a = &sim.atoms;
        let d = &sim.domain;
        let lo = d.boxlo;
        let prd = d.prd();
        let get = |v: &Vec<f64>| v.get(i).copied().unwrap_or(0.0);
        match self {
            Id => a.tag[i] as f64,
            Mol => a.molecule.get(i).copied().unwrap_or(0) as f64,
            Proc => 0.0,
            ProcP1 => 1.0,
            Type => a.typ[i] as f64,
            Mass => a.mass_of(i),
            X => a.x[i].x,
            Y => a.x[i].y,
            Z => a.x[i].z,
            Xs => (a.x[i].x - lo.x) * (1.0 / prd.x),
            Ys => (a.x[i].y - lo.y) * (1.0 / prd.y),
            Zs => (a.x[i].z - lo.z) * (1.0 / prd.z),
            Xu => a.x[i].x + a.image[i][0] as f64 * prd.x,
            Yu => a.x[i].y + a.image[i][1] as f64 * prd.y,
            Zu => a.x[i].z + a.image[i][2] as f64 * prd.z,
            Xsu => (a.x[i].x - lo.x) * (1.0 / prd.x) + a.image[i][0] as f64,
            Ysu => (a.x[i].y - lo.y) * (1.0 / prd.y) + a.image[i][1] as f64,
            Zsu => (a.x[i].z - lo.z) * (1.0 / prd.z) + a.image[i][2] as f64,
            Ix => a.image[i][0] as f64,
            Iy => a.image[i][1] as f64,
            Iz => a.image[i][2] as f64,
            Vx => a.v[i].x,
            Vy => a.v[i].y,
            Vz => a.v[i].z,
            Fx => a.f[i].x,
            Fy => a.f[i].y,
            Fz => a.f[i].z,
            Rho => get(&a.rho),
            Drho => get(&a.drho),
            Esph => get(&a.esph),
            Desph => get(&a.desph),
            Cv => get(&a.cv),
        }
    }

    /// The attribute for every local atom.
    pub fn column(self, sim: &Sim) -> Vec<f64> {
        (0..sim.atoms.len()).map(|i| self.value(sim, i)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn names() {
        assert_eq!(Attr::parse("xu"), Some(Attr::Xu));
        assert!(Attr::parse("id").unwrap().is_int());
        assert!(!Attr::parse("vx").unwrap().is_int());
        assert_eq!(Attr::parse("bogus"), None);
    }
}
