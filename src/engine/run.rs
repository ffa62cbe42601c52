//! `run` setup and the Verlet loop, in LAMMPS's order (`Verlet::setup`,
//! `Verlet::run`, `Verlet::cleanup`).

use super::{build, forces, sort};
use crate::error::Result;
use crate::sim::Sim;
use crate::styles::fix::mask;
use crate::styles::modify::call_fixes;
use std::time::Instant;

/// LAMMPS's `lmp->init()` as far as a run needs it: force field and neighbour cutoffs,
/// then every fix's `init` in definition order.
pub fn init(sim: &mut Sim) -> Result<()> {
    if !sim.domain.box_exist {
        crate::bail!("Run command before simulation box is defined");
    }
    crate::styles::fix::integrate_warnings(sim);
    build::init_full(sim, &[])?;
    // atom->init(): every per-type mass must be set
    sim.atoms.check_mass()?;
    crate::styles::region::init_all(sim)?;
    sim.neighbor.exclude.check_types(sim.atoms.ntypes)?;
    call_fixes(sim, 0, |f, s| f.init(s))?;
    // Modify::init: every compute may be invoked by the output of the setup step
    let step = sim.update.ntimestep;
    sim.modify.addstep(step, true);
    // LAMMPS's Modify::init (computes after fixes) and Output::init (thermo) come
    // before setup, so fix setup hooks (fix print, ave/time) can evaluate thermo
    // keywords and computes
    crate::output::init_computes(sim)?;
    Ok(())
}

/// The bonds of the owned atoms as (i, j) index pairs (LAMMPS's `atom->map` of each
/// partner, bonds of type <= 0 skipped), for the setup checks. A missing partner is an
/// ERROR with `thermo_modify lost/bond error`; `what` names the check in the message.
/// Also returns whether a partner was missing.
/// `None` when the checks do not apply (no molecular atom style or no periodic
/// dimension), so that they cost nothing there.
fn bond_pairs(sim: &Sim, what: &str) -> Result<Option<(Vec<(usize, usize)>, bool)>> {
    if !sim.atoms.style.molecular || !any_periodic(sim) {
        return Ok(None);
    }
    let a = &sim.atoms;
    let mut pairs = Vec::new();
    let mut missing = false;
    for i in 0..a.len() {
        for &(bt, partner) in &a.bonds[i] {
            if bt <= 0 {
                continue;
            }
            match a.index_of(partner) {
                Some(j) => pairs.push((i, j)),
                None => {
                    if sim.neighbor.lostbond_policy == super::neighbor::LostPolicy::Error {
                        crate::bail!("{}", missing_message(what));
                    }
                    missing = true;
                }
            }
        }
    }
    Ok(Some((pairs, missing)))
}

fn missing_message(what: &str) -> String {
    format!("Bond atom missing in {what}\nFor more information see https://docs.lammps.org/err0014")
}

/// The `lost/bond warn` warning of a setup check that found a partner missing.
fn warn_missing(sim: &mut Sim, missing: bool, what: &str) {
    if missing && sim.neighbor.lostbond_policy == super::neighbor::LostPolicy::Warn {
        sim.warning(&missing_message(what));
    }
}

/// True when the box has a periodic dimension (the setup bond checks run only then).
fn any_periodic(sim: &Sim) -> bool {
    let d = &sim.domain;
    d.periodic(0) || d.periodic(1) || (d.dimension == 3 && d.periodic(2))
}

/// `Domain::image_check()`: warn when a bond's atoms, unwrapped by their image flags,
/// are more than half a periodic box length (or a whole non-periodic one) apart.
fn image_check(sim: &mut Sim, pairs: &[(usize, usize)], missing: bool) {
    let prd = sim.domain.prd();
    let dims = if sim.domain.dimension == 3 { 3 } else { 2 };
    let a = &sim.atoms;
    let bad = pairs.iter().any(|&(i, j)| {
        let ui = sim.domain.unmap(&a.x[i], &a.image[i]);
        let uj = sim.domain.unmap(&a.x[j], &a.image[j]);
        (0..dims).any(|d| {
            let del = (ui[d] - uj[d]).abs();
            if sim.domain.periodic(d) {
                del > 0.5 * prd[d]
            } else {
                del > prd[d]
            }
        })
    });
    if bad {
        sim.warning("Inconsistent image flags");
    }
    warn_missing(sim, missing, "image check");
}

