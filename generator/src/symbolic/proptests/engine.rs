//! Property tests of the engine over random expression trees (inputs only),
//! comparing it with plain `f64` arithmetic on the raw tree and with finite
//! differences.

use std::collections::HashMap;

use proptest::prelude::*;

use super::strategy::{
    build, central_difference, close, env, point, tree, Naive, ANY, NAMES, SMOOTH,
};
use crate::symbolic::{cse, parse, Context, ExprId, Node};

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn derivative_matches_finite_difference(r in tree(SMOOTH), p in point(), i in 0usize..3) {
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
    fn canonical_form_preserves_value(r in tree(ANY), p in point()) {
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
    fn display_parses_back_to_the_same_node(r in tree(ANY)) {
        let mut c = Context::new();
        let e = build(&mut c, &r);
        let text = c.display(e);
        let back = parse(&mut c, &text);
        prop_assert!(back.is_ok(), "{} does not parse: {:?}", text, back);
        let back = back.map(|p| p.expr).unwrap_or(e);
        prop_assert_eq!(back, e, "{} re-parses as {}", text, c.display(back));
    }

    #[test]
    fn cse_binds_every_node_used_twice(r1 in tree(ANY), r2 in tree(ANY)) {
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
            for &k in c.children(n) {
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
    fn taylor1_matches_value_and_gradient(r in tree(SMOOTH), p in point()) {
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
