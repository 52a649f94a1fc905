//! Ride comfort on an irregular guideway (`docs/comfort.md`): the frequency
//! response from the guideway's cross-section deviations to the
//! acceleration at named points of the body, the ISO 2631-1 weighted rms
//! accelerations and Sperling's ride index from the linear model by spectral
//! integration over the irregularity spectrum, and the same from a
//! time-domain simulation of any of the four models on a realisation of the
//! spectrum.

use crate::analysis::{linear_system, run_model};
use crate::error::CommandError;
use crate::session::Session;
use nalgebra::Complex;
use runtime::comfort::{sperling_index, weighted_rms, welch, Irregularity, RandomProfile, WD, WK};
use runtime::frf::{acceleration, delayed_inputs, point_row, InputSystem};
use runtime::guideway::{AlongTrack, Tabulated, TrackFeature};
use runtime::simulate::SimulationOptions;
use runtime::CoordinateMotion;

/// A named point of the body, at `r` from the CoM (m).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyPoint {
    /// Its name, e.g. `floor_front`.
    pub name: String,
    /// Position relative to the CoM, `[x, y, z]` (m).
    pub r: [f64; 3],
}

impl BodyPoint {
    /// Parses `name=x,y,z` (m from the CoM).
    pub fn parse(text: &str) -> Result<BodyPoint, CommandError> {
        let bad = || {
            CommandError::usage(
                format!("`{text}` is not a point"),
                "write `--point NAME=x,y,z` with the position in m from the CoM, e.g. `--point floor=0,0,1.0`",
            )
        };
        let (name, rest) = text.split_once('=').ok_or_else(bad)?;
        let values: Vec<f64> = rest
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?;
        match values.as_slice() {
            [x, y, z] if !name.trim().is_empty() && [x, y, z].iter().all(|v| v.is_finite()) => {
                Ok(BodyPoint {
                    name: name.trim().to_string(),
                    r: [*x, *y, *z],
                })
            }
            _ => Err(bad()),
        }
    }

    /// The CoM, the default point.
    pub fn centre() -> BodyPoint {
        BodyPoint {
            name: "CoM".into(),
            r: [0.0; 3],
        }
    }
}

/// A guideway surface of the comfort analysis: the cross-section deviation
/// paired with a coordinate that translates along `y` (lateral) or `z`
/// (vertical), chosen by axis, never by position.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// The deviation's name, e.g. `y_r`.
    pub name: String,
    /// `'y'` or `'z'`.
    pub axis: char,
    /// The index of its coordinate (the column of the section gain).
    pub coordinate: usize,
}

/// The lateral and vertical cross-section deviations of the session's spec.
pub fn surfaces(s: &Session) -> Vec<Surface> {
    s.coordinates()
        .iter()
        .enumerate()
        .filter_map(|(i, c)| match c.motion {
            CoordinateMotion::Translation(a @ ('y' | 'z')) => Some(Surface {
                name: c.input.clone(),
                axis: a,
                coordinate: i,
            }),
            _ => None,
        })
        .collect()
}

/// The irregularity spectra and the band of a comfort analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortInputs {
    /// The lateral deviation's spectrum.
    pub lateral: Irregularity,
    /// The vertical deviation's spectrum.
    pub vertical: Irregularity,
    /// Shortest and longest wavelength of the irregularity (m).
    pub wavelengths: (f64, f64),
    /// Number of frequencies of the spectral integration (log-spaced).
    pub frequencies: usize,
}

/// The frequency band of ISO 2631-1 comfort, 0.5-80 Hz.
pub const COMFORT_BAND: (f64, f64) = (0.5, 80.0);

impl ComfortInputs {
    /// The spectrum of a surface.
    pub fn spectrum(&self, surface: &Surface) -> &Irregularity {
        if surface.axis == 'y' {
            &self.lateral
        } else {
            &self.vertical
        }
    }

