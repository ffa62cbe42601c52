//! Region styles. One style, one file, registered by name in [`REGISTRY`].
//! OWNER: setup helper. Shared API: [`Regions::find`] and [`Region::matches`].
//!
//! Every style parses its own geometry; [`Options`] handles the keywords LAMMPS's
//! `Region` base class accepts after it (`side`, `units`, `open`, and `move`/`rotate`
//! which make the region dynamic: see [`Motion`] and [`prematch`]).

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
    /// The common keywords (`side`, `units`, `open`, `move`, `rotate`) of the region.
    fn options(&self) -> Option<&Options> {
        None
    }
    /// Sub-regions of a union or intersection.
    fn subregions(&self) -> &[Arc<dyn Region>] {
        &[]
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

/// `move v_x v_y v_z` and `rotate v_theta Px Py Pz Rx Ry Rz` of a region (LAMMPS's
/// dynamic regions): the region is displaced by the equal-style variables' values
/// (box units) and rotated by `theta` (radians) about the axis R through P (P in the
/// region's units). [`prematch`] evaluates the variables once before a loop over
/// atoms, as LAMMPS's `Region::prematch`; [`Options::local`] then maps a point back
/// into the region's own frame (unmove, then unrotate).
#[derive(Debug)]
pub struct Motion {
    /// `move` variable names per dimension (`NULL`: none).
    pub disp: [Option<String>; 3],
    /// `rotate`: angle variable, point and unit axis.
    pub rotate: Option<(String, Vec3, Vec3)>,
    /// `style id` of the owning region, for error messages (set by the region command).
    pub label: std::sync::OnceLock<String>,
    /// dx, dy, dz, theta of the last [`prematch`] (f64 bits).
    state: [std::sync::atomic::AtomicU64; 4],
}

impl Motion {
    fn get(&self, k: usize) -> f64 {
        f64::from_bits(self.state[k].load(std::sync::atomic::Ordering::Relaxed))
    }

    fn set(&self, k: usize, v: f64) {
        self.state[k].store(v.to_bits(), std::sync::atomic::Ordering::Relaxed)
    }

    /// The variables this region reads, moves first.
    fn vars(&self) -> impl Iterator<Item = &String> {
        self.disp
            .iter()
            .flatten()
            .chain(self.rotate.iter().map(|r| &r.0))
    }
}

/// LAMMPS's `Region::rotate`: `x` rotated by `angle` (right-hand rule) about the axis
/// `runit` through `point`.
fn rotate(x: &Vec3, point: &Vec3, runit: &Vec3, angle: f64) -> Vec3 {
    let (c, disp) = crate::util::rotate_about_axis(
        [x[0], x[1], x[2]],
        [point[0], point[1], point[2]],
        [runit[0], runit[1], runit[2]],
        angle.cos(),
        angle.sin(),
    );
    Vec3::new(
        point[0] + c[0] + disp[0],
        point[1] + c[1] + disp[1],
        point[2] + c[2] + disp[2],
    )
}

/// Keywords common to all region styles.
#[derive(Debug, Clone)]
pub struct Options {
    /// `side in` (true) or `side out`.
    pub interior: bool,
    /// Lattice scale factors (1 with `units box`).
    pub scale: Vec3,
    /// Faces given with `open N` (1-based N stored at N-1). LAMMPS's `match()` is true
    /// everywhere for a region with an open face (open faces only matter to walls).
    pub open_faces: [bool; 6],
    /// `move` / `rotate`, if given.
    pub motion: Option<Arc<Motion>>,
}

impl Options {
    /// Parse the keywords after a style's own arguments.
    pub fn parse(sim: &Sim, args: &[String]) -> Result<Options> {
        let mut interior = true;
        let mut lattice_units = true;
        let mut open_faces = [false; 6];
        let mut disp: [Option<String>; 3] = [None, None, None];
        let mut moved = false;
        let mut rot: Option<(String, [f64; 6])> = None;
        let mut i = 0;
        while i < args.len() {
            let kw = args[i].as_str();
            let need = match kw {
                "move" => 4,
                "rotate" => 8,
                _ => 2,
            };
            if i + need > args.len() && matches!(kw, "side" | "units" | "open" | "move" | "rotate")
            {
                bail!("Illegal region {kw} command: missing argument(s)")
            }
            match kw {
                "side" => {
                    interior = match args[i + 1].as_str() {
                        "in" => true,
                        "out" => false,
                        o => bail!("Unknown region side setting: {o}"),
                    };
                }
                "units" => {
                    lattice_units = match args[i + 1].as_str() {
                        "box" => false,
                        "lattice" => true,
                        o => bail!("Unknown region units: {o}"),
                    };
                }
                "open" => {
                    let face = crate::util::inumeric32(&args[i + 1])?;
                    if !(1..=6).contains(&face) {
                        bail!("Illegal region open face index: {face}");
                    }
                    open_faces[face as usize - 1] = true;
                }
                "move" => {
                    for d in 0..3 {
                        let a = &args[i + 1 + d];
                        if a == "NULL" {
                            continue;
                        }
                        match a.strip_prefix("v_") {
                            Some(n) => disp[d] = Some(n.to_string()),
                            None => bail!(
                                "Illegal region move {} displacement variable: {a}",
                                ["x", "y", "z"][d]
                            ),
                        }
                    }
                    moved = true;
                }
                "rotate" => {
                    let Some(name) = args[i + 1].strip_prefix("v_") else {
                        bail!("Illegal region command");
                    };
                    let mut v = [0.0; 6];
                    for (k, slot) in v.iter_mut().enumerate() {
                        *slot = crate::util::numeric(&args[i + 2 + k])?;
                    }
                    rot = Some((name.to_string(), v));
                }
                _ => bail!("Unknown region command argument: {kw}"),
            }
            i += need;
        }
        let scale = if lattice_units {
            sim.lattice.spacing()
        } else {
            Vec3::new(1.0, 1.0, 1.0)
        };
        let rotate = match rot {
            Some((name, v)) => {
                let point = Vec3::new(v[0] * scale.x, v[1] * scale.y, v[2] * scale.z);
                let len = (v[3] * v[3] + v[4] * v[4] + v[5] * v[5]).sqrt();
                if len == 0.0 {
                    bail!("Region cannot have 0 length rotation vector");
                }
                Some((name, point, Vec3::new(v[3] / len, v[4] / len, v[5] / len)))
            }
            None => None,
        };
        let motion = (moved || rotate.is_some()).then(|| {
            Arc::new(Motion {
                disp,
                rotate,
                label: std::sync::OnceLock::new(),
                state: Default::default(),
            })
        });
        Ok(Options {
            interior,
            scale,
            open_faces,
            motion,
        })
    }

    /// Apply `side`: LAMMPS's `!(inside ^ interior)`.
    #[inline]
    pub fn side(&self, inside: bool) -> bool {
        inside == self.interior
    }

    /// The point to test in the region's own frame (a dynamic region's motion undone:
    /// unmove, then unrotate), or `None` when the region matches every point (it has
    /// an open face, as LAMMPS's `Region::match`).
    #[inline]
    pub fn local(&self, x: &Vec3) -> Option<Vec3> {
        if self.open_faces.iter().any(|&f| f) {
            return None;
        }
        match &self.motion {
            None => Some(*x),
            Some(m) => {
                let mut p = *x;
                for d in 0..3 {
                    if m.disp[d].is_some() {
                        p[d] -= m.get(d);
                    }
                }
                if let Some((_, point, runit)) = &m.rotate {
                    p = rotate(&p, point, runit, -m.get(3));
                }
                Some(p)
            }
        }
    }

    /// Refuse `open` faces beyond `n` (LAMMPS's per-style check).
    pub fn check_open(&self, n: usize, style: &str) -> Result<()> {
        if let Some(k) = (n..6).find(|&k| self.open_faces[k]) {
            bail!("Illegal region {style} open face: {}", k + 1);
        }
        Ok(())
    }
}

/// The variables of a dynamic region exist and are equal-style (LAMMPS's
/// `Region::init`, at every run and before each use).
fn check_vars(sim: &Sim, m: &Motion) -> Result<()> {
    use crate::input::variable::{kind, VarKind};
    let label = m.label.get().map(|s| s.as_str()).unwrap_or("");
    for v in m.vars() {
        match kind(sim, v) {
            None => bail!("Variable {v} for region {label} does not exist"),
            Some(VarKind::Equal) => {}
            Some(_) => bail!("Variable {v} for region {label} is invalid style"),
        }
    }
    Ok(())
}

/// LAMMPS's `Region::init()` + `prematch()` before a loop over atoms: check and
/// evaluate the motion variables of `r` and of its sub-regions at the current step.
/// Static regions cost nothing.
pub fn prematch(sim: &mut Sim, r: &Arc<dyn Region>) -> Result<()> {
    for s in r.subregions() {
        prematch(sim, s)?;
    }
    let Some(m) = r.options().and_then(|o| o.motion.clone()) else {
        return Ok(());
    };
    check_vars(sim, &m)?;
    for d in 0..3 {
        if let Some(v) = &m.disp[d] {
            let val = crate::input::variable::evaluate_equal(sim, v)?;
            m.set(d, val);
        }
    }
    if let Some((v, _, _)) = &m.rotate {
        let val = crate::input::variable::evaluate_equal(sim, v)?;
        m.set(3, val);
    }
    Ok(())
}

/// True when `r` or one of its sub-regions moves (its bounding box is then not the
/// region's current extent: create_atoms does not clip its lattice to it).
pub fn is_dynamic(r: &dyn Region) -> bool {
    r.options().is_some_and(|o| o.motion.is_some())
        || r.subregions().iter().any(|s| is_dynamic(s.as_ref()))
}

/// `Domain::init()`'s region part at every run: the variables of every dynamic
/// region must exist and be equal-style.
pub fn init_all(sim: &Sim) -> Result<()> {
    for (_, r) in &sim.regions.list {
        if let Some(m) = r.options().and_then(|o| o.motion.as_ref()) {
            check_vars(sim, m)?;
        }
    }
    Ok(())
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
    fn move_rotate_open_follow_the_step() {
        let mut sim = Sim::new(Output::new(Console::silent()));
        for l in [
            "region box block 0 10 0 10 0 10 units box",
            "create_box 1 box",
            "variable dx equal 2.0*step",
            "variable th equal PI/2",
        ] {
            crate::input::execute(&mut sim, l).unwrap();
        }
        region(
            &mut sim,
            "m block 0 1 0 1 0 1 move v_dx NULL NULL units box",
        );
        region(
            &mut sim,
            "r block 2 3 -0.5 0.5 -1 1 rotate v_th 0 0 0 0 0 1 units box",
        );
        region(&mut sim, "o sphere 0 0 0 1 open 1 side out");
        let m = sim.regions.find("m").unwrap();
        sim.update.ntimestep = 1;
        super::prematch(&mut sim, &m).unwrap();
        assert!(m.matches(&Vec3::new(2.5, 0.5, 0.5)));
        assert!(!m.matches(&Vec3::new(0.5, 0.5, 0.5)));
        // the value of the last prematch stays until the next one
        sim.update.ntimestep = 2;
        assert!(m.matches(&Vec3::new(2.5, 0.5, 0.5)));
        super::prematch(&mut sim, &m).unwrap();
        assert!(m.matches(&Vec3::new(4.5, 0.5, 0.5)));
        // a quarter turn about z carries x in [2,3] to y in [2,3]
        let r = sim.regions.find("r").unwrap();
        super::prematch(&mut sim, &r).unwrap();
        assert!(r.matches(&Vec3::new(0.0, 2.5, 0.0)));
        assert!(!r.matches(&Vec3::new(2.5, 0.0, 0.0)));
        // an open face makes match() true everywhere, side out or not
        assert!(sim
            .regions
            .find("o")
            .unwrap()
            .matches(&Vec3::new(0.0, 0.0, 0.0)));
        let bad = |sim: &mut Sim, l: &str| {
            let w: Vec<String> = l.split_whitespace().map(String::from).collect();
            crate::commands::setup::region::command(sim, &w)
                .err()
                .unwrap()
                .msg
        };
        assert_eq!(
            bad(&mut sim, "u union 2 m r move v_dx NULL NULL"),
            "Region union or intersect cannot be dynamic"
        );
        assert_eq!(
            bad(&mut sim, "c cylinder z 0 0 1 0 1 open 4"),
            "Illegal region cylinder open face: 4"
        );
        assert_eq!(
            bad(&mut sim, "q block 0 1 0 1 0 1 move 1 NULL NULL"),
            "Illegal region move x displacement variable: 1"
        );
        region(&mut sim, "z block 0 1 0 1 0 1 move v_nope NULL NULL");
        let z = sim.regions.find("z").unwrap();
        assert_eq!(
            super::prematch(&mut sim, &z).err().unwrap().msg,
            "Variable nope for region block z does not exist"
        );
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
