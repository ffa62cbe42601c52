//! Reading and splitting input lines as LAMMPS's `Input` class does: comment stripping,
//! `&` continuation and triple-quote joining, `$` substitution outside quotes, and word
//! splitting with quotes removed.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

/// Characters LAMMPS treats as word separators (`" \t\n\v\f\r"`).
pub fn is_space(c: u8) -> bool {
    matches!(c, b' ' | b'\t' | b'\n' | 0x0b | 0x0c | b'\r')
}

/// Number of `"""` in a physical line (an odd count continues the command).
pub fn numtriple(line: &str) -> usize {
    line.matches("\"\"\"").count()
}

/// Read one command from `lines` starting at `*pos`: joins `&` continuation lines (the `&`
/// is replaced by the next line) and lines inside an open `"""` (joined with a newline).
/// Returns the command text and the 1-based number of its first physical line, or None at
/// end of input.
pub fn read_command(lines: &[String], pos: &mut usize) -> Option<(String, usize)> {
    if *pos >= lines.len() {
        return None;
    }
    let start = *pos + 1;
    let mut buf = String::new();
    let mut ntriple = 0;
    while *pos < lines.len() {
        let raw = &lines[*pos];
        *pos += 1;
        ntriple += numtriple(raw);
        let trimmed = raw.trim_end_matches(|c: char| c.is_ascii() && is_space(c as u8));
        if let Some(stripped) = trimmed.strip_suffix('&') {
            // at the end of the file LAMMPS has no line to append: the `&` stays
            if *pos < lines.len() {
                buf.push_str(stripped);
                continue;
            }
        }
        buf.push_str(trimmed);
        if ntriple % 2 == 1 {
            buf.push('\n');
            continue;
        }
        break;
    }
    Some((buf, start))
}

/// LAMMPS's `utils::utf8_subst`: the non-ASCII look-alikes it knows (a byte-order
/// mark, non-breaking and other Unicode spaces, curly quotes, minus and plus signs)
/// become their ASCII characters. Other non-ASCII characters stay as they are (LAMMPS
/// garbles them into stray bytes).
pub fn utf8_subst(line: &str) -> String {
    line.chars()
        .map(|c| match c {
            '\u{a0}'
            | '\u{2000}'..='\u{200b}'
            | '\u{202f}'
            | '\u{2060}'
            | '\u{2063}'
            | '\u{feff}' => ' ',
            '\u{2d6}' | '\u{2064}' => '+',
            '\u{2d7}' | '\u{2212}' => '-',
            '\u{2018}' | '\u{2019}' => '\'',
            '\u{201c}' | '\u{201d}' => '"',
            c => c,
        })
        .collect()
}

/// Find the first `pat` in `s` at or after byte `from`.
fn find_from(s: &str, from: usize, pat: &str) -> Option<usize> {
    s.get(from..)?.find(pat).map(|p| p + from)
}

/// Strip a `#` comment that is not inside '…', "…" or """…""" (LAMMPS `Input::parse`).
pub fn strip_comment(line: &str) -> Result<String> {
    let b = line.as_bytes();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'#' => return Ok(line[..i].to_string()),
            b'\'' => match find_from(line, i + 1, "'") {
                Some(j) => i = j + 1,
                None => bail!("Unmatched single quote in command"),
            },
            b'"' => {
                if line[i..].starts_with("\"\"\"") {
                    match find_from(line, i + 3, "\"\"\"") {
                        Some(j) => i = j + 3,
                        None => bail!("Unmatched triple quote in command"),
                    }
                } else {
                    match find_from(line, i + 1, "\"") {
                        Some(j) => i = j + 1,
                        None => bail!("Unmatched double quote in command"),
                    }
                }
            }
            _ => i += 1,
        }
    }
    Ok(line.to_string())
}

/// Split a (comment-stripped, substituted) line into words as LAMMPS's `nextword` does:
/// a word starting with a quote runs to the matching quote (quotes removed) and must be
/// followed by whitespace or the end of the line.
pub fn split_words(s: &str) -> Result<Vec<String>> {
    let b = s.as_bytes();
    let mut words = Vec::new();
    let mut i = 0;
    loop {
        while i < b.len() && is_space(b[i]) {
            i += 1;
        }
        if i >= b.len() {
            break;
        }
        let (word, next) = if s[i..].starts_with("\"\"\"") {
            let stop = match find_from(s, i + 3, "\"\"\"") {
                Some(j) => j,
                None => bail!("Unbalanced quotes in input line"),
            };
            (s[i + 3..stop].to_string(), stop + 3)
        } else if b[i] == b'"' || b[i] == b'\'' {
            let q = if b[i] == b'"' { "\"" } else { "'" };
            let stop = match find_from(s, i + 1, q) {
                Some(j) => j,
                None => bail!("Unbalanced quotes in input line"),
            };
            (s[i + 1..stop].to_string(), stop + 1)
        } else {
            let mut j = i;
            while j < b.len() && !is_space(b[j]) {
                j += 1;
            }
            (s[i..j].to_string(), j)
        };
        if next < b.len() && !is_space(b[next]) && (b[i] == b'"' || b[i] == b'\'') {
            bail!("Input line quote not followed by white-space");
        }
        words.push(word);
        i = next;
    }
    Ok(words)
}

/// Check a `$(expr:fmt)` format as LAMMPS does (`%[0-9 ]*\.[0-9]+[efgEFG]` somewhere).
fn immediate_format_ok(fmt: &str) -> bool {
    let re = regex::Regex::new(r"%[0-9 ]*\.[0-9]+[efgEFG]").expect("valid regex");
    re.is_match(fmt)
}

