//! Parser for the expression strings of a vehicle spec.
//!
//! Grammar (whitespace allowed between tokens):
//! ```text
//! expr     := term (('+' | '-') term)*
//! term     := unary (('*' | '/') unary)*
//! unary    := ('-' | '+') unary | power
//! power    := primary ('^' exponent)?        // right-associative
//! exponent := ('-' | '+') exponent | power   // so `2^-1` is allowed
//! primary  := number | identifier | function '(' expr ')' | '(' expr ')'
//! ```
//! `^` binds tighter than unary minus: `-x^2 = -(x^2)`. Numbers are `2`,
//! `1.5`, `.5`, `1e-3`, `1.2E+6`; identifiers `[A-Za-z_][A-Za-z0-9_]*`.
//! Symbols are not checked here: the caller validates [`Parsed::symbols`].

use std::fmt;
use std::ops::Range;

use super::arena::Context;
use super::node::{ExprId, Func, Undefined};

/// Nesting limit: keeps recursion (here and in the engine) far from the
/// stack limit on hostile input.
const MAX_DEPTH: usize = 64;

/// A parse failure with the byte span of the offending text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    /// Byte offset of the offending text in the source string.
    pub offset: usize,
    /// Byte length of the offending text (0 at the end of the input).
    pub len: usize,
    /// What is wrong.
    pub message: String,
    /// How to fix it, when there is an obvious way.
    pub help: Option<String>,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (at byte {})", self.message, self.offset)?;
        if let Some(h) = &self.help {
            write!(f, "; help: {h}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ParseError {}

/// A parsed expression and every symbol occurrence in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Parsed {
    /// The canonical expression.
    pub expr: ExprId,
    /// Each symbol occurrence with its byte range, in source order, so the
    /// caller can report unknown names at the right place.
    pub symbols: Vec<(String, Range<usize>)>,
    /// When `expr` is undefined (see [`Context::is_undefined`]): why, and
    /// the byte range of the innermost operation that made it so (`0/0` in
    /// `M*g*(1 + 0/0)`).
    pub undefined: Option<(Undefined, Range<usize>)>,
}

#[derive(Debug, Clone, PartialEq)]
enum Kind {
    Num(f64),
    Ident(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    End,
}

#[derive(Debug, Clone)]
struct Tok {
    kind: Kind,
    offset: usize,
    len: usize,
}

impl Tok {
    fn describe(&self, src: &str) -> String {
        match self.kind {
            Kind::End => "the end of the input".to_string(),
            _ => format!(
                "`{}`",
                src.get(self.offset..self.offset + self.len).unwrap_or("?")
            ),
        }
    }
}

fn err(offset: usize, len: usize, message: impl Into<String>, help: Option<String>) -> ParseError {
    ParseError {
        offset,
        len,
        message: message.into(),
        help,
    }
}

struct Parser<'s, 'c> {
    src: &'s str,
    pos: usize,
    peeked: Option<Tok>,
    /// The last token consumed, for "missing operand after `+`".
    prev: Option<Tok>,
    ctx: &'c mut Context,
    symbols: Vec<(String, Range<usize>)>,
    depth: usize,
    /// The first (innermost) operation whose result was undefined.
    undefined: Option<(Undefined, Range<usize>)>,
}

impl Parser<'_, '_> {
    fn lex(&mut self) -> Result<Tok, ParseError> {
        let bytes = self.src.as_bytes();
        let rest = self.src.get(self.pos..).unwrap_or("");
        let trimmed = rest.trim_start();
        self.pos += rest.len() - trimmed.len();
        let start = self.pos;
        let Some(c) = trimmed.chars().next() else {
            return Ok(Tok {
                kind: Kind::End,
                offset: start,
                len: 0,
            });
        };
        let single = |kind| Tok {
            kind,
            offset: start,
            len: 1,
        };
        let tok = match c {
            '+' => single(Kind::Plus),
            '-' => single(Kind::Minus),
            '*' => single(Kind::Star),
            '/' => single(Kind::Slash),
            '^' => single(Kind::Caret),
            '(' => single(Kind::LParen),
            ')' => single(Kind::RParen),
            c if c.is_ascii_alphabetic() || c == '_' => {
                let mut end = start;
                while end < bytes.len()
                    && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'_')
                {
                    end += 1;
                }
                let name = self.src.get(start..end).unwrap_or("").to_string();
                Tok {
                    kind: Kind::Ident(name),
                    offset: start,
                    len: end - start,
                }
            }
            c if c.is_ascii_digit() || c == '.' => self.lex_number(start)?,
            c => {
                let help = match c {
                    ',' => Some("functions take exactly one argument".to_string()),
                    '[' | '{' => Some("use `(` and `)` for grouping".to_string()),
                    _ => None,
                };
                return Err(err(
                    start,
                    c.len_utf8(),
                    format!("unexpected character `{c}`"),
                    help,
                ));
            }
        };
        self.pos = tok.offset + tok.len;
        Ok(tok)
    }

    fn lex_number(&self, start: usize) -> Result<Tok, ParseError> {
        let bytes = self.src.as_bytes();
        let digits = |mut i: usize| {
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
            i
        };
        let mut end = digits(start);
        let int_digits = end - start;
        let mut frac_digits = 0;
        if end < bytes.len() && bytes[end] == b'.' {
            let f = digits(end + 1);
            frac_digits = f - end - 1;
            end = f;
        }
        if int_digits == 0 && frac_digits == 0 {
            return Err(err(
                start,
                1,
                "a `.` must be part of a number",
                Some("write decimals like `0.5` or `.5`".to_string()),
            ));
        }
        if end < bytes.len() && (bytes[end] == b'e' || bytes[end] == b'E') {
            let mut i = end + 1;
            if i < bytes.len() && (bytes[i] == b'+' || bytes[i] == b'-') {
                i += 1;
            }
            let j = digits(i);
            if j == i {
                return Err(err(
                    start,
                    i - start,
                    "malformed number: the exponent has no digits",
                    Some("write an exponent like `1e-3`".to_string()),
                ));
            }
            end = j;
        }
        let text = self.src.get(start..end).unwrap_or("");
        let v: f64 = text.parse().map_err(|_| {
            err(
                start,
                end - start,
                format!("malformed number `{text}`"),
                None,
            )
        })?;
        if !v.is_finite() {
            return Err(err(
                start,
                end - start,
                format!("the number `{text}` is too large to be represented"),
                Some("numbers must be finite (at most about 1.8e308)".to_string()),
            ));
        }
        Ok(Tok {
            kind: Kind::Num(v),
            offset: start,
            len: end - start,
        })
    }

    fn peek(&mut self) -> Result<Tok, ParseError> {
        if let Some(t) = &self.peeked {
            return Ok(t.clone());
        }
        let t = self.lex()?;
        self.peeked = Some(t.clone());
        Ok(t)
    }

    fn bump(&mut self) -> Result<Tok, ParseError> {
        let t = self.peek()?;
        self.peeked = None;
        self.prev = Some(t.clone());
        Ok(t)
    }

    fn enter(&mut self, at: &Tok) -> Result<(), ParseError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(err(
                at.offset,
                at.len,
                "expression nested too deeply",
                Some(format!(
                    "at most {MAX_DEPTH} levels of nesting are supported"
                )),
            ));
        }
        Ok(())
    }

    /// The error for a token that cannot follow a complete operand.
    fn missing_operator(&self, t: &Tok) -> ParseError {
        err(
            t.offset,
            t.len,
            format!("expected an operator before {}", t.describe(self.src)),
            Some("use `*` to multiply; implicit multiplication is not supported".to_string()),
        )
    }

    /// Record `e` as the first undefined result, spanning from byte `start`
    /// to the end of the last token consumed.
    fn note(&mut self, e: ExprId, start: usize) -> ExprId {
        if self.undefined.is_none() {
            if let Some(why) = self.ctx.as_undefined(e) {
                let end = self.prev.as_ref().map_or(start, |t| t.offset + t.len);
                self.undefined = Some((why, start..end.max(start)));
            }
        }
        e
    }

    // A whole `a + b - c ...` chain becomes one `sum` (and `a*b/c ...` one
    // `product`): building it by repeated `add` would re-flatten the growing
    // sum at every operator, quadratic in the number of terms.
    fn expr(&mut self) -> Result<ExprId, ParseError> {
        let start = self.peek()?.offset;
        let mut terms = vec![self.term()?];
        loop {
            let t = self.peek()?;
            match t.kind {
                Kind::Plus => {
                    self.bump()?;
                    terms.push(self.term()?);
                }
                Kind::Minus => {
                    self.bump()?;
                    let r = self.term()?;
                    terms.push(self.ctx.neg(r));
                }
                _ => break,
            }
        }
        Ok(match terms.as_slice() {
            [one] => *one,
            _ => {
                let s = self.ctx.sum(&terms);
                self.note(s, start)
            }
        })
    }

    fn term(&mut self) -> Result<ExprId, ParseError> {
        let start = self.peek()?.offset;
        let mut factors = vec![self.unary()?];
        loop {
            let t = self.peek()?;
            match t.kind {
                Kind::Star => {
                    self.bump()?;
                    factors.push(self.unary()?);
                }
                Kind::Slash => {
                    self.bump()?;
                    let r = self.unary()?;
                    let inv = self.ctx.powi(r, -1);
                    // `0/0`: the division is the undefined operation.
                    factors.push(self.note(inv, start));
                }
                _ => break,
            }
        }
        Ok(match factors.as_slice() {
            [one] => *one,
            _ => {
                let p = self.ctx.product(&factors);
                self.note(p, start)
            }
        })
    }

    fn unary(&mut self) -> Result<ExprId, ParseError> {
        let t = self.peek()?;
        match t.kind {
            Kind::Minus | Kind::Plus => {
                self.bump()?;
                self.enter(&t)?;
                let inner = self.unary()?;
                self.depth -= 1;
                Ok(if t.kind == Kind::Minus {
                    self.ctx.neg(inner)
                } else {
                    inner
                })
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<ExprId, ParseError> {
        let start = self.peek()?.offset;
        let base = self.primary()?;
        let t = self.peek()?;
        if t.kind != Kind::Caret {
            return Ok(base);
        }
        self.bump()?;
        self.enter(&t)?;
        let e = self.exponent()?;
        self.depth -= 1;
        let p = self.ctx.pow(base, e);
        Ok(self.note(p, start))
    }

    fn exponent(&mut self) -> Result<ExprId, ParseError> {
        let t = self.peek()?;
        match t.kind {
            Kind::Minus | Kind::Plus => {
                self.bump()?;
                self.enter(&t)?;
                let inner = self.exponent()?;
                self.depth -= 1;
                Ok(if t.kind == Kind::Minus {
                    self.ctx.neg(inner)
                } else {
                    inner
                })
            }
            _ => self.power(),
        }
    }

    fn primary(&mut self) -> Result<ExprId, ParseError> {
        let t = self.peek()?;
        match &t.kind {
            Kind::Num(v) => {
                self.bump()?;
                Ok(self.ctx.num(*v))
            }
            Kind::Ident(name) => {
                self.bump()?;
                let next = self.peek()?;
                let func = Func::from_name(name);
                if next.kind == Kind::LParen {
                    let Some(f) = func else {
                        return Err(unknown_function(name, &t));
                    };
                    let arg = self.group()?;
                    let r = self.ctx.func(f, arg);
                    return Ok(self.note(r, t.offset));
                }
                if func.is_some() {
                    return Err(err(
                        t.offset,
                        t.len,
                        format!("`{name}` is a function but has no argument"),
                        Some(format!("write `{name}(...)`")),
                    ));
                }
                self.symbols
                    .push((name.clone(), t.offset..t.offset + t.len));
                Ok(self.ctx.symbol(name))
            }
            Kind::LParen => self.group(),
            _ => Err(self.missing_operand(&t)),
        }
    }

    /// `'(' expr ')'`, with the `(` not yet consumed.
    fn group(&mut self) -> Result<ExprId, ParseError> {
        let open = self.bump()?;
        self.enter(&open)?;
        let inner = self.peek()?;
        if inner.kind == Kind::RParen {
            return Err(err(
                open.offset,
                inner.offset + inner.len - open.offset,
                "empty parentheses",
                Some("put an expression between `(` and `)`".to_string()),
            ));
        }
        let e = self.expr()?;
        let close = self.peek()?;
        match close.kind {
            Kind::RParen => {
                self.bump()?;
                self.depth -= 1;
                Ok(e)
            }
            Kind::End => Err(err(
                open.offset,
                open.len,
                "unbalanced parenthesis: this `(` is never closed",
                Some("add a matching `)`".to_string()),
            )),
            _ => Err(self.missing_operator(&close)),
        }
    }

    fn missing_operand(&self, t: &Tok) -> ParseError {
        let prev = self.prev.as_ref();
        match (&t.kind, prev) {
            (Kind::End, None) => err(
                0,
                self.src.len(),
                "empty expression",
                Some("write an expression such as `k*x`".to_string()),
            ),
            (Kind::End, Some(p)) => err(
                p.offset,
                p.len,
                format!("missing operand after {}", p.describe(self.src)),
                Some("complete the expression or remove the operator".to_string()),
            ),
            (Kind::RParen, Some(p)) => err(
                t.offset,
                t.len,
                format!("missing operand between {} and `)`", p.describe(self.src)),
                None,
            ),
            (Kind::Star, Some(p)) if p.kind == Kind::Star => err(
                t.offset,
                t.len,
                "expected an operand, found `*`",
                Some("use `^` for powers".to_string()),
            ),
            _ => err(
                t.offset,
                t.len,
                format!("expected an operand, found {}", t.describe(self.src)),
                None,
            ),
        }
    }
}

fn unknown_function(name: &str, t: &Tok) -> ParseError {
    let best = Func::ALL
        .iter()
        // Ties go to names sharing the first letter: `sn` -> `sin`, not `ln`.
        .map(|f| {
            let other_start = name.chars().next() != f.name().chars().next();
            (strsim::levenshtein(name, f.name()), other_start, f.name())
        })
        .min();
    let help = match best {
        Some((d, _, n)) if d <= 2 || d * 2 <= name.len() => format!("did you mean `{n}`?"),
        _ => {
            let names: Vec<&str> = Func::ALL.iter().map(|f| f.name()).collect();
            format!("known functions: {}", names.join(", "))
        }
    };
    err(
        t.offset,
        t.len,
        format!("unknown function `{name}`"),
        Some(help),
    )
}

/// Parse `src` into `ctx`. Errors carry the byte span of the problem and a
/// hint; symbols are not checked (see [`Parsed::symbols`]).
pub fn parse(ctx: &mut Context, src: &str) -> Result<Parsed, ParseError> {
    let mut p = Parser {
        src,
        pos: 0,
        peeked: None,
        prev: None,
        ctx,
        symbols: Vec::new(),
        depth: 0,
        undefined: None,
    };
    let expr = p.expr()?;
    let t = p.peek()?;
    match t.kind {
        Kind::End => Ok(Parsed {
            expr,
            symbols: p.symbols,
            undefined: p.undefined.filter(|_| p.ctx.is_undefined(expr)),
        }),
        Kind::RParen => Err(err(
            t.offset,
            t.len,
            "unbalanced parenthesis: this `)` has no matching `(`",
            Some("remove it or add a `(` before it".to_string()),
        )),
        _ => Err(p.missing_operator(&t)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(src: &str) -> String {
        let mut c = Context::new();
        let e = parse(&mut c, src).unwrap().expr;
        c.display(e)
    }

    fn fail(src: &str) -> ParseError {
        let mut c = Context::new();
        parse(&mut c, src).unwrap_err()
    }

    #[test]
    fn numbers() {
        assert_eq!(ok("2"), "2");
        assert_eq!(ok("1.5"), "1.5");
        assert_eq!(ok("1e-3"), "0.001");
        assert_eq!(ok(".5"), "0.5");
        assert_eq!(ok("1.2E+6"), "1200000");
        assert_eq!(ok("2."), "2");
    }

    #[test]
    fn precedence_and_associativity() {
        assert_eq!(ok("-x^2"), "-x^2");
        assert_eq!(ok("2^-1"), "0.5");
        assert_eq!(ok("x^-1"), "1/x");
        assert_eq!(ok("2^3^2"), "512");
        assert_eq!(ok("a - b - c"), "a - b - c");
        assert_eq!(ok("a/b/c"), "a/(b*c)");
        assert_eq!(ok("a - (b - c)"), "a - b + c");
        assert_eq!(ok("+x * -y"), "-x*y");
        assert_eq!(ok(" ( x\t+y ) *\n2 "), "2*(x + y)");
        assert_eq!(ok("sin(x)^2"), "sin(x)^2");
        assert_eq!(ok("heaviside(F0_p - 1)"), "heaviside(F0_p - 1)");
    }

    #[test]
    fn symbol_occurrences_in_source_order() {
        let mut c = Context::new();
        let p = parse(&mut c, "k*x + sin(k) - y_1").unwrap();
        assert_eq!(
            p.symbols,
            vec![
                ("k".to_string(), 0..1),
                ("x".to_string(), 2..3),
                ("k".to_string(), 10..11),
                ("y_1".to_string(), 15..18),
            ]
        );
    }

    #[test]
    fn unexpected_character() {
        let e = fail("x + $y");
        assert_eq!((e.offset, e.len), (4, 1));
        assert!(e.message.contains("unexpected character `$`"));
        let e = fail("sin(x, y)");
        assert_eq!((e.offset, e.len), (5, 1));
        assert!(e.help.unwrap().contains("one argument"));
        // Multi-byte characters get their full byte length.
        let e = fail("2*θ");
        assert_eq!((e.offset, e.len), (2, 2));
    }

    #[test]
    fn unbalanced_parentheses() {
        let e = fail("2*(x + (y - 1)");
        assert_eq!((e.offset, e.len), (2, 1));
        assert!(e.message.contains("never closed"));
        let e = fail("x + 1)");
        assert_eq!((e.offset, e.len), (5, 1));
        assert!(e.message.contains("no matching `(`"));
        let e = fail("()");
        assert_eq!((e.offset, e.len), (0, 2));
    }

    #[test]
    fn missing_operands() {
        let e = fail("x +");
        assert_eq!((e.offset, e.len), (2, 1));
        assert_eq!(e.message, "missing operand after `+`");
        let e = fail("x + * y");
        assert_eq!((e.offset, e.len), (4, 1));
        assert!(e.message.contains("expected an operand, found `*`"));
        let e = fail("x ** 2");
        assert_eq!(e.offset, 3);
        assert!(e.help.unwrap().contains('^'));
        let e = fail("(x - )");
        assert_eq!((e.offset, e.len), (5, 1));
    }

    #[test]
    fn trailing_input() {
        let e = fail("2 x");
        assert_eq!((e.offset, e.len), (2, 1));
        assert!(e.message.contains("expected an operator before `x`"));
        let e = fail("(a)(b)");
        assert_eq!((e.offset, e.len), (3, 1));
    }

    #[test]
    fn unknown_function_suggests_nearest() {
        let e = fail("1 + sn(x)");
        assert_eq!((e.offset, e.len), (4, 2));
        assert_eq!(e.message, "unknown function `sn`");
        assert_eq!(e.help.as_deref(), Some("did you mean `sin`?"));
        let e = fail("heavyside(x)");
        assert_eq!(e.help.as_deref(), Some("did you mean `heaviside`?"));
        let e = fail("frobnicate(x)");
        assert!(e.help.unwrap().starts_with("known functions: sin, cos"));
        let e = fail("sin + 1");
        assert_eq!((e.offset, e.len), (0, 3));
        assert!(e.message.contains("is a function"));
    }

    #[test]
    fn empty_and_bad_literals() {
        for src in ["", "   "] {
            let e = fail(src);
            assert_eq!(e.message, "empty expression");
            assert_eq!(e.offset, 0);
        }
        let e = fail("2*1e999");
        assert_eq!((e.offset, e.len), (2, 5));
        assert!(e.message.contains("too large"));
        let e = fail("1e+ 3");
        assert_eq!((e.offset, e.len), (0, 3));
        let e = fail("x + .");
        assert_eq!((e.offset, e.len), (4, 1));
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let src = format!("{}x{}", "(".repeat(5000), ")".repeat(5000));
        let e = fail(&src);
        assert!(e.message.contains("nested too deeply"));
        let e = fail(&"-".repeat(5000));
        assert!(e.message.contains("nested too deeply"));
        // Long flat input is fine.
        let src = vec!["x"; 2000].join(" + ");
        assert_eq!(ok(&src), "2000*x");
    }

    #[test]
    fn display_of_errors() {
        let e = fail("x +");
        assert_eq!(
            e.to_string(),
            "missing operand after `+` (at byte 2); help: complete the expression or remove the operator"
        );
    }

    /// The innermost undefined operation of `src` and its text.
    fn undefined_at(src: &str) -> Option<(Undefined, String)> {
        let mut c = Context::new();
        let p = parse(&mut c, src).unwrap();
        assert_eq!(p.undefined.is_some(), c.is_undefined(p.expr), "{src}");
        p.undefined.map(|(u, r)| (u, src[r].to_string()))
    }

    #[test]
    fn undefined_operations_are_located() {
        let ln0 = Undefined::Domain {
            func: Func::Ln,
            arg: 0.0,
        };
        let cases = [
            ("M*g/2*(1 + 0/0)", Undefined::DivisionByZero, "0/0"),
            ("0*(1/0)", Undefined::DivisionByZero, "1/0"),
            ("0*ln(0)", ln0, "ln(0)"),
            (
                "0*asin(2)",
                Undefined::Domain {
                    func: Func::Asin,
                    arg: 2.0,
                },
                "asin(2)",
            ),
            (
                "sqrt(-1)*0",
                Undefined::Domain {
                    func: Func::Sqrt,
                    arg: -1.0,
                },
                "sqrt(-1)",
            ),
            ("ln(0) - ln(0)", ln0, "ln(0)"),
            ("(M-M)/(M-M)", Undefined::DivisionByZero, "(M-M)/(M-M)"),
            ("x + 2*0^-1", Undefined::DivisionByZero, "0^-1"),
        ];
        for (src, why, text) in cases {
            assert_eq!(undefined_at(src), Some((why, text.to_string())), "{src}");
        }
        assert_eq!(undefined_at("x/x + ln(1)"), None);
        assert_eq!(undefined_at("1/(x - x + 1)"), None);
    }

    #[test]
    fn long_chains_build_one_sum_and_one_product() {
        // 10^5 terms through the parser (quadratic before chains were
        // gathered: 47 s).
        let n = 100_000;
        let src: Vec<String> = (0..n).map(|i| format!("x{i}")).collect();
        let mut c = Context::new();
        let e = parse(&mut c, &src.join(" + ")).unwrap().expr;
        assert_eq!(c.children(e).len(), n);
        let e = parse(&mut c, &src.join("*")).unwrap().expr;
        assert_eq!(c.children(e).len(), n);
        let e = parse(&mut c, &src.join(" - ")).unwrap().expr;
        assert_eq!(c.children(e).len(), n);
        let vals: Vec<Option<f64>> = vec![Some(1.0); c.symbol_count()];
        // x0 - x1 - ... - x99999 at 1: 1 - 99999.
        assert_eq!(c.eval_dense(e, &vals), Ok(1.0 - (n as f64 - 1.0)));
        let src = vec!["2*y"; n].join(" - ");
        assert_eq!(ok(&src), "-199996*y");
        let src = vec!["y"; n].join("/");
        assert_eq!(ok(&src), "1/y^99998");
    }
}
