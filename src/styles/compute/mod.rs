//! Compute styles. One style, one file, registered by name in [`REGISTRY`].
//! OWNER: output helper (the trait is shared: extend it, don't break it).

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// What a compute is told about itself when it is created.
#[derive(Debug, Clone)]
pub struct ComputeInfo {
    pub id: String,
    pub style: String,
    pub group: usize,
    pub groupbit: u32,
}

/// A compute: global scalar, global vector and/or per-atom values, computed on demand.
#[allow(unused_variables)]
pub trait Compute: Send {
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        Ok(())
    }
    fn has_scalar(&self) -> bool {
        false
    }
    fn scalar(&mut self, sim: &mut Sim) -> Result<f64> {
        bail!("Compute does not compute a scalar")
    }
    fn size_vector(&self) -> usize {
        0
    }
    /// Element `i` (0-based) of the global vector.
    fn vector(&mut self, sim: &mut Sim, i: usize) -> Result<f64> {
        bail!("Compute does not compute a vector")
    }
    /// Whether scalar/vector are extensive (thermo norm divides them by N).
    fn extensive(&self) -> bool {
        false
    }
    /// Number of per-atom columns (0 none, 1 a per-atom vector, n an array).
    fn peratom_cols(&self) -> usize {
        0
    }
    /// Per-atom column `col` (0-based) for every local atom.
    fn peratom(&mut self, sim: &mut Sim, col: usize) -> Result<Vec<f64>> {
        bail!("Compute does not compute per-atom values")
    }
    /// Degrees-of-freedom based temperature computes report their dof here.
    fn dof(&self) -> f64 {
        0.0
    }
}

/// Creates a compute from the arguments after `compute ID group style`.
pub type ComputeFactory =
    fn(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>>;

/// Compute styles by LAMMPS name.
pub const REGISTRY: &[(&str, ComputeFactory)] = &[];

pub fn factory(style: &str) -> Option<ComputeFactory> {
    REGISTRY.iter().find(|(n, _)| *n == style).map(|(_, f)| *f)
}

pub fn names() -> Vec<&'static str> {
    REGISTRY.iter().map(|(n, _)| *n).collect()
}