/// Replace `$x`, `${name}`, `$(expr)` and `$(expr:%fmt)` outside quotes (LAMMPS
/// `Input::substitute`). With `echo`, every substitution step is echoed as LAMMPS does.
pub fn substitute(sim: &mut Sim, s: &str, echo: bool) -> Result<String> {
    let b = s.as_bytes();
    let mut out = String::with_capacity(s.len());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'$' => {
                let (value, beyond) = if i + 1 < b.len() && b[i + 1] == b'{' {
                    let close = match find_from(s, i + 2, "}") {
                        Some(j) => j,
                        None => bail!("Invalid variable name {}", &s[i + 2..]),
                    };
                    let name = &s[i + 2..close];
                    match super::variable::retrieve(sim, name)? {
                        Some(v) => (v, close + 1),
                        None => bail!("Substitution for illegal variable {name}"),
                    }
                } else if i + 1 < b.len() && b[i + 1] == b'(' {
                    let mut depth = 0i32;
                    let mut j = i + 2;
                    while j < b.len() && (b[j] != b')' || depth != 0) {
                        match b[j] {
                            b'(' => depth += 1,
                            b')' => depth -= 1,
                            _ => {}
                        }
                        j += 1;
                    }
                    if j >= b.len() {
                        bail!("Invalid immediate variable");
                    }
                    let mut expr = &s[i + 2..j];
                    let mut fmt = "%.20g";
                    if let Some(p) = expr.rfind(':') {
                        if expr[p + 1..].starts_with('%') {
                            fmt = &expr[p + 1..];
                            expr = &expr[..p];
                        }
                    }
                    if !immediate_format_ok(fmt) {
                        bail!("Incorrect conversion in format string");
                    }
                    let v = super::variable::compute_equal_str(sim, expr)?;
                    (super::printf::cformat(fmt, v)?, j + 1)
                } else {
                    let end = if i + 1 < b.len() {
                        // one (possibly multi-byte) character
                        let mut e = i + 2;
                        while e < b.len() && !s.is_char_boundary(e) {
                            e += 1;
                        }
                        e
                    } else {
                        i + 1
                    };
                    let name = &s[i + 1..end];
                    match super::variable::retrieve(sim, name)? {
                        Some(v) => (v, end),
                        None => bail!("Substitution for illegal variable {name}"),
                    }
                };
                out.push_str(&value);
                i = beyond;
                if echo && !sim.input.label_active {
                    let text = format!("{}{}", out, &s[beyond..]);
                    sim.input.echo_text(&mut sim.output.console, &text);
                }
            }
            b'\'' => {
                let j = match find_from(s, i + 1, "'") {
                    Some(j) => j,
                    None => bail!("Unmatched single quote in command"),
                };
                out.push_str(&s[i..=j]);
                i = j + 1;
            }
            b'"' => {
                if s[i..].starts_with("\"\"\"") {
                    let j = match find_from(s, i + 3, "\"\"\"") {
                        Some(j) => j,
                        None => bail!("Unmatched triple quote in command"),
                    };
                    out.push_str(&s[i..j + 3]);
                    i = j + 3;
                } else {
                    let j = match find_from(s, i + 1, "\"") {
                        Some(j) => j,
                        None => bail!("Unmatched double quote in command"),
                    };
                    out.push_str(&s[i..=j]);
                    i = j + 1;
                }
            }
            _ => {
                // copy one whole UTF-8 character
                let mut e = i + 1;
                while e < b.len() && !s.is_char_boundary(e) {
                    e += 1;
                }
                out.push_str(&s[i..e]);
                i = e;
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn continuation_and_triple_quotes() {
        let l = lines(&[
            "print \"1 &",
            " 2\"",
            "a",
            "print \"\"\"x",
            "y\"\"\"",
            "b &",
        ]);
        let mut pos = 0;
        assert_eq!(
            read_command(&l, &mut pos),
            Some(("print \"1  2\"".into(), 1))
        );
        assert_eq!(read_command(&l, &mut pos), Some(("a".into(), 3)));
        assert_eq!(
            read_command(&l, &mut pos),
            Some(("print \"\"\"x\ny\"\"\"".into(), 4))
        );
        // a `&` on the last line has nothing to join: it stays, as in LAMMPS
        assert_eq!(read_command(&l, &mut pos), Some(("b &".into(), 6)));
        assert_eq!(read_command(&l, &mut pos), None);
    }

    #[test]
    fn comments_respect_quotes() {
        assert_eq!(strip_comment("a b # c").unwrap(), "a b ");
        assert_eq!(strip_comment("a \"# x\" # c").unwrap(), "a \"# x\" ");
        assert_eq!(
            strip_comment("a '#' \"\"\"#\"\"\"#").unwrap(),
            "a '#' \"\"\"#\"\"\""
        );
        assert!(strip_comment("a \"b").is_err());
    }

    #[test]
    fn words() {
        assert_eq!(
            split_words("print \"a b\" 'c d' \"\"\"e \"f\" g\"\"\" h").unwrap(),
            vec!["print", "a b", "c d", "e \"f\" g", "h"]
        );
        assert!(split_words("print \"q\"x").is_err());
        assert_eq!(split_words("  x\ty  ").unwrap(), vec!["x", "y"]);
        assert!(split_words("").unwrap().is_empty());
    }
}
