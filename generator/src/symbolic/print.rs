//! Infix and LaTeX printing.
//!
//! The infix form uses minimal parentheses, `^` for powers, `a - b` for
//! `a + (-1)*b`, `a/b` for `a*b^-1` and `sqrt(x)` for `x^0.5`; it is
//! deterministic (it follows the canonical operand order, with the constant
//! term of a sum printed last) and parsing it gives back the same node.

use super::arena::Context;
use super::node::{ExprId, Func, Node, Undefined};

const P_ADD: u8 = 1;
const P_MUL: u8 = 2;
const P_POW: u8 = 3;
const P_ATOM: u8 = 4;

/// Shortest text that parses back to exactly `v`.
fn fmt_num(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        // `Debug` is the shortest round-trip form and switches to exponent
        // notation for very large or small magnitudes.
        format!("{v:?}")
    }
}

/// Text of an undefined value that parses back to the same node: the
/// simplest constant operation with that reason.
fn undefined_text(u: Undefined) -> (String, u8) {
    match u {
        Undefined::DivisionByZero => ("1/0".to_string(), P_MUL),
        Undefined::Domain { func, arg } => (format!("{}({})", func.name(), fmt_num(arg)), P_ATOM),
        Undefined::NegativeBase { base, exponent } => {
            (format!("({})^{}", fmt_num(base), fmt_num(exponent)), P_POW)
        }
    }
}

/// An exponent whose sign has been flipped for printing in a denominator.
#[derive(Clone, Copy)]
enum PosExp<'a> {
    /// The node itself.
    Node(ExprId),
    /// The constant `-v` of a negative constant exponent `v`.
    Num(f64),
    /// The product `c * rest` of a product exponent with coefficient `-c`.
    Scaled(f64, &'a [ExprId]),
}

