//! The guideway along the track: deviations of the beam cross-section as
//! functions of the distance `s` along the track, met by each tyre at
//! `s = s0 + Vx t + x_tyre` (`x_tyre` its station, the equilibrium
//! contact's `x` in the vehicle frame: front tyres meet a feature first).
//! `docs/comfort.md`.

use crate::comfort::RandomProfile;
use crate::input::GuidewayInput;

/// A deviation `z(s)` of the guideway along the track, with its slope.
pub trait TrackFeature {
    /// `(z(s), dz/ds)`: the value (m or rad) and slope at `s` (m); at a
    /// jump, the value after it.
    fn at(&self, s: f64) -> (f64, f64);
    /// Distances where `z` jumps, sorted.
    fn jumps(&self) -> Vec<f64> {
        Vec::new()
    }
    /// One-line description.
    fn describe(&self) -> String;
}

/// A ramp from 0 to `height` between `start` and `start + length` (m).
#[derive(Debug, Clone, PartialEq)]
pub struct Ramp {
    /// Where it starts (m).
    pub start: f64,
    /// Its length along the track (m); zero makes it a step.
    pub length: f64,
    /// Its height (m or rad).
    pub height: f64,
}

impl TrackFeature for Ramp {
    fn at(&self, s: f64) -> (f64, f64) {
        if s < self.start {
            (0.0, 0.0)
        } else if self.length > 0.0 && s < self.start + self.length {
            let slope = self.height / self.length;
            (slope * (s - self.start), slope)
        } else {
            (self.height, 0.0)
        }
    }
    fn jumps(&self) -> Vec<f64> {
        if self.length > 0.0 {
            Vec::new()
        } else {
            vec![self.start]
        }
    }
    fn describe(&self) -> String {
        format!(
            "ramp of {} over {} m at s = {} m",
            self.height, self.length, self.start
        )
    }
}

/// `amplitude sin(2 pi (s - start) / wavelength)` for `s >= start`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sine {
    /// Where it starts (m).
    pub start: f64,
    /// Wavelength (m).
    pub wavelength: f64,
    /// Amplitude (m or rad).
    pub amplitude: f64,
}

impl TrackFeature for Sine {
    fn at(&self, s: f64) -> (f64, f64) {
        if s < self.start || self.wavelength <= 0.0 {
            return (0.0, 0.0);
        }
        let k = 2.0 * std::f64::consts::PI / self.wavelength;
        let (sin, cos) = (k * (s - self.start)).sin_cos();
        (self.amplitude * sin, self.amplitude * k * cos)
    }
    fn describe(&self) -> String {
        format!(
            "sine of amplitude {} and wavelength {} m from s = {} m",
            self.amplitude, self.wavelength, self.start
        )
    }
}

/// A train of beam joints: at `first + k * beam_length` (k = 0, 1, ...,
/// `count - 1`) the deviation changes by `offset` (a misalignment of the
/// next beam), reached over `transition` metres (zero: a step).
#[derive(Debug, Clone, PartialEq)]
pub struct JointTrain {
    /// The first joint (m).
    pub first: f64,
    /// The beam length, joint to joint (m).
    pub beam_length: f64,
    /// The number of joints.
    pub count: usize,
    /// The misalignment at each joint (m), alternating in sign when
    /// `alternate` (beams misaligned to either side).
    pub offset: f64,
    /// Alternate the sign of the offset from joint to joint.
    pub alternate: bool,
    /// The length over which the offset is reached (m).
    pub transition: f64,
}

impl JointTrain {
    fn ramps(&self) -> impl Iterator<Item = Ramp> + '_ {
        (0..self.count).map(move |k| Ramp {
            start: self.first + k as f64 * self.beam_length,
            length: self.transition,
            height: if self.alternate && k % 2 == 1 {
                -self.offset
            } else {
                self.offset
            },
        })
    }
}

