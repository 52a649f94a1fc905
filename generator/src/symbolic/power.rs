//! Power and function simplification: constant folding (an undefined
//! constant operation becomes [`Node::Undefined`]), the power rules and the
//! exact function identities.

use super::arena::{as_int_exponent, Context};
use super::node::{ExprId, Func, Node, Undefined};

/// Why the constant power `c^e` is undefined, if it is.
fn undefined_power(c: f64, e: f64) -> Option<Undefined> {
    if c == 0.0 && e < 0.0 {
        return Some(Undefined::DivisionByZero);
    }
    if c < 0.0 && e.fract() != 0.0 {
        // x^(k/2) with odd k is a power of the square root of a negative number.
        return Some(if (2.0 * e).fract() == 0.0 {
            Undefined::Domain {
                func: Func::Sqrt,
                arg: c,
            }
        } else {
            Undefined::NegativeBase {
                base: c,
                exponent: e,
            }
        });
    }
    None
}

impl Context {
    /// `a ^ b` in canonical form. Powers of constants fold when the result is
    /// exact and finite; `0^negative` and negative constants raised to
    /// non-integer powers are undefined.
    pub fn pow(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let Some(u) = self.first_undefined(&[a, b]) {
            return u;
        }
        let Some(e) = self.as_const(b) else {
            if a == self.one {
                return self.one;
            }
            return self.intern(Node::Pow(a, b));
        };
        if e == 0.0 {
            return self.one;
        }
        if e == 1.0 {
            return a;
        }
        let int = as_int_exponent(e);
        match self.node(a).clone() {
            Node::Const(c) => {
                if c == 1.0 {
                    return self.one;
                }
                if c == 0.0 && e > 0.0 {
                    return self.zero;
                }
                if let Some(why) = undefined_power(c, e) {
                    return self.undefined(why);
                }
                let folded = match int {
                    Some(n) => Some(c.powi(n as i32)),
                    // Exact square roots only, so sqrt(2) stays symbolic.
                    None if e == 0.5 && c > 0.0 => {
                        let r = c.sqrt();
                        (r * r == c).then_some(r)
                    }
                    None => None,
                };
                if let Some(r) = folded {
                    // Refuse overflow and underflow: both lose the value.
                    if r.is_finite() && r.is_normal() {
                        return self.num(r);
                    }
                }
                self.intern(Node::Pow(a, b))
            }
            Node::Pow(x, ea) if int.is_some() => {
                let ne = self.mul(ea, b);
                self.pow(x, ne)
            }
            Node::Mul(fs) if int.is_some() => {
                let ps: Vec<ExprId> = fs.iter().map(|f| self.pow(*f, b)).collect();
                self.product(&ps)
            }
            _ => self.intern(Node::Pow(a, b)),
        }
    }

