//! `monorail locus`: the root locus of model 1 over a speed range (paper
//! Figs. 6 and 7) with the `Vx -> inf` limit of eq. (13), as a text table,
//! CSV or JSON ([`crate::report::output::LocusOut`]).

use super::CommandError;
use crate::analysis::{locus_analysis, speed_grid, LocusAnalysis};
use crate::report::format::{complex, sig};
use crate::report::output::{to_json, LocusOut};
use crate::report::{csv, write_file_noting};
use crate::session::Session;
use runtime::CoordinateInfo;
use std::fmt::Write as _;
use std::path::Path;

/// The speed range of a sweep (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedRange {
    /// First speed.
    pub from: f64,
    /// Last speed (included when on the grid).
    pub to: f64,
    /// Spacing.
    pub step: f64,
}

/// Loads the spec and sweeps it over `range`.
pub fn analyse(
    spec: Option<&str>,
    overrides: &[String],
    range: SpeedRange,
) -> Result<(LocusAnalysis, Vec<CoordinateInfo>), CommandError> {
    let speeds = speed_grid(range.from, range.to, range.step)?;
    let session = Session::open(spec, overrides)?;
    Ok((locus_analysis(&session, &speeds)?, session.coordinates()))
}

/// Runs the command: writes the CSV if asked (saying whether it replaced an
/// existing file) and returns what it prints.
pub fn run(
    spec: Option<&str>,
    overrides: &[String],
    range: SpeedRange,
    csv_path: Option<&Path>,
    json: bool,
) -> Result<String, CommandError> {
    let inputs: Vec<super::InputFile> = super::spec_file(spec)
        .map(|f| ("the spec", f))
        .into_iter()
        .collect();
    super::check_outputs(&inputs, &[("--csv", csv_path)])?;
    let (analysis, coordinates) = analyse(spec, overrides, range)?;
    let mut note = String::new();
    if let Some(path) = csv_path {
        note = write_file_noting(path, &csv::locus(&analysis)?)? + "\n";
    }
    if json {
        // Keep stdout pure JSON: the CSV note goes to stderr.
        if !note.is_empty() {
            eprint!("{note}");
        }
        to_json(&LocusOut::of(&analysis, &coordinates))
    } else {
        Ok(to_text(&analysis) + &note)
    }
}

/// One block per track (speed, eigenvalue, frequency, damping), then the
/// limit.
pub fn to_text(a: &LocusAnalysis) -> String {
    let mut out = String::new();
    for t in &a.tracks {
        let _ = writeln!(out, "{}:", t.name);
        let _ = writeln!(
            out,
            "  {:>8}  {:>28}  {:>10}  {:>8}",
            "Vx (m/s)", "eigenvalue (1/s)", "f (Hz)", "zeta"
        );
        for (v, p) in t.speeds.iter().zip(&t.points) {
            let m = &p.mode;
            let _ = writeln!(
                out,
                "  {:>8}  {:>28}  {:>10}  {:>8}",
                sig(*v, 4),
                complex(m.eigenvalue, 5),
                sig(m.frequency_hz, 4),
                sig(m.damping_ratio, 4)
            );
        }
        out.push('\n');
    }
    out.push_str("Vx -> infinity (eq. 13):\n");
    for l in &a.limit {
        let m = &l.mode.mode;
        let _ = writeln!(
            out,
            "  {}: {}, f = {} Hz, zeta = {}",
            l.label(),
            complex(m.eigenvalue, 5),
            sig(m.frequency_hz, 4),
            sig(m.damping_ratio, 4)
        );
    }
    out
}
