//! The time integrator for a [`Model`] driven by a [`GuidewayInput`]:
//! adaptive Dormand-Prince 5(4) with dense output.
//!
//! It stops exactly at every input jump and restarts there with a fresh first
//! stage evaluated with the post-jump input; no step ever straddles a jump.
//! Inside a segment `[t_a, t_b)` the input is evaluated at most at the last
//! float before `t_b`, so the pre-jump input is used up to the end of the
//! segment. States at requested sample times come from Hairer's 4th-order
//! dense output of each step, without stepping to them. Sample times may be
//! streamed ([`dopri5_streaming`]) so that memory does not grow with the
//! number of samples.

use crate::input::GuidewayInput;
use crate::model::Model;
use serde::Serialize;
use std::ops::ControlFlow;
use thiserror::Error;

/// Work counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct IntegrationStats {
    /// Steps accepted (each advances time).
    pub accepted_steps: usize,
    /// Steps rejected by the error control (or because a stage was not finite).
    pub rejected_steps: usize,
    /// Right-hand-side evaluations.
    pub rhs_calls: usize,
}

/// Why an integration could not be carried out.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IntegrationError {
    /// The right-hand side produced NaN or infinity.
    #[error(
        "the right-hand side is not finite at t = {time} s: component {index} (`{name}`) is {value}"
    )]
    NonFiniteRhs {
        /// Time of the evaluation (s).
        time: f64,
        /// Index of the state component.
        index: usize,
        /// Name of the state component (`<coordinate>dot` or `<coordinate>`).
        name: String,
        /// The offending value.
        value: f64,
    },
    /// The initial state has NaN or infinite entries.
    #[error("the initial state is not finite: component {index} (`{name}`) is {value}")]
    NonFiniteInitialState {
        /// Index of the state component.
        index: usize,
        /// Name of the state component.
        name: String,
        /// The offending value.
        value: f64,
    },
    /// The initial state has the wrong length.
    #[error("the initial state has {found} components but the model's state has {expected}")]
    StateLength {
        /// Length of the model's state.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// The time span is empty, reversed or not finite.
    #[error("the time span from t0 = {t0} s to t_end = {t_end} s is invalid: t_end must be finite and greater than t0")]
    InvalidTimeSpan {
        /// Start time (s).
        t0: f64,
        /// End time (s).
        t_end: f64,
    },
    /// Sample times unsorted or outside the time span.
    #[error("sample time {index} (t = {time} s) is invalid: {reason}")]
    InvalidSampleTime {
        /// Index in the sample list.
        index: usize,
        /// The sample time (s).
        time: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// An integrator option out of range.
    #[error("the integrator option `{name}` = {value} is invalid: it must be {requirement}")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// The adaptive step size fell below the floor.
    #[error("the step size collapsed to {step:e} s at t = {time} s (floor {h_min:e} s): the response changes too fast here (stiff or diverging model?)")]
    StepSizeCollapse {
        /// Time reached (s).
        time: f64,
        /// Proposed step (s).
        step: f64,
        /// The floor (s).
        h_min: f64,
    },
    /// The step budget ran out.
    #[error("the integration needed more than {max_steps} steps and stopped at t = {time} s; loosen the tolerances or raise the step budget `max_steps`")]
    TooManySteps {
        /// Budget.
        max_steps: usize,
        /// Time reached (s).
        time: f64,
    },
}

/// Options of the adaptive Dormand-Prince 5(4) integrator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Dopri5Options {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (state units).
    pub atol: f64,
    /// First step (s) of the run; estimated from the right-hand side when
    /// `None`. After each discontinuity the step is always re-estimated.
    pub h_initial: Option<f64>,
    /// Floor of the step size (s): a step rejected below it is an error.
    pub h_min: f64,
    /// Ceiling of the step size (s).
    pub h_max: f64,
    /// Budget of attempted steps.
    pub max_steps: usize,
    /// Stabilised (PI, Lund) step-size control with `beta = 0.04`; plain
    /// I control when false.
    pub pi_control: bool,
}

impl Default for Dopri5Options {
    fn default() -> Self {
        Dopri5Options {
            rtol: 1e-8,
            atol: 1e-10,
            h_initial: None,
            h_min: 1e-12,
            h_max: f64::INFINITY,
            max_steps: 1_000_000,
            pi_control: true,
        }
    }
}

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimate: 5th-order minus embedded 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer, CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

