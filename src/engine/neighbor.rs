//! Neighbour lists and the rebuild decision. OWNER: engine helper.

#[derive(Default)]
pub struct Neighbor {}
