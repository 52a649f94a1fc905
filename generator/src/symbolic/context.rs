//! The arena, the node types and the canonicalising constructors.
//!
//! Canonical form (every constructor produces it, so structurally equal
//! expressions are the same [`ExprId`]):
//! - sums and products are n-ary and flat, with at least two operands;
//! - a sum holds at most one constant (first) and no zero; like terms
//!   `c1*r + c2*r` are collected into `(c1+c2)*r`;
//! - a product holds at most one constant coefficient (first) and no 1; like
//!   bases `x^a * x^b` are collected into `x^(a+b)`; `0 * x` is `0`;
//! - a term of a sum that is a constant times a single sum is distributed
//!   into the outer sum, so `a - (b - c)` is `a - b + c` (as a factor, `2*(x+y)`
//!   stays, which keeps products associative);
//! - operands are sorted by a total structural order ([`Context::cmp_expr`]
//!   for factors, [`Context::cmp_terms`] for terms) that does not depend on
//!   the order in which nodes were created;
//! - `x^0 = 1`, `x^1 = x`, `(x^a)^n = x^(a n)` and `(a b)^n = a^n b^n` for
//!   integer `n`; constants raised to integers are folded when the result is
//!   finite and did not underflow;
//! - `sqrt(x)` is represented as `x^0.5` (printed back as `sqrt(x)`), so that
//!   the power rules above also simplify square roots;
//! - functions of constants are folded when the result is finite, and a few
//!   exact identities are applied (see [`Context::func`]).
//!
//! Constants are always finite. A fold that would overflow is left unfolded:
//! `1/0` stays `0^-1`, and a sum or product of constants that overflows keeps
//! a factor `2^1024` (itself unfoldable), so `eval` reports the overflow.

use std::cmp::Ordering;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::hash::{Hash, Hasher};

/// A handle to a node in a [`Context`] arena; equal handles mean structurally
/// equal expressions, because the arena hash-conses its nodes.
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct ExprId(u32);

impl ExprId {
    /// Position of the node in its arena, for callers that keep dense side
    /// tables indexed by node.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The elementary functions the engine knows.
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub enum Func {
    /// Sine.
    Sin,
    /// Cosine.
    Cos,
    /// Tangent.
    Tan,
    /// Arc sine, defined on [-1, 1].
    Asin,
    /// Arc cosine, defined on [-1, 1].
    Acos,
    /// Arc tangent.
    Atan,
    /// Square root; canonically stored as `x^0.5`, never as a `Func` node.
    Sqrt,
    /// Natural exponential.
    Exp,
    /// Natural logarithm, defined for positive arguments.
    Ln,
    /// Absolute value.
    Abs,
    /// `max(x, 0)`: a one-sided contact force law.
    Ramp,
    /// 1 for `x > 0`, else 0: the derivative of `ramp`.
    Heaviside,
}

impl Func {
    /// Every function, in declaration order.
    pub const ALL: [Func; 12] = [
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Asin,
        Func::Acos,
        Func::Atan,
        Func::Sqrt,
        Func::Exp,
        Func::Ln,
        Func::Abs,
        Func::Ramp,
        Func::Heaviside,
    ];

    /// The name used by the parser and the printer.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Asin => "asin",
            Func::Acos => "acos",
            Func::Atan => "atan",
            Func::Sqrt => "sqrt",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Abs => "abs",
            Func::Ramp => "ramp",
            Func::Heaviside => "heaviside",
        }
    }

    /// The function with this name, if any (exact, case-sensitive match).
    pub fn from_name(s: &str) -> Option<Func> {
        Func::ALL.iter().copied().find(|f| f.name() == s)
    }

    /// Plain `f64` semantics (NaN outside the domain, like `std`).
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Asin => x.asin(),
            Func::Acos => x.acos(),
            Func::Atan => x.atan(),
            Func::Sqrt => x.sqrt(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Abs => x.abs(),
            // NaN propagates: `x > 0` and `x <= 0` are both false for it.
            Func::Ramp => {
                if x <= 0.0 {
                    0.0
                } else {
                    x
                }
            }
            Func::Heaviside => {
                if x > 0.0 {
                    1.0
                } else if x.is_nan() {
                    x
                } else {
                    0.0
                }
            }
        }
    }

    /// Odd functions satisfy `f(-x) = -f(x)` on their whole domain.
    fn is_odd(self) -> bool {
        matches!(self, Func::Sin | Func::Tan | Func::Asin | Func::Atan)
    }

    /// Even functions satisfy `f(-x) = f(x)` on their whole domain.
    fn is_even(self) -> bool {
        matches!(self, Func::Cos | Func::Abs)
    }
}

