//! Distribution of products over sums.

use std::collections::HashMap;

use super::context::{as_int_exponent, Context, ExprId, Node};

/// Powers of sums above this are left alone: expanding them is rarely what
/// a caller wants and the result grows combinatorially.
const MAX_EXPAND_POWER: f64 = 32.0;

/// Recursion guard for results that need another round of distribution.
const MAX_DEPTH: u32 = 64;

impl Context {
    /// Distribute products over sums and integer powers of sums (for a
    /// negative power, the positive power is expanded under the `^-1`), at
    /// every level. Equality of rational expressions can then usually be
    /// decided by `expand(a - b) == 0`. Memoised per call.
    pub fn expand(&mut self, e: ExprId) -> ExprId {
        let mut memo = HashMap::new();
        self.expand_memo(e, &mut memo, 0)
    }

    fn expand_memo(&mut self, e: ExprId, memo: &mut HashMap<ExprId, ExprId>, depth: u32) -> ExprId {
        if let Some(&r) = memo.get(&e) {
            return r;
        }
        let r = match self.node(e).clone() {
            Node::Const(_) | Node::Symbol(_) => e,
            Node::Add(ts) => {
                let xs: Vec<ExprId> = ts
                    .iter()
                    .map(|t| self.expand_memo(*t, memo, depth))
                    .collect();
                self.sum(&xs)
            }
            Node::Mul(fs) => {
                let xs: Vec<ExprId> = fs
                    .iter()
                    .map(|f| self.expand_memo(*f, memo, depth))
                    .collect();
                self.distribute(&xs, memo, depth)
            }
            Node::Pow(b, x) => {
                let b2 = self.expand_memo(b, memo, depth);
                let x2 = self.expand_memo(x, memo, depth);
                let n = self
                    .as_const(x2)
                    .and_then(as_int_exponent)
                    .filter(|n| n.abs() >= 2.0 && n.abs() <= MAX_EXPAND_POWER);
                match (self.node(b2), n) {
                    (Node::Add(_), Some(n)) => {
                        let mut acc = b2;
                        for _ in 1..(n.abs() as u32) {
                            acc = self.distribute(&[acc, b2], memo, depth);
                        }
                        if n > 0.0 {
                            acc
                        } else {
                            self.powi(acc, -1)
                        }
                    }
                    _ => {
                        let p = self.pow(b2, x2);
                        match self.node(p).clone() {
                            // (a*b)^n became a^n b^n: its factors may be powers of sums.
                            Node::Mul(fs) if p != e && depth < MAX_DEPTH => {
                                let xs: Vec<ExprId> = fs
                                    .iter()
                                    .map(|f| self.expand_memo(*f, memo, depth + 1))
                                    .collect();
                                self.distribute(&xs, memo, depth)
                            }
                            _ => p,
                        }
                    }
                }
            }
            Node::Func(f, a) => {
                let a2 = self.expand_memo(a, memo, depth);
                self.func(f, a2)
            }
        };
        memo.insert(e, r);
        r
    }

    /// Whether a product of expanded operands still holds a sum to distribute
    /// (this happens when merging powers recreates one, as in
    /// `sqrt(1+x) * sqrt(1+x) * 2`).
    fn needs_more(&self, t: ExprId) -> bool {
        let is_sum_power = |f: ExprId| match self.node(f) {
            Node::Add(_) => true,
            Node::Pow(b, x) => {
                matches!(self.node(*b), Node::Add(_))
                    && self
                        .as_const(*x)
                        .and_then(as_int_exponent)
                        .is_some_and(|n| n.abs() >= 2.0 && n.abs() <= MAX_EXPAND_POWER)
            }
            _ => false,
        };
        match self.node(t) {
            Node::Mul(fs) => fs.iter().any(|f| is_sum_power(*f)),
            Node::Pow(..) => is_sum_power(t),
            _ => false,
        }
    }

    fn distribute(
        &mut self,
        factors: &[ExprId],
        memo: &mut HashMap<ExprId, ExprId>,
        depth: u32,
    ) -> ExprId {
        let mut acc = vec![self.one()];
        for &f in factors {
            let fterms = match self.node(f) {
                Node::Add(ts) => ts.clone(),
                _ => vec![f],
            };
            let mut next = Vec::with_capacity(acc.len() * fterms.len());
            for &t in &acc {
                for &s in &fterms {
                    next.push(self.mul(t, s));
                }
            }
            acc = next;
        }
        if depth < MAX_DEPTH {
            for t in acc.iter_mut() {
                if self.needs_more(*t) {
                    *t = self.expand_memo(*t, memo, depth + 1);
                }
            }
        }
        self.sum(&acc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::parse;

    fn zero_after_expand(a: &str, b: &str) -> bool {
        let mut c = Context::new();
        let a = parse(&mut c, a).unwrap().expr;
        let b = parse(&mut c, b).unwrap().expr;
        let d = c.sub(a, b);
        c.expand(d) == c.zero()
    }

    #[test]
    fn squares_and_products_of_sums() {
        assert!(zero_after_expand("(x + 1)^2", "x^2 + 2*x + 1"));
        assert!(zero_after_expand("(a + b)*(a - b)", "a^2 - b^2"));
        assert!(zero_after_expand(
            "(a + b + c)^3",
            "(a + b + c)*(a + b + c)*(a + b + c)"
        ));
        assert!(!zero_after_expand("(x + 1)^2", "x^2 + 1"));
    }

    #[test]
    fn rational_expressions_from_the_model() {
        assert!(zero_after_expand(
            "2*k*(z0 + b^2/z0)",
            "2*k*z0 + 2*k*b^2*z0^-1"
        ));
        assert!(zero_after_expand("(x + 1)^-2", "1/(x^2 + 2*x + 1)"));
        assert!(zero_after_expand(
            "k*(x - y)*(x + y)/m",
            "k*x^2/m - k*y^2/m"
        ));
    }

    #[test]
    fn expands_inside_functions_and_merged_powers() {
        assert!(zero_after_expand("sin(2*(x + y))", "sin(2*x + 2*y)"));
        assert!(zero_after_expand("2*sqrt(x + 1)*sqrt(x + 1)", "2*x + 2"));
        let mut c = Context::new();
        let e = parse(&mut c, "3*(x + 2)").unwrap().expr;
        let e = c.expand(e);
        assert_eq!(c.display(e), "3*x + 6");
    }
}
