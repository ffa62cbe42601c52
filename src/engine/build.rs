//! One neighbour-list rebuild and the run-setup initialisation of cutoffs: periodic
//! wrap (`Domain::pbc`), shrink-wrap box reset, atoms lost through fixed boundaries,
//! the pair list and the bond list.

use super::neighbor::{BondEntry, LostPolicy};
use super::nlist;
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::domain::Bound;

/// LAMMPS's `SMALL` of `Domain::set_initial_box`: shrink-wrapped faces sit this
/// fraction of the initial box length outside the atom extent.
const SMALL: f64 = 1.0e-4;

/// Run-setup initialisation (the parts of LAMMPS's `Force::init` and
/// `Neighbor::init` the engine needs): pair and bond init, neighbour cutoffs, and the
/// `Neighbor list info ...` block when the lists changed.
pub fn init(sim: &mut Sim) -> Result<()> {
    init_with(sim, &[])
}

/// [`init`] for a command that also requests an occasional full list (`extra` names
/// it in the `Neighbor list info` block, e.g. `create_bonds`).
pub fn init_with(sim: &mut Sim, extra: &[&str]) -> Result<()> {
    init_full(sim, extra)
}

/// [`init_with`] (kept for `run`'s call).
pub fn init_full(sim: &mut Sim, extra: &[&str]) -> Result<()> {
    crate::output::restart::check_pair_restart(sim)?;
    let ntypes = sim.atoms.ntypes;
    let skin = sim.neighbor.skin.unwrap_or(sim.units.skin);
    sim.neighbor.skin_used = skin;
    let mut cutneighsq = vec![vec![0.0; ntypes + 1]; ntypes + 1];
    let mut cutneighmax: f64 = 0.0;
    if let Some(mut pair) = sim.force.pair.take() {
        let r = pair.init(sim);
        sim.force.pair = Some(pair);
        let pi = r?;
        if let Some((m, t)) = pi.mixed {
            sim.message(&format!(
                "Generated {m} of {t} mixed pair_coeff terms from geometric mixing rule"
            ));
        }
        for i in 1..=ntypes {
            for j in 1..=ntypes {
                let c = pi.cut.get(i).and_then(|r| r.get(j)).copied().unwrap_or(0.0);
                let cut = if c > 0.0 { c + skin } else { 0.0 };
                cutneighsq[i][j] = cut * cut;
                cutneighmax = cutneighmax.max(cut);
            }
        }
    }
    if sim.atoms.style.molecular && sim.atoms.nbonds() > 0 && sim.force.bond.is_none() {
        sim.warning("Bonds are defined but no bond style is set");
        if sim.force.special_lj[1] != 1.0 || sim.force.special_coul[1] != 1.0 {
            sim.warning("Likewise 1-2 special neighbor interactions != 1.0");
        }
    }
    if let Some(b) = sim.force.bond.as_mut() {
        b.init(sim.atoms.nbondtypes)?;
    }
    // Modify::init's report on the fix state of a restart file
    crate::output::restart::report_fix_info(sim);
    sim.neighbor.cutneighsq = cutneighsq;
    sim.neighbor.cutneighmax = cutneighmax;
    let cutghost = comm_cutoff_value(sim).0;
    sim.neighbor.cutghost = cutghost;
    sim.neighbor.boxcheck = sim.domain.nonperiodic_shrink();
    sim.neighbor.cutneighmin = if ntypes > 0 {
        let mut m = f64::INFINITY;
        for i in 1..=ntypes {
            for j in 1..=ntypes {
                m = m.min(sim.neighbor.cutneighsq[i][j].sqrt());
            }
        }
        m
    } else {
        0.0
    };
    // LAMMPS's print_pairwise_info() asks get_comm_cutoff() (and so warns) only when
    // it prints the block
    if let Some((info, signature)) = info_block(sim, extra) {
        comm_cutoff(sim, false);
        sim.message(&info);
        sim.neighbor.info_printed = Some(signature);
    }
    Ok(())
}

