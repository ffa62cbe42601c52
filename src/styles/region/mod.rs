//! Region styles. One style, one file, registered by name in [`REGISTRY`].
//! OWNER: setup helper. Shared API: [`Regions::find`] and [`Region::matches`].
//!
//! Every style parses its own geometry; [`Options`] handles the keywords LAMMPS's
//! `Region` base class accepts after it (`side`, `units`; `move`, `rotate` and `open`
//! are rejected as unsupported).

pub mod block;
pub mod cone;
pub mod cylinder;
pub mod intersect;
pub mod plane;
pub mod prism;
pub mod sphere;
pub mod union;

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::Vec3;
use std::sync::Arc;

/// LAMMPS's `BIG` used for `INF` region bounds.
pub const BIG: f64 = 1.0e20;

/// A geometric region. `matches` includes the region's `side in|out` setting.
pub trait Region: Send + Sync {
    /// True when `x` is in the region (inclusive test, side applied).
    fn matches(&self, x: &Vec3) -> bool;
    /// Bounding box `(lo, hi)` when the region is bounded (create_box needs it).
    fn bbox(&self) -> Option<(Vec3, Vec3)>;
    /// The style name (`block`, `sphere`, ...).
    fn style(&self) -> &str {
        ""
    }
}

/// Defined regions, by ID.
#[derive(Default)]
pub struct Regions {
    pub list: Vec<(String, std::sync::Arc<dyn Region>)>,
}

impl Regions {
    /// The region with this ID.
    pub fn find(&self, id: &str) -> Option<std::sync::Arc<dyn Region>> {
        self.list
            .iter()
            .find(|(n, _)| n == id)
            .map(|(_, r)| r.clone())
    }

    /// Add a region; LAMMPS refuses to reuse an ID.
    pub fn add(&mut self, id: &str, r: Arc<dyn Region>) -> Result<()> {
        if self.find(id).is_some() {
            bail!("Reuse of region ID {id}");
        }
        self.list.push((id.to_string(), r));
        Ok(())
    }

    /// Remove a region (`region ID delete`).
    pub fn delete(&mut self, id: &str) -> Result<()> {
        match self.list.iter().position(|(n, _)| n == id) {
            Some(k) => {
                self.list.remove(k);
                Ok(())
            }
            None => bail!("Delete region {id} does not exist"),
        }
    }
}

/// Keywords common to all region styles.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// `side in` (true) or `side out`.
    pub interior: bool,
    /// Lattice scale factors (1 with `units box`).
    pub scale: Vec3,
}

impl Options {
    /// Parse the keywords after a style's own arguments.
    pub fn parse(sim: &Sim, args: &[String]) -> Result<Options> {
        let mut interior = true;
        let mut lattice_units = true;
        let mut i = 0;
        while i < args.len() {
            let kw = args[i].as_str();
            match kw {
                "side" | "units" | "open" | "move" | "rotate" if i + 1 >= args.len() => {
                    bail!("Illegal region command: missing argument(s)")
                }
                "side" => {
                    interior = match args[i + 1].as_str() {
                        "in" => true,
                        "out" => false,
                        o => bail!("Unknown region side keyword: {o}"),
                    };
                    i += 2;
                }
                "units" => {
                    lattice_units = match args[i + 1].as_str() {
                        "box" => false,
                        "lattice" => true,
                        o => bail!("Unknown region units keyword: {o}"),
                    };
                    i += 2;
                }
                "move" | "rotate" | "open" => {
                    bail!("Region keyword {kw} is not supported by rlmp")
                }
                _ => bail!("Illegal region command: unknown keyword {kw}"),
            }
        }
        let scale = if lattice_units {
            sim.lattice.spacing()
        } else {
            Vec3::new(1.0, 1.0, 1.0)
        };
        Ok(Options { interior, scale })
    }

    /// Apply `side`: LAMMPS's `!(inside ^ interior)`.
    #[inline]
    pub fn side(&self, inside: bool) -> bool {
        inside == self.interior
    }
}

