//! Common-subexpression planning for the code emitter.

use super::context::{Context, ExprId, Node};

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
    let mut uses = vec![0u32; ctx.len()];
    for &n in &order {
        for k in ctx.children(n) {
            uses[k.index()] += 1;
        }
    }
    for r in roots {
        uses[r.index()] += 1;
    }
    let bindings = order
        .into_iter()
        .filter(|n| {
            uses[n.index()] >= 2 && !matches!(ctx.node(*n), Node::Const(_) | Node::Symbol(_))
        })
        .collect();
    CsePlan {
        bindings,
        roots: roots.to_vec(),
    }
}