/// LAMMPS's `Comm::get_comm_cutoff()` (serial), called by `Neighbor::init` and by each
/// `Comm::setup` (run setup, rebuilds of a changing box): the larger of the neighbour
/// cutoff and `comm_modify cutoff`, raised to a bond-length estimate when there is no
/// pair style and no user cutoff, else a warning when that estimate is longer;
/// `setup` (LAMMPS's `update->setupflag`) adds the warning that the neighbour cutoff
/// overrode the user's.
pub fn comm_cutoff(sim: &mut Sim, setup: bool) -> f64 {
    let (cutghost, maxbond) = comm_cutoff_value(sim);
    if let Some(maxbond) = maxbond {
        sim.warning(&format!(
            "Communication cutoff {} is shorter than a bond length based estimate of {}. This may lead to errors.",
            super::special::short(cutghost),
            super::special::short(maxbond)
        ));
    }
    let user = sim.neighbor.comm_cutoff;
    if setup && user > 0.0 && cutghost > user {
        sim.warning(&format!(
            "Communication cutoff adjusted to {}",
            super::special::short(cutghost)
        ));
    }
    cutghost
}

/// `Comm::setup()`'s warnings (printed at every comm setup: run setup, `setup` true,
/// rebuilds of a changing box, and the commands that set up ghosts themselves):
/// those of `get_comm_cutoff()`, and one when there is no ghost cutoff. Returns the
/// cutoff.
pub fn comm_setup(sim: &mut Sim, setup: bool) -> f64 {
    let cut = comm_cutoff(sim, setup);
    if cut == 0.0 {
        sim.warning("Communication cutoff is 0.0. No ghost atoms will be generated. Energies and forces may be wrong and atoms may get lost.");
    }
    cut
}

/// [`comm_cutoff`]'s value, and the bond-length estimate when it exceeds the cutoff
/// in use (the warning case), without printing.
fn comm_cutoff_value(sim: &Sim) -> (f64, Option<f64>) {
    let skin = sim.neighbor.skin.unwrap_or(sim.units.skin);
    let user = sim.neighbor.comm_cutoff;
    let mut cutghost = sim.neighbor.cutneighmax.max(user);
    let mut longer = None;
    if let Some(b) = sim.force.bond.as_ref() {
        let mut maxbond: f64 = 0.0;
        for t in 1..=sim.atoms.nbondtypes {
            maxbond = maxbond.max(b.equilibrium_distance(t));
        }
        // LAMMPS's heuristic for bonds without angles: 1.5 x with newton_bond on or off
        maxbond *= 1.5;
        maxbond += skin;
        if sim.force.pair.is_none() && user == 0.0 {
            cutghost = cutghost.max(maxbond);
        } else if maxbond > cutghost {
            longer = Some(maxbond);
        }
    }
    (cutghost, longer)
}

