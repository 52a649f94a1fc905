//! The simulation driver: one adaptive integration of a model under a
//! guideway input, sampled on an output grid, with per-tyre force summaries
//! and lift-off detection on the integrator's dense output: the extremes are
//! located on the interpolating polynomial of every accepted step (Brent's
//! method around every candidate) and lift-off at the instant the radial
//! force reaches zero, so their accuracy is the integrator's, not a grid's.
//! Input jumps are seen from both sides (the last instant before a jump and
//! the jump instant with the post-jump input).
//!
//! Only the output samples are stored, so memory does not grow with `t_end`
//! when the output is coarse.

use crate::input::GuidewayInput;
use crate::integrate::{
    integrate, DenseStep, Dopri5Options, IntegrationError, IntegrationStats, Method,
};
use crate::model::{CoordinateMotion, ElementOutput, Model, ModelDescription, TyreOutput};
use serde::Serialize;
use std::ops::ControlFlow;
use thiserror::Error;

/// Default limit of stored output samples (`t_end / output_step + 1`): a
/// million samples hold about 0.3 GB for the shipped specs, more as JSON.
pub const DEFAULT_MAX_OUTPUT_SAMPLES: usize = 1_000_000;

/// Most detection samples (`t_end / summary_step`) a run may be asked to
/// take: each costs a tyre-output evaluation (about 0.1 us with the tape), so
/// 10^8 of them take tens of seconds. Longer requests are refused up front
/// (at the default 1 ms spacing, `t_end` up to 10^5 s).
pub const MAX_SUMMARY_SAMPLES: f64 = 1e8;

/// Default budget of integrator step attempts.
pub const DEFAULT_MAX_STEPS: usize = 1_000_000;

/// What to simulate and how finely.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SimulationOptions {
    /// End of the run (s); the run starts at `t = 0`.
    pub t_end: f64,
    /// Spacing of the output samples (s).
    pub output_step: f64,
    /// Relative tolerance of the integrator.
    pub rtol: f64,
    /// Absolute tolerance of the integrator (state units: m, rad, m/s, rad/s).
    pub atol: f64,
    /// Largest spacing of the detection samples of the summaries and of
    /// lift-off on each integrator step (s; 1 ms by default); every step is
    /// cut into at least four parts. The extremes themselves are located
    /// exactly on the dense output around every local maximum of the samples,
    /// so this only bounds how close two extremes of one force may be to be
    /// told apart.
    pub summary_step: f64,
    /// Most output samples a run may store; a longer request is refused
    /// before any work, naming the number it would need.
    pub max_output_samples: usize,
    /// Budget of integrator step attempts (accepted and rejected).
    pub max_steps: usize,
    /// Divergence bound of every translation coordinate (m): a run where
    /// one leaves `[-max_translation, max_translation]` stops with
    /// [`SimulationError::Diverged`]. Infinite: not checked.
    pub max_translation: f64,
    /// Divergence bound of every rotation coordinate (rad), as above.
    pub max_rotation: f64,
    /// The integration method (Dormand-Prince 5(4) or 8(5,3)).
    pub method: Method,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            t_end: 2.0,
            output_step: 1e-3,
            rtol: 1e-8,
            atol: 1e-10,
            summary_step: 1e-3,
            max_output_samples: DEFAULT_MAX_OUTPUT_SAMPLES,
            max_steps: DEFAULT_MAX_STEPS,
            max_translation: f64::INFINITY,
            max_rotation: f64::INFINITY,
            method: Method::Dopri5,
        }
    }
}

/// Extremes of one tyre's forces over the whole run (including the instant
/// just after each input jump).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TyreSummary {
    /// Tyre name, e.g. `p1`.
    pub tyre: String,
    /// Largest radial force `F_r` (N, signed, preload included).
    pub max_radial_force: f64,
    /// Smallest radial force `F_r` (N); at or below zero means lift-off.
    pub min_radial_force: f64,
    /// Largest `|F_s|` (N).
    pub max_abs_lateral_force: f64,
    /// First time the largest radial force is reached (s).
    pub time_of_max_radial_force: f64,
    /// First time the largest `|F_s|` is reached (s).
    pub time_of_max_abs_lateral_force: f64,
}

/// A tyre losing contact: its radial force is at or below zero at `time`,
/// the first sample of an interval where it stays so.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiftOff {
    /// Tyre name.
    pub tyre: String,
    /// First sample time of the interval (s).
    pub time: f64,
}

/// Everything one simulation produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulationResult {
    /// Output sample times (s): `0, dt, 2 dt, ..., t_end`.
    pub times: Vec<f64>,
    /// State `(qdot, q)` at each output sample.
    pub states: Vec<Vec<f64>>,
    /// Every tyre's outputs at each output sample (per sample, per tyre).
    pub tyres: Vec<Vec<TyreOutput>>,
    /// Every force element's outputs at each output sample (per sample, per
    /// element output in [`ModelDescription::elements`] order; empty rows for
    /// a model without elements).
    pub elements: Vec<Vec<ElementOutput>>,
    /// Per-tyre extremes, in model tyre order.
    pub summary: Vec<TyreSummary>,
    /// Lift-off events in time order.
    pub lift_off: Vec<LiftOff>,
    /// Integrator work counters.
    pub stats: IntegrationStats,
    /// The model's names and layout.
    pub description: ModelDescription,
    /// The input's description.
    pub input: String,
}

impl SimulationResult {
    /// Time series of coordinate `k` (`q_k`, state component `n + k`).
    pub fn coordinate_series(&self, k: usize) -> Vec<f64> {
        self.state_series(self.description.coordinates.len() + k)
    }

    /// Time series of state component `j` (NaN where out of range).
    pub fn state_series(&self, j: usize) -> Vec<f64> {
        self.states
            .iter()
            .map(|x| x.get(j).copied().unwrap_or(f64::NAN))
            .collect()
    }

    /// Index of the coordinate called `name`.
    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.description
            .coordinates
            .iter()
            .position(|c| c.name == name)
    }

    /// Index of the tyre called `name`.
    pub fn tyre_index(&self, name: &str) -> Option<usize> {
        self.description.tyres.iter().position(|t| t == name)
    }

    /// Time series of tyre `i`'s outputs (default outputs where out of range).
    pub fn tyre_series(&self, i: usize) -> Vec<TyreOutput> {
        self.tyres
            .iter()
            .map(|s| s.get(i).copied().unwrap_or_default())
            .collect()
    }

    /// Time series of element output `i` (NaN outputs past the list).
    pub fn element_series(&self, i: usize) -> Vec<ElementOutput> {
        self.elements
            .iter()
            .map(|s| s.get(i).copied().unwrap_or(ElementOutput::NAN))
            .collect()
    }

    /// Summary of the tyre called `name`.
    pub fn tyre_summary(&self, name: &str) -> Option<&TyreSummary> {
        self.summary.iter().find(|s| s.tyre == name)
    }
}

