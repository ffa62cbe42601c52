//! The formula language of equal- and atom-style variables: a nom parser building an
//! AST ([`Node`]) with LAMMPS's precedences (all binary operators left-associative,
//! unary `-` and `!` binding tighter than `^`).
//!
//! Evaluation lives in [`super::eval`].

use nom::bytes::complete::{take_while, take_while1};
use nom::character::complete::{multispace0, one_of};
use nom::combinator::{opt, recognize};
use nom::sequence::{pair, tuple};
use nom::IResult;

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Mod,
    Pow,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
    Xor,
}

/// An index between brackets: a positive integer or `v_name`.
#[derive(Debug, Clone, PartialEq)]
pub enum Index {
    Num(i64),
    Var(String),
}

/// A parsed formula.
#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    Num(f64),
    Neg(Box<Node>),
    Not(Box<Node>),
    /// `a op1 b op2 c ...` of one precedence level, evaluated left to right (a flat
    /// list, so that a long sum does not make a deep tree).
    Chain(Box<Node>, Vec<(BinOp, Node)>),
    /// Math function with formula arguments (`sqrt(x)`, `atan2(y,x)`, `ramp(a,b)`, ...).
    Math(String, Vec<Node>),
    /// Group, special or feature function with raw text arguments (`xcm(all,x)`,
    /// `sum(c_ID)`, `gmask(g)`, `is_defined(fix,ID)`, ...).
    Func(String, Vec<String>),
    /// `c_ID`, `c_ID[i]`, `C_ID[i]`, ... (`upper` for the capitalised form).
    Compute {
        id: String,
        upper: bool,
        idx: Vec<Index>,
    },
    /// `f_ID`, `f_ID[i]`, ...
    Fix {
        id: String,
        upper: bool,
        idx: Vec<Index>,
    },
    /// `v_name` or `v_name[i]`.
    Var {
        name: String,
        idx: Option<Index>,
    },
    /// Atom value by atom ID, `x[N]`.
    AtomValue {
        name: String,
        id: Index,
    },
    /// A bare word: atom vector, constant or thermo keyword.
    Word(String),
}

/// Names of the math functions whose arguments are formulas.
pub const MATH_FUNCTIONS: &[&str] = &[
    "sqrt",
    "exp",
    "ln",
    "log",
    "abs",
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "atan2",
    "random",
    "normal",
    "ceil",
    "floor",
    "round",
    "ramp",
    "stagger",
    "logfreq",
    "logfreq2",
    "logfreq3",
    "stride",
    "stride2",
    "vdisplace",
    "swiggle",
    "cwiggle",
    "ternary",
    "sign",
];

/// A parse failure (always reported as LAMMPS's "Invalid syntax in variable formula",
/// except where a more specific message applies).
#[derive(Debug, Clone, PartialEq)]
pub struct ParseError(pub String);

const SYNTAX: &str = "Invalid syntax in variable formula";

/// Maximum nesting of parentheses, functions and prefix operators. LAMMPS (8 MiB
/// stack) evaluates 15000 nested parentheses and crashes at 20000; rlmp parses and
/// evaluates this many within the run thread's 64 MiB stack and refuses more.
pub const MAX_DEPTH: usize = 20_000;

const NESTED: &str = "Variable formula is nested too deeply";

/// Parse a whole formula.
pub fn parse(s: &str) -> Result<Node, ParseError> {
    let mut p = Parser {
        depth: 0,
        err: None,
    };
    match p.expr(s) {
        Ok((rest, node)) => {
            if let Some(e) = p.err {
                return Err(e);
            }
            if rest.trim().is_empty() {
                Ok(node)
            } else {
                Err(ParseError(SYNTAX.into()))
            }
        }
        Err(_) => Err(p.err.unwrap_or_else(|| ParseError(SYNTAX.into()))),
    }
}

/// Split function arguments at top-level commas (LAMMPS `parse_args`).
pub fn split_args(s: &str) -> Vec<String> {
    split_arg_slices(s).into_iter().map(String::from).collect()
}

/// [`split_args`] as slices of `s` (no copies: nested math functions re-split their
/// arguments at every level).
fn split_arg_slices(s: &str) -> Vec<&str> {
    let mut args = Vec::new();
    let mut depth = 0i32;
    let mut start = 0;
    for (i, c) in s.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                args.push(s[start..i].trim());
                start = i + 1;
            }
            _ => {}
        }
    }
    args.push(s[start..].trim());
    args
}

