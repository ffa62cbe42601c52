//! Input-language commands (variable, print, if, jump, label, next, include, log, echo,
//! quit, clear...). OWNER: input helper.

use super::{lexer, run_source, variable, Source, MAX_FILES};
use crate::bail;
use crate::commands::CommandFn;
use crate::error::{Error, Result};
use crate::sim::Sim;
use std::io::Write;

/// Commands registered by this module.
pub const COMMANDS: &[(&str, CommandFn)] = &[
    ("clear", clear),
    ("echo", echo),
    ("if", if_command),
    ("include", include),
    ("jump", jump),
    ("label", label),
    ("log", log),
    ("next", next),
    ("print", print),
    ("quit", quit),
    ("shell", shell),
    ("variable", variable_command),
];

/// `variable name style args...`
fn variable_command(sim: &mut Sim, args: &[String]) -> Result<()> {
    variable::set(sim, args)
}

/// `print "text" [file F] [append F] [screen yes|no] [universe yes|no]`
fn print(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal print command: missing argument(s)");
    }
    let text = lexer::substitute(sim, &args[0], false)?;
    let mut file: Option<std::fs::File> = None;
    let mut screen = true;
    let mut universe = false;
    let mut i = 1;
    while i < args.len() {
        let key = args[i].as_str();
        match key {
            "file" | "append" => {
                if i + 2 > args.len() {
                    bail!("Illegal print {key} command: missing argument(s)");
                }
                let path = &args[i + 1];
                let f = if key == "file" {
                    std::fs::File::create(path)
                } else {
                    std::fs::OpenOptions::new()
                        .create(true)
                        .append(true)
                        .open(path)
                };
                file = Some(f.map_err(|e| {
                    Error::new(format!(
                        "Cannot open print file {path}: {}",
                        super::io_reason(&e)
                    ))
                })?);
                i += 2;
            }
            "screen" | "universe" => {
                if i + 2 > args.len() {
                    bail!("Illegal print {key} command: missing argument(s)");
                }
                let v = crate::util::logical(&args[i + 1])?;
                if key == "screen" {
                    screen = v;
                } else {
                    universe = v;
                }
                i += 2;
            }
            _ => bail!("Unknown print keyword: {key}"),
        }
    }
    if screen {
        sim.message(&text);
    }
    if let Some(mut f) = file {
        writeln!(f, "{text}")?;
    }
    if universe {
        sim.message(&text);
    }
    Ok(())
}

/// `if "cond" then "cmd" ... [elif "cond" "cmd" ...] [else "cmd" ...]`
fn if_command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() < 3 {
        bail!("Illegal if command: missing argument(s)");
    }
    let cond = lexer::substitute(sim, &args[0], false)?;
    let mut btest = variable::evaluate_boolean(&cond)?;
    if args[1] != "then" {
        bail!(
            "Illegal if command: expected \"then\" but found \"{}\"",
            args[1]
        );
    }
    let is_branch = |s: &str| s == "elif" || s == "else";
    let mut first = 2;
    let mut iarg = first;
    while iarg < args.len() && !is_branch(&args[iarg]) {
        iarg += 1;
    }
    let mut what = "if then";
    loop {
        if btest != 0.0 {
            let cmds = &args[first..iarg];
            if cmds.is_empty() {
                bail!("Illegal {what} command: missing argument(s)");
            }
            if cmds.iter().any(|c| c.is_empty()) {
                bail!("Illegal {what} command: execute command is empty");
            }
            for c in cmds {
                super::execute(sim, c)?;
            }
            return Ok(());
        }
        if iarg >= args.len() {
            return Ok(());
        }
        what = "if elif/else";
        if iarg + 2 > args.len() {
            bail!("Illegal if then command: missing argument(s)");
        }
        if args[iarg] == "elif" {
            let c = lexer::substitute(sim, &args[iarg + 1], false)?;
            btest = variable::evaluate_boolean(&c)?;
            first = iarg + 2;
        } else {
            btest = 1.0;
            first = iarg + 1;
        }
        iarg = first;
        while iarg < args.len() && !is_branch(&args[iarg]) {
            iarg += 1;
        }
    }
}

