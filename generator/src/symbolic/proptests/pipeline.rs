//! Property tests of the engine together with its consumers, over random
//! expressions with two parameter symbols `a` and `k`: CSE preserves values,
//! tape evaluation equals direct evaluation, the Taylor linearisation with
//! parameters left symbolic matches value and finite-difference gradient,
//! and expansion preserves values. (These were `generator/tests/properties.rs`;
//! they live in the crate so that they share the one strategy in
//! [`super::strategy`].)

use std::collections::{BTreeMap, HashMap, HashSet};

use proptest::prelude::*;

use super::strategy::{build, central_difference, close, env, point, tree, Shape, NAMES, PARAMS};
use crate::symbolic::{cse, Context, ExprId, Func, Node};
use crate::tape::compile_expressions;

const ANY_PARAMS: Shape = Shape {
    smooth: false,
    params: true,
    edges: false,
};
const SMOOTH_PARAMS: Shape = Shape {
    smooth: true,
    params: true,
    edges: false,
};

/// Plain evaluation of one node from the values of its operands, which must
/// be in `known` (bound earlier or computed in this pass). `None` for an
/// operand that is missing; non-finite results propagate as NaN/inf.
fn eval_node(c: &Context, n: ExprId, known: &HashMap<ExprId, f64>, p: [f64; 3]) -> Option<f64> {
    let v = |k: &ExprId| known.get(k).copied();
    Some(match c.node(n) {
        Node::Const(x) => *x,
        Node::Symbol(s) => env(p)(c.symbol_name(*s))?,
        Node::Undefined(_) => f64::NAN,
        Node::Add(ts) => {
            let mut acc = 0.0;
            for t in ts {
                acc += v(t)?;
            }
            acc
        }
        Node::Mul(fs) => {
            let mut acc = 1.0;
            for f in fs {
                acc *= v(f)?;
            }
            acc
        }
        Node::Pow(b, e) => {
            let (b, e) = (v(b)?, v(e)?);
            if e.fract() == 0.0 && e.abs() < 1e9 {
                b.powi(e as i32)
            } else {
                b.powf(e)
            }
        }
        Node::Func(f, a) => f.apply(v(a)?),
    })
}

