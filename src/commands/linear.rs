//! `monorail linear`: model 1's matrices, the state matrix of eq. (9) and the
//! named modes at one forward speed, as text or JSON
//! ([`crate::report::output::LinearOut`]).

use super::CommandError;
use crate::analysis::{modal_analysis, ModalAnalysis};
use crate::report::format::{complex, matrix_text, sig};
use crate::report::output::{to_json, LinearOut};
use crate::session::Session;
use runtime::CoordinateInfo;
use std::fmt::Write as _;

/// Loads the spec, derives it and analyses model 1 at `speed`.
pub fn analyse(
    spec: Option<&str>,
    overrides: &[String],
    speed: f64,
) -> Result<(ModalAnalysis, Vec<CoordinateInfo>), CommandError> {
    crate::analysis::check_speed(speed)?;
    let session = Session::open(spec, overrides)?;
    Ok((modal_analysis(&session, speed)?, session.coordinates()))
}

/// Runs the command and returns what it prints.
pub fn run(
    spec: Option<&str>,
    overrides: &[String],
    speed: f64,
    json: bool,
) -> Result<String, CommandError> {
    let (analysis, coordinates) = analyse(spec, overrides, speed)?;
    if json {
        to_json(&LinearOut::of(&analysis, &coordinates))
    } else {
        Ok(to_text(&analysis, &coordinates))
    }
}

/// `linear --about`: model `model` linearised about an equilibrium or a
/// given state (crate::about), as text or JSON
/// ([`crate::report::output::AboutOut`]).
pub fn run_about(
    spec: Option<&str>,
    overrides: &[String],
    speed: f64,
    about: &str,
    model: u8,
    json: bool,
) -> Result<String, CommandError> {
    crate::analysis::check_speed(speed)?;
    let session = Session::open(spec, overrides)?;
    let about = if about == "equilibrium" {
        crate::about::About::Equilibrium
    } else {
        crate::about::About::read(std::path::Path::new(about), &session)?
    };
    let a = crate::about::linearise(&session, model, speed, &about)?;
    let coordinates = session.coordinates();
    if json {
        return to_json(&crate::report::output::AboutOut::of(&a, &coordinates));
    }
    let names: Vec<String> = coordinates.iter().map(|c| c.name.clone()).collect();
    let n = names.len();
    let mut out = format!(
        "Linear model of model {} at Vx = {} m/s about ",
        a.model, a.speed
    );
    match a.newton {
        Some((iterations, residual)) => {
            let _ = writeln!(
                out,
                "its static equilibrium ({iterations} Newton iterations, largest residual acceleration {})",
                sig(residual, 3)
            );
        }
        None => out.push_str("the given state\n"),
    }
    let _ = writeln!(out, "state:");
    for (i, name) in names.iter().enumerate() {
        let _ = writeln!(
            out,
            "  {name} = {}, {name}dot = {}",
            sig(a.state[n + i], 6),
            sig(a.state[i], 6)
        );
    }
    let _ = write!(
        out,
        "\nA (exact Jacobian df/dx, x = (qdot, q)):\n{}",
        matrix_text(&a.state_matrix)
    );
    out.push_str("\nModes:\n");
    for named in &a.modes {
        out.push_str(&mode_line(named));
    }
    Ok(out)
}

/// A mode's line of the listing: name, eigenvalue, frequency, damping.
fn mode_line(named: &crate::study::modes::NamedMode) -> String {
    let m = &named.mode;
    format!(
        "  {}: lambda = {}, f = {} Hz, zeta = {}\n",
        named.name,
        complex(m.eigenvalue, 6),
        sig(m.frequency_hz, 5),
        sig(m.damping_ratio, 4)
    )
}

/// `linear --sensitivities`: every mode's derivatives with respect to every
/// parameter ([`crate::sensitivity`]); the text lists each mode's five
/// largest normalised sensitivities, `p d(zeta)/dp` and `(p / f) df/dp`.
pub fn run_sensitivities(
    spec: Option<&str>,
    overrides: &[String],
    speed: f64,
    json: bool,
) -> Result<String, CommandError> {
    crate::analysis::check_speed(speed)?;
    let session = Session::open(spec, overrides)?;
    let s = crate::sensitivity::sensitivities(&session, speed)?;
    if json {
        return to_json(&crate::report::output::SensitivitiesOut::of(&s));
    }
    let mut out = format!(
        "Eigenvalue sensitivities of model 1 at Vx = {} m/s: per mode, the five parameters p \
         with the largest |p d(zeta)/dp| (the damping ratio's change for a 100 % change of p, \
         to first order), with (p / f) df/dp\n",
        s.speed
    );
    for m in &s.modes {
        let _ = writeln!(
            out,
            "\n  {}: f = {} Hz, zeta = {}",
            m.mode.name,
            sig(m.mode.mode.frequency_hz, 5),
            sig(m.mode.mode.damping_ratio, 4)
        );
        let mut ranked: Vec<usize> = (0..s.parameters.len()).collect();
        let weight = |k: usize| (s.parameters[k].1 * m.damping_ratio[k]).abs();
        ranked.sort_by(|&a, &b| weight(b).total_cmp(&weight(a)));
        for &k in ranked.iter().take(5) {
            let (name, value) = &s.parameters[k];
            let f = m.mode.mode.frequency_hz;
            let relative_f = if f > 0.0 {
                value * m.frequency_hz[k] / f
            } else {
                0.0
            };
            let _ = writeln!(
                out,
                "    {name}: p dzeta/dp = {}, (p/f) df/dp = {}",
                sig(value * m.damping_ratio[k], 4),
                sig(relative_f, 4)
            );
        }
    }
    Ok(out)
}

/// The readable listing: each matrix, then one block per mode.
pub fn to_text(a: &ModalAnalysis, coordinates: &[CoordinateInfo]) -> String {
    let s = &a.system;
    let names: Vec<&str> = coordinates.iter().map(|c| c.name.as_str()).collect();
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
    let tyres = s.tyres.join(", ");
    for (label, m) in [
        (
            format!("K_input (input stiffness, dQ/dw; columns w of {tyres})"),
            &s.input_stiffness,
        ),
        (
            format!("C_input (input damping, dQ/dwdot; columns wdot of {tyres})"),
            &s.input_damping,
        ),
        (
            format!("G (section gain, w = G x_r; rows {tyres})"),
            &s.section_gain,
        ),
    ] {
        let _ = write!(out, "\n{label}:\n{}", matrix_text(m));
    }
    out.push_str("\nModes:\n");
    for named in &a.modes {
        let m = &named.mode;
        out.push_str(&mode_line(named));
        if m.pole == runtime::modal::Pole::Zero {
            let _ = writeln!(
                out,
                "    neutral (rigid-body) mode: |lambda| is below its rounding bound {:e} 1/s",
                m.error_bound
            );
        }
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
        if let Some(h) = named.roll_centre_height {
            let _ = writeln!(out, "    roll centre {} m above the CoM", sig(h, 4));
        }
    }
    out
}
