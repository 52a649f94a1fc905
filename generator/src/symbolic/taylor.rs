//! First-order Taylor expansion.

use std::collections::BTreeMap;

use super::context::{Context, ExprId};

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
