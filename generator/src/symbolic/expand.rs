//! Distribution of products over sums, within a size budget.

use rustc_hash::FxHashMap as HashMap;

use super::arena::{as_int_exponent, Context};
use super::node::{ExprId, Node};

/// Powers of sums above this are left alone: expanding them is rarely what
/// a caller wants and the result grows combinatorially.
const MAX_EXPAND_POWER: f64 = 32.0;

/// Recursion guard for results that need another round of distribution.
const MAX_DEPTH: u32 = 64;

/// Size budget of one distribution: a product of sums (or one step of a
/// power of a sum) that would form more than this many terms before like
/// terms are collected is kept in its factored form, which is exact.
pub const MAX_EXPANDED_TERMS: usize = 10_000;

/// Work budget of one [`Context::expand`] call, in term products formed;
/// once spent, every further product of sums is kept factored. Bounds the
/// time and the number of nodes an expansion creates.
pub const MAX_EXPAND_WORK: usize = 1_000_000;

/// State of one `expand` call.
struct Expansion {
    memo: HashMap<ExprId, ExprId>,
    /// Term products formed so far.
    work: usize,
}

impl Expansion {
    /// Reserve the work of forming `n` terms, if the budgets allow it.
    fn reserve(&mut self, n: usize) -> bool {
        if n > MAX_EXPANDED_TERMS || self.work.saturating_add(n) > MAX_EXPAND_WORK {
            return false;
        }
        self.work += n;
        true
    }
}

impl Context {
    /// Distribute products over sums and integer powers of sums (for a
    /// negative power, the positive power is expanded under the `^-1`), at
    /// every level. Equality of rational expressions can then usually be
    /// decided by `expand(a - b) == 0`. Memoised per call.
    ///
    /// Within a budget: a distribution that would form more than
    /// [`MAX_EXPANDED_TERMS`] terms, or any once the call has formed
    /// [`MAX_EXPAND_WORK`] terms, keeps that subexpression factored (its
    /// operands still expanded), so the result is always exact and its size
    /// bounded; `(a + b + c + d + e + f)^30` stays a power.
    pub fn expand(&mut self, e: ExprId) -> ExprId {
        let mut state = Expansion {
            memo: HashMap::default(),
            work: 0,
        };
        self.expand_memo(e, &mut state, 0)
    }

    fn expand_memo(&mut self, e: ExprId, st: &mut Expansion, depth: u32) -> ExprId {
        if let Some(&r) = st.memo.get(&e) {
            return r;
        }
        let r = match self.node(e).clone() {
            Node::Const(_) | Node::Symbol(_) | Node::Undefined(_) => e,
            Node::Add(ts) => {
                let xs: Vec<ExprId> = ts.iter().map(|t| self.expand_memo(*t, st, depth)).collect();
                self.sum(&xs)
            }
            Node::Mul(fs) => {
                let xs: Vec<ExprId> = fs.iter().map(|f| self.expand_memo(*f, st, depth)).collect();
                self.distribute(&xs, st, depth)
            }
            Node::Pow(b, x) => {
                let b2 = self.expand_memo(b, st, depth);
                let x2 = self.expand_memo(x, st, depth);
                let n = self
                    .as_const(x2)
                    .and_then(as_int_exponent)
                    .filter(|n| n.abs() >= 2.0 && n.abs() <= MAX_EXPAND_POWER);
                match (self.node(b2), n) {
                    (Node::Add(_), Some(n)) => self.expand_power(b2, n, st, depth),
                    _ => {
                        let p = self.pow(b2, x2);
                        match self.node(p).clone() {
                            // (a*b)^n became a^n b^n: its factors may be powers of sums.
                            Node::Mul(fs) if p != e && depth < MAX_DEPTH => {
                                let xs: Vec<ExprId> = fs
                                    .iter()
                                    .map(|f| self.expand_memo(*f, st, depth + 1))
                                    .collect();
                                self.distribute(&xs, st, depth)
                            }
                            _ => p,
                        }
                    }
                }
            }
            Node::Func(f, a) => {
                let a2 = self.expand_memo(a, st, depth);
                self.func(f, a2)
            }
        };
        st.memo.insert(e, r);
        r
    }

