//! Property tests over random expression trees (symbols x, y, z and small
//! constants, bounded depth), comparing the engine with plain `f64`
//! arithmetic on the raw tree and with finite differences.

use std::collections::HashMap;

use proptest::prelude::*;
use proptest::sample::select;

use super::{cse, parse, Context, ExprId, Func, Node};

#[derive(Debug, Clone)]
enum Raw {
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

const NAMES: [&str; 3] = ["x", "y", "z"];

fn leaf() -> impl Strategy<Value = Raw> {
    prop_oneof![
        (0usize..3).prop_map(Raw::Sym),
        select(vec![0.0, 1.0, 2.0, 0.5, -1.0, 3.0, -2.5, 0.1]).prop_map(Raw::Num),
    ]
}

fn tree(smooth: bool) -> impl Strategy<Value = Raw> {
    use Func::*;
    let funcs: Vec<Func> = if smooth {
        vec![Sin, Cos, Tan, Asin, Acos, Atan, Sqrt, Exp, Ln]
    } else {
        Func::ALL.to_vec()
    };
    leaf().prop_recursive(4, 24, 2, move |inner| {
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

fn build(c: &mut Context, r: &Raw) -> ExprId {
    match r {
        Raw::Sym(i) => c.symbol(NAMES[*i]),
        Raw::Num(v) => c.num(*v),
        Raw::Add(a, b) => {
            let (a, b) = (build(c, a), build(c, b));
            c.add(a, b)
        }
        Raw::Sub(a, b) => {
            let (a, b) = (build(c, a), build(c, b));
            c.sub(a, b)
        }
        Raw::Mul(a, b) => {
            let (a, b) = (build(c, a), build(c, b));
            c.mul(a, b)
        }
        Raw::Div(a, b) => {
            let (a, b) = (build(c, a), build(c, b));
            c.div(a, b)
        }
        Raw::Neg(a) => {
            let a = build(c, a);
            c.neg(a)
        }
        Raw::PowI(a, n) => {
            let a = build(c, a);
            c.powi(a, i64::from(*n))
        }
        Raw::PowR(a, v) => {
            let a = build(c, a);
            let v = c.num(*v);
            c.pow(a, v)
        }
        Raw::TwoAtan(a) => {
            let a = build(c, a);
            let t = c.func(Func::Atan, a);
            let two = c.num(2.0);
            c.mul(two, t)
        }
        Raw::F(f, a) => {
            let a = build(c, a);
            c.func(*f, a)
        }
    }
}

/// Plain `f64` evaluation of the raw tree. Tracks the largest intermediate
/// magnitude and flags points where a tiny rounding difference could change
/// the value a lot (near a pole, a jump or a domain edge).
struct Naive {
    scale: f64,
    fragile: bool,
}

impl Naive {
    fn run(r: &Raw, p: [f64; 3]) -> (f64, Naive) {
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
            Raw::Sym(i) => p[*i],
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

fn env(p: [f64; 3]) -> impl Fn(&str) -> Option<f64> {
    move |n: &str| NAMES.iter().position(|m| *m == n).map(|i| p[i])
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    [-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0]
}

/// A careful central difference of `e` along symbol `i` at `p`: `None` when
/// the step halves disagree (ill-conditioned or not smooth there).
fn central_difference(c: &Context, e: ExprId, p: [f64; 3], i: usize) -> Option<f64> {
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

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn derivative_matches_finite_difference(r in tree(true), p in point(), i in 0usize..3) {
        let mut c = Context::new();
        let e = build(&mut c, &r);
        let var = c.symbol(NAMES[i]);
        let d = c.diff(e, var);
        let Some(fd) = central_difference(&c, e, p, i) else { return Ok(()) };
        let got = c.eval(d, &env(p));
        prop_assert!(got.is_ok(), "d/d{} {} = {} fails at {:?}: {:?}", NAMES[i], c.display(e), c.display(d), p, got);
        let got = got.unwrap_or(f64::NAN);
        prop_assert!(close(got, fd, 1e-5), "d/d{} {} = {}: {} vs fd {} at {:?}",
            NAMES[i], c.display(e), c.display(d), got, fd, p);
    }

    #[test]
    fn canonical_form_preserves_value(r in tree(false), p in point()) {
        let (want, naive) = Naive::run(&r, p);
        if naive.fragile || !want.is_finite() || naive.scale > 1e3 {
            return Ok(());
        }
        let mut c = Context::new();
        let e = build(&mut c, &r);
        let got = c.eval(e, &env(p));
        prop_assert!(got.is_ok(), "{} fails at {:?}: {:?} (raw {:?} = {})", c.display(e), p, got, r, want);
        let got = got.unwrap_or(f64::NAN);
        prop_assert!((got - want).abs() <= 1e-9 * (1.0 + naive.scale),
            "{}: {} vs raw {} at {:?}", c.display(e), got, want, p);
    }

    #[test]
    fn display_parses_back_to_the_same_node(r in tree(false)) {
        let mut c = Context::new();
        let e = build(&mut c, &r);
        let text = c.display(e);
        let back = parse(&mut c, &text);
        prop_assert!(back.is_ok(), "{} does not parse: {:?}", text, back);
        let back = back.map(|p| p.expr).unwrap_or(e);
        prop_assert_eq!(back, e, "{} re-parses as {}", text, c.display(back));
    }

    #[test]
    fn cse_binds_every_node_used_twice(r1 in tree(false), r2 in tree(false)) {
        let mut c = Context::new();
        let roots = [build(&mut c, &r1), build(&mut c, &r2)];
        let plan = cse(&c, &roots);
        // Count distinct uses independently: each (parent, operand slot) once.
        let mut uses: HashMap<ExprId, usize> = HashMap::new();
        let mut seen = std::collections::HashSet::new();
        let mut stack: Vec<ExprId> = roots.to_vec();
        for r in roots {
            *uses.entry(r).or_default() += 1;
        }
        while let Some(n) = stack.pop() {
            if !seen.insert(n) {
                continue;
            }
            for k in c.children(n) {
                *uses.entry(k).or_default() += 1;
                stack.push(k);
            }
        }
        let leaf = |n: ExprId| matches!(c.node(n), Node::Const(_) | Node::Symbol(_));
        for (n, k) in &uses {
            let bound = plan.bindings.contains(n);
            prop_assert_eq!(bound, *k >= 2 && !leaf(*n), "{} used {} times", c.display(*n), k);
        }
        let pos: HashMap<ExprId, usize> = plan.bindings.iter().enumerate().map(|(i, b)| (*b, i)).collect();
        prop_assert_eq!(pos.len(), plan.bindings.len());
        for b in &plan.bindings {
            for d in c.topo_order(&[*b]) {
                if let (Some(i), Some(j)) = (pos.get(&d), pos.get(b)) {
                    prop_assert!(i <= j, "binding {} before its operand {}", c.display(*b), c.display(d));
                }
            }
        }
    }

    #[test]
    fn taylor1_matches_value_and_gradient(r in tree(true), p in point()) {
        let mut c = Context::new();
        let e = build(&mut c, &r);
        let Ok(f0) = c.eval(e, &env(p)) else { return Ok(()) };
        let point: Vec<(ExprId, ExprId)> = (0..3)
            .map(|i| (c.symbol(NAMES[i]), c.num(p[i])))
            .collect();
        let t = c.taylor1(e, &point);
        let grads: Vec<Option<f64>> = (0..3).map(|i| central_difference(&c, e, p, i)).collect();
        if grads.iter().any(Option::is_none) {
            return Ok(());
        }
        let t0 = c.eval(t, &env(p));
        prop_assert!(t0.is_ok(), "taylor {} fails at {:?}: {:?}", c.display(t), p, t0);
        let t0 = t0.unwrap_or(f64::NAN);
        prop_assert!(close(t0, f0, 1e-9), "value {} vs {} for {}", t0, f0, c.display(e));
        for (i, g) in grads.iter().enumerate() {
            let mut q = p;
            q[i] += 1.0;
            let t1 = c.eval(t, &env(q)).unwrap_or(f64::NAN);
            let g = g.unwrap_or(f64::NAN);
            // t is affine, so a unit step gives its slope exactly up to rounding.
            prop_assert!(close(t1 - t0, g, 1e-5), "slope {} vs fd {} along {} for {}",
                t1 - t0, g, NAMES[i], c.display(e));
        }
    }

    #[test]
    fn parser_never_panics_and_spans_are_valid(src in "[xy0-9.eE+*/^() ,_$θsinqrtabp-]{0,24}") {
        let mut c = Context::new();
        match parse(&mut c, &src) {
            Ok(p) => {
                for (name, range) in &p.symbols {
                    prop_assert_eq!(src.get(range.clone()), Some(name.as_str()));
                }
                // Whatever parsed must print and re-parse to itself.
                let text = c.display(p.expr);
                let back = parse(&mut c, &text).map(|q| q.expr);
                prop_assert_eq!(back, Ok(p.expr), "{} printed as {}", src, text);
            }
            Err(e) => {
                prop_assert!(e.offset + e.len <= src.len(), "{:?} for {:?}", e, src);
                prop_assert!(src.get(e.offset..e.offset + e.len).is_some(), "{:?} for {:?}", e, src);
                prop_assert!(!e.message.is_empty());
            }
        }
    }
}