impl Context {
    /// The non-constant factors and the coefficient of a product.
    fn coeff_split<'a>(&'a self, fs: &'a [ExprId]) -> (f64, &'a [ExprId]) {
        match fs.first().and_then(|f| self.as_const(*f)) {
            Some(c) => (c, fs.get(1..).unwrap_or(&[])),
            None => (1.0, fs),
        }
    }

    /// If `x` is a negative exponent (negative constant or product with a
    /// negative coefficient), its negation.
    fn negated_exponent(&self, x: ExprId) -> Option<PosExp<'_>> {
        match self.node(x) {
            Node::Const(v) if *v < 0.0 => Some(PosExp::Num(-*v)),
            Node::Mul(fs) => {
                let (c, rest) = self.coeff_split(fs);
                (c < 0.0).then_some(PosExp::Scaled(-c, rest))
            }
            _ => None,
        }
    }

    /// Whether a power is printed as a denominator (`1/b^n`): a negative
    /// exponent on a non-constant base. A constant base keeps `c^-n`, since
    /// `1/0^2` would re-parse as `1/0`.
    fn denominator_exponent(&self, b: ExprId, x: ExprId) -> Option<PosExp<'_>> {
        if self.as_const(b).is_some() {
            return None;
        }
        self.negated_exponent(x)
    }

    /// Infix text of `e` (see the module docs); `parse(display(e)) == e`.
    pub fn display(&self, e: ExprId) -> String {
        self.disp(e).0
    }

    fn wrap(s: (String, u8), min: u8) -> String {
        if s.1 < min {
            format!("({})", s.0)
        } else {
            s.0
        }
    }

    fn disp(&self, e: ExprId) -> (String, u8) {
        match self.node(e) {
            Node::Const(v) => (fmt_num(*v), if *v < 0.0 { P_MUL } else { P_ATOM }),
            Node::Symbol(s) => (self.symbol_name(*s).to_string(), P_ATOM),
            Node::Undefined(u) => undefined_text(*u),
            Node::Func(f, a) => (format!("{}({})", f.name(), self.disp(*a).0), P_ATOM),
            Node::Add(ts) => {
                // The constant term reads best last: `x^2 + 1`.
                let mut order: Vec<ExprId> = ts.clone();
                if let Some(first) = order.first().copied() {
                    if self.as_const(first).is_some() {
                        order.remove(0);
                        order.push(first);
                    }
                }
                let mut out = String::new();
                for (i, t) in order.iter().enumerate() {
                    let (neg, body) = self.signed_term(*t);
                    let body = Self::wrap(body, P_MUL);
                    match (i, neg) {
                        (0, false) => out.push_str(&body),
                        (0, true) => {
                            out.push('-');
                            out.push_str(&body);
                        }
                        (_, false) => {
                            out.push_str(" + ");
                            out.push_str(&body);
                        }
                        (_, true) => {
                            out.push_str(" - ");
                            out.push_str(&body);
                        }
                    }
                }
                (out, P_ADD)
            }
            Node::Mul(fs) => {
                let (c, rest) = self.coeff_split(fs);
                if c < 0.0 {
                    let body = self.mul_body(-c, rest);
                    (format!("-{}", Self::wrap(body, P_MUL)), P_MUL)
                } else {
                    self.mul_body(c, rest)
                }
            }
            Node::Pow(b, x) => match self.denominator_exponent(*b, *x) {
                Some(pe) => (format!("1/{}", self.den_factor(*b, pe)), P_MUL),
                None => self.pow_form(*b, PosExp::Node(*x)),
            },
        }
    }

    /// A sum term as (is negative, magnitude text).
    fn signed_term(&self, t: ExprId) -> (bool, (String, u8)) {
        match self.node(t) {
            Node::Const(v) if *v < 0.0 => (true, (fmt_num(-*v), P_ATOM)),
            Node::Mul(fs) => {
                let (c, rest) = self.coeff_split(fs);
                if c < 0.0 {
                    (true, self.mul_body(-c, rest))
                } else {
                    (false, self.mul_body(c, rest))
                }
            }
            _ => (false, self.disp(t)),
        }
    }

    /// A denominator factor `b^n` (with `n` already made positive), wrapped
    /// so that it binds tighter than `/`.
    fn den_factor(&self, b: ExprId, pe: PosExp<'_>) -> String {
        Self::wrap(self.pow_form(b, pe), P_POW)
    }

    /// `c * factors` with `c >= 0`, negative-power factors moved below a `/`.
    fn mul_body(&self, c: f64, factors: &[ExprId]) -> (String, u8) {
        let mut nums: Vec<(String, u8)> = Vec::new();
        let mut dens: Vec<String> = Vec::new();
        for &f in factors {
            if let Node::Pow(b, x) = self.node(f) {
                if let Some(pe) = self.denominator_exponent(*b, *x) {
                    dens.push(self.den_factor(*b, pe));
                    continue;
                }
            }
            nums.push(self.disp(f));
        }
        let show_coeff = c != 1.0 || nums.is_empty();
        if !show_coeff && nums.len() == 1 && dens.is_empty() {
            return nums.remove(0);
        }
        let mut parts: Vec<String> = Vec::new();
        if show_coeff {
            parts.push(fmt_num(c));
        }
        parts.extend(nums.into_iter().map(|n| Self::wrap(n, P_POW)));
        let mut out = parts.join("*");
        match dens.len() {
            0 => {}
            1 => {
                out.push('/');
                out.push_str(&dens.join(""));
            }
            _ => {
                out.push_str("/(");
                out.push_str(&dens.join("*"));
                out.push(')');
            }
        }
        (out, P_MUL)
    }

    fn pos_exp_text(&self, pe: PosExp<'_>) -> (String, u8, Option<f64>) {
        match pe {
            PosExp::Node(x) => {
                let v = self.as_const(x);
                let (s, p) = self.disp(x);
                // A bare negative constant is fine after `^` (`x^-1`).
                (s, if v.is_some() { P_ATOM } else { p }, v)
            }
            PosExp::Num(v) => (fmt_num(v), P_ATOM, Some(v)),
            PosExp::Scaled(c, rest) => {
                let (s, p) = self.mul_body(c, rest);
                (s, p, None)
            }
        }
    }

    fn pow_form(&self, b: ExprId, pe: PosExp<'_>) -> (String, u8) {
        let (xs, xp, xv) = self.pos_exp_text(pe);
        if xv == Some(1.0) {
            return self.disp(b);
        }
        if xv == Some(0.5) {
            return (format!("sqrt({})", self.disp(b).0), P_ATOM);
        }
        let base = Self::wrap(self.disp(b), P_ATOM);
        let exp = if xp >= P_POW { xs } else { format!("({xs})") };
        (format!("{base}^{exp}"), P_POW)
    }

    /// LaTeX text of `e`: `\frac`, `^{}`, `\sqrt`, `\sin`, `\left( \right)`,
    /// greek letter names as commands and `name_sub` as `name_{sub}`. Meant
    /// for documentation, not for parsing back.
    pub fn latex(&self, e: ExprId) -> String {
        self.tex(e).0
    }

    fn tex_wrap(s: (String, u8), min: u8) -> String {
        if s.1 < min {
            format!("\\left({}\\right)", s.0)
        } else {
            s.0
        }
    }

    fn tex(&self, e: ExprId) -> (String, u8) {
        match self.node(e) {
            Node::Const(v) => (fmt_num(*v), if *v < 0.0 { P_MUL } else { P_ATOM }),
            Node::Symbol(s) => (latex_symbol(self.symbol_name(*s)), P_ATOM),
            Node::Undefined(u) => (
                format!("\\text{{undefined: }}{}", undefined_text(*u).0),
                P_ATOM,
            ),
            Node::Func(f, a) => {
                let arg = self.tex(*a).0;
                let s = match f {
                    Func::Abs => format!("\\left|{arg}\\right|"),
                    Func::Sqrt => format!("\\sqrt{{{arg}}}"),
                    _ => format!("{}\\left({arg}\\right)", latex_func(*f)),
                };
                (s, P_ATOM)
            }
            Node::Add(ts) => {
                let mut order: Vec<ExprId> = ts.clone();
                if let Some(first) = order.first().copied() {
                    if self.as_const(first).is_some() {
                        order.remove(0);
                        order.push(first);
                    }
                }
                let mut out = String::new();
                for (i, t) in order.iter().enumerate() {
                    let (neg, body) = match self.node(*t) {
                        Node::Const(v) if *v < 0.0 => (true, (fmt_num(-*v), P_ATOM)),
                        Node::Mul(fs) => {
                            let (c, rest) = self.coeff_split(fs);
                            (c < 0.0, self.tex_mul(c.abs(), rest))
                        }
                        _ => (false, self.tex(*t)),
                    };
                    let body = Self::tex_wrap(body, P_MUL);
                    let sep = match (i, neg) {
                        (0, false) => "",
                        (0, true) => "-",
                        (_, false) => " + ",
                        (_, true) => " - ",
                    };
                    out.push_str(sep);
                    out.push_str(&body);
                }
                (out, P_ADD)
            }
            Node::Mul(fs) => {
                let (c, rest) = self.coeff_split(fs);
                if c < 0.0 {
                    let body = self.tex_mul(-c, rest);
                    (format!("-{}", Self::tex_wrap(body, P_MUL)), P_MUL)
                } else {
                    self.tex_mul(c, rest)
                }
            }
            Node::Pow(b, x) => match self.denominator_exponent(*b, *x) {
                Some(pe) => (format!("\\frac{{1}}{{{}}}", self.tex_pow(*b, pe).0), P_ATOM),
                None => self.tex_pow(*b, PosExp::Node(*x)),
            },
        }
    }

    fn tex_mul(&self, c: f64, factors: &[ExprId]) -> (String, u8) {
        let mut nums: Vec<String> = Vec::new();
        let mut dens: Vec<(String, u8)> = Vec::new();
        for &f in factors {
            if let Node::Pow(b, x) = self.node(f) {
                if let Some(pe) = self.denominator_exponent(*b, *x) {
                    dens.push(self.tex_pow(*b, pe));
                    continue;
                }
            }
            nums.push(Self::tex_wrap(self.tex(f), P_POW));
        }
        let mut parts = Vec::new();
        if c != 1.0 || nums.is_empty() {
            parts.push(fmt_num(c));
        }
        parts.extend(nums);
        let num = parts.join(" ");
        if dens.is_empty() {
            let p = if parts.len() == 1 && c == 1.0 {
                P_POW
            } else {
                P_MUL
            };
            (num, p)
        } else {
            // The fraction bar groups a lone denominator; several need
            // parentheses around sums.
            let den: Vec<String> = if dens.len() == 1 {
                dens.into_iter().map(|d| d.0).collect()
            } else {
                dens.into_iter().map(|d| Self::tex_wrap(d, P_POW)).collect()
            };
            (format!("\\frac{{{num}}}{{{}}}", den.join(" ")), P_ATOM)
        }
    }

    fn tex_pow(&self, b: ExprId, pe: PosExp<'_>) -> (String, u8) {
        let (xs, xv) = match pe {
            PosExp::Node(x) => (self.tex(x).0, self.as_const(x)),
            PosExp::Num(v) => (fmt_num(v), Some(v)),
            PosExp::Scaled(c, rest) => (self.tex_mul(c, rest).0, None),
        };
        if xv == Some(1.0) {
            return self.tex(b);
        }
        if xv == Some(0.5) {
            return (format!("\\sqrt{{{}}}", self.tex(b).0), P_ATOM);
        }
        let base = Self::tex_wrap(self.tex(b), P_ATOM);
        (format!("{{{base}}}^{{{xs}}}"), P_POW)
    }
}