/// Evaluates `e` reading the value of every bound node (other than `e`
/// itself) from `bound` and never descending into it; every other node is
/// computed from its operands. Fails if `e` needs a bound node that has no
/// value yet (a binding placed after a node that uses it).
fn eval_through(
    c: &Context,
    e: ExprId,
    bound_set: &HashSet<ExprId>,
    bound: &HashMap<ExprId, f64>,
    p: [f64; 3],
) -> Result<f64, String> {
    fn go(
        c: &Context,
        n: ExprId,
        root: ExprId,
        bound_set: &HashSet<ExprId>,
        bound: &HashMap<ExprId, f64>,
        known: &mut HashMap<ExprId, f64>,
        p: [f64; 3],
    ) -> Result<f64, String> {
        if n != root && bound_set.contains(&n) {
            return bound
                .get(&n)
                .copied()
                .ok_or_else(|| format!("{} is used before it is bound", c.display(n)));
        }
        if let Some(&v) = known.get(&n) {
            return Ok(v);
        }
        for &k in c.children(n) {
            let v = go(c, k, root, bound_set, bound, known, p)?;
            known.insert(k, v);
        }
        let v =
            eval_node(c, n, known, p).ok_or_else(|| format!("no value for {}", c.display(n)))?;
        known.insert(n, v);
        Ok(v)
    }
    go(c, e, e, bound_set, bound, &mut HashMap::new(), p)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Evaluating every binding of the CSE plan in order, each from the values
    /// of earlier bindings, then the roots from the bindings, gives the direct
    /// values of the roots.
    #[test]
    fn cse_preserves_values(r1 in tree(ANY_PARAMS), r2 in tree(ANY_PARAMS), r3 in tree(ANY_PARAMS), p in point()) {
        let mut c = Context::new();
        let (e1, e2, e3) = (build(&mut c, &r1), build(&mut c, &r2), build(&mut c, &r3));
        // Shared structure on purpose: the third root reuses the first two.
        let s = c.add(e1, e2);
        let e4 = c.mul(s, e3);
        let roots = [e1, e2, e4, s];
        let plan = cse(&c, &roots);
        prop_assert_eq!(&plan.roots, &roots.to_vec());
        let direct: Vec<_> = roots.iter().map(|&r| c.eval(r, &env(p))).collect();
        let bound_set: HashSet<ExprId> = plan.bindings.iter().copied().collect();
        let mut bound: HashMap<ExprId, f64> = HashMap::new();
        for &b in &plan.bindings {
            let v = eval_through(&c, b, &bound_set, &bound, p);
            prop_assert!(v.is_ok(), "binding {}: {:?}", c.display(b), v);
            bound.insert(b, v.unwrap_or(f64::NAN));
        }
        for (&r, want) in roots.iter().zip(&direct) {
            let got = eval_through(&c, r, &bound_set, &bound, p);
            prop_assert!(got.is_ok(), "root {}: {:?}", c.display(r), got);
            let got = got.unwrap_or(f64::NAN);
            if let Ok(want) = want {
                prop_assert!(close(got, *want, 1e-12), "{}: via bindings {} vs direct {}",
                    c.display(r), got, want);
            }
        }
    }

    /// A tape compiled over inputs `x, y, z` with the parameters folded to
    /// constants evaluates to what `Context::eval` gives, wherever that is
    /// defined.
    #[test]
    fn tape_equals_direct_evaluation(r1 in tree(ANY_PARAMS), r2 in tree(ANY_PARAMS), p in point()) {
        let mut c = Context::new();
        let roots = [build(&mut c, &r1), build(&mut c, &r2)];
        let inputs = [c.symbol("x"), c.symbol("y"), c.symbol("z")];
        let values: BTreeMap<String, f64> =
            [("a".to_string(), PARAMS[0]), ("k".to_string(), PARAMS[1])].into_iter().collect();
        let direct: Vec<_> = roots.iter().map(|&r| c.eval(r, &env(p))).collect();
        let tape = match compile_expressions(&c, &roots, &inputs, &values) {
            Ok(t) => t,
            Err(e) => {
                // Only a parameter-only subexpression that cannot be evaluated
                // may refuse compilation; then that root has no value either.
                prop_assert!(direct.iter().any(|d| d.is_err()), "compilation failed: {}", e);
                return Ok(());
            }
        };
        prop_assert_eq!(tape.n_inputs, 3);
        prop_assert_eq!(tape.outputs.len(), 2);
        // A tape's slots hold its inputs and constants too.
        let mut scratch = vec![0.0; tape.scratch_len()];
        let mut out = [f64::NAN; 2];
        tape.eval(&p, &mut scratch, &mut out);
        for ((&r, want), got) in roots.iter().zip(&direct).zip(out) {
            if let Ok(want) = want {
                prop_assert!(close(got, *want, 1e-12), "{}: tape {} vs eval {} at {:?}",
                    c.display(r), got, want, p);
            }
        }
    }

    /// Linearising in `x, y` only, with `z` and the parameters left symbolic:
    /// the expansion agrees with the function at the point for any `z`
    /// (it is exact in the unlisted symbols), its slopes along `x` and `y`
    /// match central differences, and it does not depend on `x, y` beyond
    /// first order (a unit step gives the slope exactly).
    #[test]
    fn taylor1_with_parameters_matches_value_and_gradient(r in tree(SMOOTH_PARAMS), p in point(), z2 in -3.0f64..3.0) {
        let mut c = Context::new();
        let e = build(&mut c, &r);
        let point: Vec<(ExprId, ExprId)> =
            (0..2).map(|i| (c.symbol(NAMES[i]), c.num(p[i]))).collect();
        let t = c.taylor1(e, &point);
        for zz in [p[2], z2] {
            let q = [p[0], p[1], zz];
            let Ok(f0) = c.eval(e, &env(q)) else { continue };
            let grads: Vec<Option<f64>> = (0..2).map(|i| central_difference(&c, e, q, i)).collect();
            if grads.iter().any(Option::is_none) {
                continue;
            }
            let t0 = c.eval(t, &env(q));
            prop_assert!(t0.is_ok(), "taylor {} fails at {:?}: {:?}", c.display(t), q, t0);
            let t0 = t0.unwrap_or(f64::NAN);
            prop_assert!(close(t0, f0, 1e-9), "value {} vs {} for {} at {:?}", t0, f0, c.display(e), q);
            for (i, g) in grads.iter().enumerate() {
                let g = g.unwrap_or(f64::NAN);
                let mut q1 = q;
                q1[i] += 1.0;
                let mut q2 = q;
                q2[i] -= 2.0;
                let t1 = c.eval(t, &env(q1)).unwrap_or(f64::NAN);
                let t2 = c.eval(t, &env(q2)).unwrap_or(f64::NAN);
                prop_assert!(close(t1 - t0, g, 1e-5), "slope {} vs fd {} along {} for {}",
                    t1 - t0, g, NAMES[i], c.display(e));
                // Affine: the step of -2 is minus twice the unit step.
                prop_assert!(close(t2 - t0, -2.0 * (t1 - t0), 1e-6), "not affine along {}: {}",
                    NAMES[i], c.display(t));
            }
        }
    }

    /// Expansion (distribution over sums, including inside function
    /// arguments) preserves the value wherever both sides are defined.
    #[test]
    fn expand_preserves_value_with_functions(r in tree(ANY_PARAMS), p in point()) {
        let mut c = Context::new();
        let e = build(&mut c, &r);
        let x = c.expand(e);
        let (Ok(a), Ok(b)) = (c.eval(e, &env(p)), c.eval(x, &env(p))) else { return Ok(()) };
        // Expansion can cancel large terms: compare relative to the largest
        // intermediate scale, bounded via the values themselves.
        if a.abs() > 1e6 || b.abs() > 1e6 {
            return Ok(());
        }
        prop_assert!(close(a, b, 1e-6), "{} = {} but expanded {} = {} at {:?}",
            c.display(e), a, c.display(x), b, p);
    }
}

/// The property helpers themselves: a binding evaluated out of order is
/// reported, so `cse_preserves_values` can detect a bad plan.
#[test]
fn eval_through_rejects_a_binding_used_before_it_is_bound() {
    let mut c = Context::new();
    let (x, y) = (c.symbol("x"), c.symbol("y"));
    let s = c.add(x, y);
    let sn = c.func(Func::Sin, s);
    let bound_set: HashSet<ExprId> = [s, sn].into_iter().collect();
    let mut bound = HashMap::new();
    // sin(x + y) needs x + y, which has no value yet.
    assert!(eval_through(&c, sn, &bound_set, &bound, [1.0, 2.0, 0.0]).is_err());
    bound.insert(s, 3.0);
    let v = eval_through(&c, sn, &bound_set, &bound, [1.0, 2.0, 0.0]).unwrap();
    assert_eq!(v, 3.0f64.sin());
    // A wrong bound value is used as given (so wrong plans give wrong values).
    bound.insert(s, 0.0);
    let v = eval_through(&c, sn, &bound_set, &bound, [1.0, 2.0, 0.0]).unwrap();
    assert_eq!(v, 0.0);
}