    /// `f(a)` in canonical form. Functions of constants fold when the result
    /// is finite (`exp(1000)` stays symbolic and `eval` reports the
    /// overflow); outside the domain (`ln(0)`, `asin(2)`, `sqrt(-1)`) the
    /// result is undefined. These exact identities are applied, each valid
    /// wherever its left side is defined:
    /// - `sqrt(x) = x^0.5`;
    /// - odd `f` (sin, tan, asin, atan): `f(-c*r) = -f(c*r)`; even `f`
    ///   (cos, abs): `f(-c*r) = f(c*r)`, for a negative coefficient;
    /// - `sin(2 atan u) = 2u/(1+u^2)`, `cos(2 atan u) = (1-u^2)/(1+u^2)`;
    /// - `sin(atan u) = u/sqrt(1+u^2)`, `cos(atan u) = 1/sqrt(1+u^2)`,
    ///   `tan(atan u) = u`;
    /// - `sin(asin x) = x`, `cos(acos x) = x`, `exp(ln x) = x`,
    ///   `ln(exp x) = x`, `abs(abs x) = abs x`, `ramp(ramp x) = ramp x`.
    pub fn func(&mut self, f: Func, a: ExprId) -> ExprId {
        if self.is_undefined(a) {
            return a;
        }
        if f == Func::Sqrt {
            let half = self.num(0.5);
            return self.pow(a, half);
        }
        if let Some(c) = self.as_const(a) {
            if f.outside_domain(c) {
                return self.undefined(Undefined::Domain { func: f, arg: c });
            }
            let r = f.apply(c);
            if r.is_finite() {
                return self.num(r);
            }
            return self.intern(Node::Func(f, a));
        }
        // Sign symmetry: make the argument's coefficient positive.
        if f.is_odd() || f.is_even() {
            if let Node::Mul(fs) = self.node(a) {
                if let Some(c) = fs.first().and_then(|x| self.as_const(*x)) {
                    if c < 0.0 {
                        let pos = self.neg(a);
                        let inner = self.func(f, pos);
                        return if f.is_odd() { self.neg(inner) } else { inner };
                    }
                }
            }
        }
        let arg = self.node(a).clone();
        match (f, &arg) {
            (Func::Sin | Func::Cos, Node::Mul(fs)) if fs.len() == 2 => {
                if let (Some(2.0), Node::Func(Func::Atan, u)) =
                    (self.as_const(fs[0]), self.node(fs[1]).clone())
                {
                    // With u = tan(t): sin 2t = 2u/(1+u^2), cos 2t = (1-u^2)/(1+u^2).
                    let u2 = self.powi(u, 2);
                    let one = self.one;
                    let den = self.add(one, u2);
                    let num = if f == Func::Sin {
                        let two = self.num(2.0);
                        self.mul(two, u)
                    } else {
                        self.sub(one, u2)
                    };
                    return self.div(num, den);
                }
            }
            (Func::Sin | Func::Cos | Func::Tan, Node::Func(Func::Atan, u)) => {
                let u = *u;
                if f == Func::Tan {
                    return u;
                }
                let u2 = self.powi(u, 2);
                let one = self.one;
                let s = self.add(one, u2);
                let m_half = self.num(-0.5);
                let inv_sqrt = self.pow(s, m_half);
                return if f == Func::Sin {
                    self.mul(u, inv_sqrt)
                } else {
                    inv_sqrt
                };
            }
            (Func::Sin, Node::Func(Func::Asin, x))
            | (Func::Cos, Node::Func(Func::Acos, x))
            | (Func::Exp, Node::Func(Func::Ln, x))
            | (Func::Ln, Node::Func(Func::Exp, x)) => return *x,
            (Func::Abs, Node::Func(Func::Abs, _)) | (Func::Ramp, Node::Func(Func::Ramp, _)) => {
                return a
            }
            _ => {}
        }
        self.intern(Node::Func(f, a))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::{parse, EvalError};

    fn p(ctx: &mut Context, s: &str) -> ExprId {
        parse(ctx, s).unwrap().expr
    }

    fn pc(ctx: &mut Context, s: &str) -> Option<f64> {
        let e = p(ctx, s);
        ctx.as_const(e)
    }

    #[test]
    fn constants_fold() {
        let mut c = Context::new();
        assert_eq!(pc(&mut c, "2 + 3*4"), Some(14.0));
        assert_eq!(pc(&mut c, "2^10"), Some(1024.0));
        assert_eq!(pc(&mut c, "2^-1"), Some(0.5));
        assert_eq!(pc(&mut c, "(-2)^3"), Some(-8.0));
        assert_eq!(pc(&mut c, "abs(-3)"), Some(3.0));
        assert_eq!(pc(&mut c, "ramp(-3) + heaviside(2)"), Some(1.0));
        assert_eq!(pc(&mut c, "0^0"), Some(1.0));
        let m0 = c.num(-0.0);
        assert_eq!(m0, c.zero());
    }

    #[test]
    fn division_by_zero_is_undefined() {
        let mut c = Context::new();
        let e = p(&mut c, "1/0");
        assert_eq!(c.as_undefined(e), Some(Undefined::DivisionByZero));
        assert_eq!(c.eval(e, &|_| None), Err(EvalError::DivisionByZero));
        let e = p(&mut c, "0^-0.5");
        assert_eq!(c.as_undefined(e), Some(Undefined::DivisionByZero));
    }

    #[test]
    fn powers_of_negative_constants() {
        let mut c = Context::new();
        let e = p(&mut c, "(-4)^1.5");
        assert_eq!(
            c.as_undefined(e),
            Some(Undefined::Domain {
                func: Func::Sqrt,
                arg: -4.0
            })
        );
        let e = p(&mut c, "(-8)^0.25");
        assert_eq!(
            c.as_undefined(e),
            Some(Undefined::NegativeBase {
                base: -8.0,
                exponent: 0.25
            })
        );
        assert_eq!(pc(&mut c, "(-2)^-2"), Some(0.25));
    }

    #[test]
    fn power_rules() {
        let mut c = Context::new();
        let x6 = p(&mut c, "x^6");
        assert_eq!(p(&mut c, "(x^2)^3"), x6);
        let x2y2 = p(&mut c, "x^2*y^2");
        assert_eq!(p(&mut c, "(x*y)^2"), x2y2);
        let e = p(&mut c, "(2*x)^3");
        assert_eq!(c.display(e), "8*x^3");
        // Not valid for non-integer outer exponents: (x^2)^0.5 = |x|.
        let e = p(&mut c, "(x^2)^0.5");
        assert!(matches!(c.node(e), Node::Pow(b, _) if matches!(c.node(*b), Node::Pow(..))));
        let x = c.symbol("x");
        assert_eq!(p(&mut c, "sqrt(x)^2"), x);
        assert_eq!(p(&mut c, "sqrt(x)*sqrt(x)"), x);
    }

    #[test]
    fn sqrt_is_a_half_power() {
        let mut c = Context::new();
        let x = c.symbol("x");
        let s = c.func(Func::Sqrt, x);
        let half = c.num(0.5);
        assert_eq!(c.node(s), &Node::Pow(x, half));
        assert_eq!(pc(&mut c, "sqrt(4)"), Some(2.0));
        assert_eq!(pc(&mut c, "sqrt(2)"), None);
        assert_eq!(pc(&mut c, "sqrt(2)*sqrt(2)"), Some(2.0));
    }

    #[test]
    fn functions_of_constants_fold_when_finite_and_are_undefined_outside_the_domain() {
        let mut c = Context::new();
        assert_eq!(pc(&mut c, "sin(0) + cos(0)"), Some(1.0));
        assert_eq!(pc(&mut c, "ln(1)"), Some(0.0));
        let e = p(&mut c, "asin(2)");
        assert_eq!(
            c.as_undefined(e),
            Some(Undefined::Domain {
                func: Func::Asin,
                arg: 2.0
            })
        );
        let e = p(&mut c, "ln(0)");
        assert_eq!(
            c.as_undefined(e),
            Some(Undefined::Domain {
                func: Func::Ln,
                arg: 0.0
            })
        );
        assert_eq!(
            c.eval(e, &|_| None),
            Err(EvalError::Domain {
                func: Func::Ln,
                arg: 0.0
            })
        );
        // Overflow is not undefined: it stays symbolic.
        let e = p(&mut c, "exp(1000)");
        assert!(matches!(c.node(e), Node::Func(Func::Exp, _)));
    }

    #[test]
    fn undefined_absorbs_every_operation() {
        let mut c = Context::new();
        // The examples of issue 10: each used to fold to 0.
        for src in [
            "0/0",
            "0*(1/0)",
            "0*ln(0)",
            "0*asin(2)",
            "sqrt(-1)*0",
            "ln(0) - ln(0)",
            "(M-M)/(M-M)",
            "M*g/2*(1 + 0/0)",
            "(1/0)^0",
            "1^(1/0)",
            "sin(0/0) - sin(0/0)",
            "0*heaviside(ln(-1))",
        ] {
            let e = p(&mut c, src);
            assert!(c.is_undefined(e), "{src} = {}", c.display(e));
            assert!(c.eval(e, &|_| Some(1.0)).is_err(), "{src}");
        }
        // The choice among several undefined parts does not depend on order.
        let a = p(&mut c, "ln(0) + asin(2)");
        let b = p(&mut c, "asin(2) + ln(0)");
        assert_eq!(a, b);
        let a = p(&mut c, "ln(0)*asin(2)");
        let b = p(&mut c, "asin(2)*ln(0)");
        assert_eq!(a, b);
    }

    /// Check a rewrite rule: the canonical form of `src` must agree with a
    /// direct evaluation `f` of the unrewritten expression at many points.
    fn check_rule(src: &str, f: impl Fn(f64) -> f64, expect_no: Option<Func>) {
        let mut c = Context::new();
        let e = p(&mut c, src);
        if let Some(func) = expect_no {
            let has = c
                .topo_order(&[e])
                .iter()
                .any(|n| matches!(c.node(*n), Node::Func(g, _) if *g == func));
            assert!(!has, "{src} was not rewritten: {}", c.display(e));
        }
        let mut checked = 0;
        for i in 0..400 {
            let u = -5.0 + 10.0 * (i as f64) / 399.0 + 1e-3;
            let want = f(u);
            if !want.is_finite() {
                continue;
            }
            let got = c.eval(e, &|n| (n == "u").then_some(u)).unwrap();
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "{src} at {u}: {got} vs {want}"
            );
            checked += 1;
        }
        assert!(checked > 50, "{src}: too few points in the domain");
    }