/// `include file`
fn include(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() != 1 {
        bail!("Illegal include command");
    }
    if sim.input.sources.len() >= MAX_FILES {
        bail!("Too many nested levels of input scripts");
    }
    let path = lexer::substitute(sim, &args[0], false)?;
    let src = Source::open(&path)?;
    run_source(sim, src)
}

/// `jump SELF|file [label]`
fn jump(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() || args.len() > 2 {
        bail!(
            "Illegal jump command: expected 1 or 2 argument(s) but found {}",
            args.len()
        );
    }
    if sim.input.jump_skip {
        sim.input.jump_skip = false;
        return Ok(());
    }
    if args[0] == "SELF" {
        match sim.input.sources.last_mut() {
            Some(src) => src.rewind(),
            None => bail!("Cannot use jump SELF outside of an input script"),
        }
    } else {
        let src = Source::open(&args[0])?;
        match sim.input.sources.last_mut() {
            Some(top) => *top = src,
            None => bail!("Cannot use jump outside of an input script"),
        }
    }
    if args.len() == 2 {
        sim.input.label_active = true;
        sim.input.labelstr = args[1].clone();
    }
    Ok(())
}

/// `label name`
fn label(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() != 1 {
        bail!(
            "Illegal label command: expected 1 argument but found {}",
            args.len()
        );
    }
    if sim.input.label_active && sim.input.labelstr == args[0] {
        sim.input.label_active = false;
    }
    Ok(())
}

/// `log file [append]` or `log none`
fn log(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() || args.len() > 2 {
        bail!(
            "Illegal log command: expected 1 or 2 argument(s) but found {}",
            args.len()
        );
    }
    let append = match args.get(1).map(|s| s.as_str()) {
        None => false,
        Some("append") => true,
        Some(k) => bail!("Unknown log keyword: {k}"),
    };
    sim.output.console.open_log(&args[0], append).map_err(|e| {
        Error::new(format!(
            "Cannot open logfile {}: {}",
            args[0],
            super::io_reason(&e)
        ))
    })
}

/// `next v1 [v2 ...]`
fn next(sim: &mut Sim, args: &[String]) -> Result<()> {
    if variable::next(sim, args)? {
        sim.input.jump_skip = true;
    }
    Ok(())
}

/// `echo none|screen|log|both`
fn echo(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.len() != 1 {
        bail!(
            "Illegal echo command: expected 1 argument but found {}",
            args.len()
        );
    }
    sim.input.set_echo(&args[0])
}

/// `quit [status]`
fn quit(_sim: &mut Sim, args: &[String]) -> Result<()> {
    match args.len() {
        0 => Err(Error::quit(0)),
        1 => {
            let n = crate::util::inumeric(&args[0])?;
            Err(Error::quit(n as i32))
        }
        n => bail!("Illegal quit command: expected 0 or 1 argument but found {n}"),
    }
}

/// `clear`: a fresh simulation; variables, the console and the input reader survive
/// (as in LAMMPS, where `Input` and `Variable` outlive `LAMMPS::destroy()`).
fn clear(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !args.is_empty() {
        bail!(
            "Illegal clear command: unexpected arguments but found {}",
            args.len()
        );
    }
    let console = std::mem::replace(
        &mut sim.output.console,
        crate::output::console::Console::silent(),
    );
    let vars = std::mem::take(&mut sim.vars);
    let input = std::mem::take(&mut sim.input);
    *sim = Sim::new(crate::output::Output::new(console));
    sim.vars = vars;
    sim.input = input;
    Ok(())
}

/// `shell ...`: not supported.
fn shell(_sim: &mut Sim, args: &[String]) -> Result<()> {
    bail!(
        "The shell command is not supported by rlmp (shell {})",
        args.join(" ")
    )
}
