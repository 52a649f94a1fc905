//! Traversal and rebuilding: topological order, free symbols and
//! substitution. The read-only passes allocate per call only what they
//! reach: their visited marks are per-thread scratch (`scratch.rs`), never
//! a buffer the size of the arena.

use rustc_hash::FxHashMap as HashMap;
use std::collections::{BTreeMap, BTreeSet};

use super::arena::Context;
use super::node::{ExprId, Node};

impl Context {
    /// Rebuild node `e` with new operands through the canonical constructors.
    fn rebuild(&mut self, e: ExprId, kids: &[ExprId]) -> ExprId {
        match self.node(e) {
            Node::Const(_) | Node::Symbol(_) | Node::Undefined(_) => e,
            Node::Add(_) => self.sum(kids),
            Node::Mul(_) => self.product(kids),
            Node::Pow(..) => match kids {
                [a, b] => self.pow(*a, *b),
                _ => e,
            },
            &Node::Func(f, _) => match kids {
                [a] => self.func(f, *a),
                _ => e,
            },
        }
    }

    /// Replace every occurrence of each key of `map` in `e` by its value,
    /// rebuilding canonically. Memoised per call. A substitution that makes
    /// a constant operation undefined (`1/x` with `x -> 0`) gives an
    /// undefined result (see [`Context::is_undefined`]).
    pub fn substitute(&mut self, e: ExprId, map: &BTreeMap<ExprId, ExprId>) -> ExprId {
        let mut memo = HashMap::default();
        self.substitute_memo(e, map, &mut memo)
    }

    /// [`Context::substitute`] with a memo the caller keeps across calls.
    /// Valid while every key added to `map` since a node was memoised is
    /// no descendant of it (callers that substitute children first).
    pub fn substitute_with_memo(
        &mut self,
        e: ExprId,
        map: &BTreeMap<ExprId, ExprId>,
        memo: &mut HashMap<ExprId, ExprId>,
    ) -> ExprId {
        self.substitute_memo(e, map, memo)
    }

    pub(super) fn substitute_memo(
        &mut self,
        e: ExprId,
        map: &BTreeMap<ExprId, ExprId>,
        memo: &mut HashMap<ExprId, ExprId>,
    ) -> ExprId {
        if let Some(&r) = map.get(&e) {
            return r;
        }
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let n = self.children(e).len();
        let r = if n == 0 {
            e
        } else {
            let mut new = Vec::with_capacity(n);
            let mut changed = false;
            for i in 0..n {
                let k = self.children(e)[i];
                let s = self.substitute_memo(k, map, memo);
                changed |= s != k;
                new.push(s);
            }
            if changed {
                self.rebuild(e, &new)
            } else {
                e
            }
        };
        memo.insert(e, r);
        r
    }

    /// Names of the symbols `e` depends on.
    pub fn free_symbols(&self, e: ExprId) -> BTreeSet<String> {
        self.topo_order(&[e])
            .into_iter()
            .filter_map(|n| self.as_symbol(n).map(str::to_string))
            .collect()
    }

    /// The symbols `e` reads, or `None` if it holds an undefined node (whose
    /// derivatives and values are undefined whatever they read).
    pub fn leaves_unless_undefined(&self, e: ExprId) -> Option<rustc_hash::FxHashSet<ExprId>> {
        let mut out = rustc_hash::FxHashSet::default();
        for n in self.topo_order(&[e]) {
            match self.node(n) {
                Node::Symbol(_) => {
                    out.insert(n);
                }
                Node::Undefined(_) => return None,
                _ => {}
            }
        }
        Some(out)
    }

    /// Every node reachable from `roots`, each once, children before
    /// parents; deterministic (depth-first, operands in order). Costs the
    /// nodes reached, not the arena (epoch-stamped marks, `scratch.rs`).
    pub fn topo_order(&self, roots: &[ExprId]) -> Vec<ExprId> {
        super::scratch::with_marks(self.len(), |marks| {
            self.topo_walk(roots, |i| marks.insert(i))
        })
    }

    /// [`Context::topo_order`] of the nodes not yet marked in `seen` (one
    /// flag per node of the arena, as long as [`Context::len`]), marking
    /// them: successive calls with one `seen` visit every node once in all.
    pub fn topo_order_unseen(&self, roots: &[ExprId], seen: &mut [bool]) -> Vec<ExprId> {
        self.topo_walk(roots, |i| !std::mem::replace(&mut seen[i], true))
    }

    /// The depth-first post-order of the nodes reachable from `roots` for
    /// which `first(index)` (marking them) says they are new.
    fn topo_walk(&self, roots: &[ExprId], mut first: impl FnMut(usize) -> bool) -> Vec<ExprId> {
        let mut out = Vec::new();
        // (node, next operand to visit)
        let mut stack: Vec<(ExprId, usize)> = Vec::new();
        for &r in roots {
            if !first(r.index()) {
                continue;
            }
            stack.push((r, 0));
            while let Some((n, i)) = stack.last_mut() {
                if let Some(&k) = self.children(*n).get(*i) {
                    *i += 1;
                    if first(k.index()) {
                        stack.push((k, 0));
                    }
                } else {
                    out.push(*n);
                    stack.pop();
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::parse;

    fn p(ctx: &mut Context, s: &str) -> ExprId {
        parse(ctx, s).unwrap().expr
    }

    #[test]
    fn topo_order_puts_children_first_once() {
        let mut c = Context::new();
        let e1 = p(&mut c, "sin(x + y)*(x + y)");
        let e2 = p(&mut c, "x + y + 1");
        let order = c.topo_order(&[e1, e2]);
        let mut pos = HashMap::default();
        for (i, n) in order.iter().enumerate() {
            assert!(pos.insert(*n, i).is_none(), "node twice");
        }
        for n in &order {
            for k in c.children(*n) {
                assert!(pos[k] < pos[n]);
            }
        }
        assert_eq!(order.last(), Some(&e2));
        assert_eq!(order, c.topo_order(&[e1, e2]));
        // x, y, 1, x + y, sin(x + y), product, the second sum
        assert_eq!(order.len(), 7);
    }

    #[test]
    fn substitute_rebuilds_canonically() {
        let mut c = Context::new();
        let e = p(&mut c, "x*y + x^2");
        let x = c.symbol("x");
        let y = c.symbol("y");
        let two = c.num(2.0);
        let map: BTreeMap<ExprId, ExprId> = [(x, y), (y, two)].into_iter().collect();
        let r = c.substitute(e, &map);
        // Simultaneous: x -> y, y -> 2.
        let want = p(&mut c, "2*y + y^2");
        assert_eq!(r, want);
        let map: BTreeMap<ExprId, ExprId> = [(x, y)].into_iter().collect();
        let r = c.substitute(e, &map);
        let want = p(&mut c, "2*y^2");
        assert_eq!(r, want);
    }

    #[test]
    fn substituting_into_a_pole_is_undefined_not_zero() {
        let mut c = Context::new();
        // d/dx abs(x) = x/abs(x): at x = 0 it has no value.
        let e = p(&mut c, "y*x/abs(x)");
        let x = c.symbol("x");
        let zero = c.zero();
        let map: BTreeMap<ExprId, ExprId> = [(x, zero)].into_iter().collect();
        let r = c.substitute(e, &map);
        assert!(c.is_undefined(r), "{}", c.display(r));
        let e = p(&mut c, "ln(x) - ln(x)");
        assert_eq!(e, c.zero(), "symbolic cancellation is still exact");
    }
}