    #[test]
    fn rule_sin_two_atan() {
        check_rule(
            "sin(2*atan(u))",
            |u| (2.0 * u.atan()).sin(),
            Some(Func::Sin),
        );
        check_rule(
            "2.5*sin(2*atan(u/3))",
            |u| 2.5 * (2.0 * (u / 3.0).atan()).sin(),
            Some(Func::Sin),
        );
        let mut c = Context::new();
        let e = p(&mut c, "sin(2*atan(u))");
        assert_eq!(c.display(e), "2*u/(u^2 + 1)");
    }

    #[test]
    fn rule_cos_two_atan() {
        check_rule(
            "cos(2*atan(u))",
            |u| (2.0 * u.atan()).cos(),
            Some(Func::Cos),
        );
        check_rule(
            "cos(-2*atan(u))",
            |u| (-2.0 * u.atan()).cos(),
            Some(Func::Cos),
        );
    }

    #[test]
    fn rules_of_atan() {
        check_rule("tan(atan(u))", |u| u.atan().tan(), Some(Func::Tan));
        check_rule("sin(atan(u))", |u| u.atan().sin(), Some(Func::Sin));
        check_rule("cos(atan(u))", |u| u.atan().cos(), Some(Func::Cos));
        check_rule(
            "sin(-2*atan(u))",
            |u| (-2.0 * u.atan()).sin(),
            Some(Func::Sin),
        );
    }

