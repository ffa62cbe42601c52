//! Small parsing helpers shared by all commands, with LAMMPS's error texts.

use crate::error::Result;
use crate::{bail, err};

/// Parse a floating-point argument as LAMMPS's `utils::numeric` does.
pub fn numeric(s: &str) -> Result<f64> {
    let t = s.trim();
    let ok = !t.is_empty()
        && t.chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '+' | '-' | '.' | 'e' | 'E'));
    match (ok, t.parse::<f64>()) {
        (true, Ok(v)) if v.is_finite() => Ok(v),
        (true, Ok(_)) => Err(err!(
            "Floating point number {t} in input script or data file is out of range"
        )),
        _ => Err(err!(
            "Expected floating point parameter instead of '{s}' in input script or data file"
        )),
    }
}

/// Parse an integer argument as LAMMPS's `utils::inumeric` does.
pub fn inumeric(s: &str) -> Result<i64> {
    let t = s.trim();
    t.parse::<i64>().map_err(|_| {
        err!("Expected integer parameter instead of '{s}' in input script or data file")
    })
}

/// Parse an integer argument that must fit LAMMPS's 32-bit `int` (`utils::inumeric`).
pub fn inumeric32(s: &str) -> Result<i64> {
    let v = inumeric(s)?;
    if v < i32::MIN as i64 || v > i32::MAX as i64 {
        bail!(
            "Integer {} in input script or data file is out of range",
            s.trim()
        );
    }
    Ok(v)
}

/// Parse a non-negative index (type, count).
pub fn unumeric(s: &str) -> Result<usize> {
    let v = inumeric(s)?;
    if v < 0 {
        bail!("Expected non-negative integer parameter instead of '{s}'");
    }
    Ok(v as usize)
}

/// `yes`/`no` (also `on`/`off`, `true`/`false`, `1`/`0`) as LAMMPS's `utils::logical`.
pub fn logical(s: &str) -> Result<bool> {
    match s.to_ascii_lowercase().as_str() {
        "yes" | "on" | "true" | "1" => Ok(true),
        "no" | "off" | "false" | "0" => Ok(false),
        _ => Err(err!(
            "Expected boolean parameter instead of '{s}' in input script or data file"
        )),
    }
}

/// Expand a type range `N`, `*`, `N*`, `*M`, `N*M` within `[nmin, nmax]` (LAMMPS
/// `utils::bounds`). Returns the inclusive range.
pub fn bounds(s: &str, nmin: i64, nmax: i64) -> Result<(i64, i64)> {
    let (lo, hi) = match s.find('*') {
        None => {
            let v = inumeric(s)?;
            (v, v)
        }
        Some(p) => {
            let a = &s[..p];
            let b = &s[p + 1..];
            let lo = if a.is_empty() { nmin } else { inumeric(a)? };
            let hi = if b.is_empty() { nmax } else { inumeric(b)? };
            (lo, hi)
        }
    };
    if lo < nmin || hi > nmax || lo > hi {
        bail!("Numeric index {s} is out of bounds ({nmin}-{nmax})");
    }
    Ok((lo, hi))
}

/// Check that `args` has at least `n` entries, else LAMMPS's "Illegal ... command" error.
pub fn need(args: &[String], n: usize, cmd: &str) -> Result<()> {
    if args.len() < n {
        bail!("Illegal {cmd} command: missing argument(s)");
    }
    Ok(())
}

/// Format a double with `%.15g`, as LAMMPS's `Variable::retrieve` does for equal-style
/// variables (the 15-digit rounding trap), and thermo/print paths that use `%.15g`.
pub fn fmt_g15(v: f64) -> String {
    crate::output::format::format_g(v, 15, false)
}

/// Format a double the way the C `%.*g` conversion does.
pub fn fmt_g(v: f64, prec: usize) -> String {
    crate::output::format::format_g(v, prec, false)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn bounds_forms() {
        assert_eq!(bounds("*", 1, 4).unwrap(), (1, 4));
        assert_eq!(bounds("2*", 1, 4).unwrap(), (2, 4));
        assert_eq!(bounds("*3", 1, 4).unwrap(), (1, 3));
        assert_eq!(bounds("2*3", 1, 4).unwrap(), (2, 3));
        assert_eq!(bounds("3", 1, 4).unwrap(), (3, 3));
        assert!(bounds("5", 1, 4).is_err());
        assert!(numeric("1.5e-3").is_ok());
        assert!(numeric("abc").is_err());
    }
}

/// The rotation arithmetic shared by `displace_atoms rotate` and `fix move rotate`
/// (LAMMPS's, operation for operation): for a point `x`, an axis through `point` with
/// unit vector `r`, and the cosine and sine of the angle, returns `(c, disp)` where
/// `c = ((x - point).r) r` is the part along the axis and `disp = a cos + (r x a) sin`
/// (with `a = x - point - c`) the rotated perpendicular part; the rotated point is
/// `point + c + disp`.
pub fn rotate_about_axis(
    x: [f64; 3],
    point: [f64; 3],
    r: [f64; 3],
    cosine: f64,
    sine: f64,
) -> ([f64; 3], [f64; 3]) {
    let d = [x[0] - point[0], x[1] - point[1], x[2] - point[2]];
    let ddotr = d[0] * r[0] + d[1] * r[1] + d[2] * r[2];
    let c = [ddotr * r[0], ddotr * r[1], ddotr * r[2]];
    let a = [d[0] - c[0], d[1] - c[1], d[2] - c[2]];
    let b = [
        r[1] * a[2] - r[2] * a[1],
        r[2] * a[0] - r[0] * a[2],
        r[0] * a[1] - r[1] * a[0],
    ];
    let disp = [
        a[0] * cosine + b[0] * sine,
        a[1] * cosine + b[1] * sine,
        a[2] * cosine + b[2] * sine,
    ];
    (c, disp)
}