fn latex_func(f: Func) -> &'static str {
    match f {
        Func::Sin => "\\sin",
        Func::Cos => "\\cos",
        Func::Tan => "\\tan",
        Func::Asin => "\\arcsin",
        Func::Acos => "\\arccos",
        Func::Atan => "\\arctan",
        Func::Sqrt => "\\sqrt",
        Func::Exp => "\\exp",
        Func::Ln => "\\ln",
        Func::Abs => "\\operatorname{abs}",
        Func::Ramp => "\\operatorname{ramp}",
        Func::Heaviside => "\\operatorname{H}",
    }
}

const GREEK: [&str; 33] = [
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi",
    "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi", "Pi", "Sigma", "Phi", "Psi", "Omega",
];

fn latex_name_part(s: &str) -> String {
    if GREEK.contains(&s) {
        format!("\\{s}")
    } else {
        s.to_string()
    }
}

/// `theta` -> `\theta`, `F0_p` -> `F0_{p}`, `mu_y_1` -> `\mu_{y,1}`.
fn latex_symbol(name: &str) -> String {
    match name.split_once('_') {
        Some((head, sub)) if !head.is_empty() && !sub.is_empty() => {
            let sub: Vec<String> = sub.split('_').map(latex_name_part).collect();
            format!("{}_{{{}}}", latex_name_part(head), sub.join(","))
        }
        _ => latex_name_part(name).replace('_', "\\_"),
    }
}

