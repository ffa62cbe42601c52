//! `create_atoms type box|region R|single x y z|random N seed R [basis i t]
//! [units box|lattice] [remap yes|no]`, with LAMMPS's insertion rules:
//! lattice points in z-outer, y, x, basis-inner order, a half-open sub-box test
//! (nudged by 1e-6·L on periodic dimensions) and an inclusive region test.

use super::create_box::box_text;
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::atoms::NewAtom;
use crate::system::random::RanPark;
use crate::system::Vec3;
use crate::util::{inumeric, numeric, unumeric};
use std::sync::Arc;
use std::time::Instant;

const EPSILON: f64 = 1.0e-6;

enum Style {
    Box,
    Region(Arc<dyn crate::styles::region::Region>),
    Single(Vec3),
    Random(usize, i64, Option<Arc<dyn crate::styles::region::Region>>),
}

/// A blank atom of type `typ` at `x` with the atom style's creation defaults.
pub fn new_atom(typ: i32, x: Vec3) -> NewAtom {
    NewAtom {
        tag: 0,
        typ,
        x,
        cv: 1.0,
        ..Default::default()
    }
}

/// The `create_atoms` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Create_atoms command before simulation box is defined\nFor more information see https://docs.lammps.org/err0033");
    }
    if args.len() < 2 {
        bail!("Illegal create_atoms command: missing argument(s)");
    }
    let start = Instant::now();
    let ntypes = sim.atoms.ntypes as i64;
    let ntype = inumeric(&args[0])?;
    let mut iarg;
    let mut style = match args[1].as_str() {
        "box" => {
            iarg = 2;
            Style::Box
        }
        "region" => {
            if args.len() < 3 {
                bail!("Illegal create_atoms region command: missing argument(s)");
            }
            let Some(r) = sim.regions.find(&args[2]) else {
                bail!("Create_atoms region {} does not exist", args[2]);
            };
            crate::styles::region::prematch(sim, &r)?;
            iarg = 3;
            Style::Region(r)
        }
        "single" => {
            if args.len() < 5 {
                bail!("Illegal create_atoms single command: missing argument(s)");
            }
            iarg = 5;
            Style::Single(Vec3::new(
                numeric(&args[2])?,
                numeric(&args[3])?,
                numeric(&args[4])?,
            ))
        }
        "random" => {
            if args.len() < 5 {
                bail!("Illegal create_atoms random command: missing argument(s)");
            }
            let n = unumeric(&args[2])?;
            let seed = inumeric(&args[3])?;
            if seed <= 0 {
                bail!("Illegal create_atoms random seed {seed}");
            }
            let r = if args[4] == "NULL" {
                None
            } else {
                match sim.regions.find(&args[4]) {
                    Some(r) => {
                        crate::styles::region::prematch(sim, &r)?;
                        Some(r)
                    }
                    None => bail!("Create_atoms region {} does not exist", args[4]),
                }
            };
            iarg = 5;
            Style::Random(n, seed, r)
        }
        o => bail!("Unknown create_atoms command option {o}"),
    };
    let mut basistype: Vec<i64> = vec![ntype; sim.lattice.basis.len()];
    let mut scale_lattice = true;
    let mut remap = false;
    while iarg < args.len() {
        let kw = args[iarg].as_str();
        match kw {
            "basis" => {
                if iarg + 2 >= args.len() {
                    bail!("Illegal create_atoms basis command: missing argument(s)");
                }
                let ib = inumeric(&args[iarg + 1])?;
                let it = inumeric(&args[iarg + 2])?;
                if ib <= 0 || ib as usize > basistype.len() || it <= 0 || it > ntypes {
                    bail!("Out of range basis setting '{ib} {it}' in create_atoms command");
                }
                basistype[ib as usize - 1] = it;
                iarg += 3;
            }
            "units" => {
                if iarg + 1 >= args.len() {
                    bail!("Illegal create_atoms units command: missing argument(s)");
                }
                scale_lattice = match args[iarg + 1].as_str() {
                    "box" => false,
                    "lattice" => true,
                    o => bail!("Illegal create_atoms units value: {o}"),
                };
                iarg += 2;
            }
            "remap" => {
                if iarg + 1 >= args.len() {
                    bail!("Illegal create_atoms remap command: missing argument(s)");
                }
                remap = crate::util::logical(&args[iarg + 1])?;
                iarg += 2;
            }
            "mol" | "molecule" | "var" | "set" | "rotate" | "overlap" | "maxtry" | "ratio"
            | "subset" | "meshmode" | "radscale" | "radthresh" => {
                bail!("Create_atoms keyword {kw} is not supported by rlmp")
            }
            _ => bail!("Illegal create_atoms command: unknown keyword {kw}"),
        }
    }
    if ntype <= 0 || ntype > ntypes {
        bail!("Invalid atom type in create_atoms command");
    }
    let dim = sim.domain.dimension;
    match &mut style {
        Style::Box | Style::Region(_) => {
            if sim.lattice.basis.is_empty() {
                bail!("Cannot create atoms with undefined lattice");
            }
        }
        Style::Single(x) => {
            if scale_lattice {
                let s = sim.lattice.spacing();
                x.x *= s.x;
                x.y *= s.y;
                x.z *= s.z;
            }
            if dim == 2 && x.z != 0.0 {
                bail!("Create_atoms single for 2d simulation requires z coord = 0.0");
            }
        }
        Style::Random(..) => {}
    }

    // Insertion sub-box, nudged on periodic dimensions for box/region styles.
    let mut sublo = sim.domain.boxlo;
    let mut subhi = sim.domain.boxhi;
    if matches!(style, Style::Box | Style::Region(_)) {
        let prd = sim.domain.prd();
        for d in 0..3 {
            if sim.domain.periodic(d) {
                let eps = prd[d] * EPSILON;
                sublo[d] -= eps;
                subhi[d] -= 2.0 * eps;
            }
        }
    }
    let inside = |x: &Vec3| (0..3).all(|d| x[d] >= sublo[d] && x[d] < subhi[d]);

    let mut created: Vec<NewAtom> = Vec::new();
    match &style {
        Style::Box | Style::Region(_) => {
            let region = match &style {
                Style::Region(r) => Some(r.clone()),
                _ => None,
            };
            let mut blo = sim.domain.boxlo;
            let mut bhi = sim.domain.boxhi;
            if let Some((rlo, rhi)) = region
                .as_ref()
                .filter(|r| !crate::styles::region::is_dynamic(r.as_ref()))
                .and_then(|r| r.bbox())
            {
                for d in 0..3 {
                    if rlo[d] > blo[d] {
                        blo[d] = if rlo[d] > bhi[d] { bhi[d] } else { rlo[d] };
                    }
                    if rhi[d] < bhi[d] {
                        bhi[d] = if rhi[d] < blo[d] { blo[d] } else { rhi[d] };
                    }
                }
            }
            let lat = &sim.lattice;
            let mut lmin = [1.0e30f64; 3];
            let mut lmax = [-1.0e30f64; 3];
            for cx in [blo.x, bhi.x] {
                for cy in [blo.y, bhi.y] {
                    for cz in [blo.z, bhi.z] {
                        let p = lat.box2lattice([cx, cy, cz]);
                        for d in 0..3 {
                            lmin[d] = lmin[d].min(p[d]);
                            lmax[d] = lmax[d].max(p[d]);
                        }
                    }
                }
            }
            let cast = |v: f64| -> Result<i64> {
                if !v.is_finite() || v.abs() > 2.0e9 {
                    bail!("Too many atoms to create (lattice too fine for the box)");
                }
                Ok(v as i64)
            };
            let mut lo = [0i64; 3];
            let mut hi = [0i64; 3];
            for d in 0..3 {
                lo[d] = cast(lmin[d])? - 1;
                hi[d] = cast(lmax[d])? + 1;
                if lmin[d] < 0.0 {
                    lo[d] -= 1;
                }
            }
            let npoints = (hi[0] - lo[0] + 1) as f64
                * (hi[1] - lo[1] + 1) as f64
                * (hi[2] - lo[2] + 1) as f64
                * lat.basis.len() as f64;
            if npoints > 2.0e9 {
                bail!("Too many atoms to create (lattice too fine for the box)");
            }
            for k in lo[2]..=hi[2] {
                for j in lo[1]..=hi[1] {
                    for i in lo[0]..=hi[0] {
                        for (m, b) in lat.basis.iter().enumerate() {
                            let p =
                                lat.lattice2box([i as f64 + b.x, j as f64 + b.y, k as f64 + b.z]);
                            let x = Vec3::new(p[0], p[1], p[2]);
                            if let Some(r) = &region {
                                if !r.matches(&x) {
                                    continue;
                                }
                            }
                            if !inside(&x) {
                                continue;
                            }
                            if created.len() == created.capacity() {
                                // a huge lattice: LAMMPS's "Failed to allocate", not an abort
                                let n = created.len().max(1024);
                                if created.try_reserve(n).is_err() {
                                    bail!(
                                        "Failed to allocate memory for {} atoms in create_atoms",
                                        created.len() + n
                                    );
                                }
                            }
                            created.push(new_atom(basistype[m] as i32, x));
                        }
                    }
                }
            }
        }
        Style::Single(x) => {
            let mut x = *x;
            if remap {
                let mut img = [0; 3];
                sim.domain.remap(&mut x, &mut img)?;
            }
            if inside(&x) {
                created.push(new_atom(ntype as i32, x));
            }
        }
        Style::Random(n, seed, region) => {
            let mut rng = RanPark::new(*seed)?;
            for _ in 0..30 {
                rng.uniform();
            }
            let (mut lo, mut hi) = (sim.domain.boxlo, sim.domain.boxhi);
            let zmid = lo.z + 0.5 * (hi.z - lo.z);
            if let Some((rlo, rhi)) = region
                .as_ref()
                .filter(|r| !crate::styles::region::is_dynamic(r.as_ref()))
                .and_then(|r| r.bbox())
            {
                lo = lo.sup(&rlo);
                hi = hi.inf(&rhi);
            }
            if lo.x > hi.x || lo.y > hi.y || lo.z > hi.z {
                bail!("No overlap of box and region for create_atoms");
            }
            let mut ninsert = 0;
            for _ in 0..*n {
                let mut ok = None;
                for _ in 0..1000 {
                    let mut x = Vec3::new(
                        lo.x + rng.uniform() * (hi.x - lo.x),
                        lo.y + rng.uniform() * (hi.y - lo.y),
                        lo.z + rng.uniform() * (hi.z - lo.z),
                    );
                    if dim == 2 {
                        x.z = zmid;
                    }
                    if let Some(r) = region {
                        if !r.matches(&x) {
                            continue;
                        }
                    }
                    ok = Some(x);
                    break;
                }
                let Some(x) = ok else { continue };
                ninsert += 1;
                if inside(&x) {
                    created.push(new_atom(ntype as i32, x));
                }
            }
            if ninsert < *n {
                sim.warning(&format!("Only inserted {ninsert} particles out of {n}"));
            }
        }
    }
    let count = created.len();
    add_atoms(sim, created)?;
    sim.message(&format!("Created {count} atoms"));
    let prefix = if scale_lattice {
        "  using lattice units in "
    } else {
        "  using box units in "
    };
    let msg = box_text(sim, prefix);
    sim.message(&msg);
    sim.message(&format!(
        "  create_atoms CPU = {:.3} seconds",
        start.elapsed().as_secs_f64()
    ));
    Ok(())
}

