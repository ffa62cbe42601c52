//! The engine: forces container, neighbour lists, the run loop. OWNER: engine helper.

pub mod force;
pub mod neighbor;
