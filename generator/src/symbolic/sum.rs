//! The sum canonicaliser: flattening, collection of like terms, constant
//! folding (with an exact carrier for overflow) and sorting.
//!
//! Building a sum of `n` terms costs O(n log n): terms are grouped by their
//! non-constant part in a hash map and sorted once. (Building it by `n`
//! successive [`Context::add`] calls re-flattens every time and is
//! quadratic, which is why the parser gathers a whole `a + b - c ...` chain
//! into one [`Context::sum`].)

use rustc_hash::FxHashMap as HashMap;

use super::arena::Context;
use super::node::{ExprId, Node};
use super::product::TWO_POW_M1024;

impl Context {
    /// `a + b`.
    pub fn add(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.sum(&[a, b])
    }

    /// `a - b`, stored as `a + (-1)*b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.neg(b);
        self.sum(&[a, nb])
    }

    /// The sum of `terms` in canonical form (0 for no terms; undefined if
    /// any term is).
    pub fn sum(&mut self, terms: &[ExprId]) -> ExprId {
        if let Some(u) = self.first_undefined(terms) {
            return u;
        }
        let mut flat = Vec::with_capacity(terms.len());
        for &t in terms {
            match self.node(t) {
                Node::Add(ts) => flat.extend(ts.iter().copied()),
                Node::Mul(fs) => match fs.as_slice() {
                    [c, s]
                        if self.as_const(*c).is_some() && matches!(self.node(*s), Node::Add(_)) =>
                    {
                        let (c, s) = (*c, *s);
                        // The inner sum's terms are atomic (never a sum or a
                        // constant times a sum), so one level suffices.
                        for i in 0..self.children(s).len() {
                            let u = self.children(s)[i];
                            flat.push(self.mul(c, u));
                        }
                    }
                    _ => flat.push(t),
                },
                _ => flat.push(t),
            }
        }
        // Terms grouped by their non-constant part; constants use `one`.
        let mut order: Vec<ExprId> = Vec::new();
        let mut coeffs: HashMap<ExprId, f64> = HashMap::default();
        for t in flat {
            let (c, rest) = self.split_term(t);
            self.add_coeff(&mut order, &mut coeffs, rest, c);
        }
        let mut out = Vec::with_capacity(order.len());
        for rest in order {
            let c = coeffs.get(&rest).copied().unwrap_or(0.0);
            if c != 0.0 {
                out.push(self.scale_term(c, rest));
            }
        }
        out.sort_by(|a, b| self.cmp_terms(*a, *b));
        match out.len() {
            0 => self.zero,
            1 => out[0],
            _ => self.intern(Node::Add(out)),
        }
    }

    /// The least undefined operand (by the structural order, so the result
    /// does not depend on operand order), if any.
    pub(super) fn first_undefined(&self, xs: &[ExprId]) -> Option<ExprId> {
        xs.iter()
            .copied()
            .filter(|x| self.is_undefined(*x))
            .min_by(|a, b| self.cmp_expr(*a, *b))
    }

    fn add_coeff(
        &mut self,
        order: &mut Vec<ExprId>,
        coeffs: &mut HashMap<ExprId, f64>,
        rest: ExprId,
        c: f64,
    ) {
        match coeffs.get(&rest).copied() {
            None => {
                order.push(rest);
                coeffs.insert(rest, c);
            }
            Some(old) => {
                let s = old + c;
                if s.is_finite() {
                    coeffs.insert(rest, s);
                } else {
                    // Overflow: carry the sum as (s * 2^-1024) * 2^1024 * rest.
                    let scaled = old * TWO_POW_M1024 + c * TWO_POW_M1024;
                    coeffs.insert(rest, 0.0);
                    let big = self.big_factor();
                    let rest2 = self.mul(big, rest);
                    self.add_coeff(order, coeffs, rest2, scaled);
                }
            }
        }
    }

    /// Split a term into its constant coefficient and the rest (`one` for a
    /// constant term).
    fn split_term(&mut self, t: ExprId) -> (f64, ExprId) {
        match self.node(t) {
            Node::Const(v) => (*v, self.one),
            Node::Mul(fs) => match fs.first().and_then(|f| self.as_const(*f)) {
                Some(c) => match fs.get(1..).unwrap_or(&[]) {
                    [only] => (c, *only),
                    // The factors of a canonical product without its
                    // coefficient are themselves canonical.
                    rest => {
                        let rest = rest.to_vec();
                        (c, self.intern(Node::Mul(rest)))
                    }
                },
                None => (1.0, t),
            },
            _ => (1.0, t),
        }
    }

    fn scale_term(&mut self, c: f64, rest: ExprId) -> ExprId {
        if rest == self.one {
            return self.num(c);
        }
        if c == 1.0 {
            return rest;
        }
        let cn = self.num(c);
        match self.node(rest) {
            Node::Mul(fs) => {
                let mut v = Vec::with_capacity(fs.len() + 1);
                v.push(cn);
                v.extend(fs.iter().copied());
                self.intern(Node::Mul(v))
            }
            _ => self.intern(Node::Mul(vec![cn, rest])),
        }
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
    fn commuted_products_cancel() {
        let mut c = Context::new();
        let e = p(&mut c, "a*b + b*a - 2*a*b");
        assert_eq!(e, c.zero());
    }

    #[test]
    fn like_terms_collect() {
        let mut c = Context::new();
        let five_x = p(&mut c, "5*x");
        assert_eq!(p(&mut c, "2*x + 3*x"), five_x);
        assert_eq!(p(&mut c, "x - x"), c.zero());
        let e = p(&mut c, "2*x*y + 3*y*x");
        assert_eq!(c.display(e), "5*x*y");
        let e = p(&mut c, "2*(x + y) + 3*(y + x)");
        assert_eq!(c.display(e), "5*x + 5*y");
        let e = p(&mut c, "z*(x + y) + 3*(y + x)*z");
        assert_eq!(c.display(e), "4*z*(x + y)");
        let e = p(&mut c, "a - (b - c)");
        assert_eq!(c.display(e), "a - b + c");
    }

    #[test]
    fn a_large_sum_is_built_in_one_pass() {
        // 10^5 distinct terms and 10^5 copies of one term.
        let n = 100_000;
        let mut c = Context::new();
        let xs: Vec<ExprId> = (0..n).map(|i| c.symbol(&format!("x{i}"))).collect();
        let s = c.sum(&xs);
        assert_eq!(c.children(s).len(), n);
        // Sorted by name: x0, x1, x10, x100, ...
        let first: Vec<&str> = c.children(s)[..4]
            .iter()
            .map(|t| c.as_symbol(*t).unwrap())
            .collect();
        assert_eq!(first, ["x0", "x1", "x10", "x100"]);
        let y = c.symbol("y");
        let ys = vec![y; n];
        let s = c.sum(&ys);
        assert_eq!(c.display(s), "100000*y");
        // Undefined anywhere in the sum wins.
        let mut zs = xs.clone();
        let u = c.undefined(crate::symbolic::Undefined::DivisionByZero);
        zs.push(u);
        let s = c.sum(&zs);
        assert_eq!(s, u);
    }
}