/// Append atoms with tag 0 replaced by consecutive IDs after the current largest ID
/// (LAMMPS's `tag_extend`), then tell the fixes.
pub fn add_atoms(sim: &mut Sim, atoms: Vec<NewAtom>) -> Result<()> {
    if atoms.is_empty() {
        return Ok(());
    }
    let mut next = sim.atoms.max_tag();
    for mut a in atoms {
        if a.tag == 0 {
            next += 1;
            a.tag = next;
        }
        sim.atoms.push(a);
    }
    super::grow_fixes(sim)
}

#[cfg(test)]
mod tests {
    use crate::output::{console::Console, Output};
    use crate::sim::Sim;

    fn run(sim: &mut Sim, line: &str) {
        let w: Vec<String> = line.split_whitespace().map(String::from).collect();
        let f = crate::commands::lookup(&w[0]).unwrap();
        f(sim, &w[1..]).unwrap();
    }

    fn count(bnd: &str) -> usize {
        let mut sim = Sim::new(Output::new(Console::silent()));
        run(&mut sim, &format!("boundary {bnd} {bnd} {bnd}"));
        run(&mut sim, "lattice sc 1");
        run(&mut sim, "region b block 0 4 0 4 0 4");
        run(&mut sim, "create_box 1 b");
        run(&mut sim, "create_atoms 1 box");
        sim.atoms.len()
    }

    #[test]
    fn edge_rules() {
        assert_eq!(count("p"), 64);
        assert_eq!(count("f"), 64);
        assert_eq!(count("m"), 64);
        assert_eq!(count("s"), 125);
    }

    #[test]
    fn fcc_order() {
        let mut sim = Sim::new(Output::new(Console::silent()));
        run(&mut sim, "lattice fcc 0.8442");
        run(&mut sim, "region b block 0 3 0 3 0 3");
        run(&mut sim, "create_box 1 b");
        run(&mut sim, "create_atoms 1 box");
        assert_eq!(sim.atoms.len(), 108);
        assert_eq!(sim.atoms.tag[5], 6);
        assert!((sim.atoms.x[5].x - 2.519394287073761).abs() < 1e-15);
        assert!((sim.atoms.x[5].y - 0.8397980956912536).abs() < 1e-15);
    }
}
