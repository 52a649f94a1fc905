//! Property tests of the adversarial families of issue 10: large sums and
//! products, the expansion budget, and undefined constants.

use proptest::prelude::*;
use proptest::sample::select;

use super::strategy::{build, build_noting, close, env, point, tree, Shape, ANY, NAMES};
use crate::symbolic::{parse, Context, ExprId, Func, MAX_EXPAND_WORK};

/// Mostly constants at domain edges, every function.
const EDGES: Shape = Shape {
    smooth: false,
    params: false,
    edges: true,
};

/// A monomial `c * x_i^k` of a large sum.
fn monomial() -> impl Strategy<Value = (f64, usize, i32)> {
    (
        select(vec![1.0, -1.0, 2.0, 0.5, -3.0, 0.25]),
        0usize..3,
        0i32..4,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// A sum of many monomials built in one `sum` is the same node as the
    /// one built term by term with `add`, and evaluates to the plain sum.
    #[test]
    fn large_sums_are_associative_and_exact(
        ms in prop::collection::vec(monomial(), 1..1500),
        p in point(),
    ) {
        let mut c = Context::new();
        let terms: Vec<ExprId> = ms
            .iter()
            .map(|&(k, i, n)| {
                let x = c.symbol(NAMES[i]);
                let xn = c.powi(x, i64::from(n));
                let k = c.num(k);
                c.mul(k, xn)
            })
            .collect();
        let once = c.sum(&terms);
        let mut fold = c.zero();
        for &t in &terms {
            fold = c.add(fold, t);
        }
        prop_assert_eq!(once, fold, "{} vs {}", c.display(once), c.display(fold));
        let want: f64 = ms.iter().map(|&(k, i, n)| k * p[i].powi(n)).sum();
        let scale: f64 = ms.iter().map(|&(k, i, n)| (k * p[i].powi(n)).abs()).sum();
        let got = c.eval(once, &env(p));
        prop_assert!(got.is_ok(), "{:?}", got);
        let got = got.unwrap_or(f64::NAN);
        prop_assert!((got - want).abs() <= 1e-12 * (1.0 + scale), "{} vs {}", got, want);
        // At most 3 symbols x 4 powers, plus nothing else.
        prop_assert!(c.children(once).len() <= 12);
    }

    /// A product of many random factors built at once equals the one built
    /// factor by factor.
    #[test]
    fn large_products_are_associative(rs in prop::collection::vec(tree(ANY), 1..200)) {
        let mut c = Context::new();
        let fs: Vec<ExprId> = rs.iter().map(|r| build(&mut c, r)).collect();
        let once = c.product(&fs);
        let mut fold = c.one();
        for &f in &fs {
            fold = c.mul(fold, f);
        }
        // Both are canonical; they may differ only where merging powers
        // re-canonicalised differently, and then they evaluate alike.
        if once != fold {
            let p = [0.31, -0.77, 1.13];
            let (a, b) = (c.eval(once, &env(p)), c.eval(fold, &env(p)));
            if let (Ok(a), Ok(b)) = (a, b) {
                prop_assert!(close(a, b, 1e-9), "{} = {} vs {} = {}", c.display(once), a, c.display(fold), b);
            }
        }
    }

    /// `(s_1 + ... + s_k)^n * t` for up to eight symbols and n up to 32:
    /// expansion stays within its node budget and keeps the value.
    #[test]
    fn expansion_is_bounded_and_exact(k in 2usize..9, n in 2u32..33, r in tree(ANY)) {
        let names: Vec<String> = (0..k).map(|i| format!("s{i}")).collect();
        let src = format!("({})^{n}", names.join(" + "));
        let mut c = Context::new();
        let power = parse(&mut c, &src).map(|p| p.expr);
        prop_assert!(power.is_ok());
        let power = power.unwrap_or_else(|_| c.zero());
        let t = build(&mut c, &r);
        let e = c.mul(power, t);
        let before = c.len();
        let x = c.expand(e);
        prop_assert!(c.len() - before <= 4 * MAX_EXPAND_WORK, "{} nodes for {}", c.len() - before, src);
        let p = [0.4, 0.9, 1.7];
        let env_s = |name: &str| {
            name.strip_prefix('s')
                .and_then(|i| i.parse::<f64>().ok())
                .map(|i| 0.05 + 0.01 * i)
                .or_else(|| env(p)(name))
        };
        if let (Ok(a), Ok(b)) = (c.eval(e, &env_s), c.eval(x, &env_s)) {
            if a.abs() < 1e6 {
                prop_assert!(close(a, b, 1e-6), "{} = {} vs expanded {}", c.display(e), a, b);
            }
        }
    }

    /// Undefined is absorbing: if any sub-result of a build is undefined, the
    /// whole expression is, it prints and re-parses to itself, and it never
    /// evaluates to a number; a defined result had no undefined part.
    #[test]
    fn an_undefined_sub_result_never_becomes_a_number(r in tree(EDGES), p in point()) {
        let mut c = Context::new();
        let mut any_undefined = false;
        let mut sub = Vec::new();
        let e = build_noting(&mut c, &r, &mut |s| sub.push(s));
        for s in &sub {
            any_undefined |= c.is_undefined(*s);
        }
        prop_assert_eq!(c.is_undefined(e), any_undefined, "{}", c.display(e));
        if any_undefined {
            prop_assert!(c.eval(e, &env(p)).is_err());
            prop_assert_eq!(c.as_const(e), None);
            let text = c.display(e);
            let back = parse(&mut c, &text).map(|q| q.expr);
            prop_assert_eq!(back, Ok(e), "{} re-parses differently", text);
            // Every operation keeps it undefined.
            let x = c.symbol("x");
            let zero = c.zero();
            for f in [c.mul(zero, e), c.sub(e, e), c.pow(e, zero), c.func(Func::Abs, e), c.diff(e, x), c.expand(e)] {
                prop_assert!(c.is_undefined(f));
            }
        }
    }
}
