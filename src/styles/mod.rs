//! Styles: pair, bond, fix, compute and region, each registered by its LAMMPS name.
//! [`modify`] holds the defined fixes and computes and calls their hooks in definition
//! order.

pub mod bond;
pub mod compute;
pub mod fix;
pub mod modify;
pub mod pair;
pub mod region;
