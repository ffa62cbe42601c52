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

/// Atoms per rayon task of a streaming per-atom loop (clearing forces, the rebuild
/// and finite checks): such a loop costs 1-2 ns an atom, so below this a task would
/// cost less than waking a second thread for it (tens of microseconds), and the
/// 12k-30k-atom scenes run these loops on one thread without a join.
pub const PAR_STREAM: usize = 32768;

/// Three-vector used for positions, velocities and forces.
pub type Vec3 = nalgebra::Vector3<f64>;
