//! The one random-expression strategy of the property tests: expression
//! trees over inputs `x`, `y`, `z` (point coordinates), optionally the
//! parameters `a` and `k` (fixed values [`PARAMS`]), and small constants, of
//! bounded depth; plus the plain-`f64` reference evaluation of such a tree.

use proptest::prelude::*;
use proptest::sample::select;

use crate::symbolic::{Context, ExprId, Func};

/// Symbols: inputs `x`, `y`, `z` (indices 0..3) and parameters `a`, `k`.
pub const NAMES: [&str; 5] = ["x", "y", "z", "a", "k"];
/// Values of the parameters `a` and `k`.
pub const PARAMS: [f64; 2] = [0.7, -1.3];

/// A raw expression tree, built into a context by [`build`].
#[derive(Debug, Clone)]
pub enum Raw {
    Sym(usize),
    Num(f64),
    Add(Box<Raw>, Box<Raw>),
    Sub(Box<Raw>, Box<Raw>),
    Mul(Box<Raw>, Box<Raw>),
    Div(Box<Raw>, Box<Raw>),
    Neg(Box<Raw>),
    PowI(Box<Raw>, i32),
    PowR(Box<Raw>, f64),
    /// `2*atan(a)`, so that the trigonometric rewrite rules get exercised.
    TwoAtan(Box<Raw>),
    F(Func, Box<Raw>),
}

/// Which trees to draw.
#[derive(Debug, Clone, Copy)]
pub struct Shape {
    /// Only functions that are smooth on their domain (for derivatives).
    pub smooth: bool,
    /// Draw the parameters `a` and `k` as leaves too.
    pub params: bool,
    /// Draw mostly the constants at domain edges (0, -1, 2), so that
    /// undefined constant operations (`0/0`, `ln(0)`, `asin(2)`) are common.
    pub edges: bool,
}

/// Inputs only, every function.
pub const ANY: Shape = Shape {
    smooth: false,
    params: false,
    edges: false,
};
/// Inputs only, smooth functions.
pub const SMOOTH: Shape = Shape {
    smooth: true,
    params: false,
    edges: false,
};

fn leaf(params: bool, edges: bool) -> BoxedStrategy<Raw> {
    let num = select(vec![0.0, 1.0, 2.0, 0.5, -1.0, 3.0, -2.5, 0.1]).prop_map(Raw::Num);
    if edges {
        let edge = select(vec![0.0, 0.0, -1.0, 2.0, 1.0]).prop_map(Raw::Num);
        return prop_oneof![1 => (0usize..3).prop_map(Raw::Sym), 3 => edge].boxed();
    }
    if params {
        prop_oneof![
            3 => (0usize..3).prop_map(Raw::Sym),
            1 => (3usize..5).prop_map(Raw::Sym),
            2 => num,
        ]
        .boxed()
    } else {
        prop_oneof![(0usize..3).prop_map(Raw::Sym), num].boxed()
    }
}

