//! `fix ID group rigid/meso bodystyle [keywords]` (DPD-SMOOTH `FixRigidMeso`): rigid
//! bodies of SPH particles. The rigid/nve integrator of [`super::rigid`], which also
//! sets each body atom's `vest = 2 v − v_old` when it moves the atoms and advances
//! `rho` and `esph` by `dtf·drho`, `dtf·desph` in both half steps (not at run
//! setup: LAMMPS's `FixRigid::setup` calls the base class's non-virtual `set_v`).
//! Global array: 28 columns per
//! body (xcm, vcm, fcm, quat, omega, torque, inertia, angmom, image); no scalar.

use super::rigid::{FixRigid, Kind};
use super::{Fix, FixInfo};
use crate::error::Result;
use crate::sim::Sim;

/// Factory of `fix rigid/meso`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    Ok(Box::new(FixRigid::new(sim, info, args, Kind::Meso)?))
}