/// Why a simulation failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimulationError {
    /// A simulation option out of range.
    #[error("the simulation option `{name}` = {value} is invalid: it must be {requirement}")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// The integrator failed.
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    /// A tyre output is NaN or infinite.
    #[error("the {quantity} of tyre `{tyre}` is not finite at t = {time} s (it is {value})")]
    NonFiniteTyreOutput {
        /// Tyre name.
        tyre: String,
        /// Sample time (s).
        time: f64,
        /// Which output: radial force, lateral force or cornering stiffness.
        quantity: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The run would store more output samples than allowed.
    #[error(
        "the run would store {needed} output samples (t_end / output_step + 1), \
         more than the limit of {limit}"
    )]
    TooManyOutputSamples {
        /// Samples the request needs.
        needed: f64,
        /// The limit (`max_output_samples`).
        limit: usize,
    },
    /// The run would evaluate more summary samples than allowed.
    #[error(
        "the run would evaluate the tyre forces at {needed:.0} summary instants \
         (t_end / summary_step), more than the limit of {limit:.0}; t_end may be at most \
         {max_t_end} s with a summary step of {summary_step} s"
    )]
    TooManySummarySamples {
        /// Summary samples the request needs.
        needed: f64,
        /// The limit ([`MAX_SUMMARY_SAMPLES`]).
        limit: f64,
        /// The longest run allowed with this summary step (s).
        max_t_end: f64,
        /// The summary step (s).
        summary_step: f64,
    },
    /// A coordinate left its divergence bound.
    #[error(
        "the simulation diverges: coordinate `{coordinate}` reached {value:.4e} at t = {time} s, \
         beyond the bound of {bound} {unit}"
    )]
    Diverged {
        /// Coordinate name.
        coordinate: String,
        /// Sample time (s).
        time: f64,
        /// Its value there (m or rad).
        value: f64,
        /// The bound it crossed (m or rad).
        bound: f64,
        /// `m` for a translation, `rad` for a rotation.
        unit: &'static str,
    },
}

/// The initial state at rest in equilibrium: all zeros (coordinates are
/// measured from equilibrium).
pub fn equilibrium_state<M: Model + ?Sized>(model: &M) -> Vec<f64> {
    vec![0.0; model.description().state_len()]
}

fn validate(options: &SimulationOptions) -> Result<(), SimulationError> {
    let positive = |name: &'static str, value: f64| {
        if value > 0.0 && value.is_finite() {
            Ok(())
        } else {
            Err(SimulationError::InvalidOption {
                name,
                value,
                requirement: "positive and finite",
            })
        }
    };
    positive("t_end", options.t_end)?;
    positive("output_step", options.output_step)?;
    positive("summary_step", options.summary_step)?;
    positive("atol", options.atol)?;
    for (name, value) in [
        ("max_translation", options.max_translation),
        ("max_rotation", options.max_rotation),
    ] {
        if value.is_nan() || value <= 0.0 {
            return Err(SimulationError::InvalidOption {
                name,
                value,
                requirement: "positive (infinite: not checked)",
            });
        }
    }
    let summary = (options.t_end / options.summary_step).ceil();
    if summary > MAX_SUMMARY_SAMPLES {
        return Err(SimulationError::TooManySummarySamples {
            needed: summary,
            limit: MAX_SUMMARY_SAMPLES,
            max_t_end: MAX_SUMMARY_SAMPLES * options.summary_step,
            summary_step: options.summary_step,
        });
    }
    let needed = output_count(options.t_end, options.output_step);
    if needed > options.max_output_samples as f64 {
        return Err(SimulationError::TooManyOutputSamples {
            needed,
            limit: options.max_output_samples,
        });
    }
    if !(options.rtol > 0.0 && options.rtol < 1.0) {
        return Err(SimulationError::InvalidOption {
            name: "rtol",
            value: options.rtol,
            requirement: "between 0 and 1 (exclusive)",
        });
    }
    Ok(())
}

/// Number of output samples a run from 0 to `t_end` every `dt` stores, as a
/// float (the request may be absurdly large).
pub fn output_count(t_end: f64, dt: f64) -> f64 {
    ((t_end / dt) - 1e-9).ceil().max(0.0) + 1.0
}

/// `0, dt, 2 dt, ...` up to `t_end`, with `t_end` itself as the last entry
/// (a grid point within `1e-9 dt` of `t_end` is replaced by it), generated
/// one at a time.
struct OutputGrid {
    t_end: f64,
    dt: f64,
    i: f64,
    done: bool,
}

impl Iterator for OutputGrid {
    type Item = f64;
    fn next(&mut self) -> Option<f64> {
        if self.done {
            return None;
        }
        let t = self.i * self.dt;
        self.i += 1.0;
        if t >= self.t_end - 1e-9 * self.dt {
            self.done = true;
            return Some(self.t_end);
        }
        Some(t)
    }
}

/// The quantities whose extremes a summary reports, each as a maximum:
/// `F_r` (largest radial force), `-F_r` (smallest) and `|F_s|`.
const QUANTITIES: usize = 3;

fn quantity(o: &TyreOutput, q: usize) -> f64 {
    match q {
        0 => o.radial_force,
        1 => -o.radial_force,
        _ => o.lateral_force.abs(),
    }
}

/// Fewest detection samples per accepted step (the step is cut into this
/// many equal parts at least).
const MIN_SAMPLES_PER_STEP: usize = 4;

/// Running maximum of one quantity of one tyre and its last two detection
/// samples in the current segment (to recognise a local maximum).
#[derive(Clone, Copy)]
struct Extreme {
    best: f64,
    time: f64,
    history: [(f64, f64); 2],
    len: usize,
}

impl Extreme {
    fn push(&mut self, t: f64, f: f64) {
        if self.len == 2 {
            self.history[0] = self.history[1];
            self.history[1] = (t, f);
        } else {
            self.history[self.len] = (t, f);
            self.len += 1;
        }
    }
}

/// Running extremes and lift-off state of one tyre.
struct Tracker {
    name: String,
    extremes: [Extreme; QUANTITIES],
    lifted: bool,
}