/// Random trees of depth at most 4.
pub fn tree(shape: Shape) -> impl Strategy<Value = Raw> {
    use Func::*;
    let funcs: Vec<Func> = if shape.smooth {
        vec![Sin, Cos, Tan, Asin, Acos, Atan, Sqrt, Exp, Ln]
    } else {
        Func::ALL.to_vec()
    };
    leaf(shape.params, shape.edges).prop_recursive(4, 24, 2, move |inner| {
        let b = |r: Raw| Box::new(r);
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Raw::Add(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Raw::Sub(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Raw::Mul(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Raw::Div(b(x), b(y))),
            inner.clone().prop_map(move |x| Raw::Neg(b(x))),
            (inner.clone(), -3i32..=3).prop_map(move |(x, n)| Raw::PowI(b(x), n)),
            (inner.clone(), select(vec![0.5, 1.5, -0.5, 2.5]))
                .prop_map(move |(x, r)| Raw::PowR(b(x), r)),
            inner.clone().prop_map(move |x| Raw::TwoAtan(b(x))),
            (select(funcs.clone()), inner.clone()).prop_map(move |(f, x)| Raw::F(f, b(x))),
        ]
    })
}

/// Build `r` into `c` through the public constructors.
pub fn build(c: &mut Context, r: &Raw) -> ExprId {
    build_noting(c, r, &mut |_| {})
}

/// [`build`], calling `seen` with every intermediate result (children
/// before parents), so that properties can inspect sub-results.
pub fn build_noting(c: &mut Context, r: &Raw, seen: &mut dyn FnMut(ExprId)) -> ExprId {
    let mut go = |c: &mut Context, r: &Raw| build_noting(c, r, seen);
    let e = match r {
        Raw::Sym(i) => c.symbol(NAMES[*i]),
        Raw::Num(v) => c.num(*v),
        Raw::Add(a, b) => {
            let (a, b) = (go(c, a), go(c, b));
            c.add(a, b)
        }
        Raw::Sub(a, b) => {
            let (a, b) = (go(c, a), go(c, b));
            c.sub(a, b)
        }
        Raw::Mul(a, b) => {
            let (a, b) = (go(c, a), go(c, b));
            c.mul(a, b)
        }
        Raw::Div(a, b) => {
            let (a, b) = (go(c, a), go(c, b));
            c.div(a, b)
        }
        Raw::Neg(a) => {
            let a = go(c, a);
            c.neg(a)
        }
        Raw::PowI(a, n) => {
            let a = go(c, a);
            c.powi(a, i64::from(*n))
        }
        Raw::PowR(a, v) => {
            let a = go(c, a);
            let v = c.num(*v);
            c.pow(a, v)
        }
        Raw::TwoAtan(a) => {
            let a = go(c, a);
            let t = c.func(Func::Atan, a);
            let two = c.num(2.0);
            c.mul(two, t)
        }
        Raw::F(f, a) => {
            let a = go(c, a);
            c.func(*f, a)
        }
    };
    seen(e);
    e
}

/// Plain `f64` evaluation of the raw tree. Tracks the largest intermediate
/// magnitude and flags points where a tiny rounding difference could change
/// the value a lot (near a pole, a jump or a domain edge).
pub struct Naive {
    /// Largest finite intermediate magnitude.
    pub scale: f64,
    /// Whether a tiny rounding difference could change the value a lot.
    pub fragile: bool,
}

impl Naive {
    /// The value of `r` at point `p` and what was seen on the way.
    pub fn run(r: &Raw, p: [f64; 3]) -> (f64, Naive) {
        let mut n = Naive {
            scale: 0.0,
            fragile: false,
        };
        let v = n.eval(r, p);
        (v, n)
    }

    fn near_zero(&mut self, a: f64) {
        if a.abs() < 1e-6 {
            self.fragile = true;
        }
    }

    fn eval(&mut self, r: &Raw, p: [f64; 3]) -> f64 {
        let v = match r {
            Raw::Sym(i) => p.get(*i).copied().unwrap_or_else(|| PARAMS[*i - 3]),
            Raw::Num(v) => *v,
            Raw::Add(a, b) => self.eval(a, p) + self.eval(b, p),
            Raw::Sub(a, b) => self.eval(a, p) - self.eval(b, p),
            Raw::Mul(a, b) => self.eval(a, p) * self.eval(b, p),
            Raw::Div(a, b) => {
                let (a, b) = (self.eval(a, p), self.eval(b, p));
                self.near_zero(b);
                a / b
            }
            Raw::Neg(a) => -self.eval(a, p),
            Raw::PowI(a, n) => {
                let a = self.eval(a, p);
                if *n < 0 {
                    self.near_zero(a);
                }
                a.powi(*n)
            }
            Raw::PowR(a, e) => {
                let a = self.eval(a, p);
                self.near_zero(a);
                a.powf(*e)
            }
            Raw::TwoAtan(a) => 2.0 * self.eval(a, p).atan(),
            Raw::F(f, a) => {
                let a = self.eval(a, p);
                match f {
                    Func::Sqrt | Func::Ln | Func::Heaviside => self.near_zero(a),
                    Func::Asin | Func::Acos => self.near_zero(1.0 - a.abs()),
                    Func::Tan => self.near_zero(a.cos()),
                    _ => {}
                }
                f.apply(a)
            }
        };
        if v.is_finite() {
            self.scale = self.scale.max(v.abs());
        } else {
            self.fragile = true;
        }
        v
    }
}

/// The environment: `x, y, z` from the point, `a, k` from [`PARAMS`].
pub fn env(p: [f64; 3]) -> impl Fn(&str) -> Option<f64> {
    move |n: &str| match n {
        "x" => Some(p[0]),
        "y" => Some(p[1]),
        "z" => Some(p[2]),
        "a" => Some(PARAMS[0]),
        "k" => Some(PARAMS[1]),
        _ => None,
    }
}

/// Random points of [-3, 3]^3.
pub fn point() -> impl Strategy<Value = [f64; 3]> {
    [-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0]
}

/// A careful central difference of `e` along symbol `i` at `p`: `None` when
/// the step halves disagree (ill-conditioned or not smooth there).
pub fn central_difference(c: &Context, e: ExprId, p: [f64; 3], i: usize) -> Option<f64> {
    let f = |q: [f64; 3]| c.eval(e, &env(q)).ok();
    let fp = f(p)?;
    if fp.abs() > 1e6 {
        return None;
    }
    let diff = |h: f64| -> Option<f64> {
        let (mut a, mut b) = (p, p);
        a[i] += h;
        b[i] -= h;
        Some((f(a)? - f(b)?) / (2.0 * h))
    };
    let h = 1e-3 * p[i].abs().max(1.0);
    let d1 = diff(h)?;
    let d2 = diff(h / 2.0)?;
    if (d1 - d2).abs() > 1e-4 * (1.0 + d2.abs()) {
        return None;
    }
    // Richardson extrapolation: O(h^4) error.
    Some((4.0 * d2 - d1) / 3.0)
}

pub fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * (1.0 + a.abs().max(b.abs()))
}