/// LAMMPS's `Neighbor list info ...` block and its signature (the block without its
/// bins line), when the signature differs from the last one printed (`None`: nothing
/// to print). `extra` names occasional lists requested by commands (e.g.
/// `create_bonds`), printed before the pair list as full lists.
fn info_block(sim: &Sim, extra: &[&str]) -> Option<(String, String)> {
    let n = &sim.neighbor;
    let newton = sim.force.newton_pair;
    let dim = sim.domain.dimension;
    let binsize = 0.5 * n.cutneighmax;
    let prd = sim.domain.prd();
    let nb = |d: usize| {
        if binsize > 0.0 {
            (prd[d] / binsize).ceil()
        } else {
            1.0
        }
    };
    let mut s = String::from("Neighbor list info ...\n");
    s += &format!(
        "  update: every = {} steps, delay = {} steps, check = {}\n",
        n.every,
        n.delay,
        if n.check { "yes" } else { "no" }
    );
    s += &format!("  max neighbors/atom: {}, page size: {}\n", n.one, n.page);
    s += &format!(
        "  master list distance cutoff = {}\n",
        crate::util::fmt_g(n.cutneighmax, 8)
    );
    s += &format!(
        "  ghost atom cutoff = {}\n",
        crate::util::fmt_g(n.cutghost, 8)
    );
    s += &format!(
        "  binsize = {}, bins = {} {} {}\n",
        crate::util::fmt_g(binsize, 6),
        nb(0),
        nb(1),
        nb(2)
    );
    let has_pair = sim.force.pair.is_some();
    if !has_pair && extra.is_empty() {
        return None;
    }
    let atomonly = if sim.atoms.style.molecular {
        ""
    } else {
        "atomonly/"
    };
    let reqs = sim
        .force
        .pair
        .as_ref()
        .map(|p| p.list_requests())
        .unwrap_or_default();
    let blocks = pair_blocks(
        &reqs,
        extra.len(),
        newton,
        dim,
        atomonly,
        &sim.force.pair_style,
        n.cutneighmax,
    );
    let nlists = extra.len() + blocks.len();
    s += &format!(
        "  {} neighbor lists, perpetual/occasional/extra = {} {} 0\n",
        nlists,
        blocks.len(),
        extra.len()
    );
    let mut k = 1;
    for name in extra {
        s += &format!(
            "  ({k}) command {name}, occasional\n      attributes: full, newton {}\n      pair build: full/bin\n      stencil: full/bin/{dim}d\n      bin: standard\n",
            if newton { "on" } else { "off" }
        );
        k += 1;
    }
    for b in &blocks {
        s += b;
        s.push('\n');
    }
    s.pop();
    // LAMMPS prints the block again only when its lists change, not when the bins
    // of a shrink-wrapped box do: the signature leaves the bins line out
    let signature: String = s
        .lines()
        .filter(|l| !l.starts_with("  binsize = "))
        .collect::<Vec<_>>()
        .join("\n");
    (sim.neighbor.info_printed.as_deref() != Some(signature.as_str())).then_some((s, signature))
}

