//! The LAMMPS input language. OWNER: input helper.
//!
//! * [`lexer`]: comments, continuation, quotes, `$` substitution, words;
//! * [`formula`] and [`eval`]: the equal/atom-style formula language;
//! * [`variable`]: variable styles, `next`, retrieval;
//! * [`boolean`]: `if` conditions;
//! * [`commands`]: variable, print, if, label, jump, next, include, log, echo, quit, clear.
//!
//! The reader state (the stack of input files, label search, jump skipping, echo
//! settings) lives in [`InputState`] inside the `Sim`, so that commands run through
//! [`execute`] (from `if`, `run every`, ...) can change the control flow.

pub mod boolean;
pub mod commands;
pub mod eval;
pub mod formula;
pub mod lexer;
pub mod printf;
pub mod variable;

use crate::bail;
use crate::error::{Error, Result};
use crate::output::console::Console;
use crate::sim::Sim;

/// Most input files open at once (LAMMPS's `LMP_MAXFILE`).
pub const MAX_FILES: usize = 32;

/// One open input file: its lines (read whole) and the read position.
#[derive(Debug, Clone)]
pub struct Source {
    /// File name as given (`stdin` for standard input).
    pub name: String,
    lines: Vec<String>,
    pos: usize,
    /// Line number of the command being executed.
    pub line_no: usize,
}

impl Source {
    /// A source from text.
    pub fn from_text(name: &str, text: &str) -> Source {
        Source {
            name: name.to_string(),
            lines: text.split('\n').map(|l| l.to_string()).collect(),
            pos: 0,
            line_no: 0,
        }
    }

    /// Open a file (LAMMPS's wording when it cannot be read).
    pub fn open(path: &str) -> Result<Source> {
        match std::fs::read(path) {
            Ok(bytes) => {
                let mut text = String::from_utf8_lossy(&bytes).into_owned();
                if text.ends_with('\n') {
                    text.pop();
                }
                Ok(Source::from_text(path, &text))
            }
            Err(e) => bail!("Cannot open input script {path}: {}", io_reason(&e)),
        }
    }

    /// Restart from the first line (`jump SELF`).
    pub fn rewind(&mut self) {
        self.pos = 0;
    }
}

/// The C library's wording of an I/O error (as `utils::getsyserror` prints it).
pub fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "No such file or directory".into(),
        std::io::ErrorKind::PermissionDenied => "Permission denied".into(),
        _ => {
            let s = e.to_string();
            match s.find(" (os error") {
                Some(p) => s[..p].to_string(),
                None => s,
            }
        }
    }
}

/// Where the first error happened, for `ERROR: ... (file:line)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorPlace {
    pub file: String,
    pub line: usize,
}

/// The input reader's state: file stack, labels, jump requests, echo settings.
#[derive(Debug, Clone)]
pub struct InputState {
    /// Open input files; the last is the current one (`jump` acts on it).
    pub sources: Vec<Source>,
    /// Skipping commands until `label <labelstr>`.
    pub label_active: bool,
    pub labelstr: String,
    /// Set by `next` when a variable is exhausted: the next `jump` is skipped.
    pub jump_skip: bool,
    pub echo_screen: bool,
    pub echo_log: bool,
    /// The command line being executed (`Last input line:`).
    pub last_line: String,
    /// Location of the first error (set by the file reader).
    pub error_place: Option<ErrorPlace>,
    /// Nesting of [`execute`] calls (an `if` running an `if` ...), bounded.
    pub exec_depth: usize,
    /// The non-ASCII warning was printed (LAMMPS prints it once).
    pub utf8_warned: bool,
}

impl Default for InputState {
    fn default() -> Self {
        InputState {
            sources: Vec::new(),
            label_active: false,
            labelstr: String::new(),
            jump_skip: false,
            echo_screen: false,
            echo_log: true,
            last_line: String::new(),
            error_place: None,
            exec_depth: 0,
            utf8_warned: false,
        }
    }
}

impl InputState {
    /// Echo one line to screen and/or log per the `echo` setting.
    pub fn echo_text(&self, console: &mut Console, text: &str) {
        if self.echo_screen {
            console.screen_only(text);
        }
        if self.echo_log {
            console.log_only(text);
        }
    }

    /// Set the echo mode from `none|screen|log|both`.
    pub fn set_echo(&mut self, mode: &str) -> Result<()> {
        let (s, l) = match mode {
            "none" => (false, false),
            "screen" => (true, false),
            "log" => (false, true),
            "both" => (true, true),
            _ => bail!("Unknown echo keyword: {mode}"),
        };
        self.echo_screen = s;
        self.echo_log = l;
        Ok(())
    }
}

