//! A C `printf` for one double (`%[flags][width][.prec](e|f|g|E|F|G)` plus literal text and
//! `%%`), used by `$(expr:%fmt)` and format-style variables.

use crate::bail;
use crate::err;
use crate::error::Result;
use crate::output::format::{Arg, Format};

/// Format `v` with a C format string holding at most one floating-point conversion
/// (`%f %e %g` and upper-case forms), as LAMMPS's format-style variables and
/// `$(expr:fmt)` allow.
pub fn cformat(fmt: &str, v: f64) -> Result<String> {
    let f = Format::parse(fmt).map_err(|_| err!("Incorrect conversion in format string"))?;
    if f.nconv() > 1
        || f.specs()
            .iter()
            .any(|s| !matches!(s.conv, 'f' | 'F' | 'e' | 'E' | 'g' | 'G'))
    {
        bail!("Incorrect conversion in format string");
    }
    f.apply(&[Arg::Float(v)])
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn like_c() {
        assert_eq!(
            cformat("%.20g", 1.0 / 3.0).unwrap(),
            "0.33333333333333331483"
        );
        assert_eq!(cformat("%10.4f", 2f64.sqrt()).unwrap(), "    1.4142");
        assert_eq!(cformat("%.3e", 1.0 / 3.0).unwrap(), "3.333e-01");
        assert_eq!(cformat("%5.1f", 10.0).unwrap(), " 10.0");
        assert_eq!(cformat("%-6.1f|", -1.25).unwrap(), "-1.2  |");
        assert_eq!(cformat("%08.3f", -1.5).unwrap(), "-001.500");
        assert_eq!(cformat("x=%.2G%%", 1e-7).unwrap(), "x=1E-07%");
        assert_eq!(cformat("%.15g", 0.1 + 0.2).unwrap(), "0.3");
    }
}