fn bad<T>(i: &str) -> IResult<&str, T> {
    Err(nom::Err::Error(nom::error::Error::new(
        i,
        nom::error::ErrorKind::Verify,
    )))
}

struct Parser {
    depth: usize,
    err: Option<ParseError>,
}

impl Parser {
    fn fail<'a, T>(&mut self, i: &'a str, msg: &str) -> IResult<&'a str, T> {
        if self.err.is_none() {
            self.err = Some(ParseError(msg.to_string()));
        }
        Err(nom::Err::Failure(nom::error::Error::new(
            i,
            nom::error::ErrorKind::Verify,
        )))
    }

    /// A formula: operands (unary expressions) joined by binary operators, folded
    /// into [`Node::Chain`]s by precedence with an explicit stack (no recursion per
    /// operator or precedence level; only parentheses and functions nest).
    fn expr<'a>(&mut self, i: &'a str) -> IResult<&'a str, Node> {
        // operands with the precedence level of the chain they head (None: closed)
        let mut vals: Vec<(Node, Option<u8>)> = Vec::new();
        let mut ops: Vec<(u8, BinOp)> = Vec::new();
        let (mut i, first) = self.unary(i)?;
        vals.push((first, None));
        loop {
            let (j, _) = multispace0(i)?;
            let Some((text, level, op)) = binary_op(j) else {
                break;
            };
            while let Some(&(top, _)) = ops.last() {
                if top < level {
                    break;
                }
                reduce(&mut vals, &mut ops);
            }
            ops.push((level, op));
            let (k, rhs) = self.unary(&j[text.len()..])?;
            vals.push((rhs, None));
            i = k;
        }
        while !ops.is_empty() {
            reduce(&mut vals, &mut ops);
        }
        match vals.pop() {
            Some((node, _)) => Ok((i, node)),
            None => bad(i),
        }
    }

    /// Prefix `-` and `!` (read in a loop), then a primary.
    fn unary<'a>(&mut self, i: &'a str) -> IResult<&'a str, Node> {
        let mut negate = Vec::new();
        let mut i = i;
        loop {
            let (j, _) = multispace0(i)?;
            if let Some(rest) = j.strip_prefix('-') {
                negate.push(true);
                i = rest;
            } else if j.starts_with('!') && !j.starts_with("!=") {
                negate.push(false);
                i = &j[1..];
            } else {
                i = j;
                break;
            }
        }
        // each prefix is a level of the tree (evaluated recursively)
        if self.depth + negate.len() > MAX_DEPTH {
            return self.fail(i, NESTED);
        }
        self.depth += negate.len();
        let r = self.primary(i);
        self.depth -= negate.len();
        let (rest, mut node) = r?;
        for neg in negate.into_iter().rev() {
            node = if neg {
                Node::Neg(Box::new(node))
            } else {
                Node::Not(Box::new(node))
            };
        }
        Ok((rest, node))
    }

    fn primary<'a>(&mut self, i: &'a str) -> IResult<&'a str, Node> {
        let (i, _) = multispace0(i)?;
        if i.starts_with('(') {
            let (contents, rest) = match matching_paren(i) {
                Some(x) => x,
                None => return self.fail(i, SYNTAX),
            };
            let node = self.sub_formula(contents)?;
            return Ok((rest, node));
        }
        if let Ok((rest, n)) = number(i) {
            return Ok((rest, Node::Num(n)));
        }
        let (rest, word) = match word(i) {
            Ok(x) => x,
            Err(_) => return bad(i),
        };
        let lower = word.to_string();
        if let Some(id) = lower
            .strip_prefix("c_")
            .or_else(|| lower.strip_prefix("C_"))
        {
            let (rest, idx) = self.brackets(rest, 2)?;
            return Ok((
                rest,
                Node::Compute {
                    id: id.to_string(),
                    upper: word.starts_with('C'),
                    idx,
                },
            ));
        }
        if let Some(id) = lower
            .strip_prefix("f_")
            .or_else(|| lower.strip_prefix("F_"))
        {
            let (rest, idx) = self.brackets(rest, 2)?;
            return Ok((
                rest,
                Node::Fix {
                    id: id.to_string(),
                    upper: word.starts_with('F'),
                    idx,
                },
            ));
        }
        if let Some(name) = lower.strip_prefix("v_") {
            let (rest, mut idx) = self.brackets(rest, 1)?;
            return Ok((
                rest,
                Node::Var {
                    name: name.to_string(),
                    idx: idx.pop(),
                },
            ));
        }
        if rest.starts_with('(') {
            let (contents, after) = match matching_paren(rest) {
                Some(x) => x,
                None => return self.fail(rest, SYNTAX),
            };
            let args = split_arg_slices(contents);
            if MATH_FUNCTIONS.contains(&word) {
                let mut nodes = Vec::new();
                for a in args {
                    nodes.push(self.sub_formula(a)?);
                }
                return Ok((after, Node::Math(lower, nodes)));
            }
            return Ok((
                after,
                Node::Func(lower, args.into_iter().map(String::from).collect()),
            ));
        }
        if rest.starts_with('[') {
            let (r, mut idx) = self.brackets(rest, 1)?;
            let id = idx.pop().unwrap_or(Index::Num(0));
            return Ok((r, Node::AtomValue { name: lower, id }));
        }
        Ok((rest, Node::Word(lower)))
    }

    /// Parse the text of a parenthesised group or function argument as a full formula.
    fn sub_formula<'a>(
        &mut self,
        contents: &str,
    ) -> Result<Node, nom::Err<nom::error::Error<&'a str>>> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            if self.err.is_none() {
                self.err = Some(ParseError(NESTED.into()));
            }
            return Err(nom::Err::Failure(nom::error::Error::new(
                "",
                nom::error::ErrorKind::Verify,
            )));
        }
        let r = self.expr(contents);
        self.depth -= 1;
        match r {
            Ok((rest, node)) if rest.trim().is_empty() => Ok(node),
            _ => {
                if self.err.is_none() {
                    self.err = Some(ParseError(SYNTAX.into()));
                }
                Err(nom::Err::Failure(nom::error::Error::new(
                    "",
                    nom::error::ErrorKind::Verify,
                )))
            }
        }
    }

    /// Up to `max` bracketed indices directly after a reference.
    fn brackets<'a>(&mut self, mut i: &'a str, max: usize) -> IResult<&'a str, Vec<Index>> {
        let mut idx = Vec::new();
        while idx.len() < max && i.starts_with('[') {
            let close = match i.find(']') {
                Some(c) => c,
                None => return self.fail(i, "Mismatched brackets in variable"),
            };
            let inner = &i[1..close];
            if inner.is_empty() {
                return self.fail(i, "Empty brackets in variable");
            }
            if let Some(v) = inner.strip_prefix("v_") {
                if !v.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                    return self.fail(
                        i,
                        "Variable name between brackets must be letters, numbers, or underscores",
                    );
                }
                idx.push(Index::Var(v.to_string()));
            } else {
                if !inner.chars().all(|c| c.is_ascii_digit()) {
                    return self.fail(i, "Non digit character between brackets in variable");
                }
                let n: i64 = match inner.parse() {
                    Ok(n) => n,
                    Err(_) => {
                        return self.fail(i, "Non digit character between brackets in variable")
                    }
                };
                if n == 0 {
                    return self.fail(i, "Index between variable brackets must be positive");
                }
                idx.push(Index::Num(n));
            }
            i = &i[close + 1..];
        }
        Ok((i, idx))
    }
}

