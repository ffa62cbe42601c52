//! C `printf` number formatting (`%g`, `%e`, `%f`, `%d` with flags and widths), so that
//! rlmp prints numbers exactly as LAMMPS does. OWNER: output helper.

use crate::bail;
use crate::error::Result;

/// Largest width or precision of a format (Rust's formatter stops at 65535; C's
/// would print that many characters).
pub const MAX_FIELD: usize = 65535;

/// C's `%.{prec}g` (with `alt` = the `#` flag keeping trailing zeros).
pub fn format_g(v: f64, prec: usize, alt: bool) -> String {
    let mut s = String::new();
    format_g_into(&mut s, v, prec, alt);
    s
}

/// A fixed-size text buffer for one formatted number (no allocation); writing past
/// its 64 bytes fails.
pub(crate) struct Stack {
    b: [u8; 64],
    n: usize,
}

impl Stack {
    /// An empty buffer.
    pub(crate) fn new() -> Stack {
        Stack { b: [0; 64], n: 0 }
    }
    /// The text written.
    pub(crate) fn as_str(&self) -> &str {
        std::str::from_utf8(&self.b[..self.n]).unwrap_or("")
    }
}

impl std::fmt::Write for Stack {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let e = self.n + s.len();
        if e > self.b.len() {
            return Err(std::fmt::Error);
        }
        self.b[self.n..e].copy_from_slice(s.as_bytes());
        self.n = e;
        Ok(())
    }
}

/// [`format_g`] appended to `out`. The `e` form is formatted once (the exponent after
/// rounding to `prec` significant digits); the `f` form, where C's rule picks it, is
/// made from the same digits: both round the exact value at the same decimal place.
pub fn format_g_into(out: &mut String, v: f64, prec: usize, alt: bool) {
    use std::fmt::Write;
    if v.is_nan() {
        out.push_str(if v.is_sign_negative() { "-nan" } else { "nan" });
        return;
    }
    if v.is_infinite() {
        out.push_str(if v < 0.0 { "-inf" } else { "inf" });
        return;
    }
    let p = if prec == 0 { 1 } else { prec };
    let mut st = Stack { b: [0; 64], n: 0 };
    if write!(st, "{:.*e}", p - 1, v).is_err() {
        return format_g_long(out, v, p, alt);
    }
    let b = &st.b[..st.n];
    let Some(epos) = b.iter().position(|&c| c == b'e') else {
        return format_g_long(out, v, p, alt);
    };
    let (mut x, mut k) = (0i32, epos + 1);
    let xneg = b.get(k) == Some(&b'-');
    if xneg {
        k += 1;
    }
    for &c in &b[k..] {
        x = x * 10 + (c - b'0') as i32;
    }
    if xneg {
        x = -x;
    }
    let mant = &b[..epos];
    // the formatter writes only ASCII
    fn text(bs: &[u8]) -> &str {
        std::str::from_utf8(bs).unwrap_or("")
    }
    if (x as i64) < p as i64 && x >= -4 {
        let neg = mant.first() == Some(&b'-');
        let ds = if neg { &mant[1..] } else { mant };
        // the p significant digits
        let digit = |q: usize| if q == 0 { ds[0] } else { ds[q + 1] };
        if neg {
            out.push('-');
        }
        let mut frac = Stack { b: [0; 64], n: 0 };
        let push = |f: &mut Stack, c: u8| {
            if f.n < f.b.len() {
                f.b[f.n] = c;
                f.n += 1;
            }
        };
        if x >= 0 {
            for q in 0..=x as usize {
                out.push(digit(q) as char);
            }
            for q in x as usize + 1..p {
                push(&mut frac, digit(q));
            }
        } else {
            out.push('0');
            for _ in 0..(-x - 1) {
                push(&mut frac, b'0');
            }
            for q in 0..p {
                push(&mut frac, digit(q));
            }
        }
        let mut n = frac.n;
        if !alt {
            while n > 0 && frac.b[n - 1] == b'0' {
                n -= 1;
            }
        }
        if n > 0 {
            out.push('.');
            out.push_str(text(&frac.b[..n]));
        }
    } else {
        let mut m = mant.len();
        if !alt && mant.contains(&b'.') {
            while m > 0 && mant[m - 1] == b'0' {
                m -= 1;
            }
            if m > 0 && mant[m - 1] == b'.' {
                m -= 1;
            }
        }
        out.push_str(text(&mant[..m]));
        let sign = if x < 0 { '-' } else { '+' };
        let _ = write!(out, "e{sign}{:02}", x.abs());
    }
}