impl TrackFeature for JointTrain {
    fn at(&self, s: f64) -> (f64, f64) {
        self.ramps().fold((0.0, 0.0), |(z, dz), r| {
            let (a, b) = r.at(s);
            (z + a, dz + b)
        })
    }
    fn jumps(&self) -> Vec<f64> {
        self.ramps().flat_map(|r| r.jumps()).collect()
    }
    fn describe(&self) -> String {
        format!(
            "{} beam joints every {} m from s = {} m, misalignment {}{}",
            self.count,
            self.beam_length,
            self.first,
            self.offset,
            if self.alternate { " alternating" } else { "" }
        )
    }
}

/// A profile sampled at increasing distances, linearly interpolated (its
/// slope the interpolant's), held constant outside.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledProfile {
    /// Distances (m), strictly increasing.
    pub s: Vec<f64>,
    /// Values.
    pub z: Vec<f64>,
    /// Where it came from.
    pub source: String,
}

impl TrackFeature for SampledProfile {
    fn at(&self, s: f64) -> (f64, f64) {
        let n = self.s.len().min(self.z.len());
        let upper = self.s[..n].partition_point(|&x| x <= s);
        if n == 0 {
            return (0.0, 0.0);
        }
        if upper == 0 {
            return (self.z[0], 0.0);
        }
        if upper >= n {
            return (self.z[n - 1], 0.0);
        }
        let (s0, s1, z0, z1) = (
            self.s[upper - 1],
            self.s[upper],
            self.z[upper - 1],
            self.z[upper],
        );
        let slope = (z1 - z0) / (s1 - s0);
        (z0 + slope * (s - s0), slope)
    }
    fn describe(&self) -> String {
        format!("profile `{}` ({} samples)", self.source, self.s.len())
    }
}

/// A smooth feature tabulated with its slope every `ds` and read back by
/// cubic Hermite interpolation (value and slope continuous; error about
/// `ds^4 max|z''''| / 384`): a sum of many cosines costs one table look-up
/// per call instead of one cosine per component. Held constant outside.
#[derive(Debug, Clone, PartialEq)]
pub struct Tabulated {
    start: f64,
    ds: f64,
    z: Vec<f64>,
    dz: Vec<f64>,
    source: String,
}

impl Tabulated {
    /// `feature` sampled on `[from, to]` every `ds` (m).
    pub fn new(feature: &dyn TrackFeature, from: f64, to: f64, ds: f64) -> Tabulated {
        let n = (((to - from) / ds).ceil().max(1.0) as usize) + 1;
        let (z, dz) = (0..n).map(|k| feature.at(from + k as f64 * ds)).unzip();
        Tabulated {
            start: from,
            ds,
            z,
            dz,
            source: feature.describe(),
        }
    }
}

impl Tabulated {
    /// A random profile tabulated on `[from, to]` every `ds` (m), as
    /// [`Tabulated::new`] gives, by [`RandomProfile::sample`]: about ten
    /// times faster for a profile of many components.
    pub fn of_profile(profile: &RandomProfile, from: f64, to: f64, ds: f64) -> Tabulated {
        let n = (((to - from) / ds).ceil().max(1.0) as usize) + 1;
        let (z, dz) = profile.sample(from, ds, n);
        Tabulated {
            start: from,
            ds,
            z,
            dz,
            source: TrackFeature::describe(profile),
        }
    }
}

impl TrackFeature for Tabulated {
    fn at(&self, s: f64) -> (f64, f64) {
        let n = self.z.len();
        let u = (s - self.start) / self.ds;
        if n < 2 || u < 0.0 {
            return (self.z.first().copied().unwrap_or(0.0), 0.0);
        }
        let k = u.floor() as usize;
        if k + 1 >= n {
            return (self.z[n - 1], 0.0);
        }
        let t = u - k as f64;
        let (z0, z1) = (self.z[k], self.z[k + 1]);
        let (m0, m1) = (self.dz[k] * self.ds, self.dz[k + 1] * self.ds);
        let (t2, t3) = (t * t, t * t * t);
        let z = (2.0 * t3 - 3.0 * t2 + 1.0) * z0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * z1
            + (t3 - t2) * m1;
        let dz = ((6.0 * t2 - 6.0 * t) * z0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * z1
            + (3.0 * t2 - 2.0 * t) * m1)
            / self.ds;
        (z, dz)
    }
    fn describe(&self) -> String {
        format!("{} (tabulated every {} m)", self.source, self.ds)
    }
}