#[cfg(test)]
mod tests {
    use crate::symbolic::{parse, Context};

    fn show(src: &str) -> (String, String) {
        let mut c = Context::new();
        let e = parse(&mut c, src).unwrap().expr;
        let d = c.display(e);
        let back = parse(&mut c, &d).unwrap().expr;
        assert_eq!(back, e, "{src} printed as {d} does not round-trip");
        (d, c.latex(e))
    }

    #[test]
    fn infix() {
        let cases = [
            ("x + 1", "x + 1"),
            ("1 + x", "x + 1"),
            ("x - 2", "x - 2"),
            ("y - x", "-x + y"),
            ("a*b^-1", "a/b"),
            ("a/(b*c)", "a/(b*c)"),
            ("-a/b", "-a/b"),
            ("a - 2*b/c", "a - 2*b/c"),
            ("-(a + b)", "-(a + b)"),
            ("c - (a + b)", "-a - b + c"),
            ("-(a + b)*c", "-c*(a + b)"),
            ("2*(a + b)^-1", "2/(a + b)"),
            ("(a + b)^2", "(a + b)^2"),
            ("1/(a + b)", "1/(a + b)"),
            ("sqrt(a + b)", "sqrt(a + b)"),
            ("1/sqrt(x)", "1/sqrt(x)"),
            ("x^1.5", "x^1.5"),
            ("x^(2*y)", "x^(2*y)"),
            ("x^-y", "1/x^y"),
            ("x^(-2*y)", "1/x^(2*y)"),
            ("(x^a)^b", "(x^a)^b"),
            ("x^(a^b)", "x^a^b"),
            ("(-x)^0.3", "(-x)^0.3"),
            ("2^x", "2^x"),
            // Undefined values print as the simplest operation with that reason.
            ("1/0", "1/0"),
            ("0/0 + x", "1/0"),
            ("sqrt(-1) - 1", "sqrt(-1)"),
            ("ln(0)*0", "ln(0)"),
            ("(-8)^0.25", "(-8)^0.25"),
            ("x^(1/y)", "x^(1/y)"),
            ("exp(-x)*sin(x)", "sin(x)*exp(-x)"),
            ("1e-20*x", "1e-20*x"),
            ("x*1e20", "1e20*x"),
            ("x^2 + x*y^2*z", "x*y^2*z + x^2"),
        ];
        for (src, want) in cases {
            assert_eq!(show(src).0, want, "{src}");
        }
    }

    #[test]
    fn latex() {
        assert_eq!(show("theta + kappa_y").1, "\\kappa_{y} + \\theta");
        assert_eq!(show("F0_p/m").1, "\\frac{F0_{p}}{m}");
        assert_eq!(show("sin(x)^2").1, "{\\sin\\left(x\\right)}^{2}");
        assert_eq!(show("sqrt(x + 1)").1, "\\sqrt{x + 1}");
        assert_eq!(show("2*(a - b)").1, "2 \\left(a - b\\right)");
        assert_eq!(show("abs(x)").1, "\\left|x\\right|");
        assert_eq!(show("-x/y").1, "-\\frac{x}{y}");
        assert_eq!(show("x/(x + 1)").1, "\\frac{x}{x + 1}");
        assert_eq!(
            show("x/((x + 1)*y^2)").1,
            "\\frac{x}{{y}^{2} \\left(x + 1\\right)}"
        );
    }
}
