//! `monorail study`: the paper's section 5 for any spec, computed by
//! [`crate::study`] and written as a report with figures and data.

use super::CommandError;
use crate::session::Session;
use crate::study::{compute, StudyOptions, StudyOutcome};
use std::path::Path;

/// Runs the command: computes the study with the paper's settings and writes
/// the report, figures and data into `out`, saying on standard error which
/// existing files it replaced.
pub fn run(
    spec: Option<&str>,
    overrides: &[String],
    out: &Path,
) -> Result<StudyOutcome, CommandError> {
    let session = Session::open(spec, overrides)?;
    let data = compute(&session, &StudyOptions::default())?;
    let outcome = crate::study::report::write(&data, out)?;
    if !outcome.replaced.is_empty() {
        eprintln!(
            "replaced {} existing file(s) in {}: {}",
            outcome.replaced.len(),
            out.display(),
            outcome.replaced.join(", ")
        );
    }
    Ok(outcome)
}