/// Parse one bound that may be `INF` or `EDGE` (dimension `d`, upper face when `upper`).
pub fn bound(sim: &Sim, s: &str, d: usize, upper: bool, scale: f64, what: &str) -> Result<f64> {
    match s {
        "INF" | "EDGE" => {
            if !sim.domain.box_exist {
                bail!("Cannot use region INF or EDGE when box does not exist");
            }
            Ok(match (s, upper) {
                ("INF", false) => -BIG,
                ("INF", true) => BIG,
                (_, false) => sim.domain.boxlo[d],
                (_, true) => sim.domain.boxhi[d],
            })
        }
        _ => {
            let _ = what;
            Ok(scale * crate::util::numeric(s)?)
        }
    }
}

/// Axis letter to dimension index.
pub fn axis(s: &str, what: &str) -> Result<usize> {
    match s {
        "x" => Ok(0),
        "y" => Ok(1),
        "z" => Ok(2),
        _ => bail!("Illegal region {what} axis: {s}"),
    }
}

/// Creates a region from the arguments after `region ID style`.
pub type RegionFactory = fn(sim: &Sim, args: &[String]) -> Result<Arc<dyn Region>>;

/// Region styles by LAMMPS name.
pub const REGISTRY: &[(&str, RegionFactory)] = &[
    ("block", block::create),
    ("cone", cone::create),
    ("cylinder", cylinder::create),
    ("intersect", intersect::create),
    ("plane", plane::create),
    ("prism", prism::create),
    ("sphere", sphere::create),
    ("union", union::create),
];

/// Look up a region style.
pub fn factory(style: &str) -> Option<RegionFactory> {
    REGISTRY.iter().find(|(n, _)| *n == style).map(|(_, f)| *f)
}

/// Names of all region styles, for `-help`.
pub fn names() -> Vec<&'static str> {
    REGISTRY.iter().map(|(n, _)| *n).collect()
}

/// Check that a style got at least `n` geometry arguments.
pub fn need(args: &[String], n: usize, style: &str) -> Result<()> {
    if args.len() < n {
        let _ = style;
        bail!("Illegal region command: missing argument(s)");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::output::{console::Console, Output};
    use crate::sim::Sim;
    use crate::system::Vec3;

    fn region(sim: &mut Sim, line: &str) {
        let w: Vec<String> = line.split_whitespace().map(String::from).collect();
        crate::commands::setup::region::command(sim, &w).unwrap();
    }

    #[test]
    fn side_union_intersect_and_lattice_units() {
        let mut sim = Sim::new(Output::new(Console::silent()));
        sim.lattice =
            crate::system::Lattice::from_args(&["sc".into(), "2".into()], 3, false).unwrap();
        region(&mut sim, "a block 0 1 0 1 0 1");
        region(&mut sim, "b sphere 0 0 0 1 units box side out");
        region(&mut sim, "u union 2 a b");
        region(&mut sim, "i intersect 2 a b");
        region(&mut sim, "c cylinder z 0 0 1 -1e9 1e9 units box");
        let a = sim.regions.find("a").unwrap();
        assert!(a.matches(&Vec3::new(2.0, 2.0, 2.0)));
        assert!(!a.matches(&Vec3::new(2.1, 0.0, 0.0)));
        assert_eq!(a.bbox().unwrap().1, Vec3::new(2.0, 2.0, 2.0));
        let i = sim.regions.find("i").unwrap();
        assert!(i.matches(&Vec3::new(1.5, 1.5, 0.0)));
        assert!(!i.matches(&Vec3::new(0.5, 0.0, 0.0)));
        let u = sim.regions.find("u").unwrap();
        assert!(u.matches(&Vec3::new(5.0, 5.0, 5.0)));
        assert!(u.bbox().is_none());
        let c = sim.regions.find("c").unwrap();
        assert!(c.matches(&Vec3::new(0.9, 0.0, 1e8)));
        assert!(!c.matches(&Vec3::new(1.1, 0.0, 0.0)));
        let w: Vec<String> = "a block 0 1 0 1 0 1".split(' ').map(String::from).collect();
        assert!(crate::commands::setup::region::command(&mut sim, &w).is_err());
    }
}