/// [`bond_pairs`] reduced to the longest bond (minimum image, squared) and whether a
/// partner was missing, without building the pair list.
fn longest_bond_sq(sim: &Sim, what: &str) -> Result<Option<(f64, bool)>> {
    if !sim.atoms.style.molecular || !any_periodic(sim) {
        return Ok(None);
    }
    let a = &sim.atoms;
    let mut maxsq: f64 = 0.0;
    let mut missing = false;
    for i in 0..a.len() {
        for &(bt, partner) in &a.bonds[i] {
            if bt <= 0 {
                continue;
            }
            match a.index_of(partner) {
                Some(j) => {
                    let mut del = a.x[i] - a.x[j];
                    sim.domain.minimum_image(&mut del);
                    maxsq = maxsq.max(del.norm_squared());
                }
                None => {
                    if sim.neighbor.lostbond_policy == super::neighbor::LostPolicy::Error {
                        crate::bail!("{}", missing_message(what));
                    }
                    missing = true;
                }
            }
        }
    }
    Ok(Some((maxsq, missing)))
}

/// LAMMPS's `BONDSTRETCH`: the margin the box-size check allows a bond to stretch.
const BONDSTRETCH: f64 = 1.1;

/// `Domain::box_too_small_check()`: warn when the longest bond (minimum image), times
/// `BONDSTRETCH`, exceeds half a periodic box length, since the bond list's closest
/// image could then pick the wrong image. The run goes on.
fn box_too_small_check(sim: &mut Sim, pairs: &[(usize, usize)], missing: bool) {
    let a = &sim.atoms;
    let mut maxsq: f64 = 0.0;
    for &(i, j) in pairs {
        let mut del = a.x[i] - a.x[j];
        sim.domain.minimum_image(&mut del);
        maxsq = maxsq.max(del.norm_squared());
    }
    box_too_small_warn(sim, maxsq, missing);
}

/// The warnings of [`box_too_small_check`] for the longest bond `maxsq` (squared).
fn box_too_small_warn(sim: &mut Sim, maxsq: f64, missing: bool) {
    warn_missing(sim, missing, "box size check");
    let maxdelta = maxsq.sqrt() * BONDSTRETCH;
    let prd = sim.domain.prd();
    let dims = if sim.domain.dimension == 3 { 3 } else { 2 };
    if (0..dims).any(|d| sim.domain.periodic(d) && maxdelta > 0.5 * prd[d]) {
        sim.warning("Bond/angle/dihedral extent > half of periodic box length");
    }
}

/// `Verlet::setup(1)`: wrap, sort, neighbour and bond lists, forces, fix setup, then
/// the output's setup (thermo header and first line, dumps of this step).
pub fn setup(sim: &mut Sim) -> Result<()> {
    sim.update.running = true;
    sim.update.setup_count += 1;
    let text = format!(
        "Setting up Verlet run ...\n  Unit style    : {}\n  Current step  : {}\n  Time step     : {}",
        sim.units.style,
        sim.update.ntimestep,
        super::special::short(sim.update.dt)
    );
    sim.output.console.screen_only(&text);
    // atom->setup(): sort bins
    if sim.atoms.sortfreq > 0 && sort::sort_bins(sim)?.is_none() {
        sim.atoms.sortfreq = 0;
        sim.warning("No pairwise cutoff or binsize set. Atom sorting therefore disabled.");
    }
    build::pbc(sim)?;
    build::reset_box(sim)?;
    build::comm_setup(sim, true);
    super::neighbor::check_bins(sim)?;
    build::remove_lost(sim);
    if sim.atoms.sortfreq > 0 {
        sort::sort(sim)?;
    }
    // one pass over the bonds for both setup checks (a missing partner is an ERROR
    // of the image check, as in LAMMPS, which runs it first)
    if let Some((pairs, missing)) = bond_pairs(sim, "image check")? {
        image_check(sim, &pairs, missing);
        box_too_small_check(sim, &pairs, missing);
    }
    call_fixes(sim, mask::PRE_NEIGHBOR, |f, s| f.setup_pre_neighbor(s))?;
    build::build_lists(sim, false)?;
    sim.neighbor.nbuild = 0;
    sim.neighbor.ndanger = 0;
    sim.atoms.force_clear();
    // the ghosts keep the vest that borders() copied (P3)
    sim.neighbor.vest_ghost = if sim.atoms.style.sph {
        Some(sim.atoms.vest.clone())
    } else {
        None
    };
    sim.force.vflag_atom = sim.modify.vflag_atom(sim.update.ntimestep);
    // no inner list at setup: it is filtered when the evaluation before asked for it,
    // here the end of the last run (or nothing, after read_restart), and the pair
    // sums depend on the list walked, so a continuation from a restart file would not
    // be the bits of one long run; the setup evaluation walks the half lists
    sim.neighbor.inner.wanted = false;
    let r = call_fixes(sim, mask::PRE_FORCE, |f, s| f.setup_pre_force(s))
        .and_then(|_| forces::compute(sim));
    sim.neighbor.vest_ghost = None;
    r?;
    let r = call_fixes(sim, 0, |f, s| f.setup(s));
    sim.force.vflag_atom = false;
    r?;
    super::stability::report(sim);
    crate::styles::pair::report_precision(sim);
    // LAMMPS prints the setup thermo row (and may stop on lost atoms) whatever the
    // values are; rlmp then stops on a non-finite one, naming atom and cause
    crate::output::setup(sim)?;
    build::check_finite(sim)?;
    Ok(())
}

