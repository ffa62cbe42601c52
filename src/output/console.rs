//! Screen and log file (LAMMPS's `screen` and `logfile`). Shared by all layers.

use std::fs::File;
use std::io::Write;

/// Where text goes: the screen (stdout or a file, or nowhere) and the log file.
pub struct Console {
    pub screen: Option<Box<dyn Write + Send>>,
    pub log: Option<Box<dyn Write + Send>>,
    /// Flush after every line (thermo_modify flush yes).
    pub flush: bool,
}

impl Default for Console {
    /// Screen = stdout, no log.
    fn default() -> Self {
        Console {
            screen: Some(Box::new(std::io::stdout())),
            log: None,
            flush: false,
        }
    }
}

impl Console {
    /// A console writing nowhere (for tests).
    pub fn silent() -> Self {
        Console {
            screen: None,
            log: None,
            flush: false,
        }
    }

    /// Open (truncate, or append) a log file; `none` closes it.
    pub fn open_log(&mut self, path: &str, append: bool) -> std::io::Result<()> {
        if let Some(l) = self.log.as_mut() {
            let _ = l.flush();
        }
        if path == "none" {
            self.log = None;
            return Ok(());
        }
        let f = if append {
            std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(path)?
        } else {
            File::create(path)?
        };
        self.log = Some(Box::new(std::io::BufWriter::new(f)));
        Ok(())
    }

    /// Text (with a trailing newline added when missing) to screen and log.
    pub fn message(&mut self, text: &str) {
        self.write_both(text);
    }

    /// `WARNING: text` to screen and log; a warning that LAMMPS documents on its
    /// error pages gets LAMMPS's second line `For more information see
    /// https://docs.lammps.org/errNNNN (source:line)` (see [`WARNING_PAGES`]).
    pub fn warning(&mut self, text: &str) {
        match warning_page(text) {
            Some((page, at)) => self.write_both(&format!(
                "WARNING: {text}\nFor more information see https://docs.lammps.org/err{page:04} ({at})"
            )),
            None => self.write_both(&format!("WARNING: {text}")),
        }
    }

    /// Text to the screen only.
    pub fn screen_only(&mut self, text: &str) {
        if let Some(s) = self.screen.as_mut() {
            let _ = writeln_maybe(s, text);
            if self.flush {
                let _ = s.flush();
            }
        }
    }

    /// Text to the log only.
    pub fn log_only(&mut self, text: &str) {
        if let Some(l) = self.log.as_mut() {
            let _ = writeln_maybe(l, text);
            if self.flush {
                let _ = l.flush();
            }
        }
    }

    fn write_both(&mut self, text: &str) {
        self.screen_only(text);
        self.log_only(text);
    }

    /// Flush both streams.
    pub fn flush_all(&mut self) {
        if let Some(s) = self.screen.as_mut() {
            let _ = s.flush();
        }
        if let Some(l) = self.log.as_mut() {
            let _ = l.flush();
        }
    }
}

fn writeln_maybe(w: &mut Box<dyn Write + Send>, text: &str) -> std::io::Result<()> {
    if text.ends_with('\n') {
        w.write_all(text.as_bytes())
    } else {
        w.write_all(text.as_bytes())?;
        w.write_all(b"\n")
    }
}

impl Drop for Console {
    fn drop(&mut self) {
        self.flush_all();
    }
}

/// The warnings that LAMMPS (22 Jul 2025) follows with a link to its error pages:
/// (message, page number, the source location LAMMPS prints after the link).
pub const WARNING_PAGES: &[(&str, u32, &str)] = &[
    ("Inconsistent image flags", 27, "src/src/domain.cpp:1052"),
    (
        "No fixes with time integration, atoms won't move",
        28,
        "src/src/verlet.cpp:60",
    ),
];

/// The error page and source location of a warning, when LAMMPS links one.
pub fn warning_page(text: &str) -> Option<(u32, &'static str)> {
    WARNING_PAGES
        .iter()
        .find(|(m, _, _)| *m == text)
        .map(|&(_, page, at)| (page, at))
}

#[cfg(test)]
mod warning_page_tests {
    #[test]
    fn linked_warnings() {
        assert_eq!(
            super::warning_page("No fixes with time integration, atoms won't move"),
            Some((28, "src/src/verlet.cpp:60"))
        );
        assert_eq!(super::warning_page("Lost atoms"), None);
    }
}