    /// The frequency grid at `speed`: the wavelength band met at that speed,
    /// within the comfort band, log-spaced; empty when they do not overlap.
    pub fn grid(&self, speed: f64) -> Vec<f64> {
        let v = speed.abs();
        let lo = (v / self.wavelengths.1).max(COMFORT_BAND.0);
        let hi = (v / self.wavelengths.0).min(COMFORT_BAND.1);
        let n = self.frequencies.max(2);
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
            return Vec::new();
        }
        (0..n)
            .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64))
            .collect()
    }
}

/// Model 1 at a speed with what the frequency response needs.
pub struct SpeedModel {
    /// The linear model with its input matrices.
    pub system: InputSystem,
    /// The section gain (tyres x coordinates).
    pub gain: Vec<Vec<f64>>,
    /// Each tyre's contact distance ahead of the CoM (m).
    pub x: Vec<f64>,
    /// The speed (m/s).
    pub speed: f64,
}

/// Model 1 of the session's spec at `speed`.
pub fn speed_model(s: &Session, speed: f64) -> Result<SpeedModel, CommandError> {
    let l = linear_system(s, speed)?;
    let system = InputSystem::new(
        l.mass,
        l.total_damping,
        l.stiffness,
        l.input_stiffness,
        l.input_damping,
    )
    .map_err(|e| CommandError::Failed(e.to_string()))?;
    let gain = crate::analysis::to_rows(&l.section_gain);
    let geometry = s.tyre_geometry();
    let x = s
        .tyres()
        .iter()
        .map(|t| {
            geometry
                .iter()
                .find(|g| &g.name == t)
                .map_or(0.0, |g| g.contact[0])
        })
        .collect();
    Ok(SpeedModel {
        system,
        gain,
        x,
        speed,
    })
}

impl SpeedModel {
    /// The coordinates' amplitudes per unit amplitude of `surface` at `f`
    /// (Hz), and the angular frequency.
    pub fn coordinates(
        &self,
        surface: &Surface,
        f: f64,
    ) -> Result<(nalgebra::DVector<Complex<f64>>, f64), CommandError> {
        let omega = 2.0 * std::f64::consts::PI * f;
        let gains: Vec<f64> = self
            .gain
            .iter()
            .map(|r| r.get(surface.coordinate).copied().unwrap_or(0.0))
            .collect();
        let w = delayed_inputs(&gains, &self.x, omega, self.speed);
        let q = self
            .system
            .response(omega, &w)
            .map_err(|e| CommandError::Failed(e.to_string()))?;
        Ok((q, omega))
    }

    /// The acceleration along `dir` (1 = y, 2 = z) at `row` (a point row)
    /// per unit amplitude of `surface` at frequency `f` (Hz).
    pub fn acceleration(
        &self,
        row: &[f64],
        surface: &Surface,
        f: f64,
    ) -> Result<Complex<f64>, CommandError> {
        let (q, omega) = self.coordinates(surface, f)?;
        Ok(acceleration(row, &q, omega))
    }
}

/// The comfort numbers at one point and speed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ComfortValues {
    /// Speed (m/s).
    pub speed: f64,
    /// The point's name.
    pub point: String,
    /// ISO 2631-1 `a_w` of the vertical acceleration, `Wk` (m/s^2).
    pub a_w_vertical: f64,
    /// ISO 2631-1 `a_w` of the lateral acceleration, `Wd` (m/s^2).
    pub a_w_lateral: f64,
    /// Sperling's `Wz`, vertical.
    pub wz_vertical: f64,
    /// Sperling's `Wz`, lateral.
    pub wz_lateral: f64,
}

/// The comfort numbers of the acceleration spectra `(f, lateral, vertical)`.
fn values(speed: f64, point: &str, f: &[f64], lat: &[f64], vert: &[f64]) -> ComfortValues {
    ComfortValues {
        speed,
        point: point.to_string(),
        a_w_vertical: weighted_rms(&WK, f, vert),
        a_w_lateral: weighted_rms(&WD, f, lat),
        wz_vertical: sperling_index(f, vert, true),
        wz_lateral: sperling_index(f, lat, false),
    }
}