    #[test]
    fn rules_of_inverses() {
        check_rule(
            "sin(asin(u/5))",
            |u| (u / 5.0).asin().sin(),
            Some(Func::Sin),
        );
        check_rule(
            "cos(acos(u/5))",
            |u| (u / 5.0).acos().cos(),
            Some(Func::Cos),
        );
        check_rule("exp(ln(u))", |u| u.ln().exp(), Some(Func::Exp));
        check_rule("ln(exp(u))", |u| u.exp().ln(), Some(Func::Ln));
        check_rule("abs(abs(u))", |u| u.abs().abs(), None);
        check_rule("ramp(ramp(u - 1))", |u| (u - 1.0).max(0.0), None);
    }

    #[test]
    fn rules_of_symmetry() {
        check_rule("sin(-u) + sin(u)", |_| 0.0, Some(Func::Sin));
        check_rule("cos(-3*u) - cos(3*u)", |_| 0.0, Some(Func::Cos));
        check_rule("tan(-u/3)", |u| (-u / 3.0).tan(), None);
        check_rule("atan(-2*u)", |u| (-2.0 * u).atan(), None);
        check_rule("abs(-u)", |u| u.abs(), None);
        check_rule("asin(-u/5)", |u| (-u / 5.0).asin(), None);
        let mut c = Context::new();
        let e = p(&mut c, "sin(-x)");
        assert_eq!(c.display(e), "-sin(x)");
    }
}