/// Execute one command line (as if it were read from the deck): substitution, word
/// splitting, dispatch. Used by `if`, `run every`, and `-var`-driven code paths.
pub fn execute(sim: &mut Sim, line: &str) -> Result<()> {
    if sim.input.exec_depth >= MAX_EXEC_DEPTH {
        bail!("Too many nested commands (if/include/jump) in input");
    }
    sim.input.exec_depth += 1;
    let r = execute_one(sim, line);
    sim.input.exec_depth -= 1;
    r
}

/// Most nested [`execute`] calls (protects the stack from self-invoking `if` commands).
pub const MAX_EXEC_DEPTH: usize = 256;

fn execute_one(sim: &mut Sim, line: &str) -> Result<()> {
    if !sim.input.label_active {
        let st = &sim.input;
        st.echo_text(&mut sim.output.console, line);
    }
    sim.input.last_line = line.to_string();
    let mut copy = lexer::strip_comment(line)?;
    if !copy.is_ascii() {
        copy = lexer::utf8_subst(&copy);
        if !sim.input.utf8_warned {
            sim.input.utf8_warned = true;
            sim.warning("Detected non-ASCII characters in input. Will try to continue by replacing with ASCII equivalents where known.");
        }
    }
    let copy = if sim.input.label_active {
        copy
    } else {
        lexer::substitute(sim, &copy, true)?
    };
    let words = lexer::split_words(&copy)?;
    let Some((cmd, args)) = words.split_first() else {
        return Ok(());
    };
    if sim.input.label_active && cmd != "label" {
        return Ok(());
    }
    match crate::commands::lookup(cmd) {
        Some(f) => f(sim, args),
        None => bail!("Unknown command: {line}"),
    }
}

/// Run the commands of the source at stack position `level` until it ends.
pub fn run_level(sim: &mut Sim, level: usize) -> Result<()> {
    loop {
        let next = match sim.input.sources.get_mut(level) {
            Some(src) => {
                let r = lexer::read_command(&src.lines, &mut src.pos);
                if let Some((_, no)) = &r {
                    src.line_no = *no;
                }
                r
            }
            None => None,
        };
        let Some((line, no)) = next else {
            if sim.input.label_active {
                return Err(locate(
                    sim,
                    level,
                    no_line(sim, level),
                    Error::new("Label wasn't found in input script"),
                ));
            }
            return Ok(());
        };
        if let Err(e) = execute(sim, &line) {
            return Err(locate(sim, level, no, e));
        }
    }
}

fn no_line(sim: &Sim, level: usize) -> usize {
    sim.input.sources.get(level).map(|s| s.line_no).unwrap_or(0)
}

/// Record the place of the first error (not for `quit`).
fn locate(sim: &mut Sim, level: usize, line: usize, e: Error) -> Error {
    if e.quit.is_none() && sim.input.error_place.is_none() {
        let file = sim
            .input
            .sources
            .get(level)
            .map(|s| s.name.clone())
            .unwrap_or_default();
        sim.input.error_place = Some(ErrorPlace { file, line });
    }
    e
}

/// Read and run a whole input source (the `-in` file or standard input) on top of the
/// file stack.
pub fn run_source(sim: &mut Sim, src: Source) -> Result<()> {
    if sim.input.sources.len() >= MAX_FILES {
        bail!("Too many nested levels of input scripts");
    }
    sim.input.sources.push(src);
    let level = sim.input.sources.len() - 1;
    let r = run_level(sim, level);
    sim.input.sources.truncate(level);
    r
}

/// Run a deck given as text (tests, library use).
pub fn run_string(sim: &mut Sim, name: &str, text: &str) -> Result<()> {
    run_source(sim, Source::from_text(name, text))
}

/// The two lines LAMMPS prints for an error: `ERROR: msg (file:line)` and
/// `Last input line: ...` (the second only when a line was being executed).
pub fn error_lines(sim: &Sim, e: &Error) -> Vec<String> {
    let mut v = Vec::new();
    match &sim.input.error_place {
        Some(p) if !p.file.is_empty() => {
            v.push(format!("ERROR: {} ({}:{})", e.msg, p.file, p.line));
        }
        _ => v.push(format!("ERROR: {}", e.msg)),
    }
    if !sim.input.last_line.is_empty() {
        v.push(format!("Last input line: {}", sim.input.last_line));
    }
    v
}

#[cfg(test)]
mod tests;
