//! The checked-in generated Rust of the shipped specs. Every module here is
//! written by `cargo run -- generate`; a test fails when one is stale.

#[rustfmt::skip]
pub mod paper;
#[rustfmt::skip]
pub mod paper_rigid;
#[rustfmt::skip]
pub mod suspended;
#[rustfmt::skip]
pub mod full_vehicle;
