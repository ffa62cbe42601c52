//! Output: screen/log ([`console`]), thermo ([`thermo`]), dumps ([`dump`]), data files,
//! number formatting ([`format`]). OWNER: output helper (console and the three run hooks
//! below are shared API).

pub mod console;
pub mod dump;
pub mod format;
pub mod peratom;
pub mod progress;
pub mod restart;
pub mod thermo;
pub mod write_data;

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use console::Console;
use std::time::Instant;

/// Everything that writes: the console, thermo settings, dumps.
pub struct Output {
    pub console: Console,
    pub thermo: thermo::Thermo,
    /// Dumps in definition order.
    pub dumps: Vec<dump::Dump>,
    /// Wall-clock start of the current run's loop (after setup), for `cpu` keywords.
    pub run_start: Option<Instant>,
    /// Print the memory line at the next [`setup`] (the run loop sets it false for a
    /// `pre no` setup, LAMMPS's `setup_minimal`); reset to true by [`setup`].
    pub memflag: bool,
    /// Print the full statistics in the next [`finish_run`] (the run loop sets it false
    /// for `run ... post no`); reset to true by [`finish_run`].
    pub post: bool,
    /// `restart N file [file2]` (None: `restart 0`, the default).
    pub restart: Option<restart::Periodic>,
}

impl Output {
    pub fn new(console: Console) -> Output {
        Output {
            console,
            thermo: thermo::Thermo::default(),
            dumps: Vec::new(),
            run_start: None,
            memflag: true,
            post: true,
            restart: None,
        }
    }

    /// Index of dump `id`.
    pub fn find_dump(&self, id: &str) -> Option<usize> {
        self.dumps.iter().position(|d| d.id == id)
    }
}

/// Run `f` on dump `k` taken out of the list (so it can use the whole `Sim`).
fn with_dump<R>(
    sim: &mut Sim,
    k: usize,
    f: impl FnOnce(&mut dump::Dump, &mut Sim) -> Result<R>,
) -> Result<R> {
    let mut d = sim.output.dumps.remove(k);
    let r = f(&mut d, sim);
    sim.output.dumps.insert(k, d);
    r
}

/// Next thermo step after `step` (LAMMPS's next_thermo rule, capped at the last step).
fn next_thermo(sim: &mut Sim, step: i64, at_setup: bool) -> Result<i64> {
    let th = &sim.output.thermo;
    let last = sim.update.laststep;
    if let Some(v) = th.every_var.clone() {
        let n = crate::input::variable::evaluate_equal(sim, &v)? as i64;
        if n <= step {
            bail!("Thermo every variable returned a bad timestep");
        }
        return Ok(n);
    }
    let every = th.every;
    Ok(if every > 0 {
        let n = if at_setup {
            (step / every) * every + every
        } else {
            th.next_thermo + every
        };
        n.min(last)
    } else {
        last
    })
}

/// The computes' init and the thermo's (LAMMPS's `Modify::init` of the computes and
/// `Output::init`), at run init, before fix setup.
pub fn init_computes(sim: &mut Sim) -> Result<()> {
    crate::styles::compute::ensure_defaults(sim)?;
    for k in 0..sim.modify.computes.len() {
        if sim.modify.computes[k].compute.is_some() {
            crate::styles::modify::with_compute(sim, k, |c, s| c.init(s))?;
        }
    }
    sim.output.thermo.initialized = true;
    Ok(())
}

/// Run setup: dumps due at this step, the memory line, the thermo header and first line
/// (LAMMPS `Output::setup`). Called by the run loop after the setup force evaluation.
pub fn setup(sim: &mut Sim) -> Result<()> {
    crate::styles::compute::ensure_defaults(sim)?;
    // LAMMPS's Modify::init/setup of the computes (temperature dof is counted here).
    for k in 0..sim.modify.computes.len() {
        if sim.modify.computes[k].compute.is_some() {
            crate::styles::modify::with_compute(sim, k, |c, s| c.init(s))?;
        }
    }
    let kw = sim.output.thermo.keywords.clone();
    thermo::check_keywords(sim, &kw)?;
    let step = sim.update.ntimestep;
    for k in 0..sim.output.dumps.len() {
        with_dump(sim, k, |d, s| {
            d.init(s)?;
            d.open_single(step)?;
            let mut write = step % d.every == 0 && d.last_dump != Some(step);
            if d.last_dump.is_none() && d.first {
                write = true;
            }
            // dumps may invoke computes: wrap with clear/add (LAMMPS's Output::setup)
            s.modify.clearstep();
            if write {
                d.write(s)?;
                d.last_dump = Some(step);
            }
            d.next_dump = (step / d.every) * d.every + d.every;
            s.modify.addstep(d.next_dump, !write);
            Ok(())
        })?;
    }
    restart::setup(sim);
    if sim.output.memflag {
        let mb = 2.3 + sim.atoms.len() as f64 * 400.0 / 1048576.0;
        let m = format::format_g(mb, 4, false);
        sim.message(&format!(
            "Per MPI rank memory allocation (min/avg/max) = {m} | {m} | {m} Mbytes"
        ));
    }
    sim.output.memflag = true;
    sim.output.thermo.initialized = true;
    let hdr = thermo::header(sim);
    sim.message(&hdr);
    sim.modify.clearstep();
    thermo::compute_line(sim, false)?;
    let n = next_thermo(sim, step, true)?;
    sim.output.thermo.next_thermo = n;
    sim.modify.addstep(n, false);
    sim.output.run_start = Some(Instant::now());
    Ok(())
}