/// The binary operators by precedence level (low to high), two-character ones first.
const BINARY_OPS: &[(&str, u8, BinOp)] = &[
    ("||", 0, BinOp::Or),
    ("|^", 0, BinOp::Xor),
    ("&&", 1, BinOp::And),
    ("==", 2, BinOp::Eq),
    ("!=", 2, BinOp::Ne),
    ("<=", 3, BinOp::Le),
    (">=", 3, BinOp::Ge),
    ("<", 3, BinOp::Lt),
    (">", 3, BinOp::Gt),
    ("+", 4, BinOp::Add),
    ("-", 4, BinOp::Sub),
    ("*", 5, BinOp::Mul),
    ("/", 5, BinOp::Div),
    ("%", 5, BinOp::Mod),
    ("^", 6, BinOp::Pow),
];

/// The binary operator at the start of `i`: its text, level and operator.
fn binary_op(i: &str) -> Option<(&'static str, u8, BinOp)> {
    BINARY_OPS
        .iter()
        .find(|(t, _, _)| i.starts_with(t))
        .map(|&(t, l, o)| (t, l, o))
}

/// Apply the top operator to the top two operands: appended to the left operand's
/// chain when that chain is of the same level, else a new chain.
fn reduce(vals: &mut Vec<(Node, Option<u8>)>, ops: &mut Vec<(u8, BinOp)>) {
    let (Some((level, op)), Some((rhs, _)), Some((lhs, lhs_level))) =
        (ops.pop(), vals.pop(), vals.pop())
    else {
        return;
    };
    let node = match (lhs, lhs_level) {
        (Node::Chain(first, mut rest), Some(l)) if l == level => {
            rest.push((op, rhs));
            Node::Chain(first, rest)
        }
        (lhs, _) => Node::Chain(Box::new(lhs), vec![(op, rhs)]),
    };
    vals.push((node, Some(level)));
}