/// One rebuild step of the loop: pre_exchange fixes, wrap, box reset, lost atoms,
/// sort when due, pre_neighbor fixes, lists. Sections as in LAMMPS's Verlet: the wrap
/// and box reset in none (Other), `exchange()` (rlmp: lost atoms) and the sort in
/// Comm, the lists in Neigh (rlmp's ghosts, LAMMPS's `borders()` in Comm, are made
/// with them).
fn rebuild(sim: &mut Sim) -> Result<()> {
    use super::timer::Section::{Comm, Modify, Neigh};
    sim.timer.stamp();
    call_fixes(sim, mask::PRE_EXCHANGE, |f, s| f.pre_exchange(s))?;
    sim.timer.stamp_to(Modify);
    build::pbc(sim)?;
    if sim.neighbor.boxcheck {
        build::reset_box(sim)?;
        build::comm_setup(sim, false);
        super::neighbor::check_bins(sim)?;
    }
    sim.timer.stamp();
    build::remove_lost(sim);
    if sim.atoms.sortfreq > 0 && sim.update.ntimestep >= sim.neighbor.nextsort {
        sort::sort(sim)?;
    }
    sim.timer.stamp_to(Comm);
    call_fixes(sim, mask::PRE_NEIGHBOR, |f, s| f.pre_neighbor(s))?;
    sim.timer.stamp_to(Modify);
    build::build_lists(sim, true)?;
    sim.timer.stamp_to(Neigh);
    Ok(())
}

/// LAMMPS's `ev_set`: energy and virial are needed on thermo steps, on dump steps,
/// on the last step of the run, and on the steps a fix says it reads them
/// ([`crate::styles::fix::Fix::needs_ev`]: fix ave/time, ave/chunk, print).
/// (Fix rigid asks it at initial_integrate, as LAMMPS's `vflag` of that step.)
pub(crate) fn needs_ev(sim: &Sim) -> bool {
    let step = sim.update.ntimestep;
    if step == sim.update.laststep || sim.output.thermo.next_thermo == step {
        return true;
    }
    if sim.output.dumps.iter().any(|d| d.next_dump == step) {
        return true;
    }
    sim.modify
        .fixes
        .iter()
        .any(|f| f.fix.as_ref().is_some_and(|x| x.needs_ev(step)))
}

/// `Verlet::run(n)`: `n` steps. Returns the loop's wall time in seconds; the time
/// per section is left in `sim.timer`.
pub fn steps(sim: &mut Sim, n: i64) -> Result<f64> {
    let t0 = Instant::now();
    sim.timer.reset();
    let mut progress =
        crate::output::progress::Progress::new(sim.update.ntimestep, sim.update.ntimestep + n);
    // the other workers poll for the steps' parallel sweeps (see [`super::workers`])
    super::workers::hot(|w| steps_loop(sim, n, &mut progress, w))?;
    progress.finish();
    Ok(t0.elapsed().as_secs_f64())
}