/// Called by the run loop at the end of every step (after end_of_step fixes); writes the
/// dumps and the thermo line due at `sim.update.ntimestep` (thermo also at the run's last
/// step).
pub fn write_step(sim: &mut Sim) -> Result<()> {
    let step = sim.update.ntimestep;
    for k in 0..sim.output.dumps.len() {
        if sim.output.dumps[k].next_dump != step {
            continue;
        }
        with_dump(sim, k, |d, s| {
            s.modify.clearstep();
            if d.last_dump != Some(step) {
                d.write(s)?;
                d.last_dump = Some(step);
            }
            d.next_dump += d.every;
            s.modify.addstep(d.next_dump, false);
            Ok(())
        })?;
    }
    restart::write_step(sim)?;
    if sim.output.thermo.next_thermo == step {
        sim.modify.clearstep();
        if sim.output.thermo.last_thermo != Some(step) {
            thermo::compute_line(sim, true)?;
        }
        let n = next_thermo(sim, step, false)?;
        sim.output.thermo.next_thermo = n.min(sim.update.laststep);
        let n = sim.output.thermo.next_thermo;
        sim.modify.addstep(n, false);
    }
    Ok(())
}

/// Called once after a run's last step: the "Loop time of ..." summary (LAMMPS's
/// `Finish`; the timing numbers are rlmp's own).
pub fn finish_run(sim: &mut Sim, loop_seconds: f64, nsteps: i64) -> Result<()> {
    let natoms = sim.atoms.len();
    let mut text = format!(
        "Loop time of {} on 1 procs for {nsteps} steps with {natoms} atoms\n",
        format::format_g(loop_seconds, 6, false)
    );
    let post = sim.output.post;
    sim.output.post = true;
    if !post {
        text.push('\n');
        sim.message(&text);
        sim.output.console.flush_all();
        return Ok(());
    }
    if nsteps > 0 && loop_seconds > 0.0 {
        let t_step = loop_seconds / nsteps as f64;
        let step_t = 1.0 / t_step;
        let atom_step_s = natoms as f64 * step_t;
        let dt = sim.update.dt;
        match sim.units.style.as_str() {
            "lj" => {
                let tau_day = 24.0 * 3600.0 / t_step * dt;
                text.push_str(&format!(
                    "\nPerformance: {tau_day:.3} tau/day, {step_t:.3} timesteps/s, {}\n",
                    atom_steps(atom_step_s)
                ));
            }
            "real" | "metal" => {
                let fs = if sim.units.style == "real" {
                    1.0
                } else {
                    1000.0
                };
                let one_fs = fs * dt;
                let hrs_ns = t_step / one_fs * 1.0e6 / 3600.0;
                let ns_day = 24.0 * 3600.0 / t_step * one_fs / 1.0e6;
                text.push_str(&format!(
                    "\nPerformance: {ns_day:.3} ns/day, {hrs_ns:.3} hours/ns, {step_t:.3} timesteps/s, {}\n",
                    atom_steps(atom_step_s)
                ));
            }
            _ => text.push('\n'),
        }
    } else {
        text.push('\n');
    }
    text.push_str(&format!(
        "100.0% CPU use with 1 MPI tasks x {} OpenMP threads\n",
        rayon::current_num_threads()
    ));
    text.push_str(&timing_table(
        loop_seconds,
        &sim.timer.sec,
        sim.atoms.style.molecular,
    ));
    text.push_str(&neighbor_stats(sim));
    sim.message(&text);
    for d in sim.output.dumps.iter_mut() {
        d.flush_file();
    }
    sim.output.console.flush_all();
    Ok(())
}