/// One node of the expression DAG. Operands are handles into the same arena.
#[derive(Clone, PartialEq, Debug)]
pub enum Node {
    /// A finite constant; `-0.0` is normalised to `0.0`.
    Const(f64),
    /// A named quantity (parameter, coordinate, input).
    Symbol(String),
    /// An n-ary sum: at least two terms, canonical order, constant first.
    Add(Vec<ExprId>),
    /// An n-ary product: at least two factors, canonical order, coefficient first.
    Mul(Vec<ExprId>),
    /// `base ^ exponent`.
    Pow(ExprId, ExprId),
    /// A function applied to one argument.
    Func(Func, ExprId),
}

// Constants are finite and -0.0 is normalised away, so bitwise equality agrees
// with the derived `==` and the arena can hash nodes.
impl Eq for Node {}

impl Hash for Node {
    fn hash<H: Hasher>(&self, state: &mut H) {
        std::mem::discriminant(self).hash(state);
        match self {
            Node::Const(v) => v.to_bits().hash(state),
            Node::Symbol(s) => s.hash(state),
            Node::Add(xs) | Node::Mul(xs) => xs.hash(state),
            Node::Pow(a, b) => {
                a.hash(state);
                b.hash(state);
            }
            Node::Func(f, a) => {
                f.hash(state);
                a.hash(state);
            }
        }
    }
}

/// 2^-1024 (a subnormal power of two, exact), used to rescale constant folds
/// that would overflow.
const TWO_POW_M1024: f64 = f64::from_bits(1u64 << 50);

/// Largest integer exponent handled with `powi`; larger ones use `powf`.
const POWI_LIMIT: f64 = 1_073_741_824.0;

/// The arena: owns every node and hash-conses them, so equal expressions get
/// equal [`ExprId`]s.
#[derive(Debug, Clone)]
pub struct Context {
    nodes: Vec<Node>,
    index: HashMap<Node, ExprId>,
    zero: ExprId,
    one: ExprId,
}

impl Default for Context {
    fn default() -> Self {
        Self::new()
    }
}

/// Is `v` an integer small enough for exact integer-power arithmetic?
pub(crate) fn as_int_exponent(v: f64) -> Option<f64> {
    (v.fract() == 0.0 && v.abs() <= POWI_LIMIT).then_some(v)
}

impl Context {
    /// An empty arena (holding only the constants 0 and 1).
    pub fn new() -> Self {
        let mut ctx = Context {
            nodes: Vec::new(),
            index: HashMap::new(),
            zero: ExprId(0),
            one: ExprId(0),
        };
        ctx.zero = ctx.intern(Node::Const(0.0));
        ctx.one = ctx.intern(Node::Const(1.0));
        ctx
    }

    /// The node behind a handle.
    ///
    /// Panics if `e` comes from another context (a programming error; handles
    /// never come from user input).
    pub fn node(&self, e: ExprId) -> &Node {
        &self.nodes[e.index()]
    }

