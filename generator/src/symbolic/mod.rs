//! A small symbolic engine: a hash-consed expression DAG in canonical form.
//!
//! Every expression lives in a [`Context`] arena and is named by an
//! [`ExprId`]; structurally equal expressions are the same node. Constructors
//! canonicalise as they build (n-ary sums and products, sorted by a total
//! structural order, constants folded, like terms and like powers collected),
//! so `a*b + b*a - 2*a*b` is the constant 0 and equal expressions compare equal
//! in the usual cases. Nothing depends on hash-map iteration order.

mod context;
mod cse;
mod diff;
mod eval;
mod expand;
mod parse;
mod print;
mod taylor;

#[cfg(test)]
mod proptests;

pub use context::{Context, ExprId, Func, Node};
pub use cse::{cse, CsePlan};
pub use eval::EvalError;
pub use parse::{parse, ParseError, Parsed};