/// The pair-list blocks of the `Neighbor list info` (LAMMPS's request resolution
/// for equal sub-style cutoffs): each request in order; a full or half list without
/// skipping is built from bins unless an earlier list of the same kind exists
/// (`copy from`), a half list derives from a full one (`half/full from`), skip lists
/// derive from a list of their kind, added as `neighbor class addition` when needed.
/// `base` is the number of lists printed before (occasional command lists).
fn pair_blocks(
    reqs: &[crate::styles::pair::ListRequest],
    base: usize,
    newton: bool,
    dim: usize,
    atomonly: &str,
    style: &str,
    cutneighmax: f64,
) -> Vec<String> {
    let non = if newton { "on" } else { "off" };
    let bin_half = if newton {
        format!("      pair build: half/bin/{atomonly}newton\n      stencil: half/bin/{dim}d\n      bin: standard")
    } else {
        format!("      pair build: half/bin/{atomonly}newtoff\n      stencil: full/bin/{dim}d\n      bin: standard")
    };
    let full_build = if atomonly.is_empty() {
        "full/bin".to_string()
    } else {
        format!("full/bin/{}", atomonly.trim_end_matches('/'))
    };
    let bin_full = format!(
        "      pair build: {full_build}\n      stencil: full/bin/{dim}d\n      bin: standard"
    );
    let derived = |b: &str| format!("      pair build: {b}\n      stencil: none\n      bin: none");
    if reqs.len() <= 1 && !reqs.iter().any(|r| r.full || r.skip) {
        // a plain style: its own half list
        let name = reqs.first().map_or(style, |r| r.name.as_str());
        let cut = if reqs.first().is_some_and(|r| r.cut) {
            format!(", cut {}", super::special::short(cutneighmax))
        } else {
            String::new()
        };
        return vec![format!(
            "  ({}) pair {name}, perpetual\n      attributes: half, newton {non}{cut}\n{bin_half}",
            base + 1
        )];
    }
    let n = reqs.len();
    // the lists the others derive from: first non-skip full and half
    let first_full = reqs.iter().position(|r| r.full && !r.skip);
    let first_half = reqs.iter().position(|r| !r.full && !r.skip);
    let need_full_add = first_full.is_none() && reqs.iter().any(|r| r.full && r.skip);
    let need_half_add = first_half.is_none() && reqs.iter().any(|r| !r.full && r.skip);
    let full_idx = first_full.or(need_full_add.then_some(n));
    let half_idx = first_half.or(need_half_add.then_some(n + need_full_add as usize));
    let num = |i: usize| base + i + 1;
    let mut out = Vec::new();
    let half_src = |out_full: Option<usize>| -> String {
        match out_full {
            Some(f) => format!(", half/full from ({})", num(f)),
            None => String::new(),
        }
    };
    for (i, r) in reqs.iter().enumerate() {
        let kind = if r.full { "full" } else { "half" };
        let (tail, build) = if r.skip {
            let src = if r.full { full_idx } else { half_idx };
            (
                format!(", skip from ({})", num(src.unwrap_or(n))),
                derived("skip"),
            )
        } else if r.full {
            if Some(i) == first_full {
                (String::new(), bin_full.clone())
            } else {
                (
                    format!(", copy from ({})", num(full_idx.unwrap_or(0))),
                    derived("copy"),
                )
            }
        } else if Some(i) == first_half {
            match full_idx {
                Some(_) => (
                    half_src(full_idx),
                    derived(if newton {
                        "halffull/newton"
                    } else {
                        "halffull/newtoff"
                    }),
                ),
                None => (String::new(), bin_half.clone()),
            }
        } else {
            (
                format!(", copy from ({})", num(half_idx.unwrap_or(0))),
                derived("copy"),
            )
        };
        out.push(format!(
            "  ({}) pair {}, perpetual{tail}\n      attributes: {kind}, newton {non}\n{build}",
            num(i),
            r.name
        ));
    }
    if need_full_add {
        out.push(format!(
            "  ({}) neighbor class addition, perpetual\n      attributes: full, newton {non}\n{bin_full}",
            num(n)
        ));
    }
    if need_half_add {
        let (tail, build) = match full_idx {
            Some(_) => (
                half_src(full_idx),
                derived(if newton {
                    "halffull/newton"
                } else {
                    "halffull/newtoff"
                }),
            ),
            None => (String::new(), bin_half.clone()),
        };
        out.push(format!(
            "  ({}) neighbor class addition, perpetual{tail}\n      attributes: half, newton {non}\n{build}",
            num(n + need_full_add as usize)
        ));
    }
    out
}

/// Check every local position and velocity for NaN/inf; the error names the atom.
pub fn check_finite(sim: &Sim) -> Result<()> {
    use rayon::prelude::*;
    let a = &sim.atoms;
    let ok = |i: usize| {
        a.x[i].iter().all(|c| c.is_finite())
            && a.v[i].iter().all(|c| c.is_finite())
            && a.f[i].iter().all(|c| c.is_finite())
    };
    // fast parallel test without branches: 0 * c is 0 for every finite c and NaN
    // otherwise, so a chunk's sum is 0 exactly when all its values are finite; then
    // the first bad atom (storage order) is looked for and named
    let n = a.len().min(a.v.len()).min(a.f.len());
    let zero_sum = |s: &[crate::system::Vec3]| {
        s.iter()
            .fold(0.0, |acc, p| acc + (p.x * 0.0 + p.y * 0.0 + p.z * 0.0))
    };
    let finite = a.x[..n]
        .par_chunks(crate::system::PAR_STREAM)
        .zip(a.v[..n].par_chunks(crate::system::PAR_STREAM))
        .zip(a.f[..n].par_chunks(crate::system::PAR_STREAM))
        .all(|((x, v), f)| zero_sum(x) + zero_sum(v) + zero_sum(f) == 0.0);
    if finite {
        return Ok(());
    }
    for i in 0..a.len() {
        if !ok(i) {
            let what = if !a.x[i].iter().all(|c| c.is_finite()) {
                "atom coords (x)"
            } else if !a.v[i].iter().all(|c| c.is_finite()) {
                "velocity (v)"
            } else {
                "force (f)"
            };
            bail!(
                "Non-numeric {what} of atom {} at step {} - simulation unstable: {}",
                a.tag[i],
                sim.update.ntimestep,
                diagnose(sim, i)
            );
        }
    }
    Ok(())
}