/// The `n` time steps of [`steps`].
fn steps_loop(
    sim: &mut Sim,
    n: i64,
    progress: &mut crate::output::progress::Progress,
    workers: &super::workers::Pollers,
) -> Result<()> {
    use super::timer::Section::{Modify, Output};
    for _ in 0..n {
        workers.arm();
        sim.update.ntimestep += 1;
        sim.timer.stamp();
        call_fixes(sim, mask::INITIAL_INTEGRATE, |f, s| f.initial_integrate(s))?;
        call_fixes(sim, mask::POST_INTEGRATE, |f, s| f.post_integrate(s))?;
        sim.timer.stamp_to(Modify);
        let (lo, hi) = (sim.domain.boxlo, sim.domain.boxhi);
        // LAMMPS's Neighbor::decide: a fix's next_reneighbor comes first, and a restart
        // file is written after a rebuild. Charged to no section (Other), as in
        // LAMMPS's Verlet; rlmp has no forward_comm() here (the pair styles read
        // ghosts through their owners, the bond compute forwards its ghost partners)
        let forced = sim.neighbor.force_rebuild_at == sim.update.ntimestep
            || crate::output::restart::due(sim);
        if forced || sim.neighbor.decide(&sim.atoms.x, &lo, &hi) {
            rebuild(sim)?;
        }
        sim.atoms.force_clear();
        sim.timer.stamp();
        call_fixes(sim, mask::PRE_FORCE, |f, s| f.pre_force(s))?;
        sim.timer.stamp_to(Modify);
        sim.force.evflag = needs_ev(sim);
        sim.force.vflag_atom = sim.modify.vflag_atom(sim.update.ntimestep);
        workers.arm();
        let r = forces::compute(sim)
            .and_then(|_| call_fixes(sim, mask::POST_FORCE, |f, s| f.post_force(s)));
        sim.force.evflag = true;
        sim.force.vflag_atom = false;
        r?;
        call_fixes(sim, mask::FINAL_INTEGRATE, |f, s| f.final_integrate(s))?;
        call_fixes(sim, mask::END_OF_STEP, |f, s| f.end_of_step(s))?;
        sim.timer.stamp_to(Modify);
        // output first, as LAMMPS: its thermo row and lost-atom check of this step
        // come before rlmp's non-finite check (which LAMMPS does not have)
        crate::output::write_step(sim)?;
        sim.timer.stamp_to(Output);
        build::check_finite(sim)?;
        super::stability::density_check(sim);
        progress.tick(sim.update.ntimestep, sim.update.time());
        // rlmp's own checks are charged to no section (Other), as before
        sim.timer.stamp();
    }
    Ok(())
}

/// `Verlet::cleanup()`: post_run fixes, bring the time bookkeeping up to date.
pub fn cleanup(sim: &mut Sim) -> Result<()> {
    call_fixes(sim, mask::POST_RUN, |f, s| f.post_run(s))?;
    // the box-size check of the end of a run, in one pass without a pair list (a
    // loop of short runs does this after every run)
    if let Some((maxsq, missing)) = longest_bond_sq(sim, "box size check")? {
        box_too_small_warn(sim, maxsq, missing);
    }
    let u = &mut sim.update;
    u.atime += (u.ntimestep - u.atimestep) as f64 * u.dt;
    u.atimestep = u.ntimestep;
    Ok(())
}

/// Options of the `run` command.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub nsteps: i64,
    pub start: Option<i64>,
    pub stop: Option<i64>,
    pub pre: bool,
    pub post: bool,
    /// `every M` and the commands to run after each chunk.
    pub every: i64,
    pub commands: Vec<String>,
}

/// The `run` command proper (LAMMPS's `Run::command` after argument parsing).
pub fn run(sim: &mut Sim, o: &RunOptions) -> Result<()> {
    let mut nleft = o.nsteps;
    let mut iter = 0;
    loop {
        let n = if o.every > 0 {
            nleft.min(o.every)
        } else {
            nleft
        };
        {
            let u = &mut sim.update;
            u.firststep = u.ntimestep;
            let Some(last) = u.ntimestep.checked_add(n) else {
                crate::bail!("Too many timesteps");
            };
            u.laststep = last;
            u.beginstep = o.start.unwrap_or(u.firststep);
            u.endstep = o.stop.unwrap_or(u.laststep);
        }
        let full = if o.every > 0 {
            o.pre || iter == 0
        } else {
            o.pre || sim.update.setup_count == 0
        };
        if full {
            init(sim)?;
            setup(sim)?;
        } else {
            sim.update.running = true;
            crate::output::setup(sim)?;
        }
        let r = steps(sim, n);
        let secs = match r {
            Ok(s) => s,
            Err(e) => {
                sim.update.running = false;
                return Err(e);
            }
        };
        cleanup(sim)?;
        // LAMMPS: the full summary after the last chunk or with `post yes`
        sim.output.post = o.post || (o.every > 0 && nleft <= n);
        crate::output::finish_run(sim, secs, n)?;
        sim.update.running = false;
        nleft -= n;
        iter += 1;
        if o.every > 0 {
            for c in &o.commands {
                crate::input::execute(sim, c)?;
            }
        }
        if nleft <= 0 {
            break;
        }
    }
    Ok(())
}