/// Brent's minimiser without derivatives (R. P. Brent, *Algorithms for
/// Minimization without Derivatives*, Prentice-Hall 1973, ch. 5, `localmin`)
/// applied to `-f`: the largest value of `f` on `[a, b]` and where, to a
/// relative time tolerance of `sqrt(eps)` (golden sections where a parabola
/// through the last three points is not trusted).
fn brent_max(f: &mut dyn FnMut(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    const CGOLD: f64 = 0.381_966_011_250_105_1;
    let (mut a, mut b) = (a, b);
    let mut x = a + CGOLD * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = -f(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e): (f64, f64) = (0.0, 0.0);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        let tol = 1.5e-8 * x.abs() + 1e-13;
        let t2 = 2.0 * tol;
        if (x - m).abs() <= t2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < t2 || b - u < t2 {
                    d = if x < m { tol } else { -tol };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < m { b - x } else { a - x };
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol {
            x + d
        } else if d > 0.0 {
            x + tol
        } else {
            x - tol
        };
        let fu = -f(u);
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, -fx)
}

/// The first instant in `(good, bad]` where `is_bad` holds, by bisection,
/// given that it fails at `good` and holds at `bad`: the returned time
/// always satisfies `is_bad`, within a few ulps of the crossing.
fn first_bad(is_bad: &mut dyn FnMut(f64) -> bool, mut good: f64, mut bad: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (good + bad);
        if mid <= good || mid >= bad {
            break;
        }
        if is_bad(mid) {
            bad = mid;
        } else {
            good = mid;
        }
    }
    bad
}

/// The dense output of the current step and of the step before it in the
/// same segment: brackets of a detection interval may straddle the two.
struct Trajectory {
    previous: DenseStep,
    current: DenseStep,
    has_previous: bool,
}

impl Trajectory {
    fn eval(&self, t: f64, x: &mut [f64]) {
        if self.has_previous && t < self.current.t_start() {
            self.previous.eval(t, x);
        } else {
            self.current.eval(t, x);
        }
    }
}

/// Everything the step callback of [`simulate`] updates: outputs,
/// summaries, lift-off events and the first failure.
struct Observer<'a, M: Model + ?Sized> {
    model: &'a M,
    input: &'a dyn GuidewayInput,
    description: &'a ModelDescription,
    bounds: Vec<f64>,
    summary_step: f64,
    trajectory: Trajectory,
    x: Vec<f64>,
    u: Vec<f64>,
    out: Vec<TyreOutput>,
    now: Vec<TyreOutput>,
    trackers: Vec<Tracker>,
    /// Brackets to refine: tyre, quantity, interval, in contact at its middle.
    candidates: Vec<(usize, usize, f64, f64, bool)>,
    /// The last detection sample of the segment (time), if any.
    last_sample: Option<f64>,
    outputs: std::iter::Peekable<OutputGrid>,
    times: Vec<f64>,
    states: Vec<Vec<f64>>,
    tyres: Vec<Vec<TyreOutput>>,
    /// Element outputs of the current output sample, and of every one.
    element_out: Vec<ElementOutput>,
    elements: Vec<Vec<ElementOutput>>,
    lift_off: Vec<LiftOff>,
    failure: Option<SimulationError>,
}

