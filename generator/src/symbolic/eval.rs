//! Numerical evaluation with domain checking.

use std::fmt;

use super::context::{as_int_exponent, Context, ExprId, Func, Node};

/// Why an expression has no finite value at a point.
#[derive(Debug, Clone, PartialEq)]
pub enum EvalError {
    /// The environment gave no value for this symbol.
    UnboundSymbol(String),
    /// A function argument outside its domain: asin/acos outside [-1, 1],
    /// sqrt of a negative number (also `x^(k/2)` for odd `k`), ln of a
    /// non-positive number.
    Domain {
        /// The function.
        func: Func,
        /// The offending argument.
        arg: f64,
    },
    /// Zero raised to a negative power (`1/0`).
    DivisionByZero,
    /// Any other non-finite intermediate: overflow, or a negative base raised
    /// to a non-integer power.
    NonFinite,
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EvalError::UnboundSymbol(s) => write!(f, "symbol `{s}` has no value"),
            EvalError::Domain { func, arg } => {
                let why = match func {
                    Func::Asin | Func::Acos => "its argument must lie in [-1, 1]",
                    Func::Sqrt => "its argument must be non-negative",
                    Func::Ln => "its argument must be positive",
                    _ => "its argument is outside its domain",
                };
                write!(f, "{} of {arg} is undefined ({why})", func.name())
            }
            EvalError::DivisionByZero => {
                write!(f, "division by zero (zero raised to a negative power)")
            }
            EvalError::NonFinite => write!(
                f,
                "a non-finite intermediate value (overflow, or a negative number raised to a non-integer power)"
            ),
        }
    }
}

impl std::error::Error for EvalError {}

fn finite(v: f64) -> Result<f64, EvalError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(EvalError::NonFinite)
    }
}

pub(crate) fn eval_pow(b: f64, e: f64) -> Result<f64, EvalError> {
    if b == 0.0 && e < 0.0 {
        return Err(EvalError::DivisionByZero);
    }
    if let Some(n) = as_int_exponent(e) {
        return finite(b.powi(n as i32));
    }
    if b < 0.0 {
        // x^(k/2) with odd k is a square root of a negative number.
        if (2.0 * e).fract() == 0.0 {
            return Err(EvalError::Domain {
                func: Func::Sqrt,
                arg: b,
            });
        }
        return Err(EvalError::NonFinite);
    }
    finite(b.powf(e))
}

pub(crate) fn eval_func(f: Func, x: f64) -> Result<f64, EvalError> {
    let bad = match f {
        Func::Asin | Func::Acos => !(-1.0..=1.0).contains(&x),
        Func::Sqrt => x < 0.0,
        Func::Ln => x <= 0.0,
        _ => false,
    };
    if bad {
        return Err(EvalError::Domain { func: f, arg: x });
    }
    finite(f.apply(x))
}

impl Context {
    /// The value of `e`, with symbols looked up in `env`.
    pub fn eval(&self, e: ExprId, env: &dyn Fn(&str) -> Option<f64>) -> Result<f64, EvalError> {
        let vs = self.eval_many(&[e], env)?;
        Ok(vs.first().copied().unwrap_or(0.0))
    }