/// The likely cause of atom `i` going non-finite (the slow path of [`check_finite`],
/// run once): an SPH density that is 0, negative or not a number (its atom, or the
/// first such atom), a non-finite drho/esph/desph, two atoms at one position, else a
/// time-step limit that the stability report found exceeded.
pub fn diagnose(sim: &Sim, i: usize) -> String {
    let a = &sim.atoms;
    let g = |x: f64| crate::util::fmt_g(x, 6);
    if a.style.sph {
        let bad_rho = |k: usize| !a.rho[k].is_finite() || a.rho[k] <= 0.0;
        let k = if i < a.rho.len() && bad_rho(i) {
            Some(i)
        } else {
            (0..a.rho.len()).find(|&k| bad_rho(k))
        };
        if let Some(k) = k {
            let r = a.rho[k];
            let why = if r == 0.0 {
                "the SPH pressure term p/rho^2 divides by rho^2; set sph/rho (set ... sph/rho, or the data file) before run"
            } else if r < 0.0 {
                "continuity (drho) drove the density below 0: the time step is too large for the pressure or density ratio of the scene (see the rlmp: limits at run setup)"
            } else {
                "the density is not a number"
            };
            return format!("rho of atom {} is {}: {why}", a.tag[k], g(r));
        }
        for (name, v) in [("drho", &a.drho), ("esph", &a.esph), ("desph", &a.desph)] {
            let k = if v.get(i).is_some_and(|x| !x.is_finite()) {
                Some(i)
            } else {
                v.iter().position(|x| !x.is_finite())
            };
            if let Some(k) = k {
                return format!(
                    "{name} of atom {} is {}: an SPH rate or energy overflowed (see the rlmp: limits at run setup)",
                    a.tag[k],
                    g(v[k])
                );
            }
        }
    }
    if let Some(j) =
        (0..a.len()).find(|&j| j != i && a.x[j] == a.x[i] && a.x[i].iter().all(|c| c.is_finite()))
    {
        return format!(
            "atoms {} and {} are at the same position: a pair force divides by r = 0",
            a.tag[i], a.tag[j]
        );
    }
    match sim.stability.exceeded() {
        Some(w) => format!("the time step exceeds the {w} limit (see the WARNING at run setup)"),
        None => "forces or the time step are too large for the scene".to_string(),
    }
}

/// LAMMPS's `Domain::pbc()`: wrap local atoms into periodic dimensions, updating image
/// flags. Errors on non-finite coordinates.
pub fn pbc(sim: &mut Sim) -> Result<()> {
    let dom = &sim.domain;
    let a = &mut sim.atoms;
    for i in 0..a.x.len() {
        if !a.x[i].iter().all(|c| c.is_finite()) {
            bail!(
                "Non-numeric atom coords - simulation unstable (atom {} at step {})",
                a.tag[i],
                sim.update.ntimestep
            );
        }
        dom.pbc_one(&mut a.x[i], &mut a.image[i]);
    }
    Ok(())
}