impl TrackFeature for RandomProfile {
    fn at(&self, s: f64) -> (f64, f64) {
        RandomProfile::at(self, s)
    }
    fn describe(&self) -> String {
        format!("random profile of {} components", self.wavenumbers.len())
    }
}

/// The deviations of the beam cross-section along the track, one feature
/// (or none) per cross-section component (the deviation paired with each
/// coordinate, `x_r`), met by each tyre at `s0 + Vx t + x_t`:
/// `w_t = sum_j G_tj z_j(s_t)`, `wdot_t = Vx sum_j G_tj z_j'(s_t)`.
pub struct AlongTrack {
    features: Vec<Option<Box<dyn TrackFeature>>>,
    /// Section gain, row-major tyres x components.
    gain: Vec<Vec<f64>>,
    /// Each tyre's contact distance ahead of the CoM (m).
    x: Vec<f64>,
    /// The distinct contact distances, and each tyre's index among them:
    /// tyres side by side share one evaluation of the features.
    positions: Vec<f64>,
    position_of: Vec<usize>,
    speed: f64,
    s0: f64,
}

impl AlongTrack {
    /// The features (one slot per cross-section component), through the
    /// section gain `gain` (tyres x components) with the tyres at `x` (m
    /// ahead of the CoM), at `speed` (m/s), the CoM at `s0` at `t = 0`.
    pub fn new(
        features: Vec<Option<Box<dyn TrackFeature>>>,
        gain: Vec<Vec<f64>>,
        x: Vec<f64>,
        speed: f64,
        s0: f64,
    ) -> AlongTrack {
        let mut positions: Vec<f64> = Vec::new();
        let position_of = x
            .iter()
            .map(|&xt| match positions.iter().position(|&p| p == xt) {
                Some(k) => k,
                None => {
                    positions.push(xt);
                    positions.len() - 1
                }
            })
            .collect();
        AlongTrack {
            features,
            gain,
            x,
            positions,
            position_of,
            speed,
            s0,
        }
    }
}