    /// The values of several roots, evaluating each shared node once.
    /// Errors are reported for the first failing node in topological order.
    pub fn eval_many(
        &self,
        roots: &[ExprId],
        env: &dyn Fn(&str) -> Option<f64>,
    ) -> Result<Vec<f64>, EvalError> {
        let order = self.topo_order(roots);
        let mut val = vec![0.0f64; self.len()];
        for n in order {
            let v = match self.node(n) {
                Node::Const(c) => *c,
                Node::Symbol(s) => match env(s) {
                    Some(v) => finite(v)?,
                    None => return Err(EvalError::UnboundSymbol(s.clone())),
                },
                Node::Add(ts) => finite(ts.iter().map(|t| val[t.index()]).sum())?,
                Node::Mul(fs) => finite(fs.iter().map(|t| val[t.index()]).product())?,
                Node::Pow(b, e) => eval_pow(val[b.index()], val[e.index()])?,
                Node::Func(f, a) => eval_func(*f, val[a.index()])?,
            };
            val[n.index()] = v;
        }
        Ok(roots.iter().map(|r| val[r.index()]).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::parse;

    fn ev(src: &str, x: f64) -> Result<f64, EvalError> {
        let mut c = Context::new();
        let e = parse(&mut c, src).unwrap().expr;
        c.eval(e, &|n| (n == "x").then_some(x))
    }

    #[test]
    fn values() {
        assert_eq!(ev("x^2 + 1", 3.0), Ok(10.0));
        assert_eq!(ev("2/x", 4.0), Ok(0.5));
        assert_eq!(ev("sqrt(x)", 9.0), Ok(3.0));
        assert_eq!(ev("ramp(x) + heaviside(x)", -1.0), Ok(0.0));
        assert_eq!(ev("ramp(x) + heaviside(x)", 2.0), Ok(3.0));
        assert_eq!(ev("(-x)^3", 2.0), Ok(-8.0));
    }

    #[test]
    fn errors() {
        assert_eq!(ev("y + 1", 0.0), Err(EvalError::UnboundSymbol("y".into())));
        assert_eq!(
            ev("asin(x)", 1.2),
            Err(EvalError::Domain {
                func: Func::Asin,
                arg: 1.2
            })
        );
        assert_eq!(
            ev("acos(x)", -1.5),
            Err(EvalError::Domain {
                func: Func::Acos,
                arg: -1.5
            })
        );
        assert_eq!(
            ev("sqrt(x)", -4.0),
            Err(EvalError::Domain {
                func: Func::Sqrt,
                arg: -4.0
            })
        );
        assert_eq!(
            ev("ln(x)", 0.0),
            Err(EvalError::Domain {
                func: Func::Ln,
                arg: 0.0
            })
        );
        assert_eq!(ev("1/x", 0.0), Err(EvalError::DivisionByZero));
        assert_eq!(ev("x^-0.5", 0.0), Err(EvalError::DivisionByZero));
        assert_eq!(ev("exp(x)", 1000.0), Err(EvalError::NonFinite));
        assert_eq!(ev("x^0.3", -2.0), Err(EvalError::NonFinite));
        assert_eq!(ev("x", f64::NAN), Err(EvalError::NonFinite));
        // asin(2) is not folded, so the error survives to evaluation.
        assert_eq!(
            ev("asin(2)", 0.0),
            Err(EvalError::Domain {
                func: Func::Asin,
                arg: 2.0
            })
        );
    }

    #[test]
    fn messages() {
        let e = EvalError::Domain {
            func: Func::Asin,
            arg: 1.2,
        };
        assert_eq!(
            e.to_string(),
            "asin of 1.2 is undefined (its argument must lie in [-1, 1])"
        );
        assert_eq!(
            EvalError::UnboundSymbol("k".into()).to_string(),
            "symbol `k` has no value"
        );
    }

    #[test]
    fn eval_many_shares_nodes() {
        let mut c = Context::new();
        let a = parse(&mut c, "sin(x + y)").unwrap().expr;
        let b = parse(&mut c, "sin(x + y)^2 + 1").unwrap().expr;
        let calls = std::cell::Cell::new(0);
        let env = |n: &str| {
            calls.set(calls.get() + 1);
            match n {
                "x" => Some(0.25),
                "y" => Some(0.5),
                _ => None,
            }
        };
        let vs = c.eval_many(&[a, b], &env).unwrap();
        let s = 0.75f64.sin();
        assert_eq!(vs, vec![s, s * s + 1.0]);
        // Each symbol looked up once.
        assert_eq!(calls.get(), 2);
    }
}
