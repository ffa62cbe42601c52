//! The Boolean expressions of the `if` command (LAMMPS `Variable::evaluate_boolean`):
//! numbers or words, compared with `== != < <= > >=`, combined with `&& || |^ !` and
//! parentheses. Words may only be compared with `==` and `!=`.

use crate::bail;
use crate::error::Result;

const SYNTAX: &str = "Invalid Boolean syntax in if command";

#[derive(Debug, Clone, PartialEq)]
enum Arg {
    Num(f64),
    Str(String),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    Not,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    And,
    Or,
    Xor,
    Done,
}

fn precedence(op: Op) -> u8 {
    match op {
        Op::Done => 0,
        Op::Or | Op::Xor => 1,
        Op::And => 2,
        Op::Eq | Op::Ne => 3,
        Op::Lt | Op::Le | Op::Gt | Op::Ge => 4,
        Op::Not => 8,
    }
}

fn num(a: Arg) -> Result<f64> {
    match a {
        Arg::Num(v) => Ok(v),
        Arg::Str(_) => bail!("If command boolean can only operate on numbers"),
    }
}

fn apply(op: Op, a: Option<Arg>, b: Arg) -> Result<Arg> {
    let t = |x: bool| Arg::Num(if x { 1.0 } else { 0.0 });
    Ok(match op {
        Op::Not => t(num(b)? == 0.0),
        Op::Eq | Op::Ne => {
            let a = a.ok_or_else(|| crate::err!("{SYNTAX}"))?;
            let same = match (&a, &b) {
                (Arg::Num(x), Arg::Num(y)) => x == y,
                (Arg::Str(x), Arg::Str(y)) => x == y,
                _ => bail!("If command boolean is comparing string to number"),
            };
            t(if op == Op::Eq { same } else { !same })
        }
        _ => {
            let a = num(a.ok_or_else(|| crate::err!("{SYNTAX}"))?)?;
            let b = num(b)?;
            t(match op {
                Op::Lt => a < b,
                Op::Le => a <= b,
                Op::Gt => a > b,
                Op::Ge => a >= b,
                Op::And => a != 0.0 && b != 0.0,
                Op::Or => a != 0.0 || b != 0.0,
                _ => (a == 0.0) != (b == 0.0),
            })
        }
    })
}

/// Evaluate a Boolean expression; the result is 1.0 (true) or 0.0 (false), or the plain
/// number when the expression is a single number.
pub fn evaluate(s: &str) -> Result<f64> {
    evaluate_depth(s, 0)
}

fn evaluate_depth(s: &str, depth: usize) -> Result<f64> {
    // LAMMPS evaluates 2000 nested parentheses and crashes at 10000
    if depth > super::formula::MAX_DEPTH {
        bail!("Boolean expression in if command is nested too deeply");
    }
    let b = s.as_bytes();
    let mut args: Vec<Arg> = Vec::new();
    let mut ops: Vec<Op> = Vec::new();
    let mut expect_arg = true;
    let mut i = 0;
    loop {
        let c = if i < b.len() { b[i] } else { 0 };
        if c != 0 && super::lexer::is_space(c) {
            i += 1;
        } else if c == b'(' {
            if !expect_arg {
                bail!("{SYNTAX}");
            }
            expect_arg = false;
            let mut level = 0;
            let mut j = i + 1;
            while j < b.len() {
                match b[j] {
                    b'(' => level += 1,
                    b')' if level > 0 => level -= 1,
                    b')' => break,
                    _ => {}
                }
                j += 1;
            }
            if j >= b.len() {
                bail!("{SYNTAX}");
            }
            args.push(Arg::Num(evaluate_depth(&s[i + 1..j], depth + 1)?));
            i = j + 1;
        } else if c.is_ascii_digit() || c == b'.' || c == b'-' {
            if !expect_arg {
                bail!("{SYNTAX}");
            }
            expect_arg = false;
            let start = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                i += 1;
                if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
                    i += 1;
                }
                while i < b.len() && b[i].is_ascii_digit() {
                    i += 1;
                }
            }
            let text = &s[start..i];
            if text == "-" || text == "." || text == "-." {
                bail!("{SYNTAX}");
            }
            args.push(Arg::Num(super::formula::atof(text)));
        } else if c.is_ascii_alphabetic() {
            if !expect_arg {
                bail!("{SYNTAX}");
            }
            expect_arg = false;
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            args.push(Arg::Str(s[start..i].to_string()));
        } else if c == 0 || b"<>=!&|".contains(&c) {
            let next = if i + 1 < b.len() { b[i + 1] } else { 0 };
            let op = match c {
                b'=' if next == b'=' => {
                    i += 1;
                    Op::Eq
                }
                b'!' if next == b'=' => {
                    i += 1;
                    Op::Ne
                }
                b'!' => Op::Not,
                b'<' if next == b'=' => {
                    i += 1;
                    Op::Le
                }
                b'<' => Op::Lt,
                b'>' if next == b'=' => {
                    i += 1;
                    Op::Ge
                }
                b'>' => Op::Gt,
                b'&' if next == b'&' => {
                    i += 1;
                    Op::And
                }
                b'|' if next == b'|' => {
                    i += 1;
                    Op::Or
                }
                b'|' if next == b'^' => {
                    i += 1;
                    Op::Xor
                }
                0 => Op::Done,
                _ => bail!("{SYNTAX}"),
            };
            i += 1;
            if op == Op::Not && expect_arg {
                ops.push(op);
                continue;
            }
            if expect_arg {
                bail!("{SYNTAX}");
            }
            expect_arg = true;
            while let Some(&top) = ops.last() {
                if precedence(top) < precedence(op) {
                    break;
                }
                ops.pop();
                let bv = args.pop().ok_or_else(|| crate::err!("{SYNTAX}"))?;
                let av = if top == Op::Not {
                    None
                } else {
                    Some(args.pop().ok_or_else(|| crate::err!("{SYNTAX}"))?)
                };
                args.push(apply(top, av, bv)?);
            }
            if op == Op::Done {
                break;
            }
            ops.push(op);
        } else {
            bail!("{SYNTAX}");
        }
    }
    if !ops.is_empty() || args.len() != 1 {
        bail!("{SYNTAX}");
    }
    match args.pop() {
        Some(Arg::Num(v)) => Ok(v),
        _ => bail!("If command boolean cannot be single string"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn booleans() {
        assert_eq!(evaluate("abc == abc").unwrap(), 1.0);
        assert_eq!(evaluate("a_b1 != a_c").unwrap(), 1.0);
        assert_eq!(evaluate("-2 < -1").unwrap(), 1.0);
        assert_eq!(evaluate("1e3 == 1000").unwrap(), 1.0);
        assert_eq!(evaluate("(1<2) && !(2<1)").unwrap(), 1.0);
        assert_eq!(evaluate("1 |^ 0").unwrap(), 1.0);
        assert_eq!(evaluate("2").unwrap(), 2.0);
        assert!(evaluate("abc").is_err());
        assert!(evaluate("abc < 3").is_err());
        assert!(evaluate("1 == abc").is_err());
        assert!(evaluate("1+1 == 2").is_err());
        assert!(evaluate("abc.d == abc.d").is_err());
        assert!(evaluate("- 2 < 1").is_err());
    }
}
