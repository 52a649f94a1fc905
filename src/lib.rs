//! The `monorail` command-line tool: generation, equations, linear analysis,
//! simulation and the paper's study, over any vehicle spec.

pub mod commands;
pub mod spec_arg;
