//! `rlmp`: run a LAMMPS input deck (`rlmp -in deck.in` like `lmp -in deck.in`).
//!
//! Exit status: 0 on success, 1 after an `ERROR:` line, N after `quit N`.

use rlmp::output::console::Console;
use rlmp::output::Output;
use rlmp::{cli, input, Sim};
use std::io::{Read, Write};
use std::time::Instant;

fn main() {
    let start = Instant::now();
    let opts = match cli::parse(std::env::args().skip(1)) {
        Ok(o) => o,
        Err(e) => {
            println!("ERROR: {e}");
            std::process::exit(1);
        }
    };
    if opts.help {
        print!("{}", cli::help_text());
        let _ = std::io::stdout().flush();
        std::process::exit(0);
    }
    // The whole run happens on a worker of the pool, so that the parallel loops it
    // starts run inline there instead of handing work to another thread and waiting.
    // Without a pool the run still gets a thread with the workers' large stack (the
    // formula nesting bounds are sized for it).
    let code = match thread_pool() {
        Some(pool) => pool.install(|| run(&opts, start)),
        None => std::thread::scope(|s| {
            std::thread::Builder::new()
                .stack_size(STACK_BYTES)
                .spawn_scoped(s, || run(&opts, start))
                .map(|h| h.join().unwrap_or(1))
                .unwrap_or_else(|_| run(&opts, start))
        }),
    };
    std::process::exit(code);
}

/// Stack of the thread the run happens on (64 MiB).
const STACK_BYTES: usize = 64 << 20;

/// The rayon pool: `RAYON_NUM_THREADS` threads (rayon reads it itself), else
/// `OMP_NUM_THREADS` as LAMMPS users set it, else all cores. Workers get a large stack
/// (deeply nested decks recurse). `None` when the pool cannot be built (the run then
/// uses rayon's global pool).
fn thread_pool() -> Option<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new().stack_size(STACK_BYTES);
    if std::env::var_os("RAYON_NUM_THREADS").is_none() {
        let n = std::env::var("OMP_NUM_THREADS")
            .ok()
            .and_then(|v| v.trim().parse::<usize>().ok())
            .filter(|&n| n > 0);
        if let Some(n) = n {
            b = b.num_threads(n);
        }
    }
    b.build().ok()
}

/// Build the console from `-screen` and `-log`.
fn console(opts: &cli::Options) -> Result<Console, String> {
    let mut c = Console::default();
    match opts.screen.as_deref() {
        None => {}
        Some("none") => c.screen = None,
        Some(path) => match std::fs::File::create(path) {
            Ok(f) => c.screen = Some(Box::new(std::io::BufWriter::new(f))),
            Err(e) => {
                return Err(format!(
                    "Cannot open screen file {path}: {}",
                    input::io_reason(&e)
                ))
            }
        },
    }
    if opts.log != "none" {
        if let Err(e) = c.open_log(&opts.log, false) {
            return Err(format!(
                "Cannot open logfile {}: {}",
                opts.log,
                input::io_reason(&e)
            ));
        }
    }
    Ok(c)
}

fn run(opts: &cli::Options, start: Instant) -> i32 {
    let console = match console(opts) {
        Ok(c) => c,
        Err(msg) => {
            println!("ERROR: {msg}");
            return 1;
        }
    };
    let mut sim = Sim::new(Output::new(console));
    sim.message(&format!("rlmp (LAMMPS {} compatible)", rlmp::VERSION));
    match cli::suffix_effect(&opts.suffix) {
        Ok((mixed, warnings)) => {
            for w in warnings {
                sim.warning(&w);
            }
            if mixed {
                sim.force.precision = rlmp::styles::pair::sph_fused::Precision::Mixed;
            }
        }
        Err(msg) => {
            sim.message(&format!("ERROR: {msg}"));
            sim.output.console.flush_all();
            return 1;
        }
    }
    let result = setup_and_run(&mut sim, opts);
    let code = match result {
        Ok(()) => {
            let secs = start.elapsed().as_secs();
            sim.message(&format!(
                "Total wall time: {}:{:02}:{:02}",
                secs / 3600,
                (secs / 60) % 60,
                secs % 60
            ));
            0
        }
        Err(e) if e.quit.is_some() => e.quit.unwrap_or(0),
        Err(e) => {
            for line in input::error_lines(&sim, &e) {
                sim.message(&line);
            }
            1
        }
    };
    sim.output.console.flush_all();
    drop(sim);
    code
}

fn setup_and_run(sim: &mut Sim, opts: &cli::Options) -> rlmp::Result<()> {
    if let Some(mode) = &opts.echo {
        sim.input.set_echo(mode)?;
    }
    for (name, values) in &opts.vars {
        sim.vars.set_index(name, values)?;
    }
    let src = match &opts.input {
        Some(path) => input::Source::open(path)?,
        None => {
            let mut text = String::new();
            std::io::stdin().read_to_string(&mut text)?;
            if text.ends_with('\n') {
                text.pop();
            }
            input::Source::from_text("stdin", &text)
        }
    };
    input::run_source(sim, src)
}
