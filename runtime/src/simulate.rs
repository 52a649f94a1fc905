//! The simulation driver: one adaptive integration of a model under a
//! guideway input, sampled on an output grid, with per-tyre force summaries
//! and lift-off detection on a finer grid that includes every input jump
//! instant (evaluated just after the jump) and the end time.
//!
//! Both grids are generated as the integration goes and the summaries are
//! updated on the fly: only the output samples are stored, so memory does not
//! grow with `t_end` when the output is coarse.

use crate::input::GuidewayInput;
use crate::integrate::{dopri5_streaming, Dopri5Options, IntegrationError, IntegrationStats};
use crate::model::{CoordinateMotion, Model, ModelDescription, TyreOutput};
use serde::Serialize;
use std::ops::ControlFlow;
use thiserror::Error;

/// Default limit of stored output samples (`t_end / output_step + 1`): a
/// million samples hold about 0.3 GB for the shipped specs, more as JSON.
pub const DEFAULT_MAX_OUTPUT_SAMPLES: usize = 1_000_000;

/// Most summary samples (`t_end / summary_step`) a run may take: each costs
/// a tyre-output evaluation (about 0.5 us with the tape), so 10^8 of them
/// (`t_end` = 10^4 s at the default 0.1 ms) take about a minute. Longer
/// requests are refused up front.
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
    /// Largest spacing of the summary/lift-off grid (s); 0.1 ms by default.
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
}

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            t_end: 2.0,
            output_step: 1e-3,
            rtol: 1e-8,
            atol: 1e-10,
            summary_step: 1e-4,
            max_output_samples: DEFAULT_MAX_OUTPUT_SAMPLES,
            max_steps: DEFAULT_MAX_STEPS,
            max_translation: f64::INFINITY,
            max_rotation: f64::INFINITY,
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

/// The summary grid `t_end * i / n`, `i = 0..=n`, the last one exactly
/// `t_end`, generated one at a time.
struct SummaryGrid {
    t_end: f64,
    n: usize,
    i: usize,
}

impl Iterator for SummaryGrid {
    type Item = f64;
    fn next(&mut self) -> Option<f64> {
        if self.i > self.n {
            return None;
        }
        let i = self.i;
        self.i += 1;
        Some(if i == self.n {
            self.t_end
        } else {
            self.t_end * (i as f64 / self.n as f64)
        })
    }
}

/// Every sample instant of a run, in time order, each once, flagged when it
/// is an output sample: the merge of the output grid, the summary grid and
/// the input's jump instants (the same list as sorting their union and
/// merging equal times). Deterministic, so that the integrator and the
/// observer can each walk their own copy.
struct SampleGrid {
    outputs: std::iter::Peekable<OutputGrid>,
    summary: std::iter::Peekable<SummaryGrid>,
    jumps: std::iter::Peekable<std::vec::IntoIter<f64>>,
    pending: Option<(f64, bool)>,
}

impl SampleGrid {
    fn new(options: &SimulationOptions, jumps: &[f64]) -> Self {
        let t_end = options.t_end;
        let n = (t_end / options.summary_step).ceil().max(1.0) as usize;
        let mut jumps: Vec<f64> = jumps
            .iter()
            .copied()
            .filter(|&d| d.is_finite() && (0.0..=t_end).contains(&d))
            .collect();
        jumps.sort_by(f64::total_cmp);
        SampleGrid {
            outputs: OutputGrid {
                t_end,
                dt: options.output_step,
                i: 0.0,
                done: false,
            }
            .peekable(),
            summary: SummaryGrid { t_end, n, i: 0 }.peekable(),
            jumps: jumps.into_iter().peekable(),
            pending: None,
        }
    }

    /// The earliest head of the three streams, consumed, with its flag.
    fn pop_earliest(&mut self) -> Option<(f64, bool)> {
        let heads = [
            self.outputs.peek().copied(),
            self.summary.peek().copied(),
            self.jumps.peek().copied(),
        ];
        let (which, t) = heads
            .iter()
            .enumerate()
            .filter_map(|(k, h)| h.map(|t| (k, t)))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        match which {
            0 => self.outputs.next(),
            1 => self.summary.next(),
            _ => self.jumps.next(),
        };
        Some((t, which == 0))
    }
}