/// (a) The comfort of model 1 at each speed and point, by spectral
/// integration: the acceleration spectrum at a point along a direction is
/// `sum_surfaces |H(f)|^2 S(f)` with `S(f) = 2 pi Phi(2 pi f / V) / V`
/// (the surfaces uncorrelated).
pub fn spectral(
    s: &Session,
    speeds: &[f64],
    points: &[BodyPoint],
    inputs: &ComfortInputs,
) -> Result<Vec<ComfortValues>, CommandError> {
    let coordinates = s.coordinates();
    let surfaces = surfaces(s);
    let mut out = Vec::new();
    for &speed in speeds {
        let m = speed_model(s, speed)?;
        let f = inputs.grid(speed);
        // Per point and direction (y, z): the acceleration spectrum.
        let rows: Vec<[Vec<f64>; 2]> = points
            .iter()
            .map(|p| {
                [
                    point_row(&coordinates, p.r, 1),
                    point_row(&coordinates, p.r, 2),
                ]
            })
            .collect();
        let mut psd = vec![[vec![0.0; f.len()], vec![0.0; f.len()]]; points.len()];
        for surface in &surfaces {
            let spectrum = inputs.spectrum(surface);
            for (k, &fk) in f.iter().enumerate() {
                let input = spectrum.time_psd(fk, speed);
                // One solve per surface and frequency, read at every point.
                let (q, omega) = m.coordinates(surface, fk)?;
                for (p, row) in rows.iter().enumerate() {
                    for d in 0..2 {
                        psd[p][d][k] += acceleration(&row[d], &q, omega).norm_sqr() * input;
                    }
                }
            }
        }
        for (p, [lat, vert]) in points.iter().zip(&psd) {
            out.push(values(speed, &p.name, &f, lat, vert));
        }
    }
    Ok(out)
}

/// A realisation of the irregularity spectra and the simulation's length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Realisation {
    /// Simulated time (s), including the 2 s start from rest.
    pub duration: f64,
    /// Seed of the random phases.
    pub seed: u64,
    /// Number of cosines per surface.
    pub components: usize,
}

/// (b) The comfort of model `number` at `speed` from a simulation of
/// `duration` seconds on a realisation (seed `seed`, `components` cosines)
/// of the spectra, every tyre meeting it at its own position; the
/// accelerations are central differences of the sampled rates (`dt`
/// 2.5 ms), their spectra Welch estimates (segments of 4096 samples,
/// 10.24 s); the first 2 s (the start from rest) are left out.
pub fn time_domain(
    s: &Session,
    number: u8,
    speed: f64,
    points: &[BodyPoint],
    inputs: &ComfortInputs,
    realisation: &Realisation,
) -> Result<Vec<ComfortValues>, CommandError> {
    let Realisation {
        duration,
        seed,
        components,
    } = *realisation;
    let coordinates = s.coordinates();
    let m = speed_model(s, speed)?;
    let mut features: Vec<Option<Box<dyn TrackFeature>>> =
        (0..coordinates.len()).map(|_| None).collect();
    for (k, surface) in surfaces(s).iter().enumerate() {
        let profile = RandomProfile::new(
            inputs.spectrum(surface),
            inputs.wavelengths.0,
            inputs.wavelengths.1,
            components,
            seed.wrapping_add(k as u64),
        );
        // Tabulated over the distance every tyre covers, every twentieth of
        // the shortest wavelength (docs/comfort.md).
        let reach = m.x.iter().fold(0.0f64, |a, x| a.max(x.abs())) + 1.0;
        let table = Tabulated::new(
            &profile,
            -reach,
            speed.abs() * duration + reach,
            inputs.wavelengths.0 / 20.0,
        );
        features[surface.coordinate] = Some(Box::new(table));
    }
    let input = AlongTrack::new(features, m.gain.clone(), m.x.clone(), speed, 0.0);
    let dt = 2.5e-3;
    let options = SimulationOptions {
        t_end: duration,
        output_step: dt,
        // The tyre summaries are not needed at their fine default grid.
        summary_step: dt,
        ..SimulationOptions::default()
    };
    let r = run_model(s, number, speed, &input, &options)?;
    let n = coordinates.len();
    // Central differences of the rates (the state's first n components).
    let acc: Vec<Vec<f64>> = (1..r.states.len().saturating_sub(1))
        .map(|k| {
            (0..n)
                .map(|i| (r.states[k + 1][i] - r.states[k - 1][i]) / (2.0 * dt))
                .collect()
        })
        .collect();
    let band = inputs.grid(speed);
    let (lo, hi) = (
        band.first().copied().unwrap_or(0.0),
        band.last().copied().unwrap_or(0.0),
    );
    let mut out = Vec::new();
    for p in points {
        let mut spectra = Vec::new();
        for dir in [1, 2] {
            let row = point_row(&coordinates, p.r, dir);
            // The first 2 s are the start-up transient from rest.
            let skip = (2.0 / dt) as usize;
            let a: Vec<f64> = acc
                .iter()
                .skip(skip)
                .map(|q| row.iter().zip(q).map(|(r, x)| r * x).sum())
                .collect();
            let (f, psd) = welch(&a, dt, 4096).ok_or_else(|| {
                CommandError::usage(
                    format!("a {duration} s simulation is too short for the spectrum"),
                    "simulate at least 10 s (`--duration 60`)",
                )
            })?;
            let kept: Vec<(f64, f64)> = f
                .into_iter()
                .zip(psd)
                .filter(|(fk, _)| *fk >= lo && *fk <= hi)
                .collect();
            spectra.push(kept);
        }
        let f: Vec<f64> = spectra[0].iter().map(|x| x.0).collect();
        let lat: Vec<f64> = spectra[0].iter().map(|x| x.1).collect();
        let vert: Vec<f64> = spectra[1].iter().map(|x| x.1).collect();
        out.push(values(speed, &p.name, &f, &lat, &vert));
    }
    Ok(out)
}

