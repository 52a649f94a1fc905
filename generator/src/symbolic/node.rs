//! The node types of the expression DAG: handles, symbols, functions and the
//! absorbing `Undefined` value.

use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};

/// A handle to a node in a [`Context`](super::Context) arena; equal handles
/// mean structurally equal expressions, because the arena hash-conses its
/// nodes.
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct ExprId(pub(super) u32);

impl ExprId {
    /// Position of the node in its arena, for callers that keep dense side
    /// tables indexed by node.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A dense handle to an interned symbol name: ids run from 0 to
/// [`Context::symbol_count`](super::Context::symbol_count), in order of
/// first use, so values can be kept in a plain slice indexed by id.
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct SymbolId(pub(super) u32);

impl SymbolId {
    /// Position of the symbol in its context's symbol table.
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

    /// Whether `x` lies outside the function's real domain (asin/acos
    /// outside [-1, 1], sqrt of a negative number, ln of a non-positive one).
    pub fn outside_domain(self, x: f64) -> bool {
        match self {
            Func::Asin | Func::Acos => !(-1.0..=1.0).contains(&x),
            Func::Sqrt => x < 0.0,
            Func::Ln => x <= 0.0,
            _ => false,
        }
    }

    /// Odd functions satisfy `f(-x) = -f(x)` on their whole domain.
    pub(super) fn is_odd(self) -> bool {
        matches!(self, Func::Sin | Func::Tan | Func::Asin | Func::Atan)
    }

    /// Even functions satisfy `f(-x) = f(x)` on their whole domain.
    pub(super) fn is_even(self) -> bool {
        matches!(self, Func::Cos | Func::Abs)
    }
}

/// Why a constant operation has no value. Carried by [`Node::Undefined`],
/// which absorbs every operation applied to it, so an undefined constant can
/// never be simplified away (`0 * (1/0)` stays undefined).
#[derive(Copy, Clone, PartialEq, Debug)]
pub enum Undefined {
    /// Zero raised to a negative power: `1/0`, `0/0`, `0^-0.5`.
    DivisionByZero,
    /// A function of a constant outside its domain: `ln(0)`, `asin(2)`,
    /// `sqrt(-1)` (also `(-1)^1.5`, a power of a square root).
    Domain {
        /// The function.
        func: Func,
        /// The constant argument (always finite).
        arg: f64,
    },
    /// A negative constant raised to a non-integer power that is not a
    /// multiple of 1/2, such as `(-8)^(1/3)` (no real value with `powf`).
    NegativeBase {
        /// The negative base.
        base: f64,
        /// The exponent.
        exponent: f64,
    },
}

impl Undefined {
    /// A total order, so that the choice among several undefined operands
    /// does not depend on the order they were given in.
    pub(super) fn total_cmp(&self, other: &Undefined) -> Ordering {
        fn key(u: &Undefined) -> (u8, Option<Func>, f64, f64) {
            match *u {
                Undefined::DivisionByZero => (0, None, 0.0, 0.0),
                Undefined::Domain { func, arg } => (1, Some(func), arg, 0.0),
                Undefined::NegativeBase { base, exponent } => (2, None, base, exponent),
            }
        }
        let (a, b) = (key(self), key(other));
        a.0.cmp(&b.0)
            .then(a.1.cmp(&b.1))
            .then(a.2.total_cmp(&b.2))
            .then(a.3.total_cmp(&b.3))
    }
}

impl fmt::Display for Undefined {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Undefined::DivisionByZero => {
                write!(f, "division by zero (zero raised to a negative power)")
            }
            Undefined::Domain { func, arg } => {
                let why = match func {
                    Func::Asin | Func::Acos => "its argument must lie in [-1, 1]",
                    Func::Sqrt => "its argument must be non-negative",
                    Func::Ln => "its argument must be positive",
                    _ => "its argument is outside its domain",
                };
                write!(f, "{} of {arg} is undefined ({why})", func.name())
            }
            Undefined::NegativeBase { base, exponent } => write!(
                f,
                "{base} raised to the power {exponent} is undefined (a negative number raised to a non-integer power)"
            ),
        }
    }
}

/// One node of the expression DAG. Operands are handles into the same arena.
#[derive(Clone, PartialEq, Debug)]
pub enum Node {
    /// A finite constant; `-0.0` is normalised to `0.0`.
    Const(f64),
    /// A named quantity (parameter, coordinate, input); the name is in the
    /// context's symbol table ([`Context::symbol_name`](super::Context::symbol_name)).
    Symbol(SymbolId),
    /// An n-ary sum: at least two terms, canonical order, constant first.
    Add(Vec<ExprId>),
    /// An n-ary product: at least two factors, canonical order, coefficient first.
    Mul(Vec<ExprId>),
    /// `base ^ exponent`.
    Pow(ExprId, ExprId),
    /// A function applied to one argument.
    Func(Func, ExprId),
    /// The result of an undefined constant operation. It absorbs every
    /// operation (so it is never an operand of another node): a whole
    /// expression is either undefined or contains no undefined part.
    Undefined(Undefined),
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
            Node::Undefined(u) => match *u {
                Undefined::DivisionByZero => 0u8.hash(state),
                Undefined::Domain { func, arg } => {
                    func.hash(state);
                    arg.to_bits().hash(state);
                }
                Undefined::NegativeBase { base, exponent } => {
                    base.to_bits().hash(state);
                    exponent.to_bits().hash(state);
                }
            },
        }
    }
}