    /// `sum^n` for an expanded sum and an integer `2 <= |n| <= 32`, by
    /// repeated multiplication; kept as the power when over budget.
    fn expand_power(&mut self, sum: ExprId, n: f64, st: &mut Expansion, depth: u32) -> ExprId {
        let k = self.children(sum).len();
        let mut acc = sum;
        for _ in 1..(n.abs() as u32) {
            let width = match self.node(acc) {
                Node::Add(ts) => ts.len(),
                _ => 1,
            };
            if !st.reserve(width.saturating_mul(k)) {
                let m = self.num(n);
                return self.pow(sum, m);
            }
            acc = self.distribute_unchecked(&[acc, sum], st, depth);
        }
        if n > 0.0 {
            acc
        } else {
            self.powi(acc, -1)
        }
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

    /// The product of expanded `factors`, distributed over their sums when
    /// the budget allows it, else kept factored.
    fn distribute(&mut self, factors: &[ExprId], st: &mut Expansion, depth: u32) -> ExprId {
        let width = |c: &Context, f: ExprId| match c.node(f) {
            Node::Add(ts) => ts.len(),
            _ => 1,
        };
        let terms = factors
            .iter()
            .fold(1usize, |n, f| n.saturating_mul(width(self, *f)));
        if terms > 1 && !st.reserve(terms) {
            return self.product(factors);
        }
        self.distribute_unchecked(factors, st, depth)
    }

    fn distribute_unchecked(
        &mut self,
        factors: &[ExprId],
        st: &mut Expansion,
        depth: u32,
    ) -> ExprId {
        // The factors that are not sums form one product, built at once:
        // multiplying them into the terms one by one would re-canonicalise
        // a growing product (quadratic in the number of factors).
        let (sums, others): (Vec<ExprId>, Vec<ExprId>) = factors
            .iter()
            .partition(|f| matches!(self.node(**f), Node::Add(_)));
        let mut acc = vec![self.product(&others)];
        for f in sums {
            let fterms = self.children(f).to_vec();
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
                    *t = self.expand_memo(*t, st, depth + 1);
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

    /// Value of `e` at a point given by name.
    fn at(c: &Context, e: ExprId, vals: &[(&str, f64)]) -> f64 {
        c.eval(e, &|n| vals.iter().find(|(m, _)| *m == n).map(|(_, v)| *v))
            .unwrap()
    }

    #[test]
    fn a_long_product_expands_in_one_pass() {
        // Multiplying 10^5 plain factors into the terms one at a time was
        // quadratic.
        let n = 100_000;
        let mut c = Context::new();
        let mut fs: Vec<ExprId> = (0..n).map(|i| c.symbol(&format!("x{i}"))).collect();
        let s = parse(&mut c, "a + b").unwrap().expr;
        fs.push(s);
        let e = c.product(&fs);
        let x = c.expand(e);
        assert_eq!(c.children(x).len(), 2);
        for &t in c.children(x) {
            assert_eq!(c.children(t).len(), n + 1);
        }
    }

    #[test]
    fn a_large_power_of_a_sum_stays_factored_and_exact() {
        let mut c = Context::new();
        let e = parse(&mut c, "(b + B + Hq + Hr + z0 + kappa)^30")
            .unwrap()
            .expr;
        let before = c.len();
        let x = c.expand(e);
        // 324632 distinct monomials: over the budget, so the power is kept.
        assert_eq!(x, e, "{}", c.display(x));
        assert!(
            c.len() - before < 4 * MAX_EXPAND_WORK,
            "{} nodes",
            c.len() - before
        );
        // A small power of the same sum is expanded.
        let e = parse(&mut c, "(b + B + Hq + Hr + z0 + kappa)^3")
            .unwrap()
            .expr;
        let x = c.expand(e);
        assert_eq!(c.children(x).len(), 56);
        let p = [
            ("b", 0.3),
            ("B", -1.1),
            ("Hq", 0.7),
            ("Hr", 0.2),
            ("z0", 1.3),
            ("kappa", -0.4),
        ];
        let (a, b) = (at(&c, e, &p), at(&c, x, &p));
        assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "{a} {b}");
    }

    #[test]
    fn a_product_of_twelve_sums_stays_factored_and_exact() {
        let mut c = Context::new();
        let factors: Vec<String> = (0..12)
            .map(|i| format!("(a{i} + b{i} + c + d*{i} + e^{})", i + 1))
            .collect();
        let src = format!("{}*(x + 1)", factors.join("*"));
        let e = parse(&mut c, &src).unwrap().expr;
        let before = c.len();
        let x = c.expand(e);
        assert!(
            c.len() - before < 4 * MAX_EXPAND_WORK,
            "{} nodes",
            c.len() - before
        );
        assert!(matches!(c.node(x), Node::Mul(_)), "kept as a product");
        let vals: Vec<(String, f64)> = c
            .free_symbols(e)
            .into_iter()
            .enumerate()
            .map(|(i, n)| (n, 0.9 + 0.01 * i as f64))
            .collect();
        let p: Vec<(&str, f64)> = vals.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        let (a, b) = (at(&c, e, &p), at(&c, x, &p));
        assert!((a - b).abs() <= 1e-12 * a.abs(), "{a} {b}");
        // Under the budget the same kind of product is distributed.
        let e = parse(&mut c, "(a + b)*(c + d)*(x + 1)").unwrap().expr;
        let x = c.expand(e);
        assert_eq!(c.children(x).len(), 8);
    }

    #[test]
    fn the_work_budget_bounds_many_medium_expansions() {
        // 200 products of 4 four-term sums: 256 terms each, 51200 in all,
        // within budget; the result is exact either way.
        let mut c = Context::new();
        let parts: Vec<String> = (0..200)
            .map(|i| format!("(x{i} + a + b + c)*(y + a + b + c)*(z + a + 1 + c)*(w + b + 2 + c)"))
            .collect();
        let e = parse(&mut c, &parts.join(" + ")).unwrap().expr;
        let x = c.expand(e);
        let vals: Vec<(String, f64)> = c
            .free_symbols(e)
            .into_iter()
            .enumerate()
            .map(|(i, n)| (n, 0.5 - 0.003 * i as f64))
            .collect();
        let p: Vec<(&str, f64)> = vals.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        let (a, b) = (at(&c, e, &p), at(&c, x, &p));
        assert!((a - b).abs() <= 1e-10 * a.abs().max(1.0), "{a} {b}");
    }
}