/// The largest float below `x` (the instant just before a jump at `x`).
fn prev_float(x: f64) -> f64 {
    if !x.is_finite() {
        return x;
    }
    if x == 0.0 {
        return -f64::from_bits(1);
    }
    let bits = x.to_bits();
    if x > 0.0 {
        f64::from_bits(bits - 1)
    } else {
        f64::from_bits(bits + 1)
    }
}

/// The right-hand side with the input attached and calls counted.
struct Rhs<'a, M: Model + ?Sized> {
    model: &'a M,
    input: &'a dyn GuidewayInput,
    u: Vec<f64>,
    calls: usize,
}

/// A non-finite right-hand-side value: time, component, value.
#[derive(Debug, Clone, Copy)]
struct Bad {
    time: f64,
    index: usize,
    value: f64,
}

impl<M: Model + ?Sized> Rhs<'_, M> {
    /// Evaluates `f(t, x, x_r(t))` with `t` capped at `t_cap` (the last float
    /// of the current segment), checking every component.
    fn eval(&mut self, t: f64, t_cap: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Bad> {
        let t = t.min(t_cap);
        self.input.value(t, &mut self.u);
        self.model.rhs(t, x, &self.u, dx);
        self.calls += 1;
        match dx.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(index) => Err(Bad {
                time: t,
                index,
                value: dx.get(index).copied().unwrap_or(f64::NAN),
            }),
        }
    }
}

fn non_finite<M: Model + ?Sized>(model: &M, bad: Bad) -> IntegrationError {
    IntegrationError::NonFiniteRhs {
        time: bad.time,
        index: bad.index,
        name: model.description().state_name(bad.index),
        value: bad.value,
    }
}

/// Checks the initial state and the time span, and returns the segment
/// ends: every input jump strictly inside `(t0, t_end)`, then `t_end`.
fn prepare<M: Model + ?Sized>(
    model: &M,
    input: &dyn GuidewayInput,
    x0: &[f64],
    t0: f64,
    t_end: f64,
) -> Result<Vec<f64>, IntegrationError> {
    let description = model.description();
    let expected = description.state_len();
    if x0.len() != expected {
        return Err(IntegrationError::StateLength {
            expected,
            found: x0.len(),
        });
    }
    if let Some(index) = x0.iter().position(|v| !v.is_finite()) {
        return Err(IntegrationError::NonFiniteInitialState {
            index,
            name: description.state_name(index),
            value: x0.get(index).copied().unwrap_or(f64::NAN),
        });
    }
    if !t0.is_finite() || !t_end.is_finite() || t_end <= t0 {
        return Err(IntegrationError::InvalidTimeSpan { t0, t_end });
    }
    let mut stops: Vec<f64> = input
        .discontinuities()
        .into_iter()
        .filter(|&d| d.is_finite() && d > t0 && d < t_end)
        .collect();
    stops.sort_by(f64::total_cmp);
    stops.dedup();
    stops.push(t_end);
    Ok(stops)
}

/// Sample times pulled one at a time from a stream and checked as they come
/// (finite, inside the span, non-decreasing), so that none is ever stored.
struct Samples<'a> {
    source: &'a mut dyn Iterator<Item = f64>,
    peeked: Option<f64>,
    index: usize,
    previous: f64,
    t0: f64,
    t_end: f64,
}

impl<'a> Samples<'a> {
    fn new(source: &'a mut dyn Iterator<Item = f64>, t0: f64, t_end: f64) -> Self {
        Samples {
            source,
            peeked: None,
            index: 0,
            previous: t0,
            t0,
            t_end,
        }
    }

    /// The next sample time, checked, without consuming it.
    fn peek(&mut self) -> Result<Option<f64>, IntegrationError> {
        if self.peeked.is_none() {
            let Some(time) = self.source.next() else {
                return Ok(None);
            };
            let reason = if !time.is_finite() {
                Some("it is not finite")
            } else if time < self.t0 || time > self.t_end {
                Some("it lies outside the integration span")
            } else if time < self.previous {
                Some("sample times must be sorted in increasing order")
            } else {
                None
            };
            if let Some(reason) = reason {
                return Err(IntegrationError::InvalidSampleTime {
                    index: self.index,
                    time,
                    reason,
                });
            }
            self.peeked = Some(time);
        }
        Ok(self.peeked)
    }

