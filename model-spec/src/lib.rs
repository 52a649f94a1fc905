//! The declarative vehicle spec: serde types, loading from TOML with source
//! spans, structural validation, and compiler-style diagnostics.
//!
//! Expressions stay strings here; the generator parses them and reports
//! expression errors through [`LoadedSpec::error_at`], so every diagnostic of
//! every stage names file, line and column.

mod diagnostic;
mod embedded;
mod load;
mod types;
mod validate;

pub use diagnostic::{Location, SpecError};
pub use embedded::{embedded_spec, EMBEDDED_SPECS};
pub use load::{load_file, load_str, LoadedSpec, SourceFile};
pub use types::*;
