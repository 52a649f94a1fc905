//! A small symbolic engine: a hash-consed expression DAG in canonical form.
//!
//! Every expression lives in a [`Context`] arena and is named by an
//! [`ExprId`]; structurally equal expressions are the same node. Constructors
//! canonicalise as they build (n-ary sums and products, sorted by a total
//! structural order, constants folded, like terms and like powers collected),
//! so `a*b + b*a - 2*a*b` is the constant 0 and equal expressions compare equal
//! in the usual cases. Nothing depends on hash-map iteration order.
//!
//! Canonical form (every constructor produces it):
//! - sums and products are n-ary and flat, with at least two operands;
//! - a sum holds at most one constant (first) and no zero; like terms
//!   `c1*r + c2*r` are collected into `(c1+c2)*r`;
//! - a product holds at most one constant coefficient (first) and no 1; like
//!   bases `x^a * x^b` are collected into `x^(a+b)`; `0 * x` is `0`;
//! - a term of a sum that is a constant times a single sum is distributed
//!   into the outer sum, so `a - (b - c)` is `a - b + c` (as a factor,
//!   `2*(x+y)` stays, which keeps products associative);
//! - operands are sorted by a total structural order ([`Context::cmp_expr`]
//!   for factors, [`Context::cmp_terms`] for terms) that compares symbols by
//!   name and does not depend on the order in which nodes were created;
//! - `x^0 = 1`, `x^1 = x`, `(x^a)^n = x^(a n)` and `(a b)^n = a^n b^n` for
//!   integer `n`; constants raised to integers are folded when the result is
//!   finite and did not underflow;
//! - `sqrt(x)` is represented as `x^0.5` (printed back as `sqrt(x)`), so that
//!   the power rules above also simplify square roots;
//! - functions of constants are folded when the result is finite, and a few
//!   exact identities are applied (see [`Context::func`]);
//! - an undefined constant operation (`0/0`, `ln(0)`, `asin(2)`,
//!   `sqrt(-1)`, `0^-1`, ...) is [`Node::Undefined`], which absorbs every
//!   operation: `0 * (1/0)` and `ln(0) - ln(0)` are undefined, never 0.
//!
//! Constants are always finite. A fold that would overflow is left unfolded
//! and a sum or product of constants that overflows keeps a factor `2^1024`
//! (itself unfoldable), so `eval` reports the overflow.
//!
//! Modules, one job each: `node` (types), `arena` (storage, hash-consing,
//! symbol table), `order`, `sum`, `product`, `power` (powers and functions),
//! `traverse` (topological order, substitution), `eval`, `expand`, `diff`,
//! `taylor`, `cse`, `parse`, `print`.

mod arena;
mod cse;
mod diff;
mod eval;
mod expand;
mod node;
mod order;
mod parse;
mod power;
mod print;
mod product;
mod scratch;
mod sum;
mod taylor;
mod traverse;

#[cfg(test)]
mod proptests;

pub use arena::Context;
pub use cse::{cse, CsePlan};
pub use eval::EvalError;
pub use expand::{MAX_EXPANDED_TERMS, MAX_EXPAND_WORK};
pub use node::{ExprId, Func, Node, SymbolId, Undefined};
pub use parse::{parse, ParseError, Parsed};