/// [`format_g_into`] for a precision too long for its buffer.
fn format_g_long(out: &mut String, v: f64, p: usize, alt: bool) {
    let e_repr = format!("{:.*e}", p - 1, v);
    let epos = e_repr.find('e').unwrap_or(e_repr.len());
    let x: i32 = e_repr
        .get(epos + 1..)
        .and_then(|t| t.parse().ok())
        .unwrap_or(0);
    if (x as i64) < p as i64 && x >= -4 {
        let decimals = (p as i32 - 1 - x).max(0) as usize;
        let mut s = format!("{:.*}", decimals, v);
        if !alt {
            strip_zeros(&mut s);
        }
        out.push_str(&s);
    } else {
        let mut mant = e_repr[..epos].to_string();
        if !alt {
            strip_zeros(&mut mant);
        }
        let sign = if x < 0 { '-' } else { '+' };
        out.push_str(&format!("{mant}e{sign}{:02}", x.abs()));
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

/// One argument of [`printf`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Arg<'a> {
    Int(i64),
    Float(f64),
    Str(&'a str),
}

/// One `%...` conversion of a C format string.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    pub left: bool,
    pub plus: bool,
    pub space: bool,
    pub alt: bool,
    pub zero: bool,
    pub width: usize,
    pub prec: Option<usize>,
    /// Conversion character (`d i u o x X f F e E g G s c`).
    pub conv: char,
}

/// A piece of a parsed format: literal text or a conversion.
#[derive(Debug, Clone, PartialEq)]
enum Piece {
    Text(String),
    Conv(Spec),
}

/// A parsed C `printf` format string; parse once, apply many times.
#[derive(Debug, Clone, PartialEq)]
pub struct Format {
    pieces: Vec<Piece>,
}

impl Format {
    /// Parse a C format string (`%d`, `%10d `, `% -14.8g`, `%15.10f`, `%.17g`, `%e`, `%s`,
    /// `%%` ...). Length modifiers (`l`, `ll`, `h`, `z`, `j`, `L`) are accepted and ignored.
    pub fn parse(fmt: &str) -> Result<Format> {
        let mut pieces = Vec::new();
        let mut text = String::new();
        let chars: Vec<char> = fmt.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if c != '%' {
                text.push(c);
                i += 1;
                continue;
            }
            i += 1;
            if i < chars.len() && chars[i] == '%' {
                text.push('%');
                i += 1;
                continue;
            }
            let mut spec = Spec {
                left: false,
                plus: false,
                space: false,
                alt: false,
                zero: false,
                width: 0,
                prec: None,
                conv: ' ',
            };
            while i < chars.len() {
                match chars[i] {
                    '-' => spec.left = true,
                    '+' => spec.plus = true,
                    ' ' => spec.space = true,
                    '#' => spec.alt = true,
                    '0' => spec.zero = true,
                    _ => break,
                }
                i += 1;
            }
            while i < chars.len() && chars[i].is_ascii_digit() {
                spec.width = spec.width * 10 + chars[i].to_digit(10).unwrap_or(0) as usize;
                if spec.width > MAX_FIELD {
                    bail!("Field width larger than {MAX_FIELD} in format string '{fmt}'");
                }
                i += 1;
            }
            if i < chars.len() && chars[i] == '*' {
                bail!("Unsupported '*' width in format string '{fmt}'");
            }
            if i < chars.len() && chars[i] == '.' {
                i += 1;
                let mut p = 0usize;
                if i < chars.len() && chars[i] == '*' {
                    bail!("Unsupported '*' precision in format string '{fmt}'");
                }
                while i < chars.len() && chars[i].is_ascii_digit() {
                    p = p * 10 + chars[i].to_digit(10).unwrap_or(0) as usize;
                    if p > MAX_FIELD {
                        bail!("Precision larger than {MAX_FIELD} in format string '{fmt}'");
                    }
                    i += 1;
                }
                spec.prec = Some(p);
            }
            while i < chars.len() && matches!(chars[i], 'l' | 'h' | 'L' | 'q' | 'j' | 'z' | 't') {
                i += 1;
            }
            if i >= chars.len() {
                bail!("Incomplete conversion in format string '{fmt}'");
            }
            spec.conv = chars[i];
            if !matches!(
                spec.conv,
                'd' | 'i' | 'u' | 'o' | 'x' | 'X' | 'f' | 'F' | 'e' | 'E' | 'g' | 'G' | 's' | 'c'
            ) {
                bail!(
                    "Unsupported conversion '%{}' in format string '{fmt}'",
                    spec.conv
                );
            }
            i += 1;
            if !text.is_empty() {
                pieces.push(Piece::Text(std::mem::take(&mut text)));
            }
            pieces.push(Piece::Conv(spec));
        }
        if !text.is_empty() {
            pieces.push(Piece::Text(text));
        }
        Ok(Format { pieces })
    }

    /// Number of conversions (arguments consumed).
    pub fn nconv(&self) -> usize {
        self.pieces
            .iter()
            .filter(|p| matches!(p, Piece::Conv(_)))
            .count()
    }

    /// The conversions, in order.
    pub fn specs(&self) -> Vec<&Spec> {
        self.pieces
            .iter()
            .filter_map(|p| match p {
                Piece::Conv(s) => Some(s),
                _ => None,
            })
            .collect()
    }

    /// Format `args` (extra arguments are ignored, as in C; missing ones are an error).
    pub fn apply(&self, args: &[Arg]) -> Result<String> {
        let mut out = String::new();
        self.apply_into(&mut out, args)?;
        Ok(out)
    }

    /// [`Format::apply`] appended to `out`.
    pub fn apply_into(&self, out: &mut String, args: &[Arg]) -> Result<()> {
        let mut k = 0;
        for p in &self.pieces {
            match p {
                Piece::Text(t) => out.push_str(t),
                Piece::Conv(s) => {
                    let Some(a) = args.get(k) else {
                        bail!("Not enough arguments for format string");
                    };
                    k += 1;
                    format_spec_into(out, s, *a);
                }
            }
        }
        Ok(())
    }
}

