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
    Bin(BinOp, Box<Node>, Box<Node>),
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

/// Maximum nesting of parentheses and functions (protects the stack).
const MAX_DEPTH: usize = 200;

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
    let mut args = Vec::new();
    let mut depth = 0i32;
    let mut start = 0;
    for (i, c) in s.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                args.push(s[start..i].trim().to_string());
                start = i + 1;
            }
            _ => {}
        }
    }
    args.push(s[start..].trim().to_string());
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

type Level<'a> = fn(&mut Parser, &'a str) -> IResult<&'a str, Node>;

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

    fn expr<'a>(&mut self, i: &'a str) -> IResult<&'a str, Node> {
        self.or(i)
    }

    fn left<'a>(
        &mut self,
        i: &'a str,
        next: Level<'a>,
        ops: &[(&'static str, BinOp)],
    ) -> IResult<&'a str, Node> {
        let (mut i, mut lhs) = next(self, i)?;
        loop {
            let (j, _) = multispace0(i)?;
            let found = ops.iter().find(|(s, _)| j.starts_with(s));
            match found {
                None => return Ok((i, lhs)),
                Some((s, op)) => {
                    let (k, rhs) = next(self, &j[s.len()..])?;
                    lhs = Node::Bin(*op, Box::new(lhs), Box::new(rhs));
                    i = k;
                }
            }
        }
    }

    fn or<'a>(&mut self, i: &'a str) -> IResult<&'a str, Node> {
        self.left(i, Parser::and, &[("||", BinOp::Or), ("|^", BinOp::Xor)])
    }
    fn and<'a>(&mut self, i: &'a str) -> IResult<&'a str, Node> {
        self.left(i, Parser::eq, &[("&&", BinOp::And)])
    }
    fn eq<'a>(&mut self, i: &'a str) -> IResult<&'a str, Node> {
        self.left(i, Parser::cmp, &[("==", BinOp::Eq), ("!=", BinOp::Ne)])
    }
    fn cmp<'a>(&mut self, i: &'a str) -> IResult<&'a str, Node> {
        self.left(
            i,
            Parser::add,
            &[
                ("<=", BinOp::Le),
                ("<", BinOp::Lt),
                (">=", BinOp::Ge),
                (">", BinOp::Gt),
            ],
        )
    }
    fn add<'a>(&mut self, i: &'a str) -> IResult<&'a str, Node> {
        self.left(i, Parser::mul, &[("+", BinOp::Add), ("-", BinOp::Sub)])
    }
    fn mul<'a>(&mut self, i: &'a str) -> IResult<&'a str, Node> {
        self.left(
            i,
            Parser::pow,
            &[("*", BinOp::Mul), ("/", BinOp::Div), ("%", BinOp::Mod)],
        )
    }
    fn pow<'a>(&mut self, i: &'a str) -> IResult<&'a str, Node> {
        self.left(i, Parser::unary, &[("^", BinOp::Pow)])
    }

    fn unary<'a>(&mut self, i: &'a str) -> IResult<&'a str, Node> {
        let (i, _) = multispace0(i)?;
        if let Some(rest) = i.strip_prefix('-') {
            let (r, n) = self.nested(rest, Parser::unary)?;
            return Ok((r, Node::Neg(Box::new(n))));
        }
        if i.starts_with('!') && !i.starts_with("!=") {
            let (r, n) = self.nested(&i[1..], Parser::unary)?;
            return Ok((r, Node::Not(Box::new(n))));
        }
        self.primary(i)
    }

    fn nested<'a>(&mut self, i: &'a str, f: Level<'a>) -> IResult<&'a str, Node> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return self.fail(i, "Variable formula is nested too deeply");
        }
        let r = f(self, i);
        self.depth -= 1;
        r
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
            let args = split_args(contents);
            if MATH_FUNCTIONS.contains(&word) {
                let mut nodes = Vec::new();
                for a in &args {
                    nodes.push(self.sub_formula(a)?);
                }
                return Ok((after, Node::Math(lower, nodes)));
            }
            return Ok((after, Node::Func(lower, args)));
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
                self.err = Some(ParseError("Variable formula is nested too deeply".into()));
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
            Node::Bin(BinOp::Pow, Box::new(Node::Neg(num(2.0))), num(2.0))
        );
        // 2^3^2 = (2^3)^2
        assert_eq!(
            parse("2^3^2").unwrap(),
            Node::Bin(
                BinOp::Pow,
                Box::new(Node::Bin(BinOp::Pow, num(2.0), num(3.0))),
                num(2.0)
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
