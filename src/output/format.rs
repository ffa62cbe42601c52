//! C `printf` number formatting (`%g`, `%e`, `%f`, `%d` with flags and widths), so that
//! rlmp prints numbers exactly as LAMMPS does. OWNER: output helper.

/// C's `%.{prec}g` (with `alt` = the `#` flag keeping trailing zeros).
pub fn format_g(v: f64, prec: usize, alt: bool) -> String {
    if v.is_nan() {
        return if v.is_sign_negative() {
            "-nan".into()
        } else {
            "nan".into()
        };
    }
    if v.is_infinite() {
        return if v < 0.0 { "-inf".into() } else { "inf".into() };
    }
    let p = if prec == 0 { 1 } else { prec };
    // Exponent after rounding to p significant digits.
    let e_repr = format!("{:.*e}", p - 1, v);
    let epos = e_repr.find('e').unwrap();
    let x: i32 = e_repr[epos + 1..].parse().unwrap();
    if (x as i64) < p as i64 && x >= -4 {
        let decimals = (p as i32 - 1 - x).max(0) as usize;
        let mut s = format!("{:.*}", decimals, v);
        if !alt {
            strip_zeros(&mut s);
        }
        s
    } else {
        let mut mant = e_repr[..epos].to_string();
        if !alt {
            strip_zeros(&mut mant);
        }
        let sign = if x < 0 { '-' } else { '+' };
        format!("{mant}e{sign}{:02}", x.abs())
    }
}

/// C's `%.{prec}e`.
pub fn format_e(v: f64, prec: usize) -> String {
    if !v.is_finite() {
        return format_g(v, 6, false);
    }
    let r = format!("{:.*e}", prec, v);
    let epos = r.find('e').unwrap();
    let x: i32 = r[epos + 1..].parse().unwrap();
    let sign = if x < 0 { '-' } else { '+' };
    format!("{}e{sign}{:02}", &r[..epos], x.abs())
}

fn strip_zeros(s: &mut String) {
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn g_matches_c() {
        assert_eq!(format_g(0.0, 6, false), "0");
        assert_eq!(format_g(1.0 / 3.0, 15, false), "0.333333333333333");
        assert_eq!(format_g(1e-5, 6, false), "1e-05");
        assert_eq!(format_g(123456789.0, 6, false), "1.23457e+08");
        assert_eq!(format_g(-1.34585123, 6, false), "-1.34585");
        assert_eq!(format_g(100000.0, 6, false), "100000");
        assert_eq!(format_g(1000000.0, 6, false), "1e+06");
        assert_eq!(format_g(0.0001, 6, false), "0.0001");
        assert_eq!(format_e(3.0, 16), "3.0000000000000000e+00");
    }
}