impl Iterator for SampleGrid {
    type Item = (f64, bool);
    fn next(&mut self) -> Option<(f64, bool)> {
        loop {
            match (self.pending, self.pop_earliest()) {
                (None, None) => return None,
                (None, Some(first)) => self.pending = Some(first),
                (Some(p), None) => {
                    self.pending = None;
                    return Some(p);
                }
                (Some(p), Some((t, is_output))) if p.0 == t => {
                    self.pending = Some((t, p.1 | is_output));
                }
                (Some(p), Some(next)) => {
                    self.pending = Some(next);
                    return Some(p);
                }
            }
        }
    }
}

/// Running extremes and lift-off state of one tyre.
struct Tracker {
    summary: TyreSummary,
    lifted: bool,
}

/// Runs one DOPRI5 integration of `model` under `input` from `x0` at `t = 0`
/// to `options.t_end`, returning output samples, tyre summaries and lift-off
/// events. Use [`equilibrium_state`] for the paper's start from rest.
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

    let jumps = input.discontinuities();
    let mut integrator_samples = SampleGrid::new(options, &jumps).map(|(t, _)| t);
    let mut observer_samples = SampleGrid::new(options, &jumps);
    let n_outputs = output_count(t_end, options.output_step) as usize;
    let n = description.coordinates.len();
    let bounds: Vec<f64> = description
        .coordinates
        .iter()
        .map(|c| match c.motion {
            CoordinateMotion::Translation(_) => options.max_translation,
            CoordinateMotion::Rotation(_) => options.max_rotation,
        })
        .collect();

    let mut trackers: Vec<Tracker> = description
        .tyres
        .iter()
        .map(|name| Tracker {
            summary: TyreSummary {
                tyre: name.clone(),
                max_radial_force: f64::NEG_INFINITY,
                min_radial_force: f64::INFINITY,
                max_abs_lateral_force: f64::NEG_INFINITY,
                time_of_max_radial_force: f64::NAN,
                time_of_max_abs_lateral_force: f64::NAN,
            },
            lifted: false,
        })
        .collect();
    let mut times = Vec::with_capacity(n_outputs);
    let mut states = Vec::with_capacity(n_outputs);
    let mut tyres = Vec::with_capacity(n_outputs);
    let mut lift_off = Vec::new();
    let mut failure: Option<SimulationError> = None;
    let mut u = vec![0.0; description.input_len()];
    let mut out = vec![TyreOutput::default(); n_tyres];

    let mut observer = |t: f64, x: &[f64]| -> ControlFlow<()> {
        let is_output = observer_samples.next().is_some_and(|s| s.1);
        let escaped = bounds
            .iter()
            .zip(x.get(n..).unwrap_or_default())
            .position(|(&bound, &q)| q.abs() > bound);
        if let Some(k) = escaped {
            failure = Some(SimulationError::Diverged {
                coordinate: description
                    .coordinates
                    .get(k)
                    .map(|c| c.name.clone())
                    .unwrap_or_default(),
                time: t,
                value: x.get(n + k).copied().unwrap_or(f64::NAN),
                bound: bounds.get(k).copied().unwrap_or(f64::NAN),
                unit: match description.coordinates.get(k).map(|c| c.motion) {
                    Some(CoordinateMotion::Rotation(_)) => "rad",
                    _ => "m",
                },
            });
            return ControlFlow::Break(());
        }
        // At a jump instant this is the post-jump input: the instant just
        // after the step.
        input.value(t, &mut u);
        model.tyre_outputs(t, x, &u, &mut out);
        for (tracker, o) in trackers.iter_mut().zip(&out) {
            let bad = [
                ("radial force", o.radial_force),
                ("lateral force", o.lateral_force),
                ("cornering stiffness", o.cornering_stiffness),
            ]
            .into_iter()
            .find(|(_, v)| !v.is_finite());
            if let Some((quantity, value)) = bad {
                failure = Some(SimulationError::NonFiniteTyreOutput {
                    tyre: tracker.summary.tyre.clone(),
                    time: t,
                    quantity,
                    value,
                });
                return ControlFlow::Break(());
            }
            let s = &mut tracker.summary;
            if o.radial_force > s.max_radial_force {
                s.max_radial_force = o.radial_force;
                s.time_of_max_radial_force = t;
            }
            s.min_radial_force = s.min_radial_force.min(o.radial_force);
            if o.lateral_force.abs() > s.max_abs_lateral_force {
                s.max_abs_lateral_force = o.lateral_force.abs();
                s.time_of_max_abs_lateral_force = t;
            }
            if o.radial_force <= 0.0 {
                if !tracker.lifted {
                    lift_off.push(LiftOff {
                        tyre: s.tyre.clone(),
                        time: t,
                    });
                }
                tracker.lifted = true;
            } else {
                tracker.lifted = false;
            }
        }
        if is_output {
            times.push(t);
            states.push(x.to_vec());
            tyres.push(out.clone());
        }
        ControlFlow::Continue(())
    };

    let dopri = Dopri5Options {
        rtol: options.rtol,
        atol: options.atol,
        max_steps: options.max_steps,
        ..Dopri5Options::default()
    };
    let integration = dopri5_streaming(
        model,
        input,
        x0,
        0.0,
        &mut integrator_samples,
        t_end,
        &dopri,
        &mut observer,
    );
    if let Some(e) = failure {
        return Err(e);
    }
    let stats = integration?;
    Ok(SimulationResult {
        times,
        states,
        tyres,
        summary: trackers.into_iter().map(|t| t.summary).collect(),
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
        let options = SimulationOptions {
            t_end: 1e5,
            output_step: 100.0,
            ..Default::default()
        };
        let e = simulate(&MODEL, &step(0.01), &[0.0, 0.0], &options).unwrap_err();
        assert!(
            matches!(e, SimulationError::TooManySummarySamples { needed, .. } if needed == 1e9),
            "{e}"
        );
        assert!(e.to_string().contains("at most 10000 s"), "{e}");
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

    /// The sample list as it was built before streaming: the union of the
    /// three grids, stably sorted, equal times merged.
    fn stored_sample_list(options: &SimulationOptions, jumps: &[f64]) -> Vec<(f64, bool)> {
        let t_end = options.t_end;
        let n_summary = (t_end / options.summary_step).ceil().max(1.0) as usize;
        let mut samples: Vec<(f64, bool)> = output_grid(t_end, options.output_step)
            .into_iter()
            .map(|t| (t, true))
            .collect();
        samples.extend((0..=n_summary).map(|i| {
            let t = if i == n_summary {
                t_end
            } else {
                t_end * (i as f64 / n_summary as f64)
            };
            (t, false)
        }));
        samples.extend(
            jumps
                .iter()
                .copied()
                .filter(|&d| d.is_finite() && (0.0..=t_end).contains(&d))
                .map(|d| (d, false)),
        );
        samples.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut merged: Vec<(f64, bool)> = Vec::new();
        for (t, is_output) in samples {
            match merged.last_mut() {
                Some(last) if last.0 == t => last.1 |= is_output,
                _ => merged.push((t, is_output)),
            }
        }
        merged
    }

    #[test]
    fn streamed_samples_are_the_stored_list() {
        for (t_end, output_step, summary_step, jumps) in [
            (2.0, 1e-3, 1e-4, vec![0.1]),
            (2.0, 1e-3, 1e-4, vec![]),
            (1.0, 0.3, 0.03, vec![0.1, 0.1, 0.5, 3.0, -1.0, f64::NAN]),
            (0.7, 0.07, 0.1, vec![0.7, 0.0]),
            (1e-3, 1.0, 1e-4, vec![0.1]),
        ] {
            let options = SimulationOptions {
                t_end,
                output_step,
                summary_step,
                ..SimulationOptions::default()
            };
            let streamed: Vec<(f64, bool)> = SampleGrid::new(&options, &jumps).collect();
            assert_eq!(
                streamed,
                stored_sample_list(&options, &jumps),
                "{options:?}"
            );
        }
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
