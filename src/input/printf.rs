//! A C `printf` for one double (`%[flags][width][.prec](e|f|g|E|F|G)` plus literal text and
//! `%%`), used by `$(expr:%fmt)` and format-style variables.

use crate::bail;
use crate::error::Result;
use crate::output::format::{format_e, format_g};

/// Format `v` with a C format string holding exactly one floating-point conversion.
pub fn cformat(fmt: &str, v: f64) -> Result<String> {
    let b = fmt.as_bytes();
    let mut out = String::new();
    let mut i = 0;
    let mut done = false;
    while i < b.len() {
        if b[i] != b'%' {
            let mut e = i + 1;
            while e < b.len() && !fmt.is_char_boundary(e) {
                e += 1;
            }
            out.push_str(&fmt[i..e]);
            i = e;
            continue;
        }
        if i + 1 < b.len() && b[i + 1] == b'%' {
            out.push('%');
            i += 2;
            continue;
        }
        if done {
            bail!("Incorrect conversion in format string");
        }
        i += 1;
        let (mut left, mut plus, mut space, mut zero, mut alt) =
            (false, false, false, false, false);
        while i < b.len() {
            match b[i] {
                b'-' => left = true,
                b'+' => plus = true,
                b' ' => space = true,
                b'0' => zero = true,
                b'#' => alt = true,
                _ => break,
            }
            i += 1;
        }
        let mut width = 0usize;
        while i < b.len() && b[i].is_ascii_digit() {
            width = width * 10 + (b[i] - b'0') as usize;
            i += 1;
        }
        let mut prec = 6usize;
        if i < b.len() && b[i] == b'.' {
            i += 1;
            prec = 0;
            while i < b.len() && b[i].is_ascii_digit() {
                prec = prec * 10 + (b[i] - b'0') as usize;
                i += 1;
            }
        }
        if i >= b.len() {
            bail!("Incorrect conversion in format string");
        }
        let conv = b[i];
        i += 1;
        let mag = v.abs();
        let body = match conv.to_ascii_lowercase() {
            b'f' => {
                if mag.is_finite() {
                    let mut s = format!("{:.*}", prec, mag);
                    if alt && prec == 0 {
                        s.push('.');
                    }
                    s
                } else {
                    format_g(mag, 6, false)
                }
            }
            b'e' => format_e(mag, prec),
            b'g' => format_g(mag, prec, alt),
            _ => bail!("Incorrect conversion in format string"),
        };
        let body = if conv.is_ascii_uppercase() {
            body.to_ascii_uppercase()
        } else {
            body
        };
        let sign = if v.is_sign_negative() && !v.is_nan() {
            "-"
        } else if plus {
            "+"
        } else if space {
            " "
        } else {
            ""
        };
        let len = sign.len() + body.len();
        if len >= width {
            out.push_str(sign);
            out.push_str(&body);
        } else if left {
            out.push_str(sign);
            out.push_str(&body);
            out.push_str(&" ".repeat(width - len));
        } else if zero && v.is_finite() {
            out.push_str(sign);
            out.push_str(&"0".repeat(width - len));
            out.push_str(&body);
        } else {
            out.push_str(&" ".repeat(width - len));
            out.push_str(sign);
            out.push_str(&body);
        }
        done = true;
    }
    Ok(out)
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