/// `(...)` at the start of `i`: the contents and the text after the closing paren.
fn matching_paren(i: &str) -> Option<(&str, &str)> {
    let mut depth = 0i32;
    for (k, c) in i.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    return Some((&i[1..k], &i[k + 1..]));
                }
            }
            _ => {}
        }
    }
    None
}

/// A number as LAMMPS scans it: digits and dots, then an optional exponent; the value is
/// C `atof` of that text.
fn number(i: &str) -> IResult<&str, f64> {
    let (rest, text) = recognize(pair(
        take_while1(|c: char| c.is_ascii_digit() || c == '.'),
        opt(tuple((
            one_of("eE"),
            opt(one_of("+-")),
            take_while(|c: char| c.is_ascii_digit()),
        ))),
    ))(i)?;
    Ok((rest, atof(text)))
}

/// C `atof`: the longest leading prefix that is a valid number (0 if none).
pub fn atof(text: &str) -> f64 {
    let t = text.trim_start();
    // a whole number is its own longest prefix
    if let Ok(v) = t.parse::<f64>() {
        return v;
    }
    let mut best = 0.0;
    let mut end = 0;
    for (k, _) in t.char_indices().chain(std::iter::once((t.len(), ' '))) {
        if k == 0 {
            continue;
        }
        if let Ok(v) = t[..k].parse::<f64>() {
            let tail = &t[..k];
            // Rust accepts "inf"/"nan" words; C atof does too, keep them.
            best = v;
            end = tail.len();
        }
    }
    let _ = end;
    best
}

fn word(i: &str) -> IResult<&str, &str> {
    recognize(pair(
        take_while1(|c: char| c.is_ascii_alphabetic()),
        take_while(|c: char| c.is_ascii_alphanumeric() || c == '_'),
    ))(i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn num(v: f64) -> Box<Node> {
        Box::new(Node::Num(v))
    }

    #[test]
    fn precedence() {
        // -2^2 = (-2)^2
        assert_eq!(
            parse("-2^2").unwrap(),
            Node::Chain(
                Box::new(Node::Neg(num(2.0))),
                vec![(BinOp::Pow, Node::Num(2.0))]
            )
        );
        // 2^3^2 = (2^3)^2
        assert_eq!(
            parse("2^3^2").unwrap(),
            Node::Chain(
                num(2.0),
                vec![(BinOp::Pow, Node::Num(3.0)), (BinOp::Pow, Node::Num(2.0))]
            )
        );
        // 1-2*3+4: a chain of sums over a chain of products
        assert_eq!(
            parse("1-2*3+4").unwrap(),
            Node::Chain(
                num(1.0),
                vec![
                    (
                        BinOp::Sub,
                        Node::Chain(num(2.0), vec![(BinOp::Mul, Node::Num(3.0))])
                    ),
                    (BinOp::Add, Node::Num(4.0)),
                ]
            )
        );
        assert!(parse("2 3").is_err());
        assert!(parse("2+").is_err());
        assert!(parse("(2").is_err());
        assert!(parse("2 = 3").is_err());
        assert!(parse("${a}").is_err());
    }

    #[test]
    fn references() {
        assert_eq!(
            parse("c_ke[2]").unwrap(),
            Node::Compute {
                id: "ke".into(),
                upper: false,
                idx: vec![Index::Num(2)]
            }
        );
        assert_eq!(
            parse("v_a[v_i]").unwrap(),
            Node::Var {
                name: "a".into(),
                idx: Some(Index::Var("i".into()))
            }
        );
        assert_eq!(
            parse("xcm(all, x)").unwrap(),
            Node::Func("xcm".into(), vec!["all".into(), "x".into()])
        );
        assert_eq!(
            parse("x[3]").unwrap(),
            Node::AtomValue {
                name: "x".into(),
                id: Index::Num(3)
            }
        );
        assert!(parse("x[0]").is_err());
        assert_eq!(split_args("a,(b,c),d"), vec!["a", "(b,c)", "d"]);
        assert_eq!(atof("1.5.3"), 1.5);
        assert_eq!(atof("1e"), 1.0);
    }
}
