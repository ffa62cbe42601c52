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
/// and finite checks; half of it for the SPH integration): such a loop costs 1-2 ns
/// an atom, so a task is some 10-15 µs of work. Through the time steps the other
/// workers poll for work ([`crate::engine::workers`]), so a task starts within a
/// microsecond or so and the 12k-30k-atom scenes split these loops in two to four;
/// a sleeping worker (`OMP_WAIT_POLICY=passive`) takes tens of microseconds to
/// start, and the thread that split the loop then runs most of it itself.
pub const PAR_STREAM: usize = 8192;

/// Three-vector used for positions, velocities and forces.
pub type Vec3 = nalgebra::Vector3<f64>;
