//! Rendering of analysis results: number formatting, CSV, Markdown, SVG
//! figures, and the paper's qualitative findings computed from the data.

pub mod csv;
pub mod findings;
pub mod format;
pub mod markdown;
pub mod plot;
pub mod study;

use crate::commands::CommandError;
use std::path::Path;

/// Writes `contents` to `path`, naming the path in the error.
pub fn write_file(path: &Path, contents: &str) -> Result<(), CommandError> {
    std::fs::write(path, contents).map_err(|source| CommandError::Io {
        path: path.display().to_string(),
        source,
    })
}