    /// Consumes the sample returned by the last `peek`.
    fn advance(&mut self) {
        if let Some(time) = self.peeked.take() {
            self.previous = time;
            self.index += 1;
        }
    }
}

/// Checks every sample time up front (the slice form reports a bad sample
/// before any work is done).
fn check_samples(sample_times: &[f64], t0: f64, t_end: f64) -> Result<(), IntegrationError> {
    let mut iter = sample_times.iter().copied();
    let mut samples = Samples::new(&mut iter, t0, t_end);
    while samples.peek()?.is_some() {
        samples.advance();
    }
    Ok(())
}

fn check_positive(name: &'static str, value: f64) -> Result<(), IntegrationError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(IntegrationError::InvalidOption {
            name,
            value,
            requirement: "positive and finite",
        })
    }
}

/// Hairer's weighted RMS norm with scale `atol + rtol * max(|a|, |b|)`.
fn error_norm(err: &[f64], a: &[f64], b: &[f64], rtol: f64, atol: f64) -> f64 {
    if err.is_empty() {
        return 0.0;
    }
    let sum: f64 = err
        .iter()
        .zip(a.iter().zip(b))
        .map(|(&e, (&ya, &yb))| {
            let sk = atol + rtol * ya.abs().max(yb.abs());
            (e / sk).powi(2)
        })
        .sum();
    (sum / err.len() as f64).sqrt()
}

/// Hairer's initial step estimate (HINIT) for a method of order 5.
#[allow(clippy::too_many_arguments)]
fn initial_step<M: Model + ?Sized>(
    rhs: &mut Rhs<'_, M>,
    t: f64,
    t_cap: f64,
    y: &[f64],
    f0: &[f64],
    y1: &mut [f64],
    f1: &mut [f64],
    options: &Dopri5Options,
) -> f64 {
    let (rtol, atol) = (options.rtol, options.atol);
    let n = y.len().max(1) as f64;
    let mut dnf = 0.0;
    let mut dny = 0.0;
    for (&yi, &fi) in y.iter().zip(f0) {
        let sk = atol + rtol * yi.abs();
        dnf += (fi / sk).powi(2);
        dny += (yi / sk).powi(2);
    }
    dnf /= n;
    dny /= n;
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(options.h_max);
    for ((y1i, &yi), &fi) in y1.iter_mut().zip(y).zip(f0) {
        *y1i = yi + h * fi;
    }
    if rhs.eval(t + h, t_cap, y1, f1).is_err() {
        // The trial Euler step left the domain of the model: start small and
        // let the error control take over.
        return h.min(1e-6);
    }
    let mut der2 = 0.0;
    for ((&f1i, &f0i), &yi) in f1.iter().zip(f0).zip(y) {
        let sk = atol + rtol * yi.abs();
        der2 += ((f1i - f0i) / sk).powi(2);
    }
    let der2 = (der2 / n).sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / 5.0)
    };
    (100.0 * h).min(h1).min(options.h_max)
}

/// Work buffers of DOPRI5, allocated once per call.
struct DopriWork {
    k: [Vec<f64>; 7],
    y: Vec<f64>,
    y_new: Vec<f64>,
    y_stage: Vec<f64>,
    err: Vec<f64>,
    dense: Vec<f64>,
}

impl DopriWork {
    fn new(x0: &[f64]) -> Self {
        let n = x0.len();
        DopriWork {
            k: std::array::from_fn(|_| vec![0.0; n]),
            y: x0.to_vec(),
            y_new: vec![0.0; n],
            y_stage: vec![0.0; n],
            err: vec![0.0; n],
            dense: vec![0.0; n],
        }
    }

