//! Errors as values. Every failure in rlmp ends as an [`Error`] that the input driver
//! prints as `ERROR: <message> (<file>:<line>)` followed by `Last input line: ...`.

use std::fmt;

/// An rlmp error: a message in LAMMPS's words. Location is added by the input driver.
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    pub msg: String,
    /// Set by `quit N`: not an error, a requested exit with this status.
    pub quit: Option<i32>,
}

impl Error {
    pub fn new(msg: impl Into<String>) -> Self {
        Error {
            msg: msg.into(),
            quit: None,
        }
    }
    /// A clean exit requested by the `quit` command.
    pub fn quit(status: i32) -> Self {
        Error {
            msg: String::new(),
            quit: Some(status),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.msg)
    }
}

impl std::error::Error for Error {}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::new(format!("I/O error: {e}"))
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// `bail!("fmt", args)` returns an `Err(Error)` from the current function.
#[macro_export]
macro_rules! bail {
    ($($t:tt)*) => { return Err($crate::error::Error::new(format!($($t)*))) };
}

/// `err!("fmt", args)` builds an `Error` value.
#[macro_export]
macro_rules! err {
    ($($t:tt)*) => { $crate::error::Error::new(format!($($t)*)) };
}