/// C `snprintf(fmt, args...)`: e.g. `printf("%10d ", &[Arg::Int(5)])`.
pub fn printf(fmt: &str, args: &[Arg]) -> Result<String> {
    Format::parse(fmt)?.apply(args)
}

/// [`format_spec`] appended to `out`; a finite number with `%g` is written in place.
pub fn format_spec_into(out: &mut String, s: &Spec, a: Arg) {
    let v = match a {
        Arg::Float(f) if s.conv == 'g' && f.is_finite() => f,
        _ => return out.push_str(&format_spec(s, a)),
    };
    let start = out.len();
    if v.is_sign_negative() {
        out.push('-');
    } else if s.plus {
        out.push('+');
    } else if s.space {
        out.push(' ');
    }
    let sign = out.len() - start;
    format_g_into(out, v.abs(), s.prec.unwrap_or(6), s.alt);
    // as `pad` (the text is ASCII: bytes are characters)
    let len = out.len() - start;
    if len < s.width {
        let fill = s.width - len;
        if s.left {
            out.extend(std::iter::repeat_n(' ', fill));
        } else if s.zero {
            out.insert_str(start + sign, &"0".repeat(fill));
        } else {
            out.insert_str(start, &" ".repeat(fill));
        }
    }
}

/// Format one value with one conversion spec, as C does.
pub fn format_spec(s: &Spec, a: Arg) -> String {
    let (sign_neg, body, numeric, is_float) = match s.conv {
        'd' | 'i' | 'u' | 'o' | 'x' | 'X' | 'c' => {
            let v: i64 = match a {
                Arg::Int(i) => i,
                Arg::Float(f) => f as i64,
                Arg::Str(t) => t.trim().parse().unwrap_or(0),
            };
            if s.conv == 'c' {
                let ch = char::from_u32(v as u32).unwrap_or('?');
                return pad(s, "", &ch.to_string(), false);
            }
            let neg = v < 0 && matches!(s.conv, 'd' | 'i');
            let mag = v.unsigned_abs();
            let mag = if matches!(s.conv, 'd' | 'i') {
                mag
            } else {
                v as u64
            };
            let mut digits = match s.conv {
                'o' => format!("{mag:o}"),
                'x' => format!("{mag:x}"),
                'X' => format!("{mag:X}"),
                _ => format!("{mag}"),
            };
            if let Some(p) = s.prec {
                if p == 0 && mag == 0 {
                    digits.clear();
                }
                if digits.len() < p {
                    digits.insert_str(0, &"0".repeat(p - digits.len()));
                }
            }
            if s.alt && mag != 0 {
                match s.conv {
                    'x' => digits.insert_str(0, "0x"),
                    'X' => digits.insert_str(0, "0X"),
                    'o' if !digits.starts_with('0') => digits.insert(0, '0'),
                    _ => {}
                }
            }
            (neg, digits, true, false)
        }
        's' => {
            let t: String = match a {
                Arg::Str(t) => t.to_string(),
                Arg::Int(i) => i.to_string(),
                Arg::Float(f) => format_g(f, 6, false),
            };
            let t = match s.prec {
                Some(p) => t.chars().take(p).collect(),
                None => t,
            };
            return pad(s, "", &t, false);
        }
        _ => {
            let v: f64 = match a {
                Arg::Float(f) => f,
                Arg::Int(i) => i as f64,
                Arg::Str(t) => t.trim().parse().unwrap_or(0.0),
            };
            let neg = v.is_sign_negative() && !v.is_nan();
            let m = v.abs();
            let p = s.prec.unwrap_or(6);
            let mut body = if !m.is_finite() {
                if m.is_nan() {
                    "nan".to_string()
                } else {
                    "inf".to_string()
                }
            } else {
                match s.conv {
                    'f' | 'F' => {
                        let mut b = format!("{:.*}", p, m);
                        if s.alt && p == 0 {
                            b.push('.');
                        }
                        b
                    }
                    'e' | 'E' => format_e(m, p),
                    _ => format_g(m, p, s.alt),
                }
            };
            if s.conv.is_ascii_uppercase() {
                body = body.to_uppercase();
            }
            let finite = v.is_finite();
            (neg, body, finite, true)
        }
    };
    let _ = is_float;
    let sign = if sign_neg {
        "-"
    } else if s.plus && matches!(s.conv, 'd' | 'i' | 'f' | 'F' | 'e' | 'E' | 'g' | 'G') {
        "+"
    } else if s.space && matches!(s.conv, 'd' | 'i' | 'f' | 'F' | 'e' | 'E' | 'g' | 'G') {
        " "
    } else {
        ""
    };
    let int_conv = matches!(s.conv, 'd' | 'i' | 'u' | 'o' | 'x' | 'X');
    let zero_ok = numeric && !(int_conv && s.prec.is_some());
    pad(s, sign, &body, zero_ok)
}