/// The effective bandwidth `(int G)^2 / int G^2` (Hz) of the weighted
/// acceleration spectrum of (a) at one point: a record of `T` seconds
/// estimates `a_w^2` with a relative standard deviation of about
/// `1 / sqrt(B_e T)` (Bendat & Piersol 2010, eq. 8.128).
pub fn effective_bandwidth(
    s: &Session,
    speed: f64,
    point: &BodyPoint,
    inputs: &ComfortInputs,
    vertical: bool,
) -> Result<f64, CommandError> {
    let coordinates = s.coordinates();
    let m = speed_model(s, speed)?;
    let f = inputs.grid(speed);
    let row = point_row(&coordinates, point.r, if vertical { 2 } else { 1 });
    let weighting = if vertical { WK } else { WD };
    let mut g = vec![0.0; f.len()];
    for surface in surfaces(s) {
        for (k, &fk) in f.iter().enumerate() {
            let h = m.acceleration(&row, &surface, fk)?;
            g[k] += h.norm_sqr()
                * inputs.spectrum(&surface).time_psd(fk, speed)
                * weighting.gain(fk).powi(2);
        }
    }
    let total = runtime::comfort::trapezoid(&f, &g);
    let squares: Vec<f64> = g.iter().map(|x| x * x).collect();
    Ok(total * total / runtime::comfort::trapezoid(&f, &squares))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_parse_or_say_how() {
        let p = BodyPoint::parse("floor=1.5, 0, 1.0").unwrap();
        assert_eq!(p.r, [1.5, 0.0, 1.0]);
        assert_eq!(p.name, "floor");
        for bad in ["floor", "=1,2,3", "f=1,2", "f=1,x,3", "f=1,2,inf"] {
            let e = BodyPoint::parse(bad).unwrap_err();
            assert!(e.to_string().contains("is not a point"), "{bad}: {e}");
        }
    }

    #[test]
    fn the_surfaces_are_chosen_by_axis() {
        let s = Session::open(Some("paper"), &[]).unwrap();
        let names: Vec<(String, char)> =
            surfaces(&s).into_iter().map(|x| (x.name, x.axis)).collect();
        assert_eq!(names, [("y_r".to_string(), 'y'), ("z_r".to_string(), 'z')]);
    }
}
