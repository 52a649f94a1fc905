//! Symbolic differentiation.

use rustc_hash::FxHashMap as HashMap;

use super::arena::Context;
use super::node::{ExprId, Func, Node};

impl Context {
    /// `d e / d var`, where `var` is a symbol node. The result is built with
    /// the canonical constructors, so it comes out simplified (e.g.
    /// `d/dx (x*y + x^2) = y + 2*x`). Memoised per call over shared nodes.
    ///
    /// Rules: the power rule when the exponent does not depend on `var`,
    /// otherwise `d(b^e) = b^e (e' ln b + e b'/b)`; `d abs(x) = x/abs(x)`,
    /// `d ramp(x) = heaviside(x)`, `d heaviside(x) = 0` (away from the kinks).
    pub fn diff(&mut self, e: ExprId, var: ExprId) -> ExprId {
        let mut memo = HashMap::default();
        self.diff_memo(e, var, &mut memo)
    }

    /// `d e / d var` of each of `roots`, with one memo for all of them (a
    /// column of a Jacobian: the rows share most of their nodes).
    pub fn diff_all(&mut self, roots: &[ExprId], var: ExprId) -> Vec<ExprId> {
        let mut memo = HashMap::default();
        roots
            .iter()
            .map(|&e| self.diff_memo(e, var, &mut memo))
            .collect()
    }

    pub(super) fn diff_memo(
        &mut self,
        e: ExprId,
        var: ExprId,
        memo: &mut HashMap<ExprId, ExprId>,
    ) -> ExprId {
        if let Some(&d) = memo.get(&e) {
            return d;
        }
        let d = match self.node(e).clone() {
            Node::Const(_) => self.zero(),
            // The derivative of an undefined value is undefined.
            Node::Undefined(_) => e,
            Node::Symbol(_) => {
                if e == var {
                    self.one()
                } else {
                    self.zero()
                }
            }
            Node::Add(ts) => {
                let ds: Vec<ExprId> = ts.iter().map(|t| self.diff_memo(*t, var, memo)).collect();
                self.sum(&ds)
            }
            Node::Mul(fs) => {
                let mut terms = Vec::new();
                for (i, f) in fs.iter().enumerate() {
                    let df = self.diff_memo(*f, var, memo);
                    if df == self.zero() {
                        continue;
                    }
                    let mut parts: Vec<ExprId> = fs
                        .iter()
                        .enumerate()
                        .filter(|(j, _)| *j != i)
                        .map(|(_, g)| *g)
                        .collect();
                    parts.push(df);
                    terms.push(self.product(&parts));
                }
                self.sum(&terms)
            }
            Node::Pow(b, x) => {
                let db = self.diff_memo(b, var, memo);
                let dx = self.diff_memo(x, var, memo);
                let zero = self.zero();
                if dx == zero {
                    if db == zero {
                        zero
                    } else {
                        // x * b^(x-1) * b'
                        let m1 = self.num(-1.0);
                        let xm1 = self.add(x, m1);
                        let p = self.pow(b, xm1);
                        self.product(&[x, p, db])
                    }
                } else {
                    // b^x * (x' ln b + x b' / b)
                    let lnb = self.func(Func::Ln, b);
                    let t1 = self.mul(dx, lnb);
                    let binv = self.powi(b, -1);
                    let t2 = self.product(&[x, db, binv]);
                    let s = self.add(t1, t2);
                    self.mul(e, s)
                }
            }
            Node::Func(f, a) => {
                let da = self.diff_memo(a, var, memo);
                if da == self.zero() {
                    self.zero()
                } else {
                    let outer = self.func_derivative(f, a);
                    self.mul(outer, da)
                }
            }
        };
        memo.insert(e, d);
        d
    }

    /// `f'(a)`.
    fn func_derivative(&mut self, f: Func, a: ExprId) -> ExprId {
        let one = self.one();
        match f {
            Func::Sin => self.func(Func::Cos, a),
            Func::Cos => {
                let s = self.func(Func::Sin, a);
                self.neg(s)
            }
            Func::Tan => {
                let c = self.func(Func::Cos, a);
                self.powi(c, -2)
            }
            Func::Asin | Func::Acos => {
                let a2 = self.powi(a, 2);
                let s = self.sub(one, a2);
                let m_half = self.num(-0.5);
                let r = self.pow(s, m_half);
                if f == Func::Asin {
                    r
                } else {
                    self.neg(r)
                }
            }
            Func::Atan => {
                let a2 = self.powi(a, 2);
                let s = self.add(one, a2);
                self.powi(s, -1)
            }
            Func::Sqrt => {
                let half = self.num(0.5);
                let m_half = self.num(-0.5);
                let p = self.pow(a, m_half);
                self.mul(half, p)
            }
            Func::Exp => self.func(Func::Exp, a),
            Func::Ln => self.powi(a, -1),
            Func::Abs => {
                let ab = self.func(Func::Abs, a);
                let inv = self.powi(ab, -1);
                self.mul(a, inv)
            }
            Func::Ramp => self.func(Func::Heaviside, a),
            Func::Heaviside => self.zero(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::parse;

    /// d(src)/dx, compared with `want` (both canonical).
    fn check(src: &str, want: &str) {
        let mut c = Context::new();
        let e = parse(&mut c, src).unwrap().expr;
        let x = c.symbol("x");
        let d = c.diff(e, x);
        let w = parse(&mut c, want).unwrap().expr;
        assert_eq!(d, w, "d/dx {src} = {} , expected {want}", c.display(d));
    }

    #[test]
    fn polynomial() {
        check("x*y + x^2", "y + 2*x");
        check("3*x^4 - x + 7", "12*x^3 - 1");
        check("y^2", "0");
        check("5", "0");
        check("x", "1");
        check("1/x", "-x^-2");
    }

    #[test]
    fn functions() {
        check("sin(x)", "cos(x)");
        check("cos(x)", "-sin(x)");
        check("tan(x)", "cos(x)^-2");
        check("asin(x)", "(1 - x^2)^-0.5");
        check("acos(x)", "-(1 - x^2)^-0.5");
        check("atan(x)", "1/(1 + x^2)");
        check("sqrt(x)", "0.5/sqrt(x)");
        check("exp(x)", "exp(x)");
        check("ln(x)", "1/x");
        check("abs(x)", "x/abs(x)");
        check("ramp(x)", "heaviside(x)");
        check("heaviside(x)", "0");
    }

    #[test]
    fn chain_product_and_general_power() {
        check("sin(x^2)", "2*x*cos(x^2)");
        check("x*exp(x)", "exp(x) + x*exp(x)");
        check("x^y", "y*x^(y - 1)");
        check("y^x", "y^x*ln(y)");
        check("x^x", "x^x*(ln(x) + 1)");
        check("ramp(k*(x - y))", "k*heaviside(k*(x - y))");
    }

    #[test]
    fn only_the_named_symbol_varies() {
        let mut c = Context::new();
        let e = parse(&mut c, "x*y + y^2").unwrap().expr;
        let y = c.symbol("y");
        let d = c.diff(e, y);
        let w = parse(&mut c, "x + 2*y").unwrap().expr;
        assert_eq!(d, w);
    }
}
