//! The product canonicaliser: flattening, collection of like bases
//! (`x^a * x^b = x^(a+b)`), coefficient folding with an exact carrier for
//! overflow, and sorting.

use rustc_hash::FxHashMap as HashMap;

use super::arena::{as_int_exponent, Context};
use super::node::{ExprId, Node};

/// 2^-1024 (a subnormal power of two, exact), used to rescale constant folds
/// that would overflow.
pub(super) const TWO_POW_M1024: f64 = f64::from_bits(1u64 << 50);

/// How many times a product is re-canonicalised when merging powers creates
/// new factors (as in `(x*y)^2 * x`); each round is O(n log n).
const MAX_ROUNDS: u32 = 16;

impl Context {
    /// `a * b`.
    pub fn mul(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.product(&[a, b])
    }

    /// `a / b`, stored as `a * b^-1`.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let inv = self.powi(b, -1);
        self.product(&[a, inv])
    }

    /// `-a`, stored as `(-1)*a`.
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        let m1 = self.num(-1.0);
        self.product(&[m1, a])
    }

    /// `a ^ n` for an integer `n`.
    pub fn powi(&mut self, a: ExprId, n: i64) -> ExprId {
        let e = self.num(n as f64);
        self.pow(a, e)
    }

    /// The unfoldable constant `2^1024` that carries overflowing folds.
    pub(super) fn big_factor(&mut self) -> ExprId {
        let two = self.num(2.0);
        let e = self.num(1024.0);
        // 2^1024 overflows, so `pow` keeps it as a power node.
        self.pow(two, e)
    }

    /// The product of `factors` in canonical form (1 for no factors;
    /// undefined if any factor is, even when another factor is 0).
    pub fn product(&mut self, factors: &[ExprId]) -> ExprId {
        if let Some(u) = self.first_undefined(factors) {
            return u;
        }
        self.product_rounds(factors, 0)
    }

    fn mul_coeff(coeff: &mut f64, big: &mut u32, v: f64) {
        let p = *coeff * v;
        if p.is_finite() {
            *coeff = p;
        } else {
            // Rescale the larger operand by 2^-1024 (exact for it) and
            // remember one factor 2^1024.
            *coeff = if coeff.abs() >= v.abs() {
                (*coeff * TWO_POW_M1024) * v
            } else {
                (v * TWO_POW_M1024) * *coeff
            };
            *big += 1;
        }
    }

    /// `coeff * 2^n` when `p` is an unfolded `2^n` (integer `n`) and the
    /// product is a normal finite number; scaling by powers of two is exact.
    fn fold_power_of_two(&self, coeff: f64, p: ExprId) -> Option<f64> {
        let Node::Pow(b, e) = self.node(p) else {
            return None;
        };
        if self.as_const(*b) != Some(2.0) {
            return None;
        }
        let n = self.as_const(*e).and_then(as_int_exponent)?;
        let h = (n / 2.0).trunc();
        let r = coeff * 2f64.powi(h as i32) * 2f64.powi((n - h) as i32);
        (r.is_finite() && r.is_normal()).then_some(r)
    }

    fn product_rounds(&mut self, factors: &[ExprId], round: u32) -> ExprId {
        let mut flat = Vec::with_capacity(factors.len());
        for &f in factors {
            match self.node(f) {
                Node::Mul(fs) => flat.extend(fs.iter().copied()),
                _ => flat.push(f),
            }
        }
        let mut coeff = 1.0;
        let mut big = 0u32;
        let mut bases: Vec<ExprId> = Vec::new();
        let mut exps: HashMap<ExprId, Vec<ExprId>> = HashMap::default();
        let one = self.one;
        let mut push = |b: ExprId, e: ExprId, bases: &mut Vec<ExprId>| {
            let entry = exps.entry(b).or_default();
            if entry.is_empty() {
                bases.push(b);
            }
            entry.push(e);
        };
        for f in flat {
            match self.node(f) {
                Node::Const(v) => Self::mul_coeff(&mut coeff, &mut big, *v),
                Node::Pow(b, e) => push(*b, *e, &mut bases),
                _ => push(f, one, &mut bases),
            }
        }
        if coeff == 0.0 {
            return self.zero;
        }
        let mut out = Vec::with_capacity(bases.len() + 1);
        let mut again = false;
        for b in bases {
            let es = exps.remove(&b).unwrap_or_default();
            let e = self.sum(&es);
            let p = self.pow(b, e);
            if let Some(folded) = self.fold_power_of_two(coeff, p) {
                // An overflow carrier 2^n absorbed back into the coefficient.
                coeff = folded;
                continue;
            }
            match self.node(p) {
                Node::Const(v) => Self::mul_coeff(&mut coeff, &mut big, *v),
                // Merged exponents can make a constant power undefined
                // (`0^x * 0^(-1-x)`); it absorbs the whole product.
                Node::Undefined(_) => return p,
                Node::Mul(_) => {
                    again = true;
                    out.push(p);
                }
                Node::Pow(b2, _) => {
                    again |= *b2 != b;
                    out.push(p);
                }
                _ => {
                    again |= p != b;
                    out.push(p);
                }
            }
        }
        if coeff == 0.0 {
            return self.zero;
        }
        for _ in 0..big {
            let bf = self.big_factor();
            out.push(bf);
            again = true;
        }
        if again && round < MAX_ROUNDS {
            let c = self.num(coeff);
            out.push(c);
            return self.product_rounds(&out, round + 1);
        }
        out.sort_by(|a, b| self.cmp_expr(*a, *b));
        if coeff != 1.0 {
            let c = self.num(coeff);
            out.insert(0, c);
        }
        match out.len() {
            0 => self.one,
            1 => out[0],
            _ => self.intern(Node::Mul(out)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::{parse, EvalError, Undefined};

    fn p(ctx: &mut Context, s: &str) -> ExprId {
        parse(ctx, s).unwrap().expr
    }

    #[test]
    fn identities_drop_and_collapse() {
        let mut c = Context::new();
        let x = c.symbol("x");
        assert_eq!(p(&mut c, "x + 0"), x);
        assert_eq!(p(&mut c, "1*x"), x);
        assert_eq!(p(&mut c, "0*x"), c.zero());
        assert_eq!(p(&mut c, "x^1"), x);
        assert_eq!(p(&mut c, "x^0"), c.one());
        assert_eq!(p(&mut c, "1^x"), c.one());
        assert_eq!(c.sum(&[x]), x);
        assert_eq!(c.sum(&[]), c.zero());
        assert_eq!(c.product(&[]), c.one());
        assert_eq!(c.product(&[x]), x);
    }

    #[test]
    fn like_bases_collect() {
        let mut c = Context::new();
        let x5 = p(&mut c, "x^5");
        assert_eq!(p(&mut c, "x^2*x^3"), x5);
        assert_eq!(p(&mut c, "x*x^-1"), c.one());
        let xab = p(&mut c, "x^(a+b)");
        assert_eq!(p(&mut c, "x^a*x^b"), xab);
        let e = p(&mut c, "3*(x + y)*z");
        let f = p(&mut c, "z*(3*(x + y))");
        assert_eq!(e, f);
    }

    #[test]
    fn overflowing_folds_stay_finite_and_eval_reports_them() {
        let mut c = Context::new();
        for s in ["1e300*1e300", "1e308 + 1e308", "10^400", "exp(1000)"] {
            let e = p(&mut c, s);
            assert_eq!(c.as_const(e), None, "{s}");
            assert_eq!(c.eval(e, &|_| None), Err(EvalError::NonFinite), "{s}");
        }
        // Underflow is refused too.
        let e = p(&mut c, "10^-400");
        assert_eq!(c.as_const(e), None);
        // The carried factor still simplifies exactly.
        let e = p(&mut c, "1e300*1e300/1e300");
        let v = c.eval(e, &|_| None).unwrap();
        assert!((v / 1e300 - 1.0).abs() < 1e-15, "{v}");
        assert_eq!(c.as_const(e), Some(v));
    }

    #[test]
    fn a_large_product_is_built_in_one_pass() {
        let n = 100_000;
        let mut c = Context::new();
        let xs: Vec<ExprId> = (0..n).map(|i| c.symbol(&format!("x{i}"))).collect();
        let e = c.product(&xs);
        assert_eq!(c.children(e).len(), n);
        // Like bases: y^1 * y^2 * ... collected into one power.
        let y = c.symbol("y");
        let ys: Vec<ExprId> = (1..=1000).map(|k| c.powi(y, k)).collect();
        let e = c.product(&ys);
        assert_eq!(c.display(e), "y^500500");
        // 0 does not absorb an undefined factor: the reverse holds.
        let zero = c.zero();
        let u = c.undefined(Undefined::DivisionByZero);
        assert_eq!(c.product(&[zero, u]), u);
        let mut all = xs.clone();
        all.push(zero);
        assert_eq!(c.product(&all), zero);
    }
}
