//! CSV renderings of the analysis results (locus, modes, time series), used
//! by the commands' `--csv` options and by the study's data files. Numbers
//! are written in Rust's shortest round-trip form.

use runtime::locus::Locus;
use runtime::modal::Mode;
use runtime::simulate::SimulationResult;
use std::fmt::Write as _;

/// Quotes a field that holds a comma, quote or newline.
pub fn field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// Rows `speed,mode,re,im,frequency_hz,damping_ratio`, by track then speed.
pub fn locus(locus: &Locus) -> String {
    let mut out = String::from("speed,mode,re,im,frequency_hz,damping_ratio\n");
    for track in &locus.tracks {
        for (v, m) in track.speeds.iter().zip(&track.points) {
            let _ = writeln!(
                out,
                "{v},{},{},{},{},{}",
                field(&track.name),
                m.eigenvalue.re,
                m.eigenvalue.im,
                m.frequency_hz,
                m.damping_ratio
            );
        }
    }
    out
}

/// Rows `mode,re,im,frequency_hz,damping_ratio` of the eq. (13) limit, each
/// under the name of the track it continues.
pub fn limit(limit: &[(String, Mode)]) -> String {
    let mut out = String::from("mode,re,im,frequency_hz,damping_ratio\n");
    for (name, m) in limit {
        let _ = writeln!(
            out,
            "{},{},{},{},{}",
            field(name),
            m.eigenvalue.re,
            m.eigenvalue.im,
            m.frequency_hz,
            m.damping_ratio
        );
    }
    out
}

/// One row per mode: eigenvalue, frequency, damping, roll-centre height and,
/// per coordinate, the magnitude and phase (deg) of the normalised shape.
pub fn modes(modes: &[Mode], names: &[String]) -> String {
    let mut out = String::from("mode,re,im,frequency_hz,damping_ratio,roll_centre_height");
    for n in names {
        let _ = write!(out, ",{0}_magnitude,{0}_phase_deg", field(n));
    }
    out.push('\n');
    for m in modes {
        let _ = write!(
            out,
            "{},{},{},{},{},{}",
            field(&m.name),
            m.eigenvalue.re,
            m.eigenvalue.im,
            m.frequency_hz,
            m.damping_ratio,
            m.roll_centre_height
                .map_or(String::new(), |h| h.to_string())
        );
        for c in &m.shape {
            let _ = write!(out, ",{},{}", c.norm(), c.arg().to_degrees());
        }
        out.push('\n');
    }
    out
}

/// Columns `t`, every coordinate, then `F_r_<tyre>,F_s_<tyre>,k_s_<tyre>`
/// per tyre; one row per output sample.
pub fn simulation(r: &SimulationResult) -> String {
    let d = &r.description;
    let mut out = String::from("t");
    for c in &d.coordinates {
        let _ = write!(out, ",{}", field(&c.name));
    }
    for t in &d.tyres {
        let t = field(t);
        let _ = write!(out, ",F_r_{t},F_s_{t},k_s_{t}");
    }
    out.push('\n');
    let n = d.coordinates.len();
    for ((t, x), tyres) in r.times.iter().zip(&r.states).zip(&r.tyres) {
        let _ = write!(out, "{t}");
        for q in x.iter().skip(n).take(n) {
            let _ = write!(out, ",{q}");
        }
        for o in tyres {
            let _ = write!(
                out,
                ",{},{},{}",
                o.radial_force, o.lateral_force, o.cornering_stiffness
            );
        }
        out.push('\n');
    }
    out
}