/// Apply width, `-` and `0` flags around `sign` + `body`.
fn pad(s: &Spec, sign: &str, body: &str, zero_ok: bool) -> String {
    let len = sign.chars().count() + body.chars().count();
    if len >= s.width {
        return format!("{sign}{body}");
    }
    let fill = s.width - len;
    if s.left {
        format!("{sign}{body}{}", " ".repeat(fill))
    } else if s.zero && zero_ok {
        format!("{sign}{}{body}", "0".repeat(fill))
    } else {
        format!("{}{sign}{body}", " ".repeat(fill))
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
    /// The direct `%g` writer gives the text of formatting twice (the `e` form for the
    /// exponent, then the `f` form), as before, for any value and precision.
    #[test]
    fn g_into_matches_two_pass() {
        fn two_pass(v: f64, p: usize, alt: bool) -> String {
            let mut s = String::new();
            format_g_long(&mut s, v, p.max(1), alt);
            s
        }
        let mut seed = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut vals = vec![
            0.0,
            -0.0,
            1.0,
            9.5,
            99.95,
            0.0001,
            0.00009999999999999999,
            1e15,
        ];
        for _ in 0..20000 {
            let r = next();
            let mant = (r >> 11) as f64 / (1u64 << 53) as f64;
            let e = ((r & 63) as i32) - 32;
            vals.push(if r & 64 != 0 { -mant } else { mant } * 10f64.powi(e));
            let b = f64::from_bits(next());
            if b.is_finite() {
                vals.push(b);
            }
            // values near a rounding boundary of 15 digits
            vals.push((mant * 1e6).round() / 1e6 * 10f64.powi(e / 4) - 5e-16);
        }
        for &v in &vals {
            for p in [0, 1, 2, 3, 6, 10, 14, 15, 16, 17, 20] {
                for alt in [false, true] {
                    assert_eq!(format_g(v, p, alt), two_pass(v, p, alt), "{v:e} p={p}");
                }
            }
        }
        let spec = |f: &str| Format::parse(f).unwrap();
        for f in ["%20.15g", "%g", "%-12.6g|", "%+08.3g", "% .4g", "%#10.5g"] {
            for &v in vals.iter().take(3000) {
                let mut s = String::new();
                spec(f).apply_into(&mut s, &[Arg::Float(v)]).unwrap();
                let Piece::Conv(c) = &spec(f).pieces[0] else {
                    panic!()
                };
                let mut want = format_spec(c, Arg::Float(v));
                if f.ends_with('|') {
                    want.push('|');
                }
                assert_eq!(s, want, "{f} {v:e}");
            }
        }
    }
    #[test]
    fn printf_matches_c() {
        let f = |s: &str, a: Arg| printf(s, &[a]).unwrap();
        assert_eq!(f("%10d ", Arg::Int(0)), "         0 ");
        assert_eq!(f("% -14.8g", Arg::Float(1.0)), " 1            ");
        assert_eq!(f("% -14.8g", Arg::Float(-1.4444444444)), "-1.4444444    ");
        assert_eq!(f("% -14.8g", Arg::Float(6.6064122e-24)), " 6.6064122e-24");
        assert_eq!(
            f("%15.10f", Arg::Float(275_922_406.535_630_5)),
            "275922406.5356305242"
        );
        assert_eq!(f("%15.10f", Arg::Float(3.3333e-6)), "   0.0000033333");
        assert_eq!(f("%-1.16e", Arg::Float(0.006)), "6.0000000000000001e-03");
        assert_eq!(f("%.17g", Arg::Float(0.1)), "0.10000000000000001");
        assert_eq!(f("%5d", Arg::Int(-3)), "   -3");
        assert_eq!(f("%05d", Arg::Int(-3)), "-0003");
        assert_eq!(f("%-5d|", Arg::Int(3)), "3    |");
        assert_eq!(f("%+.3e", Arg::Float(12345.678)), "+1.235e+04");
        assert_eq!(f("%E", Arg::Float(1.5)), "1.500000E+00");
        assert_eq!(f("%g", Arg::Float(-0.0)), "-0");
        assert_eq!(f("%s!", Arg::Str("ab")), "ab!");
        assert_eq!(f("%5s", Arg::Str("ab")), "   ab");
        assert_eq!(f("%x", Arg::Int(255)), "ff");
        assert_eq!(f("%.2f%%", Arg::Float(2.345)), "2.35%");
        assert_eq!(f("%ld", Arg::Int(7)), "7");
        assert_eq!(f("%08.3f", Arg::Float(-1.23456)), "-001.235");
        assert_eq!(f("%g", Arg::Float(f64::INFINITY)), "inf");
        assert_eq!(
            printf(
                "%d %10.4f %e",
                &[Arg::Int(1), Arg::Float(0.001), Arg::Float(1e-4)]
            )
            .unwrap(),
            "1     0.0010 1.000000e-04"
        );
        assert!(printf("%d %d", &[Arg::Int(1)]).is_err());
        assert!(printf("%k", &[Arg::Int(1)]).is_err());
    }
}
