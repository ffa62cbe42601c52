//! The system state: units, box, atoms (structure of arrays), types, groups, topology,
//! lattice, and the time-stepping bookkeeping.

pub mod atoms;
pub mod domain;
pub mod groups;
pub mod lattice;
pub mod random;
pub mod units;
pub mod update;

pub use atoms::{AtomStyle, Atoms};
pub use domain::Domain;
pub use groups::Groups;
pub use lattice::Lattice;
pub use units::Units;
pub use update::Update;

/// Three-vector used for positions, velocities and forces.
pub type Vec3 = nalgebra::Vector3<f64>;