/// LAMMPS's `Domain::reset_box()` for shrink-wrapped faces: bounds follow the atom
/// extent (`s`), or never shrink inside the initial bounds (`m`).
pub fn reset_box(sim: &mut Sim) -> Result<()> {
    if !sim.domain.nonperiodic_shrink() || sim.atoms.is_empty() {
        return Ok(());
    }
    if sim.domain.small != crate::system::Vec3::zeros() {
        // the box creator recorded LAMMPS's `small` and the `m` minimum bounds
        return sim.domain.reset_box(&sim.atoms.x);
    }
    let mut lo = sim.atoms.x[0];
    let mut hi = sim.atoms.x[0];
    for p in &sim.atoms.x {
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    // the initial box: Domain::minlo/minhi when the box creator set them, else the
    // box as first seen here (before any shrink-wrapping)
    if sim.neighbor.box0.is_none() {
        // create_box/read_data already moved each `s` face out by SMALL * L0
        let (mut lo0, mut hi0) = (sim.domain.boxlo, sim.domain.boxhi);
        for d in 0..3 {
            let b = sim.domain.boundary[d];
            let (slo, shi) = (b[0] == Bound::Shrink, b[1] == Bound::Shrink);
            let k = slo as u8 + shi as u8;
            if k > 0 {
                let l0 = (hi0[d] - lo0[d]) / (1.0 + SMALL * k as f64);
                let small = SMALL * l0;
                if slo {
                    lo0[d] += small;
                }
                if shi {
                    hi0[d] -= small;
                }
            }
        }
        sim.neighbor.box0 = Some((lo0, hi0));
    }
    let (b0lo, b0hi) = sim
        .neighbor
        .box0
        .unwrap_or((sim.domain.boxlo, sim.domain.boxhi));
    let dom = &mut sim.domain;
    for d in 0..3 {
        if dom.periodic(d) {
            continue;
        }
        let (ilo, ihi) = if dom.minhi[d] - dom.minlo[d] > 0.0 {
            (dom.minlo[d], dom.minhi[d])
        } else {
            (b0lo[d], b0hi[d])
        };
        let small = SMALL * (ihi - ilo);
        match dom.boundary[d][0] {
            Bound::Shrink => dom.boxlo[d] = lo[d] - small,
            Bound::ShrinkMin => dom.boxlo[d] = (lo[d] - small).min(ilo),
            _ => {}
        }
        match dom.boundary[d][1] {
            Bound::Shrink => dom.boxhi[d] = hi[d] + small,
            Bound::ShrinkMin => dom.boxhi[d] = (hi[d] + small).max(ihi),
            _ => {}
        }
        if dom.boxlo[d] > dom.boxhi[d] {
            bail!("Illegal simulation box");
        }
    }
    Ok(())
}

/// Drop local atoms outside the box (LAMMPS's serial `Comm::exchange` loses them:
/// atoms beyond fixed faces, and atoms still outside a periodic dimension after one
/// wrap). Returns how many were dropped; they are added to
/// `sim.neighbor.nlost_pending` for thermo's lost-atom check.
pub fn remove_lost(sim: &mut Sim) -> usize {
    let dom = &sim.domain;
    let order = exchange_order(&sim.atoms.x, &dom.boxlo, &dom.boxhi);
    let nlost = sim.atoms.len() - order.len();
    if nlost > 0 {
        sim.atoms.permute(&order);
        sim.modify.reorder(&order);
        if let Some(p) = sim.force.pair.as_mut() {
            p.reorder(&order);
        }
        sim.neighbor.nlost_pending += nlost;
        sim.neighbor.nlost_total += nlost;
    }
    nlost
}

/// The atoms `Comm::exchange` keeps on one processor, in the order it leaves them:
/// for each dimension in turn, an atom with `x < lo` or `x >= hi` is dropped and the
/// last atom moves into its slot (so the order after a loss is LAMMPS's, which later
/// messages such as "Bond atoms ... missing" depend on). A NaN coordinate compares
/// false both ways and stays, as in LAMMPS.
pub fn exchange_order(
    x: &[crate::system::Vec3],
    lo: &crate::system::Vec3,
    hi: &crate::system::Vec3,
) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..x.len()).collect();
    for d in 0..3 {
        let mut i = 0;
        while i < idx.len() {
            let c = x[idx[i]][d];
            if c < lo[d] || c >= hi[d] {
                idx.swap_remove(i);
            } else {
                i += 1;
            }
        }
    }
    idx
}

