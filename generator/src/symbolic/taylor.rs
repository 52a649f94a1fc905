//! First-order Taylor expansion.

use std::collections::BTreeMap;

use rustc_hash::{FxHashMap as HashMap, FxHashSet};

use super::arena::Context;
use super::node::ExprId;

impl Context {
    /// First-order Taylor expansion of `e` about `symbol_i = value_i`:
    /// `f(p) + sum_i df/dx_i(p) (x_i - p_i)`, with `point = [(x_i, p_i)]`.
    /// Symbols not listed stay symbolic (they act as parameters). This is
    /// the linearisation of tyre force laws about the equilibrium.
    pub fn taylor1(&mut self, e: ExprId, point: &[(ExprId, ExprId)]) -> ExprId {
        self.taylor1_many(&[e], point)[0]
    }

    /// [`Context::taylor1`] of each of `es` about the same point. The
    /// derivatives share one memo per symbol and the substitutions one memo,
    /// so a subexpression common to several of `es` (an element's force in
    /// each of its generalised forces) is differentiated once per symbol.
    pub fn taylor1_many(&mut self, es: &[ExprId], point: &[(ExprId, ExprId)]) -> Vec<ExprId> {
        let map: BTreeMap<ExprId, ExprId> = point.iter().copied().collect();
        let mut at_point = HashMap::default();
        let mut terms: Vec<Vec<ExprId>> = es
            .iter()
            .map(|&e| vec![self.substitute_memo(e, &map, &mut at_point)])
            .collect();
        // A symbol absent from every `e` has zero derivatives and adds
        // nothing: skipping it saves a traversal per absent symbol (a tyre of
        // one body sees a third of a three-body vehicle's states).
        let present: FxHashSet<ExprId> = self
            .topo_order(es)
            .into_iter()
            .filter(|&n| self.as_symbol(n).is_some())
            .collect();
        for &(x, p) in point.iter().filter(|(x, _)| present.contains(x)) {
            let mut derivative = HashMap::default();
            let dx = self.sub(x, p);
            for (&e, slot) in es.iter().zip(terms.iter_mut()) {
                let d = self.diff_memo(e, x, &mut derivative);
                let dp = self.substitute_memo(d, &map, &mut at_point);
                slot.push(self.mul(dp, dx));
            }
        }
        terms.iter().map(|t| self.sum(t)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::parse;

    #[test]
    fn linearises_by_hand() {
        let mut c = Context::new();
        let e = parse(&mut c, "x^2*y + sin(x)").unwrap().expr;
        let (x, y) = (c.symbol("x"), c.symbol("y"));
        let (one, two) = (c.num(1.0), c.num(2.0));
        // f(1,2) = 2 + sin 1; f_x = 2xy + cos x = 4 + cos 1; f_y = x^2 = 1.
        let t = c.taylor1(e, &[(x, one), (y, two)]);
        let want = parse(&mut c, "2 + sin(1) + (4 + cos(1))*(x - 1) + (y - 2)")
            .unwrap()
            .expr;
        let d = c.sub(t, want);
        assert_eq!(c.expand(d), c.zero());
    }

    #[test]
    fn pacejka_about_zero_slip_is_linear() {
        let mut c = Context::new();
        let e = parse(&mut c, "c1*sin(2*atan(F/c2))").unwrap().expr;
        let f = c.symbol("F");
        let zero = c.zero();
        let t = c.taylor1(e, &[(f, zero)]);
        let want = parse(&mut c, "2*c1*F/c2").unwrap().expr;
        assert_eq!(t, want);
    }

    #[test]
    fn many_at_once_equal_each_alone() {
        let mut c = Context::new();
        // Sharing `f = k*sin(x)*y`, one of them free of `y`, one constant.
        let texts = ["k*sin(x)*y*z", "k*sin(x)*y + x^2", "cos(x)*z", "3*k"];
        let es: Vec<ExprId> = texts
            .iter()
            .map(|t| parse(&mut c, t).unwrap().expr)
            .collect();
        let (x, y, z) = (c.symbol("x"), c.symbol("y"), c.symbol("z"));
        let (half, two, zero) = (c.num(0.5), c.num(2.0), c.zero());
        let point = [(x, half), (y, two), (z, zero)];
        let together = c.taylor1_many(&es, &point);
        for (&e, &t) in es.iter().zip(&together) {
            let alone = c.taylor1(e, &point);
            let d = c.sub(t, alone);
            assert_eq!(c.expand(d), c.zero(), "{}", c.display(e));
        }
        // By hand: cos(x)*z about (1/2, ., 0) is cos(1/2)*z.
        let want = parse(&mut c, "cos(0.5)*z").unwrap().expr;
        let d = c.sub(together[2], want);
        assert_eq!(c.expand(d), c.zero());
    }

    #[test]
    fn unlisted_symbols_stay_parameters() {
        let mut c = Context::new();
        let e = parse(&mut c, "k*x^2").unwrap().expr;
        let x = c.symbol("x");
        let three = c.num(3.0);
        let t = c.taylor1(e, &[(x, three)]);
        let want = parse(&mut c, "9*k + 6*k*(x - 3)").unwrap().expr;
        let d = c.sub(t, want);
        assert_eq!(c.expand(d), c.zero());
    }
}
