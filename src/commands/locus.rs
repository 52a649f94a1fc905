//! `monorail locus`: the root locus of model 1 over a speed range (paper
//! Figs. 6 and 7) with the `Vx -> inf` limit of eq. (13), as a text table,
//! CSV or JSON.

use super::CommandError;
use crate::analysis::{locus_analysis, speed_grid, LocusAnalysis};
use crate::report::format::{complex, sig};
use crate::report::{csv, write_file};
use crate::spec_arg;
use generator::derive;
use runtime::modal::Mode;
use serde_json::{json, Value};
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
) -> Result<LocusAnalysis, CommandError> {
    let speeds = speed_grid(range.from, range.to, range.step)?;
    let spec = spec_arg::load(spec, overrides)?;
    let d = derive(&spec)?;
    locus_analysis(&d, &speeds)
}

/// Runs the command: writes the CSV if asked and returns what it prints.
pub fn run(
    spec: Option<&str>,
    overrides: &[String],
    range: SpeedRange,
    csv_path: Option<&Path>,
    json: bool,
) -> Result<String, CommandError> {
    let analysis = analyse(spec, overrides, range)?;
    let mut note = String::new();
    if let Some(path) = csv_path {
        write_file(path, &csv::locus(&analysis.locus))?;
        note = format!("wrote {}\n", path.display());
    }
    if json {
        let text = serde_json::to_string_pretty(&to_json(&analysis))
            .map_err(|e| CommandError::Failed(format!("cannot write JSON: {e}")))?;
        // Keep stdout pure JSON: the CSV note goes to stderr.
        if !note.is_empty() {
            eprint!("{note}");
        }
        Ok(text + "\n")
    } else {
        Ok(to_text(&analysis) + &note)
    }
}

fn point_json(speed: Option<f64>, m: &Mode) -> Value {
    let mut v = json!({
        "name": m.name,
        "eigenvalue": [m.eigenvalue.re, m.eigenvalue.im],
        "frequency_hz": m.frequency_hz,
        "damping_ratio": m.damping_ratio,
    });
    if let (Some(s), Some(obj)) = (speed, v.as_object_mut()) {
        obj.insert("speed".into(), json!(s));
    }
    v
}

/// The JSON document: `speeds`, `tracks` (name and points) and `limit`.
pub fn to_json(a: &LocusAnalysis) -> Value {
    let tracks: Vec<Value> = a
        .locus
        .tracks
        .iter()
        .map(|t| {
            let points: Vec<Value> = t
                .speeds
                .iter()
                .zip(&t.points)
                .map(|(&v, m)| point_json(Some(v), m))
                .collect();
            json!({ "name": t.name, "points": points })
        })
        .collect();
    let limit: Vec<Value> = a
        .limit
        .iter()
        .map(|(track, m)| {
            let mut v = point_json(None, m);
            if let Some(obj) = v.as_object_mut() {
                obj.insert("track".into(), json!(track));
            }
            v
        })
        .collect();
    json!({ "speeds": a.locus.speeds, "tracks": tracks, "limit": limit })
}

/// One block per track (speed, eigenvalue, frequency, damping), then the
/// limit.
pub fn to_text(a: &LocusAnalysis) -> String {
    let mut out = String::new();
    for t in &a.locus.tracks {
        let _ = writeln!(out, "{}:", t.name);
        let _ = writeln!(
            out,
            "  {:>8}  {:>28}  {:>10}  {:>8}",
            "Vx (m/s)", "eigenvalue (1/s)", "f (Hz)", "zeta"
        );
        for (v, m) in t.speeds.iter().zip(&t.points) {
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
    for (track, m) in &a.limit {
        let _ = writeln!(
            out,
            "  {track}: {}, f = {} Hz, zeta = {}",
            complex(m.eigenvalue, 5),
            sig(m.frequency_hz, 4),
            sig(m.damping_ratio, 4)
        );
    }
    out
}
