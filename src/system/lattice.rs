//! The `lattice` command's state (LAMMPS's `Lattice`). Default: `none 1.0`.
//! OWNER: setup helper (fills in styles, basis, orient, transforms).

use super::Vec3;

/// A lattice definition. `xlattice/ylattice/zlattice` are the "lattice units" scales used
/// by region, fix move, velocity, displace_atoms and create_atoms single.
#[derive(Debug, Clone)]
pub struct Lattice {
    pub style: String,
    pub scale: f64,
    pub xlattice: f64,
    pub ylattice: f64,
    pub zlattice: f64,
    /// Basis atoms in fractional cell coordinates.
    pub basis: Vec<Vec3>,
}

impl Default for Lattice {
    fn default() -> Self {
        Lattice {
            style: "none".into(),
            scale: 1.0,
            xlattice: 1.0,
            ylattice: 1.0,
            zlattice: 1.0,
            basis: Vec::new(),
        }
    }
}

impl Lattice {
    /// Lattice spacings as a vector.
    pub fn spacing(&self) -> Vec3 {
        Vec3::new(self.xlattice, self.ylattice, self.zlattice)
    }
}