impl<M: Model + ?Sized> Observer<'_, M> {
    /// Tyre outputs on the trajectory at `t` into `self.out`, with the input
    /// where the integrator saw it.
    fn outputs_at(&mut self, t: f64) {
        self.trajectory.eval(t, &mut self.x);
        self.outputs_of_state(t);
    }

    /// Tyre outputs of the state already in `self.x` (the trajectory at `t`).
    fn outputs_of_state(&mut self, t: f64) {
        let ti = self.trajectory.current.input_time(t);
        self.input.value(ti, &mut self.u);
        self.model.tyre_outputs(ti, &self.x, &self.u, &mut self.out);
    }

    /// Index of the first coordinate beyond its divergence bound in `x`.
    fn escaped(&self) -> Option<usize> {
        let n = self.bounds.len();
        self.bounds
            .iter()
            .zip(self.x.get(n..).unwrap_or_default())
            .position(|(&bound, &q)| q.abs() > bound)
    }

    fn first_non_finite(out: &[TyreOutput]) -> Option<(usize, &'static str, f64)> {
        out.iter().enumerate().find_map(|(i, o)| {
            [
                ("radial force", o.radial_force),
                ("lateral force", o.lateral_force),
                ("cornering stiffness", o.cornering_stiffness),
            ]
            .into_iter()
            .find(|(_, v)| !v.is_finite())
            .map(|(q, v)| (i, q, v))
        })
    }

    /// Largest value of quantity `q` of tyre `i` on `[a, b]` and where.
    fn refine(&mut self, i: usize, q: usize, a: f64, b: f64) -> (f64, f64) {
        brent_max(
            &mut |t| {
                self.outputs_at(t);
                self.out.get(i).map_or(f64::NAN, |o| quantity(o, q))
            },
            a,
            b,
        )
    }

    /// The first instant in `(a, b]` where tyre `i`'s radial force is at or
    /// below zero, given that it is positive at `a` and not at `b`.
    fn contact_lost(&mut self, i: usize, a: f64, b: f64) -> f64 {
        first_bad(
            &mut |t| {
                self.outputs_at(t);
                self.out.get(i).is_none_or(|o| o.radial_force <= 0.0)
            },
            a,
            b,
        )
    }

    /// One detection sample at `t`: divergence, finiteness, extremes
    /// (refined on the dense output around every local maximum that may
    /// beat the running one) and lift-off.
    fn sample(&mut self, t: f64) -> ControlFlow<()> {
        self.trajectory.eval(t, &mut self.x);
        if self.escaped().is_some() {
            let t = match self.last_sample {
                Some(good) => first_bad(
                    &mut |s| {
                        self.trajectory.eval(s, &mut self.x);
                        self.escaped().is_some()
                    },
                    good,
                    t,
                ),
                None => t,
            };
            self.trajectory.eval(t, &mut self.x);
            let k = self.escaped().unwrap_or(0);
            let n = self.bounds.len();
            let coordinate = self.description.coordinates.get(k);
            self.failure = Some(SimulationError::Diverged {
                coordinate: coordinate.map(|c| c.name.clone()).unwrap_or_default(),
                time: t,
                value: self.x.get(n + k).copied().unwrap_or(f64::NAN),
                bound: self.bounds.get(k).copied().unwrap_or(f64::NAN),
                unit: match coordinate.map(|c| c.motion) {
                    Some(CoordinateMotion::Rotation(_)) => "rad",
                    _ => "m",
                },
            });
            return ControlFlow::Break(());
        }
        self.outputs_of_state(t);
        if Self::first_non_finite(&self.out).is_some() {
            let t = match self.last_sample {
                Some(good) => first_bad(
                    &mut |s| {
                        self.outputs_at(s);
                        Self::first_non_finite(&self.out).is_some()
                    },
                    good,
                    t,
                ),
                None => t,
            };
            self.outputs_at(t);
            if let Some((i, quantity, value)) = Self::first_non_finite(&self.out) {
                self.failure = Some(SimulationError::NonFiniteTyreOutput {
                    tyre: self
                        .trackers
                        .get(i)
                        .map(|k| k.name.clone())
                        .unwrap_or_default(),
                    time: self.trajectory.current.input_time(t),
                    quantity,
                    value,
                });
            }
            return ControlFlow::Break(());
        }
        let ts = self.trajectory.current.input_time(t);
        self.now.clone_from(&self.out);
        // Running maxima and candidate brackets; refinements after the pass.
        self.candidates.clear();
        for (i, (k, o)) in self.trackers.iter_mut().zip(&self.now).enumerate() {
            let values = [o.radial_force, -o.radial_force, o.lateral_force.abs()];
            for (q, (ex, &f)) in k.extremes.iter_mut().zip(&values).enumerate() {
                if f > ex.best {
                    ex.best = f;
                    ex.time = ts;
                }
                match ex.len {
                    2 => {
                        let ((t0, f0), (_, f1)) = (ex.history[0], ex.history[1]);
                        if f1 >= f0 && f1 >= f {
                            let margin = f1 - f0.min(f);
                            // `-F_r` near zero: a dip to lift-off may hide inside.
                            let dip = q == 1 && f1 < 0.0 && f1 + margin >= 0.0;
                            if f1 + margin > ex.best || dip {
                                self.candidates.push((i, q, t0, ts, f1 < 0.0));
                            }
                        }
                    }
                    1 => {
                        // One-sided at the start of a segment.
                        let (t0, f0) = ex.history[0];
                        if f0 >= f && f0 + (f0 - f) > ex.best {
                            self.candidates.push((i, q, t0, ts, false));
                        }
                    }
                    _ => {}
                }
                ex.push(ts, f);
            }
        }
        for c in 0..self.candidates.len() {
            let Some(&(i, q, a, b, in_contact)) = self.candidates.get(c) else {
                continue;
            };
            let (tm, fm) = self.refine(i, q, a, b);
            let Some(k) = self.trackers.get_mut(i) else {
                continue;
            };
            if let Some(ex) = k.extremes.get_mut(q) {
                if fm > ex.best {
                    ex.best = fm;
                    ex.time = tm;
                }
            }
            // A dip of the radial force to zero between samples that are all
            // in contact: lift-off and touch-down inside the bracket.
            if q == 1 && in_contact && fm >= 0.0 && !k.lifted {
                let tyre = k.name.clone();
                let time = self.contact_lost(i, a, tm);
                self.lift_off.push(LiftOff { tyre, time });
            }
        }
        // Lift-off: the radial force reaches zero.
        for i in 0..self.trackers.len() {
            let (Some(o), Some(lifted)) = (
                self.now.get(i).copied(),
                self.trackers.get(i).map(|k| k.lifted),
            ) else {
                continue;
            };
            let down = o.radial_force <= 0.0;
            if down && !lifted {
                let time = match self.last_sample {
                    Some(a) => self.contact_lost(i, a, t),
                    None => ts,
                };
                let name = self
                    .trackers
                    .get(i)
                    .map(|k| k.name.clone())
                    .unwrap_or_default();
                self.lift_off.push(LiftOff { tyre: name, time });
            }
            if let Some(k) = self.trackers.get_mut(i) {
                k.lifted = down;
            }
        }
        self.last_sample = Some(t);
        ControlFlow::Continue(())
    }

    /// Closes a segment: a maximum at its last sample may lie just before it.
    fn end_segment(&mut self) {
        for i in 0..self.trackers.len() {
            for q in 0..QUANTITIES {
                let Some(ex) = self
                    .trackers
                    .get(i)
                    .and_then(|k| k.extremes.get(q))
                    .copied()
                else {
                    continue;
                };
                if ex.len == 2 {
                    let ((t0, f0), (t1, f1)) = (ex.history[0], ex.history[1]);
                    if f1 >= f0 && f1 + (f1 - f0) > ex.best {
                        let (tm, fm) = self.refine(i, q, t0, t1);
                        if let Some(ex) =
                            self.trackers.get_mut(i).and_then(|k| k.extremes.get_mut(q))
                        {
                            if fm > ex.best {
                                (ex.best, ex.time) = (fm, tm);
                            }
                        }
                    }
                }
                if let Some(ex) = self.trackers.get_mut(i).and_then(|k| k.extremes.get_mut(q)) {
                    ex.len = 0;
                }
            }
        }
        self.last_sample = None;
    }

    /// Everything one accepted step contributes.
    fn step(&mut self, step: &DenseStep) -> ControlFlow<()> {
        if step.starts_segment() {
            if self.trajectory.current.h() > 0.0 {
                self.end_segment();
            }
            self.trajectory.current.clone_from(step);
            self.trajectory.has_previous = false;
            self.sample(step.t_start())?;
        } else {
            std::mem::swap(&mut self.trajectory.previous, &mut self.trajectory.current);
            self.trajectory.current.clone_from(step);
            self.trajectory.has_previous = true;
        }
        let (t0, h) = (step.t_start(), step.t_end() - step.t_start());
        let parts = ((h / self.summary_step).ceil() as usize).max(MIN_SAMPLES_PER_STEP);
        for j in 1..parts {
            self.sample(t0 + h * (j as f64 / parts as f64))?;
        }
        self.sample(step.t_end())?;
        // Output samples in this step (the first step also takes t = 0).
        while let Some(&s) = self.outputs.peek() {
            if s > step.t_end() {
                break;
            }
            self.outputs.next();
            step.eval(s, &mut self.x);
            // At a jump instant this is the post-jump input, as the output
            // has always shown it.
            self.input.value(s, &mut self.u);
            self.model.tyre_outputs(s, &self.x, &self.u, &mut self.out);
            if let Some((i, quantity, value)) = Self::first_non_finite(&self.out) {
                self.failure = Some(SimulationError::NonFiniteTyreOutput {
                    tyre: self
                        .trackers
                        .get(i)
                        .map(|k| k.name.clone())
                        .unwrap_or_default(),
                    time: s,
                    quantity,
                    value,
                });
                return ControlFlow::Break(());
            }
            if !self.element_out.is_empty() {
                self.model
                    .element_outputs(s, &self.x, &self.u, &mut self.element_out);
            }
            self.times.push(s);
            self.states.push(self.x.clone());
            self.tyres.push(self.out.clone());
            self.elements.push(self.element_out.clone());
        }
        ControlFlow::Continue(())
    }
}