impl GuidewayInput for AlongTrack {
    fn value(&self, t: f64, out: &mut [f64]) {
        out.fill(0.0);
        let n_tyres = self.gain.len();
        // The features at each distinct position, evaluated once. (A few
        // positions and components: a small allocation per call is cheap
        // against the features' own cost.)
        let values: Vec<Vec<(f64, f64)>> = self
            .positions
            .iter()
            .map(|&xt| {
                let s = self.s0 + self.speed * t + xt;
                self.features
                    .iter()
                    .map(|f| f.as_ref().map_or((0.0, 0.0), |f| f.at(s)))
                    .collect()
            })
            .collect();
        for (k, (row, &p)) in self.gain.iter().zip(&self.position_of).enumerate() {
            let (mut w, mut wdot) = (0.0, 0.0);
            for (g, &(z, dz)) in row.iter().zip(&values[p]) {
                w += g * z;
                wdot += g * dz * self.speed;
            }
            if let Some(o) = out.get_mut(k) {
                *o = w;
            }
            if let Some(o) = out.get_mut(n_tyres + k) {
                *o = wdot;
            }
        }
    }
    fn discontinuities(&self) -> Vec<f64> {
        let mut times: Vec<f64> = Vec::new();
        if self.speed == 0.0 {
            return times;
        }
        for f in self.features.iter().flatten() {
            for s in f.jumps() {
                for &xt in &self.x {
                    times.push((s - self.s0 - xt) / self.speed);
                }
            }
        }
        times.retain(|t| t.is_finite());
        times.sort_by(f64::total_cmp);
        times.dedup();
        times
    }
    fn describe(&self) -> String {
        let parts: Vec<String> = self
            .features
            .iter()
            .flatten()
            .map(|f| f.describe())
            .collect();
        format!(
            "guideway along the track at {} m/s: {}",
            self.speed,
            parts.join(", ")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_tyre_meets_the_feature_at_its_own_time() {
        // Two tyres 2 m ahead of and behind the CoM, a unit gain from one
        // component: a 0.1 m ramp at s = 10 m over 1 m, at 10 m/s from s0 = 0.
        // The front tyre meets it at t = 0.8 s, the rear at 1.2 s.
        let ramp = Ramp {
            start: 10.0,
            length: 1.0,
            height: 0.1,
        };
        let input = AlongTrack::new(
            vec![Some(Box::new(ramp))],
            vec![vec![1.0], vec![1.0]],
            vec![2.0, -2.0],
            10.0,
            0.0,
        );
        let mut u = [0.0; 4];
        input.value(0.85, &mut u);
        assert!((u[0] - 0.05).abs() < 1e-12 && u[1] == 0.0, "{u:?}");
        assert!((u[2] - 1.0).abs() < 1e-12 && u[3] == 0.0, "{u:?}");
        input.value(1.25, &mut u);
        assert!((u[0] - 0.1).abs() < 1e-12 && (u[1] - 0.05).abs() < 1e-12);
        assert!(u[2] == 0.0 && (u[3] - 1.0).abs() < 1e-12);
        assert!(input.discontinuities().is_empty());
        // A train of stepped joints: one restart per tyre and joint.
        let joints = JointTrain {
            first: 5.0,
            beam_length: 20.0,
            count: 2,
            offset: 0.002,
            alternate: true,
            transition: 0.0,
        };
        assert_eq!(joints.at(6.0).0, 0.002);
        assert_eq!(joints.at(26.0).0, 0.0);
        let input = AlongTrack::new(
            vec![Some(Box::new(joints))],
            vec![vec![1.0], vec![1.0]],
            vec![2.0, -2.0],
            10.0,
            0.0,
        );
        assert_eq!(input.discontinuities(), vec![0.3, 0.7, 2.3, 2.7]);
    }

    #[test]
    fn a_tabulated_sine_reads_back_within_the_hermite_bound() {
        // ds = lambda / 20: error <= (2 pi / 20)^4 / 384 = 2.5e-5 of the amplitude.
        let sine = Sine {
            start: -1.0,
            wavelength: 1.0,
            amplitude: 1.0,
        };
        let t = Tabulated::new(&sine, 0.0, 10.0, 0.05);
        for k in 0..1000 {
            let s = 0.0099 * f64::from(k);
            let (a, b) = (sine.at(s), t.at(s));
            assert!((a.0 - b.0).abs() < 2.5e-5, "{s}");
            assert!((a.1 - b.1).abs() < 2e-3, "{s}: {} vs {}", a.1, b.1);
        }
    }

    #[test]
    fn a_profile_tabulated_by_rotation_matches_the_direct_sum() {
        let profile = RandomProfile::new(
            &crate::comfort::Irregularity::PowerLaw {
                phi0: 1e-6,
                omega0: 1.0,
                waviness: 2.0,
            },
            1.0,
            100.0,
            300,
            7,
        );
        let (from, to, ds) = (-7.0, 1300.0, 0.05);
        let direct = Tabulated::new(&profile, from, to, ds);
        let fast = Tabulated::of_profile(&profile, from, to, ds);
        assert_eq!(direct.z.len(), fast.z.len());
        let scale = direct.z.iter().fold(0.0f64, |m, z| m.max(z.abs()));
        let slope = direct.dz.iter().fold(0.0f64, |m, z| m.max(z.abs()));
        for k in 0..direct.z.len() {
            assert!((direct.z[k] - fast.z[k]).abs() < 1e-12 * scale, "{k}");
            assert!((direct.dz[k] - fast.dz[k]).abs() < 1e-12 * slope, "{k}");
        }
    }

    #[test]
    fn sines_and_samples_have_exact_slopes() {
        let s = Sine {
            start: 0.0,
            wavelength: 4.0,
            amplitude: 0.01,
        };
        let (z, dz) = s.at(1.0);
        assert!((z - 0.01).abs() < 1e-15 && dz.abs() < 1e-15);
        let p = SampledProfile {
            s: vec![0.0, 2.0, 3.0],
            z: vec![0.0, 0.02, 0.0],
            source: "t".into(),
        };
        assert_eq!(p.at(1.0), (0.01, 0.01));
        assert_eq!(p.at(2.5), (0.01, -0.02));
        assert_eq!(p.at(9.0), (0.0, 0.0));
    }
}
