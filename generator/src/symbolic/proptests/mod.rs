//! Property tests of the symbolic engine, all over the one random-expression
//! strategy of [`strategy`].

mod engine;
mod families;
mod pipeline;
mod strategy;
