//! The total structural order of operands: factors of products by
//! [`Context::cmp_expr`], terms of sums by [`Context::cmp_terms`]. Symbols
//! compare by name (not by id), so the order does not depend on the order in
//! which symbols or nodes were created.

use std::cmp::Ordering;

use super::arena::Context;
use super::node::{ExprId, Node};

fn rank(node: &Node) -> u8 {
    match node {
        Node::Const(_) => 0,
        Node::Symbol(_) => 1,
        Node::Pow(..) => 2,
        Node::Func(..) => 3,
        Node::Mul(_) => 4,
        Node::Add(_) => 5,
        // Never an operand (it absorbs every operation); ranked for totality.
        Node::Undefined(_) => 6,
    }
}

impl Context {
    /// The total structural order used for product factors (and inside it
    /// for everything else). Constants come first, by value; other nodes are
    /// compared as powers `base^exp` (a non-power is `itself^1`), so that
    /// `x`, `x^2`, `y` sort together; remaining ties are broken by kind and
    /// then by contents, children compared recursively.
    pub fn cmp_expr(&self, a: ExprId, b: ExprId) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let (na, nb) = (self.node(a), self.node(b));
        let a_const = matches!(na, Node::Const(_));
        let b_const = matches!(nb, Node::Const(_));
        match (na, nb) {
            (Node::Pow(ba, ea), Node::Pow(bb, eb)) => self
                .cmp_expr(*ba, *bb)
                .then_with(|| self.cmp_expr(*ea, *eb)),
            (Node::Pow(ba, ea), _) if !b_const => self
                .cmp_expr(*ba, b)
                .then_with(|| self.cmp_expr(*ea, self.one)),
            (_, Node::Pow(bb, eb)) if !a_const => self
                .cmp_expr(a, *bb)
                .then_with(|| self.cmp_expr(self.one, *eb)),
            _ => {
                let (ra, rb) = (rank(na), rank(nb));
                if ra != rb {
                    return ra.cmp(&rb);
                }
                match (na, nb) {
                    (Node::Const(x), Node::Const(y)) => x.total_cmp(y),
                    (Node::Symbol(x), Node::Symbol(y)) => {
                        self.symbol_name(*x).cmp(self.symbol_name(*y))
                    }
                    (Node::Func(f, x), Node::Func(g, y)) => {
                        f.cmp(g).then_with(|| self.cmp_expr(*x, *y))
                    }
                    (Node::Add(xs), Node::Add(ys)) | (Node::Mul(xs), Node::Mul(ys)) => {
                        self.cmp_slices(xs, ys)
                    }
                    (Node::Undefined(x), Node::Undefined(y)) => x.total_cmp(y),
                    // Unreachable: equal ranks imply equal kinds.
                    _ => Ordering::Equal,
                }
            }
        }
    }

    fn cmp_slices(&self, xs: &[ExprId], ys: &[ExprId]) -> Ordering {
        for (x, y) in xs.iter().zip(ys) {
            let o = self.cmp_expr(*x, *y);
            if o != Ordering::Equal {
                return o;
            }
        }
        xs.len().cmp(&ys.len())
    }

    /// The non-constant factors of a term (empty for a constant).
    fn term_rest<'a>(&'a self, t: &'a ExprId) -> &'a [ExprId] {
        match self.node(*t) {
            Node::Const(_) => &[],
            Node::Mul(fs) => match fs.first().map(|f| self.node(*f)) {
                Some(Node::Const(_)) => fs.get(1..).unwrap_or(&[]),
                _ => fs,
            },
            _ => std::slice::from_ref(t),
        }
    }

    fn term_coeff(&self, t: ExprId) -> f64 {
        match self.node(t) {
            Node::Const(v) => *v,
            Node::Mul(fs) => fs.first().and_then(|f| self.as_const(*f)).unwrap_or(1.0),
            _ => 1.0,
        }
    }

    /// The order of sum terms: by the non-constant part first (so the
    /// constant term comes first and `2*x` sorts where `x` would), then by
    /// coefficient.
    pub fn cmp_terms(&self, a: ExprId, b: ExprId) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        self.cmp_slices(self.term_rest(&a), self.term_rest(&b))
            .then_with(|| self.term_coeff(a).total_cmp(&self.term_coeff(b)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_does_not_depend_on_creation_order() {
        let mut c1 = Context::new();
        let (x, y, z) = (c1.symbol("x"), c1.symbol("y"), c1.symbol("z"));
        let xy = c1.mul(x, y);
        let e1 = c1.sum(&[z, xy, x]);
        let mut c2 = Context::new();
        let (z2, y2, x2) = (c2.symbol("z"), c2.symbol("y"), c2.symbol("x"));
        let yx = c2.mul(y2, x2);
        let e2 = c2.sum(&[x2, yx, z2]);
        assert_eq!(c1.display(e1), c2.display(e2));
        assert_eq!(c1.display(e1), "x + x*y + z");
        let e3 = c1.sum(&[x, z, xy]);
        assert_eq!(e1, e3);
    }

    #[test]
    fn symbols_order_by_name_not_by_id() {
        let mut c = Context::new();
        // `b` gets the smaller id, but `a` sorts first.
        let b = c.symbol("b");
        let a = c.symbol("a");
        assert!(c.symbol_id(b) < c.symbol_id(a));
        assert_eq!(c.cmp_expr(a, b), Ordering::Less);
        let s = c.add(b, a);
        assert_eq!(c.display(s), "a + b");
        let p = c.mul(b, a);
        assert_eq!(c.display(p), "a*b");
    }
}
