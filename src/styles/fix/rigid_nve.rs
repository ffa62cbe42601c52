//! `fix ID group rigid/nve bodystyle [keywords]` (LAMMPS `FixRigidNVE`, i.e.
//! `FixRigidNH` without thermostat or barostat): rigid bodies integrated with Miller
//! et al.'s symplectic NO_SQUISH rotation. The body code is [`super::rigid`]'s; the
//! global scalar (the NH conserved quantity) is not provided.

use super::rigid::{FixRigid, Kind};
use super::{Fix, FixInfo};
use crate::error::Result;
use crate::sim::Sim;

/// Factory of `fix rigid/nve`.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    Ok(Box::new(FixRigid::new(sim, info, args, Kind::Nve)?))
}