/// Runs one adaptive integration (the pair of `options.method`) of `model`
/// under `input` from `x0` at `t = 0` to `options.t_end`, returning output
/// samples, tyre summaries and lift-off events. Use [`equilibrium_state`]
/// for the paper's start from rest.
///
/// The summaries are exact extremes of the tyre outputs along the
/// integrator's dense output (`docs/numerics.md`): every accepted step is
/// sampled at `max(4, h / summary_step)` equal parts, and around every local
/// maximum of the samples that may beat the running extreme Brent's method
/// locates the maximum on the dense output. Lift-off times are the instants
/// the radial force reaches zero, located by bisection.
pub fn simulate<M: Model + ?Sized>(
    model: &M,
    input: &dyn GuidewayInput,
    x0: &[f64],
    options: &SimulationOptions,
) -> Result<SimulationResult, SimulationError> {
    validate(options)?;
    let t_end = options.t_end;
    let description = model.description();
    let n_tyres = description.tyres.len();
    let n_outputs = output_count(t_end, options.output_step) as usize;
    let bounds: Vec<f64> = description
        .coordinates
        .iter()
        .map(|c| match c.motion {
            CoordinateMotion::Translation(_) => options.max_translation,
            CoordinateMotion::Rotation(_) => options.max_rotation,
        })
        .collect();
    let unset = Extreme {
        best: f64::NEG_INFINITY,
        time: f64::NAN,
        history: [(0.0, 0.0); 2],
        len: 0,
    };
    let trackers: Vec<Tracker> = description
        .tyres
        .iter()
        .map(|name| Tracker {
            name: name.clone(),
            extremes: [unset; QUANTITIES],
            lifted: false,
        })
        .collect();
    let mut observer = Observer {
        model,
        input,
        description: &description,
        bounds,
        summary_step: options.summary_step,
        trajectory: Trajectory {
            previous: DenseStep::default(),
            current: DenseStep::default(),
            has_previous: false,
        },
        x: vec![0.0; x0.len()],
        u: vec![0.0; description.input_len()],
        out: vec![TyreOutput::default(); n_tyres],
        now: vec![TyreOutput::default(); n_tyres],
        trackers,
        candidates: Vec::new(),
        last_sample: None,
        outputs: OutputGrid {
            t_end,
            dt: options.output_step,
            i: 0.0,
            done: false,
        }
        .peekable(),
        times: Vec::with_capacity(n_outputs),
        states: Vec::with_capacity(n_outputs),
        tyres: Vec::with_capacity(n_outputs),
        element_out: vec![ElementOutput::default(); description.elements.len()],
        elements: Vec::with_capacity(n_outputs),
        lift_off: Vec::new(),
        failure: None,
    };
    // The tyre outputs of the initial state first: a model that cannot
    // start names the tyre (the integrator would only name a state rate).
    if x0.len() == description.state_len() && x0.iter().all(|v| v.is_finite()) {
        observer.x.copy_from_slice(x0);
        input.value(0.0, &mut observer.u);
        model.tyre_outputs(0.0, x0, &observer.u, &mut observer.out);
        if let Some((i, quantity, value)) = Observer::<M>::first_non_finite(&observer.out) {
            return Err(SimulationError::NonFiniteTyreOutput {
                tyre: description.tyres.get(i).cloned().unwrap_or_default(),
                time: 0.0,
                quantity,
                value,
            });
        }
    }
    let integrator = Dopri5Options {
        method: options.method,
        rtol: options.rtol,
        atol: options.atol,
        max_steps: options.max_steps,
        ..Dopri5Options::default()
    };
    let integration = integrate(model, input, x0, 0.0, t_end, &integrator, &mut |step| {
        observer.step(step)
    });
    if let Some(e) = observer.failure {
        return Err(e);
    }
    let stats = integration?;
    observer.end_segment();
    let mut lift_off = observer.lift_off;
    // Dips found by a refinement may precede another tyre's event.
    lift_off.sort_by(|a, b| a.time.total_cmp(&b.time));
    Ok(SimulationResult {
        times: observer.times,
        states: observer.states,
        tyres: observer.tyres,
        elements: observer.elements,
        summary: observer
            .trackers
            .into_iter()
            .map(|k| {
                let [max_r, min_r, max_s] = k.extremes;
                TyreSummary {
                    tyre: k.name,
                    max_radial_force: max_r.best,
                    min_radial_force: -min_r.best,
                    max_abs_lateral_force: max_s.best,
                    time_of_max_radial_force: max_r.time,
                    time_of_max_abs_lateral_force: max_s.time,
                }
            })
            .collect(),
        lift_off,
        stats,
        description,
        input: input.describe(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::{Step, Steps};
    use crate::model::{CoordinateInfo, CoordinateMotion};

    /// A mass `m` on coordinate `z` between two tyres: `p` below (pushes up,
    /// compression `z_r - z`) and `q` above (pushes down, compression
    /// `z - z_r`), both preloaded with `F0`. Lateral forces are made up from
    /// the velocity so that their extremes can be checked too.
    struct Sandwich {
        m: f64,
        k: f64,
        c: f64,
        f0: f64,
    }

    impl Sandwich {
        fn forces(&self, x: &[f64], u: &[f64]) -> (f64, f64) {
            let (zdot, z) = (x[0], x[1]);
            let ds = u[0] - z;
            let p = self.f0 + self.k * ds - self.c * zdot;
            let q = self.f0 - self.k * ds + self.c * zdot;
            (p, q)
        }
    }

    impl Model for Sandwich {
        fn description(&self) -> ModelDescription {
            ModelDescription {
                spec: "sandwich".into(),
                model: 1,
                coordinates: vec![CoordinateInfo {
                    name: "z".into(),
                    motion: CoordinateMotion::Translation('z'),
                    input: "z_r".into(),
                    body: "body".into(),
                }],
                tyres: vec!["p".into(), "q".into()],
                elements: vec![],
            }
        }
        fn rhs(&self, _t: f64, x: &[f64], u: &[f64], d: &mut [f64]) {
            let (p, q) = self.forces(x, u);
            d[0] = (p - q) / self.m;
            d[1] = x[0];
        }
        fn tyre_outputs(&self, _t: f64, x: &[f64], u: &[f64], out: &mut [TyreOutput]) {
            let (p, q) = self.forces(x, u);
            out[0] = TyreOutput {
                radial_force: p,
                lateral_force: 100.0 * x[0],
                cornering_stiffness: 1.0,
            };
            out[1] = TyreOutput {
                radial_force: q,
                lateral_force: -50.0 * x[0],
                cornering_stiffness: 2.0,
            };
        }
    }

    const MODEL: Sandwich = Sandwich {
        m: 1000.0,
        k: 1e5,
        c: 1414.0,
        f0: 500.0,
    };

    fn step(amplitude: f64) -> Step {
        Step {
            time: 0.1,
            amplitude: vec![amplitude],
            coordinates: vec![],
        }
    }

    #[test]
    fn too_many_output_samples_are_refused_up_front() {
        // 10^5 s every 1 ms: 10^8 + 1 samples, more than the limit.
        let options = SimulationOptions {
            t_end: 1e4,
            output_step: 1e-3,
            ..Default::default()
        };
        let e = simulate(&MODEL, &step(0.01), &[0.0, 0.0], &options).unwrap_err();
        assert_eq!(
            e,
            SimulationError::TooManyOutputSamples {
                needed: 1e7 + 1.0,
                limit: DEFAULT_MAX_OUTPUT_SAMPLES
            }
        );
        assert!(e.to_string().contains("10000001 output samples"), "{e}");
        // 10^6 s at the default 1 ms detection spacing: 10^9 samples.
        let options = SimulationOptions {
            t_end: 1e6,
            output_step: 1000.0,
            ..Default::default()
        };
        let e = simulate(&MODEL, &step(0.01), &[0.0, 0.0], &options).unwrap_err();
        assert!(
            matches!(e, SimulationError::TooManySummarySamples { needed, .. } if needed == 1e9),
            "{e}"
        );
        assert!(e.to_string().contains("at most 100000 s"), "{e}");
    }

    #[test]
    fn a_long_coarse_run_stores_only_its_output_samples() {
        // 50 s at 10 s per output sample: six samples stored, while the
        // summary still sees every 0.1 ms instant (the step's first peak).
        let options = SimulationOptions {
            t_end: 50.0,
            output_step: 10.0,
            ..Default::default()
        };
        let r = simulate(&MODEL, &step(0.01), &[0.0, 0.0], &options).unwrap();
        assert_eq!(r.times, vec![0.0, 10.0, 20.0, 30.0, 40.0, 50.0]);
        assert_eq!(r.states.capacity(), 6);
        let p = r.tyre_summary("p").unwrap();
        assert_eq!(p.time_of_max_radial_force, 0.1);
        assert_eq!(p.max_radial_force, 500.0 + 1e5 * 0.01);
    }

    /// `z'' = +a z`: an unstable mass (negative stiffness).
    struct Unstable;
    impl Model for Unstable {
        fn description(&self) -> ModelDescription {
            MODEL.description()
        }
        fn rhs(&self, _t: f64, x: &[f64], u: &[f64], d: &mut [f64]) {
            d[0] = 100.0 * (x[1] + u[0]);
            d[1] = x[0];
        }
        fn tyre_outputs(&self, t: f64, x: &[f64], u: &[f64], out: &mut [TyreOutput]) {
            MODEL.tyre_outputs(t, x, u, out);
        }
    }

    #[test]
    fn divergence_past_the_bound_stops_the_run() {
        let options = SimulationOptions {
            max_translation: 1.0,
            ..Default::default()
        };
        // From rest, z = 0.01 (cosh(10 (t - 0.1)) - 1) passes 1 m at
        // t = 0.1 + acosh(101) / 10 = 0.6309 s (first 0.1 ms sample after).
        let e = simulate(&Unstable, &step(0.01), &[0.0, 0.0], &options).unwrap_err();
        match &e {
            SimulationError::Diverged {
                coordinate,
                time,
                value,
                bound,
                unit,
            } => {
                assert_eq!(coordinate, "z");
                let crossing = 0.1 + 101f64.acosh() / 10.0;
                assert!(*time >= crossing - 1e-6 && *time < crossing + 1.1e-4, "{e}");
                assert!(value.abs() > 1.0 && value.abs() < 1.01, "{e}");
                assert_eq!((*bound, *unit), (1.0, "m"));
            }
            other => panic!("expected divergence, got {other}"),
        }
        // Without a bound the same run ends "normally" with a huge value:
        // the bound is what turns it into an error.
        let r = simulate(&Unstable, &step(0.01), &[0.0, 0.0], &Default::default()).unwrap();
        // z(2 s) = 0.01 (cosh(19) - 1), about 9e5 m.
        assert!(r.coordinate_series(0).iter().any(|z| z.abs() > 8e5));
        let bad = SimulationOptions {
            max_rotation: 0.0,
            ..Default::default()
        };
        assert!(matches!(
            simulate(&MODEL, &step(0.01), &[0.0, 0.0], &bad),
            Err(SimulationError::InvalidOption {
                name: "max_rotation",
                ..
            })
        ));
    }

    #[test]
    fn a_dense_smooth_profile_does_not_restart_at_every_row() {
        // 2x10^6 rows over 2 s of a smooth 1 Hz sine: restarting at every
        // row needed more than 10^6 steps; the error control needs a few
        // hundred.
        let n = 2_000_000;
        let times: Vec<f64> = (0..n).map(|i| i as f64 * 1e-6).collect();
        let values: Vec<f64> = times
            .iter()
            .map(|t| 0.01 * (2.0 * std::f64::consts::PI * t).sin())
            .collect();
        let profile = crate::input::Profile::from_samples(times, values, 1);
        let options = SimulationOptions {
            t_end: 2.0,
            max_steps: 10_000,
            ..Default::default()
        };
        let r = simulate(&MODEL, &profile, &[0.0, 0.0], &options).unwrap();
        assert!(r.stats.accepted_steps < 10_000, "{:?}", r.stats);
        // The mass follows the slow sine closely (resonance at 1.6 Hz).
        let z_end = r.coordinate_series(0).last().copied().unwrap();
        assert!(z_end.abs() < 0.02, "{z_end}");
    }

    #[test]
    fn summary_includes_the_post_step_instant() {
        // The summary grid (1/34 s) does not contain 0.1 s, the output grid
        // (0.03 s) neither: the step instant must be added.
        let options = SimulationOptions {
            t_end: 1.0,
            output_step: 0.03,
            summary_step: 0.03,
            ..Default::default()
        };
        let x0 = equilibrium_state(&MODEL);
        let r = simulate(&MODEL, &step(0.01), &x0, &options).unwrap();
        let p = r.tyre_summary("p").unwrap();
        assert_eq!(p.time_of_max_radial_force, 0.1);
        assert_eq!(p.max_radial_force, 500.0 + 1e5 * 0.01);
        let q = r.tyre_summary("q").unwrap();
        assert_eq!(q.min_radial_force, 500.0 - 1e5 * 0.01);
        assert_eq!(q.max_radial_force, q.max_radial_force.max(500.0));

        // Output grid: 0, 0.03, ..., 0.99, 1.0.
        assert_eq!(r.times.len(), 35);
        assert_eq!(r.times.first(), Some(&0.0));
        assert_eq!(r.times.last(), Some(&1.0));
        assert_eq!(r.states.len(), r.times.len());
        assert_eq!(r.tyres.len(), r.times.len());
        assert!(r.tyres.iter().all(|s| s.len() == 2));
        assert_eq!(r.coordinate_index("z"), Some(0));
        assert_eq!(r.coordinate_series(0).len(), r.times.len());
        assert_eq!(r.tyre_index("q"), Some(1));
        assert_eq!(r.tyre_series(1)[0].radial_force, 500.0);
        assert!(r.input.contains("step"));
    }

    /// Closed form of the sandwich under a step `U` at 0.1 s from rest:
    /// `z'' + 2 zeta w z' + w^2 z = w^2 U`, `w^2 = 2k/m`, `2 zeta w = 2c/m`.
    fn exact(t: f64, amplitude: f64) -> (f64, f64) {
        if t < 0.1 {
            return (0.0, 0.0);
        }
        let w = (2.0 * MODEL.k / MODEL.m).sqrt();
        let sigma = MODEL.c / MODEL.m;
        let wd = (w * w - sigma * sigma).sqrt();
        let tau = t - 0.1;
        let e = (-sigma * tau).exp();
        let (s, c) = (wd * tau).sin_cos();
        let z = amplitude * (1.0 - e * (c + sigma / wd * s));
        let zdot = amplitude * e * w * w / wd * s;
        (zdot, z)
    }

    #[test]
    fn samples_and_extremes_match_the_closed_form() {
        let options = SimulationOptions {
            t_end: 1.0,
            output_step: 1e-3,
            ..Default::default()
        };
        let x0 = equilibrium_state(&MODEL);
        let r = simulate(&MODEL, &step(0.01), &x0, &options).unwrap();
        for (t, x) in r.times.iter().zip(&r.states) {
            let (zdot, z) = exact(*t, 0.01);
            assert!((x[0] - zdot).abs() < 1e-8 && (x[1] - z).abs() < 1e-9, "{t}");
        }
        // Brute-force extremes of |F_s| of tyre p on a fine grid.
        let mut best = (0.0, 0.0);
        for i in 0..=100_000 {
            let t = i as f64 * 1e-5;
            let f = 100.0 * exact(t, 0.01).0.abs();
            if f > best.0 {
                best = (f, t);
            }
        }
        let p = r.tyre_summary("p").unwrap();
        assert!((p.max_abs_lateral_force - best.0).abs() < 1e-3 * best.0);
        assert!((p.time_of_max_abs_lateral_force - best.1).abs() < 2e-4);
        let q = r.tyre_summary("q").unwrap();
        assert!((q.max_abs_lateral_force - best.0 / 2.0).abs() < 1e-3 * best.0);
    }

    #[test]
    fn extremes_are_those_of_the_solution_not_of_a_grid() {
        // |F_s| of p is 100 |zdot|; zdot = U w^2 / wd e^(-sigma tau) sin(wd tau)
        // peaks where tan(wd tau) = wd / sigma (derived by hand).
        let w = (2.0 * MODEL.k / MODEL.m).sqrt();
        let sigma = MODEL.c / MODEL.m;
        let wd = (w * w - sigma * sigma).sqrt();
        let tau = (wd / sigma).atan() / wd;
        let peak = 100.0 * 0.01 * w * w / wd * (-sigma * tau).exp() * (wd * tau).sin();
        for method in [Method::Dopri5, Method::Dop853, Method::Radau5, Method::Auto] {
            let options = SimulationOptions {
                t_end: 1.0,
                rtol: 1e-10,
                atol: 1e-12,
                method,
                ..Default::default()
            };
            let r = simulate(&MODEL, &step(0.01), &[0.0, 0.0], &options).unwrap();
            let p = r.tyre_summary("p").unwrap();
            let rel = (p.max_abs_lateral_force - peak).abs() / peak;
            assert!(
                rel < 1e-8,
                "{method:?}: {} vs {peak} ({rel:e})",
                p.max_abs_lateral_force
            );
            assert!(
                (p.time_of_max_abs_lateral_force - (0.1 + tau)).abs() < 1e-6,
                "{method:?}: {} vs {}",
                p.time_of_max_abs_lateral_force,
                0.1 + tau
            );
            // Lift-off of p at the instant its force reaches zero.
            let event = r.lift_off.iter().find(|l| l.tyre == "p").unwrap();
            let (zdot, z) = exact(event.time, 0.01);
            let f = MODEL.f0 + MODEL.k * (0.01 - z) - MODEL.c * zdot;
            // Zero up to the integration error (k = 1e5 N/m times ~1e-12 m).
            assert!(f.abs() < 1e-4, "{method:?}: F_p = {f} at {}", event.time);
        }
    }

    /// A slow oscillator whose tyre `p` is unloaded by a narrow pulse in
    /// time: `F_r = 1 - 1.1 exp(-((t - 0.5) / 0.01)^2)`, below zero only for
    /// `|t - 0.5| < 0.01 sqrt(ln 1.1)` (3.1 ms).
    struct Pulse;
    impl Model for Pulse {
        fn description(&self) -> ModelDescription {
            let mut d = MODEL.description();
            d.tyres.truncate(1);
            d
        }
        fn rhs(&self, _t: f64, x: &[f64], _u: &[f64], d: &mut [f64]) {
            d[0] = -x[1];
            d[1] = x[0];
        }
        fn tyre_outputs(&self, t: f64, _x: &[f64], _u: &[f64], out: &mut [TyreOutput]) {
            out[0] = TyreOutput {
                radial_force: 1.0 - 1.1 * (-((t - 0.5) / 0.01).powi(2)).exp(),
                lateral_force: 0.0,
                cornering_stiffness: 1.0,
            };
        }
    }

    #[test]
    fn a_dip_between_detection_samples_is_found() {
        // Steps of about 0.1 s and a spacing of at most a quarter of a step:
        // the detection samples are far coarser than the dip.
        let options = SimulationOptions {
            t_end: 1.0,
            output_step: 0.5,
            summary_step: 1.0,
            rtol: 1e-6,
            atol: 1e-6,
            ..Default::default()
        };
        let r = simulate(&Pulse, &Steps(vec![]), &[1.0, 0.0], &options).unwrap();
        assert!(r.stats.accepted_steps < 40, "{:?}", r.stats);
        let p = &r.summary[0];
        assert!(
            (p.min_radial_force - (-0.1)).abs() < 1e-9,
            "{}",
            p.min_radial_force
        );
        assert_eq!(r.lift_off.len(), 1, "{:?}", r.lift_off);
        let onset = 0.5 - 0.01 * 1.1f64.ln().sqrt();
        assert!(
            (r.lift_off[0].time - onset).abs() < 1e-9,
            "{:?} vs {onset}",
            r.lift_off
        );
    }

    #[test]
    fn lift_off_is_reported() {
        let options = SimulationOptions {
            t_end: 1.0,
            ..Default::default()
        };
        let x0 = equilibrium_state(&MODEL);
        let r = simulate(&MODEL, &step(0.01), &x0, &options).unwrap();
        // q is unloaded by the step: F_q = 500 - 1000 < 0 at exactly 0.1 s.
        let first = r.lift_off.first().unwrap();
        assert_eq!(first.tyre, "q");
        assert_eq!(first.time, 0.1);
        // Both tyres lift off at times (the overshoot unloads p); every event
        // starts an interval where the force is <= 0, in time order per tyre.
        for tyre in ["p", "q"] {
            let events: Vec<f64> = r
                .lift_off
                .iter()
                .filter(|l| l.tyre == tyre)
                .map(|l| l.time)
                .collect();
            assert!(!events.is_empty(), "{tyre}");
            assert!(events.windows(2).all(|w| w[0] < w[1]));
        }
        for l in &r.lift_off {
            let (zdot, z) = exact(l.time, 0.01);
            let ds = 0.01 - z;
            let f = if l.tyre == "p" {
                MODEL.f0 + MODEL.k * ds - MODEL.c * zdot
            } else {
                MODEL.f0 - MODEL.k * ds + MODEL.c * zdot
            };
            assert!(f <= 1e-3, "{l:?}: {f}");
            // The sample just before the event was still in contact.
            let t = l.time - 1e-4;
            let (zdot, z) = exact(t, 0.01);
            let ds = if t >= 0.1 { 0.01 } else { 0.0 } - z;
            let before = if l.tyre == "p" {
                MODEL.f0 + MODEL.k * ds - MODEL.c * zdot
            } else {
                MODEL.f0 - MODEL.k * ds + MODEL.c * zdot
            };
            assert!(before > -1e-3, "{l:?}: {before}");
        }
        // A smaller step keeps both tyres in contact.
        let r = simulate(&MODEL, &step(0.004), &x0, &options).unwrap();
        assert!(r.lift_off.is_empty(), "{:?}", r.lift_off);
        assert!(r.tyre_summary("q").unwrap().min_radial_force > 0.0);
    }

    /// Tyre outputs turn NaN after 0.3 s.
    struct BadTyre;
    impl Model for BadTyre {
        fn description(&self) -> ModelDescription {
            MODEL.description()
        }
        fn rhs(&self, t: f64, x: &[f64], u: &[f64], d: &mut [f64]) {
            MODEL.rhs(t, x, u, d);
        }
        fn tyre_outputs(&self, t: f64, x: &[f64], u: &[f64], out: &mut [TyreOutput]) {
            MODEL.tyre_outputs(t, x, u, out);
            if t > 0.3 {
                out[1].cornering_stiffness = f64::NAN;
            }
        }
    }

    #[test]
    fn non_finite_tyre_output_is_an_error() {
        let options = SimulationOptions {
            t_end: 1.0,
            ..Default::default()
        };
        let e = simulate(&BadTyre, &step(0.01), &[0.0, 0.0], &options).unwrap_err();
        match &e {
            SimulationError::NonFiniteTyreOutput {
                tyre,
                time,
                quantity,
                ..
            } => {
                assert_eq!(tyre, "q");
                assert!(*time > 0.3 && *time <= 0.3 + 1e-4 + 1e-12, "{time}");
                assert_eq!(*quantity, "cornering stiffness");
            }
            other => panic!("unexpected {other}"),
        }
        assert!(e.to_string().contains("tyre `q`"), "{e}");
    }

    #[test]
    fn options_are_validated() {
        let x0 = [0.0, 0.0];
        let none = Steps(vec![]);
        for (bad, name) in [
            (
                SimulationOptions {
                    t_end: 0.0,
                    ..Default::default()
                },
                "t_end",
            ),
            (
                SimulationOptions {
                    output_step: f64::NAN,
                    ..Default::default()
                },
                "output_step",
            ),
            (
                SimulationOptions {
                    summary_step: -1.0,
                    ..Default::default()
                },
                "summary_step",
            ),
            (
                SimulationOptions {
                    rtol: 1.0,
                    ..Default::default()
                },
                "rtol",
            ),
        ] {
            let e = simulate(&MODEL, &none, &x0, &bad).unwrap_err();
            assert!(
                matches!(e, SimulationError::InvalidOption { name: n, .. } if n == name),
                "{e}"
            );
        }
        let e = simulate(&MODEL, &none, &[0.0], &SimulationOptions::default()).unwrap_err();
        assert!(matches!(
            e,
            SimulationError::Integration(IntegrationError::StateLength { .. })
        ));
    }

    fn output_grid(t_end: f64, dt: f64) -> Vec<f64> {
        let g: Vec<f64> = OutputGrid {
            t_end,
            dt,
            i: 0.0,
            done: false,
        }
        .collect();
        assert_eq!(g.len() as f64, output_count(t_end, dt), "{t_end} {dt}");
        g
    }

    #[test]
    fn output_grid_ends_at_t_end() {
        assert_eq!(output_grid(1.0, 0.5), vec![0.0, 0.5, 1.0]);
        assert_eq!(output_grid(1.0, 0.3).len(), 5);
        assert_eq!(output_grid(1.0, 0.3).last(), Some(&1.0));
        let g = output_grid(2.0, 1e-3);
        assert_eq!(g.len(), 2001);
        assert_eq!(g.last(), Some(&2.0));
        assert_eq!(output_grid(0.1, 1.0), vec![0.0, 0.1]);
        assert_eq!(output_grid(1.0, 1.0 / 3.0).len(), 4);
    }

    #[test]
    fn result_serialises_to_json_friendly_types() {
        // Only checks that the Serialize impls exist (the CLI writes JSON).
        fn is_serialize<T: Serialize>() {}
        is_serialize::<SimulationResult>();
        is_serialize::<TyreSummary>();
        is_serialize::<LiftOff>();
        is_serialize::<IntegrationStats>();
    }
}
