//! The engine: forces container, neighbour lists, the run loop. OWNER: engine helper.
//!
//! * [`force`]: the force field (pair, bond, special_bonds, newton) and tallies;
//! * [`neighbor`]: settings, rebuild decision, the lists;
//! * [`nlist`]: building the half pair list with periodic images;
//! * [`inner`]: the half list's pairs within the force cutoffs plus a small inner skin;
//! * [`special`]: 1-2/1-3/1-4 lists from the bond topology;
//! * [`sort`]: spatial sort of atom storage (LAMMPS's `Atom::sort`);
//! * [`build`]: wrap, box reset, lost atoms, sort, pair and bond lists (one rebuild);
//! * [`forces`]: one force evaluation (pair, then bonds);
//! * [`pairloop`]: the parallel half-list loop the pair styles run their kernels in;
//! * [`run`]: `run` setup and the Verlet loop;
//! * [`stability`]: time-step limits printed at run setup, the density monitor;
//! * [`timer`]: wall time per section of the loop;
//! * [`workers`]: the rayon workers kept polling for work through the time steps.

pub mod build;
pub mod comm;
pub mod force;
pub mod forces;
pub mod inner;
pub mod lmplist;
pub mod neighbor;
pub mod nlist;
pub mod pairloop;
pub mod run;
pub mod sort;
pub mod special;
pub mod stability;
#[cfg(test)]
mod tests;
pub mod timer;
pub mod workers;
