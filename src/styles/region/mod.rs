//! Region styles. One style, one file, registered by name in [`REGISTRY`].
//! OWNER: setup helper. Shared API: [`Regions::find`] and [`Region::matches`].

use crate::system::Vec3;

/// A geometric region. `matches` includes the region's `side in|out` setting.
pub trait Region: Send + Sync {
    /// True when `x` is in the region (inclusive test, side applied).
    fn matches(&self, x: &Vec3) -> bool;
    /// Bounding box `(lo, hi)` when the region is bounded (create_box needs it).
    fn bbox(&self) -> Option<(Vec3, Vec3)>;
}

/// Defined regions, by ID.
#[derive(Default)]
pub struct Regions {
    pub list: Vec<(String, std::sync::Arc<dyn Region>)>,
}

impl Regions {
    pub fn find(&self, id: &str) -> Option<std::sync::Arc<dyn Region>> {
        self.list
            .iter()
            .find(|(n, _)| n == id)
            .map(|(_, r)| r.clone())
    }
}

pub fn names() -> Vec<&'static str> {
    vec![]
}