/// The bond list (LAMMPS's `bond_all`/`bond_partial`): active bonds (type > 0), with
/// partners looked up by ID. A missing partner is an error under the default
/// `thermo_modify lostbond error`.
pub fn bond_list(sim: &mut Sim) -> Result<Vec<BondEntry>> {
    let mut list = Vec::new();
    let step = sim.update.ntimestep;
    let newton = sim.force.newton_bond;
    let mut warn = None;
    {
        let a = &sim.atoms;
        for i in 0..a.len() {
            for &(bt, partner) in &a.bonds[i] {
                if bt <= 0 {
                    continue;
                }
                if bt as usize > a.nbondtypes {
                    bail!(
                        "Bond atom {} has invalid bond type {} (bond/types = {})",
                        a.tag[i],
                        bt,
                        a.nbondtypes
                    );
                }
                let Some(j) = a.index_of(partner) else {
                    match sim.neighbor.lostbond_policy {
                        LostPolicy::Error => bail!(
                            "Bond atoms {} {} missing on proc 0 at step {}\nFor more information see https://docs.lammps.org/err0005",
                            a.tag[i],
                            partner,
                            step
                        ),
                        LostPolicy::Warn => {
                            warn.get_or_insert((a.tag[i], partner));
                        }
                        LostPolicy::Ignore => {}
                    }
                    continue;
                };
                // newton_bond off: a bond may be stored on both atoms; keep it once
                if !newton
                    && a.tag[i] > partner
                    && a.bonds[j].iter().any(|&(t, p)| t == bt && p == a.tag[i])
                {
                    continue;
                }
                list.push(BondEntry {
                    i,
                    j: sim.neighbor.comm.closest_image(a, i, j),
                    btype: bt as usize,
                });
            }
        }
    }
    if warn.is_some() {
        sim.warning(&format!(
            "Bond atoms missing at step {step}\nFor more information see https://docs.lammps.org/err0005"
        ));
    }
    Ok(list)
}

/// Build the pair list and the bond list for the current positions (LAMMPS's
/// `comm->borders()` + `neighbor->build()`), and remember the positions for the next
/// distance check. `count` adds the build to the `nbuild` tally.
pub fn build_lists(sim: &mut Sim, count: bool) -> Result<()> {
    super::comm::check_ghosts(&sim.domain, sim.neighbor.cutghost, sim.atoms.len())?;
    let ghosts = nlist::make_ghosts(&sim.atoms, &sim.domain, sim.neighbor.cutghost);
    // LAMMPS's ghosts (its slabs are inclusive, so the count differs from ours)
    // LAMMPS's own ghosts are needed by the bond list; for atomic styles only their
    // number is printed after the run, counted then (Neighbor::ghost_count)
    if sim.atoms.style.molecular {
        let comm = super::comm::Comm::borders(&sim.atoms, &sim.domain, sim.neighbor.cutghost, true);
        sim.neighbor.nghost = Some(comm.nghost());
        sim.neighbor.comm = comm;
    } else {
        sim.neighbor.nghost = None;
        sim.neighbor.comm = Default::default();
    }
    if sim.force.pair.is_some() {
        let list = nlist::build_half(
            &sim.atoms,
            &sim.domain,
            &sim.force,
            &sim.neighbor.exclude,
            &sim.neighbor.cutneighsq,
            sim.neighbor.cutneighmax,
            &ghosts,
            sim.neighbor.one.max(0) as usize,
            std::mem::take(&mut sim.neighbor.list),
        )?;
        sim.neighbor.list = list;
    } else {
        sim.neighbor.list = Default::default();
    }
    sim.neighbor.bondlist = if sim.atoms.style.molecular {
        bond_list(sim)?
    } else {
        Vec::new()
    };
    sim.neighbor.bond_ends =
        super::neighbor::BondEnds::new(&sim.neighbor.bondlist, sim.atoms.len()).unwrap_or_default();
    let (lo, hi) = (sim.domain.boxlo, sim.domain.boxhi);
    let step = sim.update.ntimestep;
    let n = &mut sim.neighbor;
    n.mark_built(step, &sim.atoms.x, &lo, &hi);
    if count {
        n.nbuild += 1;
    }
    Ok(())
}