    /// Number of nodes in the arena (including intermediate ones).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the arena is empty; never true, since 0 and 1 are preallocated.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    fn intern(&mut self, node: Node) -> ExprId {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id = ExprId(self.nodes.len() as u32);
        self.nodes.push(node.clone());
        self.index.insert(node, id);
        id
    }

    /// The constant `v`. Callers guarantee `v` is finite (the parser rejects
    /// non-finite literals and folding never creates them).
    pub fn num(&mut self, v: f64) -> ExprId {
        debug_assert!(v.is_finite(), "non-finite constant {v}");
        // Normalise -0.0 so that 0 has a single node.
        let v = if v == 0.0 { 0.0 } else { v };
        self.intern(Node::Const(v))
    }

    /// The symbol `name`.
    pub fn symbol(&mut self, name: &str) -> ExprId {
        self.intern(Node::Symbol(name.to_string()))
    }

    /// The constant 0.
    pub fn zero(&mut self) -> ExprId {
        self.zero
    }

    /// The constant 1.
    pub fn one(&mut self) -> ExprId {
        self.one
    }

    /// The value of a constant node.
    pub fn as_const(&self, e: ExprId) -> Option<f64> {
        match self.node(e) {
            Node::Const(v) => Some(*v),
            _ => None,
        }
    }

    /// The name of a symbol node.
    pub fn as_symbol(&self, e: ExprId) -> Option<&str> {
        match self.node(e) {
            Node::Symbol(s) => Some(s),
            _ => None,
        }
    }

    /// The operands of a node, in order (empty for leaves).
    pub fn children(&self, e: ExprId) -> Vec<ExprId> {
        match self.node(e) {
            Node::Const(_) | Node::Symbol(_) => Vec::new(),
            Node::Add(xs) | Node::Mul(xs) => xs.clone(),
            Node::Pow(a, b) => vec![*a, *b],
            Node::Func(_, a) => vec![*a],
        }
    }

    // ----- order -----------------------------------------------------------

    fn rank(node: &Node) -> u8 {
        match node {
            Node::Const(_) => 0,
            Node::Symbol(_) => 1,
            Node::Pow(..) => 2,
            Node::Func(..) => 3,
            Node::Mul(_) => 4,
            Node::Add(_) => 5,
        }
    }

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
                let (ra, rb) = (Self::rank(na), Self::rank(nb));
                if ra != rb {
                    return ra.cmp(&rb);
                }
                match (na, nb) {
                    (Node::Const(x), Node::Const(y)) => x.total_cmp(y),
                    (Node::Symbol(x), Node::Symbol(y)) => x.cmp(y),
                    (Node::Func(f, x), Node::Func(g, y)) => {
                        f.cmp(g).then_with(|| self.cmp_expr(*x, *y))
                    }
                    (Node::Add(xs), Node::Add(ys)) | (Node::Mul(xs), Node::Mul(ys)) => {
                        self.cmp_slices(xs, ys)
                    }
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

    // ----- constructors ----------------------------------------------------

    /// `a + b`.
    pub fn add(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.sum(&[a, b])
    }

    /// `a - b`, stored as `a + (-1)*b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.neg(b);
        self.sum(&[a, nb])
    }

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
    fn big_factor(&mut self) -> ExprId {
        let two = self.num(2.0);
        let e = self.num(1024.0);
        // 2^1024 overflows, so `pow` keeps it as a power node.
        self.pow(two, e)
    }

    /// The sum of `terms` in canonical form (0 for no terms).
    pub fn sum(&mut self, terms: &[ExprId]) -> ExprId {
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
                        for u in self.children(s) {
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
        let mut coeffs: HashMap<ExprId, f64> = HashMap::new();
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
            Node::Mul(fs) => {
                let fs = fs.clone();
                match fs.first().and_then(|f| self.as_const(*f)) {
                    Some(c) => {
                        let rest = fs.get(1..).unwrap_or(&[]);
                        if rest.len() == 1 {
                            (c, rest[0])
                        } else {
                            // The factors of a canonical product without its
                            // coefficient are themselves canonical.
                            (c, self.intern(Node::Mul(rest.to_vec())))
                        }
                    }
                    None => (1.0, t),
                }
            }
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

    /// The product of `factors` in canonical form (1 for no factors).
    pub fn product(&mut self, factors: &[ExprId]) -> ExprId {
        self.product_depth(factors, 0)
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

    fn product_depth(&mut self, factors: &[ExprId], depth: u32) -> ExprId {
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
        let mut exps: HashMap<ExprId, Vec<ExprId>> = HashMap::new();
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
            let es = exps.get(&b).cloned().unwrap_or_default();
            let e = self.sum(&es);
            let p = self.pow(b, e);
            if let Some(folded) = self.fold_power_of_two(coeff, p) {
                // An overflow carrier 2^n absorbed back into the coefficient.
                coeff = folded;
                continue;
            }
            match self.node(p) {
                Node::Const(v) => Self::mul_coeff(&mut coeff, &mut big, *v),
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
        if again && depth < 16 {
            let c = self.num(coeff);
            out.push(c);
            return self.product_depth(&out, depth + 1);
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

    /// `a ^ b` in canonical form.
    pub fn pow(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let Some(e) = self.as_const(b) else {
            if a == self.one {
                return self.one;
            }
            return self.intern(Node::Pow(a, b));
        };
        if e == 0.0 {
            return self.one;
        }
        if e == 1.0 {
            return a;
        }
        let int = as_int_exponent(e);
        match self.node(a).clone() {
            Node::Const(c) => {
                if c == 1.0 {
                    return self.one;
                }
                if c == 0.0 && e > 0.0 {
                    return self.zero;
                }
                if c != 0.0 {
                    let folded = match int {
                        Some(n) => Some(c.powi(n as i32)),
                        // Exact square roots only, so sqrt(2) stays symbolic.
                        None if e == 0.5 && c > 0.0 => {
                            let r = c.sqrt();
                            (r * r == c).then_some(r)
                        }
                        None => None,
                    };
                    if let Some(r) = folded {
                        // Refuse overflow and underflow: both lose the value.
                        if r.is_finite() && r.is_normal() {
                            return self.num(r);
                        }
                    }
                }
                self.intern(Node::Pow(a, b))
            }
            Node::Pow(x, ea) if int.is_some() => {
                let ne = self.mul(ea, b);
                self.pow(x, ne)
            }
            Node::Mul(fs) if int.is_some() => {
                let ps: Vec<ExprId> = fs.iter().map(|f| self.pow(*f, b)).collect();
                self.product(&ps)
            }
            _ => self.intern(Node::Pow(a, b)),
        }
    }

    /// `f(a)` in canonical form. Besides folding constants (only when the
    /// result is finite, so `asin(2)` stays symbolic and `eval` reports the
    /// domain error), these exact identities are applied, each valid
    /// wherever its left side is defined:
    /// - `sqrt(x) = x^0.5`;
    /// - odd `f` (sin, tan, asin, atan): `f(-c*r) = -f(c*r)`; even `f`
    ///   (cos, abs): `f(-c*r) = f(c*r)`, for a negative coefficient;
    /// - `sin(2 atan u) = 2u/(1+u^2)`, `cos(2 atan u) = (1-u^2)/(1+u^2)`;
    /// - `sin(atan u) = u/sqrt(1+u^2)`, `cos(atan u) = 1/sqrt(1+u^2)`,
    ///   `tan(atan u) = u`;
    /// - `sin(asin x) = x`, `cos(acos x) = x`, `exp(ln x) = x`,
    ///   `ln(exp x) = x`, `abs(abs x) = abs x`, `ramp(ramp x) = ramp x`.
    pub fn func(&mut self, f: Func, a: ExprId) -> ExprId {
        if f == Func::Sqrt {
            let half = self.num(0.5);
            return self.pow(a, half);
        }
        if let Some(c) = self.as_const(a) {
            let r = f.apply(c);
            if r.is_finite() {
                return self.num(r);
            }
            return self.intern(Node::Func(f, a));
        }
        // Sign symmetry: make the argument's coefficient positive.
        if f.is_odd() || f.is_even() {
            if let Node::Mul(fs) = self.node(a) {
                if let Some(c) = fs.first().and_then(|x| self.as_const(*x)) {
                    if c < 0.0 {
                        let pos = self.neg(a);
                        let inner = self.func(f, pos);
                        return if f.is_odd() { self.neg(inner) } else { inner };
                    }
                }
            }
        }
        let arg = self.node(a).clone();
        match (f, &arg) {
            (Func::Sin | Func::Cos, Node::Mul(fs)) if fs.len() == 2 => {
                if let (Some(2.0), Node::Func(Func::Atan, u)) =
                    (self.as_const(fs[0]), self.node(fs[1]).clone())
                {
                    // With u = tan(t): sin 2t = 2u/(1+u^2), cos 2t = (1-u^2)/(1+u^2).
                    let u2 = self.powi(u, 2);
                    let one = self.one;
                    let den = self.add(one, u2);
                    let num = if f == Func::Sin {
                        let two = self.num(2.0);
                        self.mul(two, u)
                    } else {
                        self.sub(one, u2)
                    };
                    return self.div(num, den);
                }
            }
            (Func::Sin | Func::Cos | Func::Tan, Node::Func(Func::Atan, u)) => {
                let u = *u;
                if f == Func::Tan {
                    return u;
                }
                let u2 = self.powi(u, 2);
                let one = self.one;
                let s = self.add(one, u2);
                let m_half = self.num(-0.5);
                let inv_sqrt = self.pow(s, m_half);
                return if f == Func::Sin {
                    self.mul(u, inv_sqrt)
                } else {
                    inv_sqrt
                };
            }
            (Func::Sin, Node::Func(Func::Asin, x))
            | (Func::Cos, Node::Func(Func::Acos, x))
            | (Func::Exp, Node::Func(Func::Ln, x))
            | (Func::Ln, Node::Func(Func::Exp, x)) => return *x,
            (Func::Abs, Node::Func(Func::Abs, _)) | (Func::Ramp, Node::Func(Func::Ramp, _)) => {
                return a
            }
            _ => {}
        }
        self.intern(Node::Func(f, a))
    }

    /// Rebuild node `e` with new operands through the canonical constructors.
    pub(crate) fn rebuild(&mut self, e: ExprId, kids: &[ExprId]) -> ExprId {
        match self.node(e).clone() {
            Node::Const(_) | Node::Symbol(_) => e,
            Node::Add(_) => self.sum(kids),
            Node::Mul(_) => self.product(kids),
            Node::Pow(..) => match kids {
                [a, b] => self.pow(*a, *b),
                _ => e,
            },
            Node::Func(f, _) => match kids {
                [a] => self.func(f, *a),
                _ => e,
            },
        }
    }

    /// Replace every occurrence of each key of `map` in `e` by its value,
    /// rebuilding canonically. Memoised per call.
    pub fn substitute(&mut self, e: ExprId, map: &BTreeMap<ExprId, ExprId>) -> ExprId {
        let mut memo = HashMap::new();
        self.substitute_memo(e, map, &mut memo)
    }

    fn substitute_memo(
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
        let kids = self.children(e);
        let r = if kids.is_empty() {
            e
        } else {
            let new: Vec<ExprId> = kids
                .iter()
                .map(|k| self.substitute_memo(*k, map, memo))
                .collect();
            if new == kids {
                e
            } else {
                self.rebuild(e, &new)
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

    /// Whether `symbol` occurs in `e`.
    pub fn depends_on(&self, e: ExprId, symbol: ExprId) -> bool {
        let mut seen = vec![false; self.len()];
        let mut stack = vec![e];
        while let Some(n) = stack.pop() {
            if n == symbol {
                return true;
            }
            if std::mem::replace(&mut seen[n.index()], true) {
                continue;
            }
            stack.extend(self.children(n));
        }
        false
    }

    /// Every node reachable from `roots`, each once, children before
    /// parents; deterministic (depth-first, operands in order).
    pub fn topo_order(&self, roots: &[ExprId]) -> Vec<ExprId> {
        let mut seen = vec![false; self.len()];
        let mut out = Vec::new();
        for &r in roots {
            if seen[r.index()] {
                continue;
            }
            seen[r.index()] = true;
            // (node, its operands, next operand to visit)
            let mut stack: Vec<(ExprId, Vec<ExprId>, usize)> = vec![(r, self.children(r), 0)];
            while let Some((n, kids, i)) = stack.last_mut() {
                if let Some(&k) = kids.get(*i) {
                    *i += 1;
                    if !seen[k.index()] {
                        seen[k.index()] = true;
                        let kk = self.children(k);
                        stack.push((k, kk, 0));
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

    fn pc(ctx: &mut Context, s: &str) -> Option<f64> {
        let e = p(ctx, s);
        ctx.as_const(e)
    }

    fn env_xyz(name: &str, x: f64, y: f64, z: f64) -> Option<f64> {
        match name {
            "x" | "u" => Some(x),
            "y" => Some(y),
            "z" => Some(z),
            _ => None,
        }
    }

    #[test]
    fn commuted_products_cancel() {
        let mut c = Context::new();
        let e = p(&mut c, "a*b + b*a - 2*a*b");
        assert_eq!(e, c.zero());
    }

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
    fn constants_fold() {
        let mut c = Context::new();
        assert_eq!(pc(&mut c, "2 + 3*4"), Some(14.0));
        assert_eq!(pc(&mut c, "2^10"), Some(1024.0));
        assert_eq!(pc(&mut c, "2^-1"), Some(0.5));
        assert_eq!(pc(&mut c, "(-2)^3"), Some(-8.0));
        assert_eq!(pc(&mut c, "abs(-3)"), Some(3.0));
        assert_eq!(pc(&mut c, "ramp(-3) + heaviside(2)"), Some(1.0));
        let m0 = c.num(-0.0);
        assert_eq!(m0, c.zero());
    }

    #[test]
    fn division_by_zero_stays_unfolded() {
        let mut c = Context::new();
        let e = p(&mut c, "1/0");
        let zero = c.zero();
        let m1 = c.num(-1.0);
        assert_eq!(c.node(e), &Node::Pow(zero, m1));
        assert_eq!(
            c.eval(e, &|_| None),
            Err(crate::symbolic::EvalError::DivisionByZero)
        );
    }

    #[test]
    fn overflowing_folds_stay_finite_and_eval_reports_them() {
        let mut c = Context::new();
        for s in ["1e300*1e300", "1e308 + 1e308", "10^400", "exp(1000)"] {
            let e = p(&mut c, s);
            assert_eq!(c.as_const(e), None, "{s}");
            assert_eq!(
                c.eval(e, &|_| None),
                Err(crate::symbolic::EvalError::NonFinite),
                "{s}"
            );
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
    fn like_terms_and_bases_collect() {
        let mut c = Context::new();
        let five_x = p(&mut c, "5*x");
        assert_eq!(p(&mut c, "2*x + 3*x"), five_x);
        assert_eq!(p(&mut c, "x - x"), c.zero());
        let x5 = p(&mut c, "x^5");
        assert_eq!(p(&mut c, "x^2*x^3"), x5);
        assert_eq!(p(&mut c, "x*x^-1"), c.one());
        let xab = p(&mut c, "x^(a+b)");
        assert_eq!(p(&mut c, "x^a*x^b"), xab);
        let e = p(&mut c, "2*x*y + 3*y*x");
        assert_eq!(c.display(e), "5*x*y");
        let e = p(&mut c, "2*(x + y) + 3*(y + x)");
        assert_eq!(c.display(e), "5*x + 5*y");
        let e = p(&mut c, "z*(x + y) + 3*(y + x)*z");
        assert_eq!(c.display(e), "4*z*(x + y)");
        let e = p(&mut c, "3*(x + y)*z");
        let f = p(&mut c, "z*(3*(x + y))");
        assert_eq!(e, f);
        let e = p(&mut c, "a - (b - c)");
        assert_eq!(c.display(e), "a - b + c");
    }

    #[test]
    fn power_rules() {
        let mut c = Context::new();
        let x6 = p(&mut c, "x^6");
        assert_eq!(p(&mut c, "(x^2)^3"), x6);
        let x2y2 = p(&mut c, "x^2*y^2");
        assert_eq!(p(&mut c, "(x*y)^2"), x2y2);
        let e = p(&mut c, "(2*x)^3");
        assert_eq!(c.display(e), "8*x^3");
        // Not valid for non-integer outer exponents: (x^2)^0.5 = |x|.
        let e = p(&mut c, "(x^2)^0.5");
        assert!(matches!(c.node(e), Node::Pow(b, _) if matches!(c.node(*b), Node::Pow(..))));
        let x = c.symbol("x");
        assert_eq!(p(&mut c, "sqrt(x)^2"), x);
        assert_eq!(p(&mut c, "sqrt(x)*sqrt(x)"), x);
    }

    #[test]
    fn sqrt_is_a_half_power() {
        let mut c = Context::new();
        let x = c.symbol("x");
        let s = c.func(Func::Sqrt, x);
        let half = c.num(0.5);
        assert_eq!(c.node(s), &Node::Pow(x, half));
        assert_eq!(pc(&mut c, "sqrt(4)"), Some(2.0));
        assert_eq!(pc(&mut c, "sqrt(2)"), None);
        assert_eq!(pc(&mut c, "sqrt(2)*sqrt(2)"), Some(2.0));
    }

    #[test]
    fn functions_of_constants_fold_only_when_finite() {
        let mut c = Context::new();
        assert_eq!(pc(&mut c, "sin(0) + cos(0)"), Some(1.0));
        assert_eq!(pc(&mut c, "ln(1)"), Some(0.0));
        let e = p(&mut c, "asin(2)");
        assert!(matches!(c.node(e), Node::Func(Func::Asin, _)));
        let e = p(&mut c, "ln(0)");
        assert!(matches!(c.node(e), Node::Func(Func::Ln, _)));
    }

    /// Check a rewrite rule: the canonical form of `src` must agree with a
    /// direct evaluation `f` of the unrewritten expression at many points.
    fn check_rule(src: &str, f: impl Fn(f64) -> f64, expect_no: Option<Func>) {
        let mut c = Context::new();
        let e = p(&mut c, src);
        if let Some(func) = expect_no {
            let has = c
                .topo_order(&[e])
                .iter()
                .any(|n| matches!(c.node(*n), Node::Func(g, _) if *g == func));
            assert!(!has, "{src} was not rewritten: {}", c.display(e));
        }
        let mut checked = 0;
        for i in 0..400 {
            let u = -5.0 + 10.0 * (i as f64) / 399.0 + 1e-3;
            let want = f(u);
            if !want.is_finite() {
                continue;
            }
            let got = c.eval(e, &|n| env_xyz(n, u, 0.0, 0.0)).unwrap();
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "{src} at {u}: {got} vs {want}"
            );
            checked += 1;
        }
        assert!(checked > 50, "{src}: too few points in the domain");
    }

    #[test]
    fn rule_sin_two_atan() {
        check_rule(
            "sin(2*atan(u))",
            |u| (2.0 * u.atan()).sin(),
            Some(Func::Sin),
        );
        check_rule(
            "2.5*sin(2*atan(u/3))",
            |u| 2.5 * (2.0 * (u / 3.0).atan()).sin(),
            Some(Func::Sin),
        );
        let mut c = Context::new();
        let e = p(&mut c, "sin(2*atan(u))");
        assert_eq!(c.display(e), "2*u/(u^2 + 1)");
    }

    #[test]
    fn rule_cos_two_atan() {
        check_rule(
            "cos(2*atan(u))",
            |u| (2.0 * u.atan()).cos(),
            Some(Func::Cos),
        );
        check_rule(
            "cos(-2*atan(u))",
            |u| (-2.0 * u.atan()).cos(),
            Some(Func::Cos),
        );
    }

    #[test]
    fn rules_of_atan() {
        check_rule("tan(atan(u))", |u| u.atan().tan(), Some(Func::Tan));
        check_rule("sin(atan(u))", |u| u.atan().sin(), Some(Func::Sin));
        check_rule("cos(atan(u))", |u| u.atan().cos(), Some(Func::Cos));
        check_rule(
            "sin(-2*atan(u))",
            |u| (-2.0 * u.atan()).sin(),
            Some(Func::Sin),
        );
    }

    #[test]
    fn rules_of_inverses() {
        check_rule(
            "sin(asin(u/5))",
            |u| (u / 5.0).asin().sin(),
            Some(Func::Sin),
        );
        check_rule(
            "cos(acos(u/5))",
            |u| (u / 5.0).acos().cos(),
            Some(Func::Cos),
        );
        check_rule("exp(ln(u))", |u| u.ln().exp(), Some(Func::Exp));
        check_rule("ln(exp(u))", |u| u.exp().ln(), Some(Func::Ln));
        check_rule("abs(abs(u))", |u| u.abs().abs(), None);
        check_rule("ramp(ramp(u - 1))", |u| (u - 1.0).max(0.0), None);
    }

    #[test]
    fn rules_of_symmetry() {
        check_rule("sin(-u) + sin(u)", |_| 0.0, Some(Func::Sin));
        check_rule("cos(-3*u) - cos(3*u)", |_| 0.0, Some(Func::Cos));
        check_rule("tan(-u/3)", |u| (-u / 3.0).tan(), None);
        check_rule("atan(-2*u)", |u| (-2.0 * u).atan(), None);
        check_rule("abs(-u)", |u| u.abs(), None);
        check_rule("asin(-u/5)", |u| (-u / 5.0).asin(), None);
        let mut c = Context::new();
        let e = p(&mut c, "sin(-x)");
        assert_eq!(c.display(e), "-sin(x)");
    }

    #[test]
    fn accessors() {
        let mut c = Context::new();
        let e = p(&mut c, "x^2 + sin(y)");
        let x = c.symbol("x");
        let y = c.symbol("y");
        let z = c.symbol("z");
        assert_eq!(c.as_symbol(x), Some("x"));
        assert_eq!(c.as_const(x), None);
        assert_eq!(c.children(e).len(), 2);
        assert!(c.children(x).is_empty());
        assert!(c.depends_on(e, y));
        assert!(!c.depends_on(e, z));
        let names: Vec<String> = c.free_symbols(e).into_iter().collect();
        assert_eq!(names, ["x", "y"]);
        assert_eq!(Func::from_name("heaviside"), Some(Func::Heaviside));
        assert_eq!(Func::from_name("Sin"), None);
        for f in Func::ALL {
            assert_eq!(Func::from_name(f.name()), Some(f));
        }
        assert_eq!(Func::Ramp.apply(-2.0), 0.0);
        assert_eq!(Func::Ramp.apply(2.0), 2.0);
        assert_eq!(Func::Heaviside.apply(0.0), 0.0);
        assert_eq!(Func::Heaviside.apply(1e-9), 1.0);
    }

    #[test]
    fn topo_order_puts_children_first_once() {
        let mut c = Context::new();
        let e1 = p(&mut c, "sin(x + y)*(x + y)");
        let e2 = p(&mut c, "x + y + 1");
        let order = c.topo_order(&[e1, e2]);
        let mut pos = HashMap::new();
        for (i, n) in order.iter().enumerate() {
            assert!(pos.insert(*n, i).is_none(), "node twice");
        }
        for n in &order {
            for k in c.children(*n) {
                assert!(pos[&k] < pos[n]);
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
}