    /// Computes stages 2..7, the 5th-order solution `y_new` and the error
    /// vector for a step of `h` from `t` (stage 1 is in `k[0]`).
    #[allow(clippy::needless_range_loop)]
    fn step<M: Model + ?Sized>(
        &mut self,
        rhs: &mut Rhs<'_, M>,
        t: f64,
        h: f64,
        t_cap: f64,
    ) -> Result<(), Bad> {
        let n = self.y.len();
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        let (y, ys) = (&self.y, &mut self.y_stage);
        for i in 0..n {
            ys[i] = y[i] + h * (A21 * k1[i]);
        }
        rhs.eval(t + C2 * h, t_cap, ys, k2)?;
        for i in 0..n {
            ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        rhs.eval(t + C3 * h, t_cap, ys, k3)?;
        for i in 0..n {
            ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        rhs.eval(t + C4 * h, t_cap, ys, k4)?;
        for i in 0..n {
            ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        rhs.eval(t + C5 * h, t_cap, ys, k5)?;
        for i in 0..n {
            ys[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        rhs.eval(t + h, t_cap, ys, k6)?;
        let yn = &mut self.y_new;
        for i in 0..n {
            yn[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        rhs.eval(t + h, t_cap, yn, k7)?;
        for i in 0..n {
            self.err[i] =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        }
        Ok(())
    }

    /// Dense output at `theta = (s - t) / h` of the last computed step,
    /// written into `self.dense`.
    #[allow(clippy::needless_range_loop)]
    fn interpolate(&mut self, theta: f64, h: f64) {
        let [k1, _, k3, k4, k5, k6, k7] = &self.k;
        let theta1 = 1.0 - theta;
        for i in 0..self.y.len() {
            let y0 = self.y[i];
            let ydiff = self.y_new[i] - y0;
            let bspl = h * k1[i] - ydiff;
            let r4 = ydiff - h * k7[i] - bspl;
            let r5 =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
            self.dense[i] = y0 + theta * (ydiff + theta1 * (bspl + theta * (r4 + theta1 * r5)));
        }
    }
}

/// Integrates `Xdot = f(t, X, x_r(t))` from `(t0, x0)` to `t_end` with the
/// adaptive Dormand-Prince 5(4) method, calling `observer(t, X)` at every
/// entry of `sample_times` (sorted, within `[t0, t_end]`) in order. Stops and
/// restarts exactly at every input discontinuity.
#[allow(clippy::too_many_arguments)]
pub fn dopri5<M: Model + ?Sized>(
    model: &M,
    input: &dyn GuidewayInput,
    x0: &[f64],
    t0: f64,
    sample_times: &[f64],
    t_end: f64,
    options: &Dopri5Options,
    observer: &mut dyn FnMut(f64, &[f64]),
) -> Result<IntegrationStats, IntegrationError> {
    prepare(model, input, x0, t0, t_end)?;
    check_samples(sample_times, t0, t_end)?;
    let mut times = sample_times.iter().copied();
    dopri5_streaming(
        model,
        input,
        x0,
        t0,
        &mut times,
        t_end,
        options,
        &mut |t, x| {
            observer(t, x);
            ControlFlow::Continue(())
        },
    )
}

/// [`dopri5`] with the sample times streamed (checked as they come: a bad
/// one is an error when reached) and an observer that may stop the run early
/// by returning `ControlFlow::Break`, after which the statistics so far are
/// returned.
#[allow(clippy::too_many_arguments)]
pub fn dopri5_streaming<M: Model + ?Sized>(
    model: &M,
    input: &dyn GuidewayInput,
    x0: &[f64],
    t0: f64,
    sample_times: &mut dyn Iterator<Item = f64>,
    t_end: f64,
    options: &Dopri5Options,
    observer: &mut dyn FnMut(f64, &[f64]) -> ControlFlow<()>,
) -> Result<IntegrationStats, IntegrationError> {
    if !(options.rtol > 0.0 && options.rtol < 1.0) {
        return Err(IntegrationError::InvalidOption {
            name: "rtol",
            value: options.rtol,
            requirement: "between 0 and 1 (exclusive)",
        });
    }
    check_positive("atol", options.atol)?;
    if !(options.h_min >= 0.0 && options.h_min.is_finite()) {
        return Err(IntegrationError::InvalidOption {
            name: "h_min",
            value: options.h_min,
            requirement: "zero or positive and finite",
        });
    }
    if options.h_max.is_nan() || options.h_max <= 0.0 {
        return Err(IntegrationError::InvalidOption {
            name: "h_max",
            value: options.h_max,
            requirement: "positive",
        });
    }
    if let Some(h) = options.h_initial {
        check_positive("h_initial", h)?;
    }
    let stops = prepare(model, input, x0, t0, t_end)?;
    let mut samples = Samples::new(sample_times, t0, t_end);
    let beta = if options.pi_control { 0.04 } else { 0.0 };
    let expo1 = 0.2 - beta * 0.75;

    let mut rhs = Rhs {
        model,
        input,
        u: vec![0.0; model.description().input_len()],
        calls: 0,
    };
    let mut w = DopriWork::new(x0);
    let mut stats = IntegrationStats::default();
    let mut t = t0;
    let mut attempts = 0usize;
    while let Some(s) = samples.peek()? {
        if s > t0 {
            break;
        }
        samples.advance();
        if observer(s, x0).is_break() {
            stats.rhs_calls = rhs.calls;
            return Ok(stats);
        }
    }

    for (segment, &seg_end) in stops.iter().enumerate() {
        let t_cap = prev_float(seg_end);
        // Fresh first stage with the input valid from `t` on (post-jump).
        {
            let [k1, ..] = &mut w.k;
            rhs.eval(t, t_cap, &w.y, k1)
                .map_err(|bad| non_finite(model, bad))?;
        }
        let mut h = match (segment, options.h_initial) {
            (0, Some(h)) => h,
            _ => {
                let [k1, k2, k3, ..] = &mut w.k;
                initial_step(&mut rhs, t, t_cap, &w.y, k1, k2, k3, options)
            }
        };
        h = h.min(options.h_max).max(options.h_min);
        let mut facold: f64 = 1e-4;
        let mut last_rejected = false;

        while t < seg_end {
            if attempts >= options.max_steps {
                return Err(IntegrationError::TooManySteps {
                    max_steps: options.max_steps,
                    time: t,
                });
            }
            attempts += 1;
            let remaining = seg_end - t;
            let last = t + 1.01 * h >= seg_end;
            if last {
                h = remaining;
            }
            let outcome = w.step(&mut rhs, t, h, t_cap);
            let err = match outcome {
                Ok(()) => error_norm(&w.err, &w.y, &w.y_new, options.rtol, options.atol),
                Err(_) => f64::NAN,
            };
            if err.is_nan() || err > 1.0 {
                // Rejected: shrink, or give up below the floor.
                stats.rejected_steps += 1;
                let h_new = if err.is_finite() {
                    let fac11 = err.powf(expo1);
                    h / (1.0 / FAC_MIN).min(fac11 / SAFETY)
                } else {
                    h * FAC_MIN
                };
                let floor = options.h_min.max(10.0 * f64::EPSILON * t.abs());
                if h_new < floor && h_new < remaining {
                    return Err(match outcome {
                        Err(bad) => non_finite(model, bad),
                        Ok(()) => IntegrationError::StepSizeCollapse {
                            time: t,
                            step: h_new,
                            h_min: options.h_min,
                        },
                    });
                }
                h = h_new;
                last_rejected = true;
                continue;
            }

            // Accepted.
            stats.accepted_steps += 1;
            let t_new = if last { seg_end } else { t + h };
            while let Some(s) = samples.peek()? {
                if s > t_new {
                    break;
                }
                samples.advance();
                let flow = if s >= t_new {
                    observer(s, &w.y_new)
                } else {
                    w.interpolate((s - t) / h, h);
                    observer(s, &w.dense)
                };
                if flow.is_break() {
                    stats.rhs_calls = rhs.calls;
                    return Ok(stats);
                }
            }
            let fac11 = err.powf(expo1);
            let fac = (fac11 / facold.powf(beta) / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            facold = err.max(1e-4);
            let mut h_new = h / fac;
            if last_rejected {
                h_new = h_new.min(h);
            }
            last_rejected = false;
            std::mem::swap(&mut w.y, &mut w.y_new);
            {
                // FSAL: the last stage is the next step's first.
                let [k1, .., k7] = &mut w.k;
                std::mem::swap(k1, k7);
            }
            t = t_new;
            h = h_new.min(options.h_max);
        }
    }
    // Samples at t_end not reached by rounding (cannot normally happen).
    while let Some(s) = samples.peek()? {
        samples.advance();
        if observer(s, &w.y).is_break() {
            break;
        }
    }
    stats.rhs_calls = rhs.calls;
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::{Step, Steps};
    use crate::model::{CoordinateInfo, CoordinateMotion, ModelDescription, TyreOutput};

    /// `x'' + 2 zeta w x' + w^2 x = w^2 u(t)`, state `(xdot, x)`.
    struct Oscillator {
        omega: f64,
        zeta: f64,
    }

    fn one_coordinate(name: &str) -> ModelDescription {
        ModelDescription {
            spec: "test".into(),
            model: 1,
            coordinates: vec![CoordinateInfo {
                name: name.into(),
                motion: CoordinateMotion::Translation('z'),
                input: format!("{name}_r"),
                body: "body".into(),
            }],
            tyres: vec![],
            elements: vec![],
        }
    }

    impl Model for Oscillator {
        fn description(&self) -> ModelDescription {
            one_coordinate("x")
        }
        fn rhs(&self, _t: f64, s: &[f64], u: &[f64], d: &mut [f64]) {
            let w = self.omega;
            d[0] = w * w * (u[0] - s[1]) - 2.0 * self.zeta * w * s[0];
            d[1] = s[0];
        }
        fn tyre_outputs(&self, _: f64, _: &[f64], _: &[f64], _: &mut [TyreOutput]) {}
    }

    const W: f64 = 2.0 * std::f64::consts::PI * 1.5;
    const ZETA: f64 = 0.1;
    const T_STEP: f64 = 0.1;
    const U: f64 = 1.0;
    const X0: [f64; 2] = [0.3, 0.5]; // (xdot, x)

    /// Closed form `(xdot, x)`: free response from `X0` plus the step
    /// response from rest at `T_STEP`.
    fn exact(t: f64, amplitude: f64) -> [f64; 2] {
        let sigma = ZETA * W;
        let wd = W * (1.0 - ZETA * ZETA).sqrt();
        let (v0, a) = (X0[0], X0[1]);
        let b = (v0 + sigma * a) / wd;
        let e = (-sigma * t).exp();
        let (s, c) = (wd * t).sin_cos();
        let mut x = e * (a * c + b * s);
        let mut v = e * ((-sigma * a + wd * b) * c + (-sigma * b - wd * a) * s);
        if t >= T_STEP {
            let tau = t - T_STEP;
            let e = (-sigma * tau).exp();
            let (s, c) = (wd * tau).sin_cos();
            x += amplitude * (1.0 - e * (c + sigma / wd * s));
            v += amplitude * e * W * W / wd * s;
        }
        [v, x]
    }

    fn step_input(amplitude: f64) -> Step {
        Step {
            time: T_STEP,
            amplitude: vec![amplitude],
            coordinates: vec![],
        }
    }

    fn grid(t_end: f64, dt: f64) -> Vec<f64> {
        let n = (t_end / dt).round() as usize;
        (0..=n).map(|i| (i as f64 * dt).min(t_end)).collect()
    }

    /// Max abs error over the samples.
    fn max_error(samples: &[(f64, Vec<f64>)]) -> f64 {
        samples
            .iter()
            .map(|(t, x)| {
                let e = exact(*t, U);
                (x[0] - e[0]).abs().max((x[1] - e[1]).abs())
            })
            .fold(0.0, f64::max)
    }

    fn run_dopri(
        amplitude: f64,
        options: &Dopri5Options,
        samples: &[f64],
    ) -> (IntegrationStats, Vec<(f64, Vec<f64>)>) {
        let m = Oscillator {
            omega: W,
            zeta: ZETA,
        };
        let mut out = Vec::new();
        let stats = dopri5(
            &m,
            &step_input(amplitude),
            &X0,
            0.0,
            samples,
            2.0,
            options,
            &mut |t, x| out.push((t, x.to_vec())),
        )
        .unwrap();
        (stats, out)
    }

    #[test]
    fn dopri5_meets_the_tolerance() {
        let samples = grid(2.0, 0.01);
        let mut previous = f64::INFINITY;
        for tol in [1e-4, 1e-6, 1e-8, 1e-10] {
            let options = Dopri5Options {
                rtol: tol,
                atol: tol,
                ..Default::default()
            };
            let (stats, out) = run_dopri(U, &options, &samples);
            let err = max_error(&out);
            // Error relative to the requested scale `atol + rtol |X|`.
            let normalised = out
                .iter()
                .map(|(t, x)| {
                    let e = exact(*t, U);
                    (0..2)
                        .map(|i| (x[i] - e[i]).abs() / (tol + tol * e[i].abs()))
                        .fold(0.0, f64::max)
                })
                .fold(0.0, f64::max);
            assert!(
                normalised < 10.0,
                "tol {tol}: error {err}, {normalised} x tolerance"
            );
            assert!(err < previous, "tol {tol}: error {err} >= {previous}");
            previous = err;
            assert!(stats.accepted_steps > 0 && stats.rhs_calls > 6 * stats.accepted_steps);
        }
    }

    #[test]
    fn dopri5_dense_output_is_accurate_between_steps() {
        let samples = grid(2.0, 0.0005);
        let options = Dopri5Options {
            rtol: 1e-7,
            atol: 1e-7,
            ..Default::default()
        };
        let (stats, out) = run_dopri(U, &options, &samples);
        assert_eq!(out.len(), samples.len());
        assert!(
            stats.accepted_steps * 10 < samples.len(),
            "{stats:?}: samples should fall between steps"
        );
        let err = max_error(&out);
        assert!(err < 1e-5, "dense output error {err}");
        for ((t, _), s) in out.iter().zip(&samples) {
            assert_eq!(t, s);
        }
    }

    #[test]
    fn dopri5_does_not_smear_the_step() {
        // With or without a (huge) step at 0.1, everything up to and including
        // 0.1 is bit-identical: no stage before 0.1 saw the jump.
        let samples: Vec<f64> = grid(0.1, 0.001)
            .into_iter()
            .chain([0.1, 0.1 + 1e-3])
            .collect();
        let options = Dopri5Options::default();
        let (_, forced) = run_dopri(1e3, &options, &samples);
        let (_, free) = run_dopri(0.0, &options, &samples);
        let n = samples.len();
        assert_eq!(forced[..n - 1], free[..n - 1]);
        assert_ne!(forced[n - 1], free[n - 1]);
        // Right after the step the forced response follows the closed form.
        let (t, x) = &forced[n - 1];
        let e = exact(*t, 1e3);
        assert!((x[1] - e[1]).abs() < 1e-6 * 1e3, "{x:?} vs {e:?}");
        // And a profile of two steps restarts at both.
        let two = Steps(vec![step_input(1.0), {
            let mut s = step_input(-1.0);
            s.time = 0.5;
            s
        }]);
        let m = Oscillator {
            omega: W,
            zeta: ZETA,
        };
        let mut last = vec![];
        dopri5(&m, &two, &X0, 0.0, &[0.5], 2.0, &options, &mut |_, x| {
            last = x.to_vec()
        })
        .unwrap();
        let e = exact(0.5, 1.0);
        assert!((last[1] - e[1]).abs() < 1e-7);
    }

    /// Right-hand side that turns NaN in `xdot`'s derivative for `t >= 0.5`.
    struct Poisoned;
    impl Model for Poisoned {
        fn description(&self) -> ModelDescription {
            one_coordinate("z")
        }
        fn rhs(&self, t: f64, s: &[f64], _u: &[f64], d: &mut [f64]) {
            d[0] = if t >= 0.5 { f64::NAN } else { -s[1] };
            d[1] = s[0];
        }
        fn tyre_outputs(&self, _: f64, _: &[f64], _: &[f64], _: &mut [TyreOutput]) {}
    }

    #[test]
    fn non_finite_rhs_names_time_and_component() {
        let none = Steps(vec![]);
        {
            let result = dopri5(
                &Poisoned,
                &none,
                &[0.0, 1.0],
                0.0,
                &[],
                1.0,
                &Dopri5Options::default(),
                &mut |_, _| {},
            );
            let e = result.unwrap_err();
            match &e {
                IntegrationError::NonFiniteRhs {
                    time, index, name, ..
                } => {
                    assert!(*time >= 0.5 && *time <= 0.5 + 1e-9, "{e}");
                    assert_eq!(*index, 0);
                    assert_eq!(name, "zdot");
                }
                other => panic!("unexpected {other}"),
            }
            let msg = e.to_string();
            assert!(msg.contains("component 0 (`zdot`) is NaN"), "{msg}");
        }
        // Non-finite at the start.
        let e = dopri5(
            &Poisoned,
            &none,
            &[0.0, 1.0],
            0.5,
            &[],
            1.0,
            &Dopri5Options::default(),
            &mut |_, _| {},
        )
        .unwrap_err();
        assert!(matches!(e, IntegrationError::NonFiniteRhs { time, .. } if time == 0.5));
    }

    /// `x' = x^2`: blows up at `t = 1 / x(0)`.
    struct BlowUp;
    impl Model for BlowUp {
        fn description(&self) -> ModelDescription {
            one_coordinate("x")
        }
        fn rhs(&self, _t: f64, s: &[f64], _u: &[f64], d: &mut [f64]) {
            d[0] = 0.0;
            d[1] = s[1] * s[1];
        }
        fn tyre_outputs(&self, _: f64, _: &[f64], _: &[f64], _: &mut [TyreOutput]) {}
    }

    #[test]
    fn step_size_collapse_is_an_error() {
        let options = Dopri5Options {
            rtol: 1e-6,
            atol: 1e-6,
            h_min: 1e-6,
            ..Default::default()
        };
        let e = dopri5(
            &BlowUp,
            &Steps(vec![]),
            &[0.0, 1.0],
            0.0,
            &[],
            2.0,
            &options,
            &mut |_, _| {},
        )
        .unwrap_err();
        match e {
            IntegrationError::StepSizeCollapse { time, step, .. } => {
                assert!(time > 0.99 && time < 1.0, "{time}");
                assert!(step < 1e-6);
            }
            other => panic!("unexpected {other}"),
        }
        let options = Dopri5Options {
            max_steps: 10,
            ..Default::default()
        };
        let e = dopri5(
            &BlowUp,
            &Steps(vec![]),
            &[0.0, 1.0],
            0.0,
            &[],
            2.0,
            &options,
            &mut |_, _| {},
        )
        .unwrap_err();
        assert!(matches!(
            e,
            IntegrationError::TooManySteps { max_steps: 10, .. }
        ));
    }

    #[test]
    fn invalid_arguments_are_reported() {
        let m = Oscillator {
            omega: W,
            zeta: ZETA,
        };
        let input = step_input(1.0);
        let o = Dopri5Options::default();
        let mut obs = |_: f64, _: &[f64]| {};
        let e = dopri5(&m, &input, &[0.0], 0.0, &[], 1.0, &o, &mut obs).unwrap_err();
        assert!(matches!(
            e,
            IntegrationError::StateLength {
                expected: 2,
                found: 1
            }
        ));
        let e = dopri5(&m, &input, &[0.0, f64::NAN], 0.0, &[], 1.0, &o, &mut obs).unwrap_err();
        assert!(e.to_string().contains("`x`"), "{e}");
        let e = dopri5(&m, &input, &[0.0; 2], 1.0, &[], 1.0, &o, &mut obs).unwrap_err();
        assert!(matches!(e, IntegrationError::InvalidTimeSpan { .. }));
        let e = dopri5(&m, &input, &[0.0; 2], 0.0, &[0.5, 0.2], 1.0, &o, &mut obs).unwrap_err();
        assert!(matches!(
            e,
            IntegrationError::InvalidSampleTime { index: 1, .. }
        ));
        let e = dopri5(&m, &input, &[0.0; 2], 0.0, &[1.5], 1.0, &o, &mut obs).unwrap_err();
        assert!(matches!(
            e,
            IntegrationError::InvalidSampleTime { index: 0, .. }
        ));
        let bad = Dopri5Options { rtol: 0.0, ..o };
        let e = dopri5(&m, &input, &[0.0; 2], 0.0, &[], 1.0, &bad, &mut obs).unwrap_err();
        assert!(matches!(
            e,
            IntegrationError::InvalidOption { name: "rtol", .. }
        ));
    }

    #[test]
    fn samples_at_start_and_end_are_exact() {
        let samples = [0.0, 0.0, 0.1, 2.0];
        let (_, out) = run_dopri(U, &Dopri5Options::default(), &samples);
        assert_eq!(out.len(), 4);
        assert_eq!(out[0].1, X0.to_vec());
        assert_eq!(out[1].1, X0.to_vec());
        assert_eq!(out[3].0, 2.0);
        assert!(max_error(&out) < 1e-7);
    }

    #[test]
    fn prev_float_is_the_neighbour_below() {
        assert!(prev_float(0.1) < 0.1);
        assert_eq!(prev_float(0.1).to_bits() + 1, 0.1f64.to_bits());
        assert!(prev_float(0.0) < 0.0);
        assert!(prev_float(-1.0) < -1.0);
    }
}
