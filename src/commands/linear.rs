//! `monorail linear`: model 1's matrices, the state matrix of eq. (9) and the
//! named modes at one forward speed, as text or JSON.

use super::CommandError;
use crate::analysis::{coordinates, modal_analysis, to_rows, ModalAnalysis};
use crate::report::format::{complex, matrix_text, sig};
use crate::spec_arg;
use generator::derive;
use runtime::modal::Mode;
use serde_json::{json, Map, Value};
use std::fmt::Write as _;

/// Loads the spec, derives it and analyses model 1 at `speed`.
pub fn analyse(
    spec: Option<&str>,
    overrides: &[String],
    speed: f64,
) -> Result<(ModalAnalysis, Vec<String>), CommandError> {
    crate::analysis::check_speed(speed)?;
    let spec = spec_arg::load(spec, overrides)?;
    let d = derive(&spec)?;
    let names = coordinates(&d).into_iter().map(|c| c.name).collect();
    Ok((modal_analysis(&d, speed)?, names))
}

/// Runs the command and returns what it prints.
pub fn run(
    spec: Option<&str>,
    overrides: &[String],
    speed: f64,
    json: bool,
) -> Result<String, CommandError> {
    let (analysis, names) = analyse(spec, overrides, speed)?;
    if json {
        let text = serde_json::to_string_pretty(&to_json(&analysis, &names))
            .map_err(|e| CommandError::Failed(format!("cannot write JSON: {e}")))?;
        Ok(text + "\n")
    } else {
        Ok(to_text(&analysis, &names))
    }
}

/// One mode as JSON: name, eigenvalue `[re, im]`, frequency, damping ratio and
/// the shape as an object from coordinate name to `[re, im]`.
pub fn mode_json(mode: &Mode, names: &[String]) -> Value {
    let shape: Map<String, Value> = names
        .iter()
        .zip(&mode.shape)
        .map(|(n, c)| (n.clone(), json!([c.re, c.im])))
        .collect();
    json!({
        "name": mode.name,
        "eigenvalue": [mode.eigenvalue.re, mode.eigenvalue.im],
        "frequency_hz": mode.frequency_hz,
        "damping_ratio": mode.damping_ratio,
        "shape": shape,
    })
}

/// The JSON document of the command.
pub fn to_json(a: &ModalAnalysis, names: &[String]) -> Value {
    let s = &a.system;
    json!({
        "speed": s.speed,
        "matrices": {
            "M": to_rows(&s.mass),
            "C": to_rows(&s.damping),
            "K": to_rows(&s.stiffness),
            "Cnc": to_rows(&s.slip_damping),
            "Cbar": to_rows(&s.total_damping),
            "A": to_rows(&a.state_matrix),
        },
        "modes": a.modes.iter().map(|m| mode_json(m, names)).collect::<Vec<_>>(),
    })
}

/// The readable listing: each matrix, then one block per mode.
pub fn to_text(a: &ModalAnalysis, names: &[String]) -> String {
    let s = &a.system;
    let mut out = format!("Linear model (model 1) at Vx = {} m/s\n", s.speed);
    let _ = writeln!(out, "coordinates: {}", names.join(", "));
    for (label, m) in [
        ("M (mass)", &s.mass),
        ("C (radial damping)", &s.damping),
        ("K (stiffness)", &s.stiffness),
        ("C_nc (slip damping, eq. 8)", &s.slip_damping),
        ("Cbar = C - C_nc / |Vx|", &s.total_damping),
        ("A (state matrix, eq. 9)", &a.state_matrix),
    ] {
        let _ = write!(out, "\n{label}:\n{}", matrix_text(m));
    }
    out.push_str("\nModes:\n");
    for m in &a.modes {
        let _ = writeln!(
            out,
            "  {}: lambda = {}, f = {} Hz, zeta = {}",
            m.name,
            complex(m.eigenvalue, 6),
            sig(m.frequency_hz, 5),
            sig(m.damping_ratio, 4)
        );
        let parts: Vec<String> = names
            .iter()
            .zip(&m.shape)
            .map(|(n, c)| {
                format!(
                    "{n} = {} at {} deg",
                    sig(c.norm(), 4),
                    sig(c.arg().to_degrees(), 4)
                )
            })
            .collect();
        let _ = writeln!(out, "    shape: {}", parts.join(", "));
        if let Some(h) = m.roll_centre_height {
            let _ = writeln!(out, "    roll centre {} m above the CoM", sig(h, 4));
        }
    }
    out
}