/// The atom-steps rate with LAMMPS's unit prefix.
fn atom_steps(rate: f64) -> String {
    if rate > 1.0e6 {
        format!("{:.3} Matom-step/s", rate / 1.0e6)
    } else if rate > 1.0e3 {
        format!("{:.3} katom-step/s", rate / 1.0e3)
    } else {
        format!("{rate:.3} atom-step/s")
    }
}

/// LAMMPS's "MPI task timing breakdown" table from the loop's section times (one
/// process: min = avg = max); "Other" is the rest of the loop time.
fn timing_table(total: f64, sec: &[f64; 6], molecular: bool) -> String {
    use crate::engine::timer::{Section, NAMES};
    let g = |v: f64| format::format_g(v, 5, false);
    let pct = |v: f64| if total > 0.0 { 100.0 * v / total } else { 0.0 };
    let mut t = String::from(
        "\nMPI task timing breakdown:\nSection |  min time  |  avg time  |  max time  |%varavg| %total\n---------------------------------------------------------------\n",
    );
    let mut sum = 0.0;
    for (k, name) in NAMES.iter().enumerate() {
        if k == Section::Bond as usize && !molecular {
            continue;
        }
        let v = sec[k];
        sum += v;
        t.push_str(&format!(
            "{name:<8}| {:<10} | {:<10} | {:<10} |   0.0 |{:6.2}\n",
            g(v),
            g(v),
            g(v),
            pct(v)
        ));
    }
    let other = (total - sum).max(0.0);
    t.push_str(&format!(
        "Other   |            | {:<10} |            |       |{:6.2}\n",
        g(other),
        pct(other)
    ));
    t
}

/// Which lists LAMMPS's statistics count (`Finish`): the first half and the first full
/// list that a pair (sub-)style requested without skipping; the unskipped lists that
/// the neighbour class adds as parents of skip lists are not among them. A plain
/// style's list (and rlmp's list without a pair style) counts as half.
fn list_kinds(sim: &Sim) -> (bool, bool) {
    let Some(p) = sim.force.pair.as_ref() else {
        return (true, false);
    };
    let reqs = p.list_requests();
    if reqs.is_empty() {
        return (true, false);
    }
    (
        reqs.iter().any(|r| !r.full && !r.skip),
        reqs.iter().any(|r| r.full && !r.skip),
    )
}

/// The per-processor statistics and neighbour counts printed after the timing table.
fn neighbor_stats(sim: &mut Sim) -> String {
    let g = |v: f64| format::format_g(v, 6, false);
    let nlocal = sim.atoms.len() as f64;
    let nghost = sim.neighbor.ghost_count(&sim.domain) as f64;
    let pairs = sim.neighbor.list.total();
    let (half, full) = list_kinds(sim);
    // LAMMPS counts the first unskipped half list (Neighs) and the first unskipped
    // full list (FullNghs, each pair twice) and reports the larger as the total
    let nhalf = if half { pairs } else { 0 };
    let nfull = full.then_some(2 * pairs);
    let nall = nhalf.max(nfull.unwrap_or(0));
    let mut t = String::from("\n");
    let mut rows = vec![
        ("Nlocal:  ", nlocal),
        ("Nghost:  ", nghost),
        ("Neighs:  ", nhalf as f64),
    ];
    if let Some(n) = nfull {
        rows.push(("FullNghs:", n as f64));
    }
    for (label, v) in rows {
        t.push_str(&format!(
            "{label}  {:>11} ave {:>11} max {:>11} min\nHistogram: 1 0 0 0 0 0 0 0 0 0\n",
            g(v),
            g(v),
            g(v)
        ));
    }
    t.push_str(&format!("\nTotal # of neighbors = {nall}\n"));
    let ave = if nlocal > 0.0 {
        nall as f64 / nlocal
    } else {
        0.0
    };
    t.push_str(&format!(
        "Ave neighs/atom = {}\n",
        format::format_g(ave, 8, false)
    ));
    if sim.atoms.style.molecular {
        let nspec: usize = sim.atoms.nspecial.iter().map(|n| n[2]).sum();
        let ave = if nlocal > 0.0 {
            nspec as f64 / nlocal
        } else {
            0.0
        };
        t.push_str(&format!(
            "Ave special neighs/atom = {}\n",
            format::format_g(ave, 8, false)
        ));
    }
    t.push_str(&format!("Neighbor list builds = {}\n", sim.neighbor.nbuild));
    if sim.neighbor.check {
        t.push_str(&format!("Dangerous builds = {}\n", sim.neighbor.ndanger));
    } else {
        t.push_str("Dangerous builds not checked\n");
    }
    t
}

#[cfg(test)]
mod tests;
