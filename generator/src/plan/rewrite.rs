//! The rewrites of the plan: which nodes depend on the state, the
//! parameter-only operands of sums and products grouped and hoisted into
//! constants computed once per parameter set, and the shared subexpressions.

use crate::symbolic::{cse, Context, ExprId, Node};
use std::collections::{BTreeSet, HashMap};

/// Which nodes depend on the state or the forced inputs.
pub(crate) fn state_dependence(
    ctx: &Context,
    roots: &[ExprId],
    state_symbols: &BTreeSet<ExprId>,
) -> HashMap<ExprId, bool> {
    let mut dep: HashMap<ExprId, bool> = HashMap::new();
    for e in ctx.topo_order(roots) {
        let d = match ctx.node(e) {
            Node::Symbol(_) => state_symbols.contains(&e),
            Node::Const(_) => false,
            _ => ctx
                .children(e)
                .iter()
                .any(|c| dep.get(c).copied().unwrap_or(false)),
        };
        dep.insert(e, d);
    }
    dep
}

/// The parameter-only nodes that state-dependent code reads: maximal
/// parameter-only subexpressions (not constants, not plain symbols), in a
/// deterministic topological order.
pub(crate) fn hoisted(
    ctx: &Context,
    roots: &[ExprId],
    dep: &HashMap<ExprId, bool>,
    splits: &HashMap<ExprId, Split>,
) -> Vec<ExprId> {
    let is_dep = |e: &ExprId| dep.get(e).copied().unwrap_or(false);
    let mut wanted: BTreeSet<ExprId> = BTreeSet::new();
    for &r in roots {
        if !is_dep(&r) {
            wanted.insert(r);
        }
    }
    let mut order = Vec::new();
    for e in ctx.topo_order(roots) {
        if is_dep(&e) {
            for c in operands(ctx, e, splits) {
                if !is_dep(&c) && wanted.insert(c) {
                    order.push(c);
                }
            }
        }
    }
    // Roots that are parameter-only come first, then the rest in the order
    // the hot path first reads them: deterministic either way.
    let mut all: Vec<ExprId> = roots.iter().copied().filter(|r| !is_dep(r)).collect();
    all.extend(order);
    let mut seen = BTreeSet::new();
    all.into_iter()
        .filter(|e| seen.insert(*e))
        .filter(|&e| !matches!(ctx.node(e), Node::Const(_) | Node::Symbol(_)))
        .collect()
}

/// Shared nodes of `roots` that need a `let`, among those `keep` accepts.
/// A negated symbol is never worth a `let`: `-x` costs nothing to write again.
pub(crate) fn shared(
    ctx: &Context,
    roots: &[ExprId],
    keep: impl Fn(ExprId) -> bool,
) -> Vec<ExprId> {
    cse(ctx, roots)
        .bindings
        .into_iter()
        .filter(|&e| keep(e) && !is_trivial(ctx, e))
        .collect()
}

fn is_trivial(ctx: &Context, e: ExprId) -> bool {
    match ctx.node(e) {
        Node::Mul(f) => {
            f.len() == 2
                && f.iter()
                    .all(|&c| matches!(ctx.node(c), Node::Const(_) | Node::Symbol(_)))
        }
        _ => false,
    }
}

/// A state-dependent sum or product whose parameter-only operands are grouped
/// into one hoisted operand: `2*c1p/c2p/|Vx| * F * V` is emitted as
/// `k[i] * F * V`, so the hot path multiplies by one constant, not four.
#[derive(Debug, Clone)]
pub(crate) struct Split {
    /// The numeric coefficient of a product, kept out of `constant` so that
    /// `-b*F` and `b*G` share the factor `b` (1 for sums).
    pub coefficient: f64,
    /// The parameter-only part, a node of its own (hoisted as a constant).
    pub constant: ExprId,
    /// The state-dependent operands.
    pub rest: Vec<ExprId>,
}

/// Groups the parameter-only operands of every state-dependent sum and
/// product reachable from `roots`. New nodes are added to `ctx`, and `dep`
/// is extended to them.
pub(crate) fn split_constant_parts(
    ctx: &mut Context,
    roots: &[ExprId],
    dep: &mut HashMap<ExprId, bool>,
) -> HashMap<ExprId, Split> {
    let mut splits = HashMap::new();
    for e in ctx.topo_order(roots) {
        if !dep.get(&e).copied().unwrap_or(false) {
            continue;
        }
        let is_sum = match ctx.node(e) {
            Node::Add(_) => true,
            Node::Mul(_) => false,
            _ => continue,
        };
        let (constant, rest): (Vec<ExprId>, Vec<ExprId>) = ctx
            .children(e)
            .iter()
            .copied()
            .partition(|c| !dep.get(c).copied().unwrap_or(false));
        // A product's sign stays outside the group, so that `-b*F` and `b*G`
        // keep the common factor `b`; any other number joins the group.
        let numeric: f64 = constant.iter().filter_map(|&c| ctx.as_const(c)).product();
        let (coefficient, constant) = if !is_sum && numeric.abs() == 1.0 {
            let symbolic: Vec<ExprId> = constant
                .into_iter()
                .filter(|&c| ctx.as_const(c).is_none())
                .collect();
            (numeric, symbolic)
        } else {
            (1.0, constant)
        };
        if constant.len() < 2 {
            continue;
        }
        let grouped = if is_sum {
            ctx.sum(&constant)
        } else {
            ctx.product(&constant)
        };
        dep.insert(grouped, false);
        splits.insert(
            e,
            Split {
                coefficient,
                constant: grouped,
                rest,
            },
        );
    }
    splits
}

/// The operands a node's emission refers to, after splitting.
pub(crate) fn operands(ctx: &Context, e: ExprId, splits: &HashMap<ExprId, Split>) -> Vec<ExprId> {
    match splits.get(&e) {
        Some(s) => std::iter::once(s.constant)
            .chain(s.rest.iter().copied())
            .collect(),
        None => ctx.children(e).to_vec(),
    }
}
