//! First-order Taylor expansion.

use std::collections::BTreeMap;

use super::arena::Context;
use super::node::ExprId;

impl Context {
    /// First-order Taylor expansion of `e` about `symbol_i = value_i`:
    /// `f(p) + sum_i df/dx_i(p) (x_i - p_i)`, with `point = [(x_i, p_i)]`.
    /// Symbols not listed stay symbolic (they act as parameters). This is
    /// the linearisation of tyre force laws about the equilibrium.
    pub fn taylor1(&mut self, e: ExprId, point: &[(ExprId, ExprId)]) -> ExprId {
        let map: BTreeMap<ExprId, ExprId> = point.iter().copied().collect();
        let mut terms = vec![self.substitute(e, &map)];
        for &(x, p) in point {
            let d = self.diff(e, x);
            let dp = self.substitute(d, &map);
            let dx = self.sub(x, p);
            terms.push(self.mul(dp, dx));
        }
        self.sum(&terms)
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
