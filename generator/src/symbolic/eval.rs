//! Numerical evaluation with domain checking.

use std::fmt;

use super::arena::{as_int_exponent, Context};
use super::node::{ExprId, Func, Node, SymbolId, Undefined};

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
            // The same words as the symbolic engine's undefined constants.
            EvalError::Domain { func, arg } => Undefined::Domain {
                func: *func,
                arg: *arg,
            }
            .fmt(f),
            EvalError::DivisionByZero => Undefined::DivisionByZero.fmt(f),
            EvalError::NonFinite => write!(
                f,
                "a non-finite intermediate value (overflow, or a negative number raised to a non-integer power)"
            ),
        }
    }
}

impl std::error::Error for EvalError {}

impl From<Undefined> for EvalError {
    fn from(u: Undefined) -> Self {
        match u {
            Undefined::DivisionByZero => EvalError::DivisionByZero,
            Undefined::Domain { func, arg } => EvalError::Domain { func, arg },
            Undefined::NegativeBase { .. } => EvalError::NonFinite,
        }
    }
}

fn finite(v: f64) -> Result<f64, EvalError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(EvalError::NonFinite)
    }
}

fn eval_pow(b: f64, e: f64) -> Result<f64, EvalError> {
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

fn eval_func(f: Func, x: f64) -> Result<f64, EvalError> {
    if f.outside_domain(x) {
        return Err(EvalError::Domain { func: f, arg: x });
    }
    finite(f.apply(x))
}

impl Context {
    /// The value of `e`, with symbols looked up by name in `env` (each
    /// symbol once); built on [`Context::eval_many_dense`].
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
        let mut values = vec![None; self.symbol_count()];
        for &n in &order {
            if let Some(id) = self.symbol_id(n) {
                values[id.index()] = env(self.symbol_name(id));
            }
        }
        self.eval_in_order(&order, roots, &values)
    }

    /// The value of `e` with symbol `s` bound to `values[s.index()]` (see
    /// [`SymbolId`]); `None` or a missing entry is an unbound symbol.
    pub fn eval_dense(&self, e: ExprId, values: &[Option<f64>]) -> Result<f64, EvalError> {
        let vs = self.eval_many_dense(&[e], values)?;
        Ok(vs.first().copied().unwrap_or(0.0))
    }

    /// The values of several roots with symbols bound by id, evaluating each
    /// shared node once; no name lookups and no allocation per node.
    pub fn eval_many_dense(
        &self,
        roots: &[ExprId],
        values: &[Option<f64>],
    ) -> Result<Vec<f64>, EvalError> {
        let order = self.topo_order(roots);
        self.eval_in_order(&order, roots, values)
    }

    /// A dense environment (indexed by [`SymbolId`]) from values by name;
    /// symbols without a value are `None`.
    pub fn dense_values(&self, env: &dyn Fn(&str) -> Option<f64>) -> Vec<Option<f64>> {
        (0..self.symbol_count())
            .map(|i| env(self.symbol_name(SymbolId(i as u32))))
            .collect()
    }

    fn eval_in_order(
        &self,
        order: &[ExprId],
        roots: &[ExprId],
        values: &[Option<f64>],
    ) -> Result<Vec<f64>, EvalError> {
        // Each node's value is written before its parents read it, so the
        // stale buffer needs no clearing (`scratch.rs`).
        super::scratch::with_values(self.len(), |val| {
            for &n in order {
                let v = match self.node(n) {
                    Node::Const(c) => *c,
                    Node::Symbol(s) => match values.get(s.index()).copied().flatten() {
                        Some(v) => finite(v)?,
                        None => {
                            return Err(EvalError::UnboundSymbol(self.symbol_name(*s).to_string()))
                        }
                    },
                    Node::Add(ts) => finite(ts.iter().map(|t| val[t.index()]).sum())?,
                    Node::Mul(fs) => finite(fs.iter().map(|t| val[t.index()]).product())?,
                    Node::Pow(b, e) => eval_pow(val[b.index()], val[e.index()])?,
                    Node::Func(f, a) => eval_func(*f, val[a.index()])?,
                    Node::Undefined(u) => return Err((*u).into()),
                };
                val[n.index()] = v;
            }
            Ok(roots.iter().map(|r| val[r.index()]).collect())
        })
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
        // asin(2) folds to an undefined node, and evaluation reports why.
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
    fn dense_evaluation_indexes_by_symbol_id() {
        let mut c = Context::new();
        let e = parse(&mut c, "y^2 + x").unwrap().expr;
        let (x, y) = (c.symbol("x"), c.symbol("y"));
        let mut values = vec![None; c.symbol_count()];
        values[c.symbol_id(x).unwrap().index()] = Some(1.0);
        assert_eq!(
            c.eval_dense(e, &values),
            Err(EvalError::UnboundSymbol("y".into()))
        );
        values[c.symbol_id(y).unwrap().index()] = Some(3.0);
        assert_eq!(c.eval_dense(e, &values), Ok(10.0));
        let by_name = c.dense_values(&|n| match n {
            "x" => Some(1.0),
            "y" => Some(3.0),
            _ => None,
        });
        assert_eq!(by_name, values);
        assert_eq!(c.eval_many_dense(&[e, x], &values), Ok(vec![10.0, 1.0]));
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
