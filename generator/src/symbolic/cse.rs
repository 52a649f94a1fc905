//! Common-subexpression planning for the code emitter.

use super::arena::Context;
use super::node::{ExprId, Node};

/// Which nodes the emitter should bind to a `let` before computing the roots.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CsePlan {
    /// Non-leaf nodes used more than once, children before parents.
    pub bindings: Vec<ExprId>,
    /// The roots, unchanged and in the order given.
    pub roots: Vec<ExprId>,
}

/// Plan the common subexpressions of `roots`: every non-leaf node (not a
/// constant or symbol) that is used more than once, counting uses by parents
/// within the reachable DAG and by the roots themselves, in topological order.
pub fn cse(ctx: &Context, roots: &[ExprId]) -> CsePlan {
    let order = ctx.topo_order(roots);
    // Uses counted per node reached (not per node of the arena).
    let mut uses: rustc_hash::FxHashMap<ExprId, u32> = Default::default();
    uses.reserve(order.len());
    for &n in &order {
        for &k in ctx.children(n) {
            *uses.entry(k).or_default() += 1;
        }
    }
    for &r in roots {
        *uses.entry(r).or_default() += 1;
    }
    let bindings = order
        .into_iter()
        .filter(|n| {
            uses.get(n).copied().unwrap_or(0) >= 2
                && !matches!(ctx.node(*n), Node::Const(_) | Node::Symbol(_))
        })
        .collect();
    CsePlan {
        bindings,
        roots: roots.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::parse;

    #[test]
    fn shared_nodes_are_bound_children_first() {
        let mut c = Context::new();
        let e1 = parse(&mut c, "sin(x + y)*(x + y)").unwrap().expr;
        let e2 = parse(&mut c, "sin(x + y) + z").unwrap().expr;
        let s = parse(&mut c, "x + y").unwrap().expr;
        let sn = parse(&mut c, "sin(x + y)").unwrap().expr;
        let plan = cse(&c, &[e1, e2]);
        // x + y: used by sin and by the product; sin(x + y): by both roots.
        assert_eq!(plan.bindings, vec![s, sn]);
        assert_eq!(plan.roots, vec![e1, e2]);
    }

    #[test]
    fn a_root_used_inside_another_root_is_bound() {
        let mut c = Context::new();
        let a = parse(&mut c, "x*y").unwrap().expr;
        let b = parse(&mut c, "sin(x*y)").unwrap().expr;
        assert_eq!(cse(&c, &[a, b]).bindings, vec![a]);
        // Leaves are never bound, single uses are not either.
        assert!(cse(&c, &[b]).bindings.is_empty());
        let x = c.symbol("x");
        assert!(cse(&c, &[x, x]).bindings.is_empty());
    }
}
