//! The time integrator for a [`Model`] driven by a [`GuidewayInput`]:
//! adaptive Dormand-Prince pairs with dense output, 5(4) (DOPRI5, 4th-order
//! dense output) or 8(5,3) (DOP853, 7th-order dense output), both after
//! Hairer's `dopri5.f` and `dop853.f` (Hairer, Norsett, Wanner, *Solving
//! Ordinary Differential Equations I*, section II.5 and II.10).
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
use crate::radau;
use serde::Serialize;
use std::ops::ControlFlow;
use thiserror::Error;

/// Work counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct IntegrationStats {
    /// Steps accepted (each advances time).
    pub accepted_steps: usize,
    /// Steps rejected by the error control (or because a stage was not finite).
    pub rejected_steps: usize,
    /// Right-hand-side evaluations (those of finite-difference Jacobians
    /// included).
    pub rhs_calls: usize,
    /// State Jacobians formed (the implicit method only: the model's own or
    /// by finite differences).
    pub jacobian_evaluations: usize,
    /// LU factorisations of the Newton matrices (the implicit method only;
    /// each is one real and one complex factorisation of the state's size).
    pub lu_decompositions: usize,
    /// Where `auto` switched from DOPRI5 to Radau IIA (s); `None` if it did
    /// not (or for the other methods).
    pub stiff_from: Option<f64>,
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

/// Which method integrates: an explicit Dormand-Prince pair, the implicit
/// Radau IIA for stiff models, or `auto` (DOPRI5 until it detects stiffness,
/// then Radau IIA; docs/numerics.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// 5th order with a 4th-order error estimate and dense output: 6 right-hand
    /// sides per step.
    #[default]
    Dopri5,
    /// 8th order with 5th- and 3rd-order error estimates and a 7th-order
    /// dense output: 12 right-hand sides per step, 15 with the dense output.
    Dop853,
    /// Radau IIA of order 5 (implicit, for stiff models): three stages, a
    /// simplified Newton iteration with the state Jacobian, a cubic dense
    /// output (the collocation polynomial).
    Radau5,
    /// DOPRI5 with Hairer's stiffness detection; switches to Radau IIA for
    /// the rest of the run once the step is found limited by stability.
    Auto,
}

impl Method {
    /// Every method's name, for help texts and error messages.
    pub const NAMES: [&'static str; 4] = ["dopri5", "dop853", "radau5", "auto"];

    /// The method's name as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            Method::Dopri5 => "dopri5",
            Method::Dop853 => "dop853",
            Method::Radau5 => "radau5",
            Method::Auto => "auto",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "dopri5" => Ok(Method::Dopri5),
            "dop853" => Ok(Method::Dop853),
            "radau5" => Ok(Method::Radau5),
            "auto" => Ok(Method::Auto),
            _ => Err(format!(
                "unknown integration method `{s}`: use `dopri5`, `dop853`, `radau5` or `auto`"
            )),
        }
    }
}

/// Options of the adaptive integrators (the name is historical: they serve
/// Radau IIA too).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Dopri5Options {
    /// The method: DOPRI5, DOP853, Radau IIA or `auto`.
    pub method: Method,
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
    /// Stabilised (PI, Lund) step-size control with `beta = 0.04` for DOPRI5;
    /// plain I control when false. DOP853 always uses Hairer's default
    /// `beta = 0`.
    pub pi_control: bool,
}

impl Default for Dopri5Options {
    fn default() -> Self {
        Dopri5Options {
            method: Method::Dopri5,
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
pub(crate) fn prev_float(x: f64) -> f64 {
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
pub(crate) struct Rhs<'a, M: Model + ?Sized> {
    pub(crate) model: &'a M,
    pub(crate) input: &'a dyn GuidewayInput,
    pub(crate) u: Vec<f64>,
    pub(crate) calls: usize,
    /// Jacobians formed (the implicit method).
    pub(crate) jacobians: usize,
}

/// A non-finite right-hand-side value: time, component, value.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bad {
    pub(crate) time: f64,
    pub(crate) index: usize,
    pub(crate) value: f64,
}

impl<M: Model + ?Sized> Rhs<'_, M> {
    /// Evaluates `f(t, x, x_r(t))` with `t` capped at `t_cap` (the last float
    /// of the current segment), checking every component.
    pub(crate) fn eval(
        &mut self,
        t: f64,
        t_cap: f64,
        x: &[f64],
        dx: &mut [f64],
    ) -> Result<(), Bad> {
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

pub(crate) fn non_finite<M: Model + ?Sized>(model: &M, bad: Bad) -> IntegrationError {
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

/// Counts one step attempt (accepted or rejected) against the budget
/// `max_steps` (docs/limits.md), refusing it at time `t` once spent.
pub(crate) fn take_attempt(
    attempts: &mut usize,
    max_steps: usize,
    t: f64,
) -> Result<(), IntegrationError> {
    if *attempts >= max_steps {
        return Err(IntegrationError::TooManySteps { max_steps, time: t });
    }
    *attempts += 1;
    Ok(())
}

/// Hairer's initial step estimate (HINIT) for a method of order `order`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn initial_step<M: Model + ?Sized>(
    rhs: &mut Rhs<'_, M>,
    t: f64,
    t_cap: f64,
    y: &[f64],
    f0: &[f64],
    y1: &mut [f64],
    f1: &mut [f64],
    options: &Dopri5Options,
    order: f64,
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
        (0.01 / der12).powf(1.0 / order)
    };
    (100.0 * h).min(h1).min(options.h_max)
}

/// The dense output of one accepted step: a polynomial in
/// `theta = (t - t_start) / h` in Hairer's nested form
/// `r1 + theta (r2 + (1 - theta) (r3 + theta (r4 + ...)))`, with five rows
/// for DOPRI5 (4th order, `CONTD5`) and eight for DOP853 (7th order,
/// `CONTD8`); for Radau IIA the collocation cubic (3rd order, four rows:
/// the start state and three divided differences). It also knows the step's segment, so that the input can be
/// evaluated where the integrator evaluated it.
#[derive(Debug, Clone, Default)]
pub struct DenseStep {
    pub(crate) t: f64,
    pub(crate) h: f64,
    pub(crate) t_new: f64,
    pub(crate) t_cap: f64,
    pub(crate) starts_segment: bool,
    n: usize,
    rows: usize,
    pub(crate) cont: Vec<f64>,
    pub(crate) y_new: Vec<f64>,
}

impl DenseStep {
    pub(crate) fn new(n: usize, rows: usize) -> Self {
        DenseStep {
            n,
            rows,
            cont: vec![0.0; n * rows],
            y_new: vec![0.0; n],
            ..DenseStep::default()
        }
    }

    /// Start of the step (s).
    pub fn t_start(&self) -> f64 {
        self.t
    }

    /// End of the step (s); exactly the segment end for a segment's last step.
    pub fn t_end(&self) -> f64 {
        self.t_new
    }

    /// The step size `h` (s).
    pub fn h(&self) -> f64 {
        self.h
    }

    /// True for the first step after `t0` or after an input jump (its start
    /// state saw the post-jump input).
    pub fn starts_segment(&self) -> bool {
        self.starts_segment
    }

    /// The time at which the integrator evaluated the input for an instant
    /// `t` of this step: `t` itself, capped at the last float before the
    /// segment's end (the pre-jump input up to a jump).
    pub fn input_time(&self, t: f64) -> f64 {
        t.min(self.t_cap)
    }

    /// The state at the start of the step.
    pub fn y_start(&self) -> &[f64] {
        self.cont.get(..self.n).unwrap_or_default()
    }

    /// The state at the end of the step (the integrator's solution, not the
    /// interpolant).
    pub fn y_end(&self) -> &[f64] {
        &self.y_new
    }

    /// The interpolated state at `t` (clamped to the step) into `out`.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        if t >= self.t_new {
            out.copy_from_slice(&self.y_new);
            return;
        }
        let theta = ((t - self.t) / self.h).max(0.0);
        let theta1 = 1.0 - theta;
        let n = self.n;
        let m = n.min(out.len());
        let out = &mut out[..m];
        match self.rows {
            4 => {
                // Radau IIA: the collocation cubic in Newton form about the
                // step's end, `s = theta - 1` in [-1, 0]:
                // `y_new + s (r1 + (s - c2 + 1) (r2 + (s - c1 + 1) r3))`.
                let [_, r1, r2, r3] = rows(&self.cont, n);
                if r3.len() < m {
                    return;
                }
                let c = crate::radau::tableau::C;
                let (c1m1, c2m1) = (c[0] - 1.0, c[1] - 1.0);
                let s = theta - 1.0;
                for (i, o) in out.iter_mut().enumerate() {
                    *o = self.y_new[i] + s * (r1[i] + (s - c2m1) * (r2[i] + (s - c1m1) * r3[i]));
                }
            }
            5 => {
                let [r1, r2, r3, r4, r5] = rows(&self.cont, n);
                if r5.len() < m {
                    return;
                }
                let (r1, r2, r3, r4, r5) = (&r1[..m], &r2[..m], &r3[..m], &r4[..m], &r5[..m]);
                for (i, o) in out.iter_mut().enumerate() {
                    *o = r1[i]
                        + theta * (r2[i] + theta1 * (r3[i] + theta * (r4[i] + theta1 * r5[i])));
                }
            }
            _ => {
                let [r1, r2, r3, r4, r5, r6, r7, r8] = rows(&self.cont, n);
                if r8.len() < m {
                    return;
                }
                let (r1, r2, r3, r4) = (&r1[..m], &r2[..m], &r3[..m], &r4[..m]);
                let (r5, r6, r7, r8) = (&r5[..m], &r6[..m], &r7[..m], &r8[..m]);
                for (i, o) in out.iter_mut().enumerate() {
                    let inner = r6[i] + theta1 * (r7[i] + theta * r8[i]);
                    *o = r1[i]
                        + theta
                            * (r2[i]
                                + theta1
                                    * (r3[i] + theta * (r4[i] + theta1 * (r5[i] + theta * inner))));
                }
            }
        }
    }
}

/// The first `R` rows of length `n` of a row-major array (empty rows past
/// its end).
pub(crate) fn rows<const R: usize>(cont: &[f64], n: usize) -> [&[f64]; R] {
    std::array::from_fn(|r| cont.get(r * n..(r + 1) * n).unwrap_or_default())
}

/// Work buffers of one integration, allocated once per call: the stages,
/// the state before and after the step and a stage argument.
struct Work {
    method: Method,
    k: Vec<Vec<f64>>,
    y: Vec<f64>,
    y_new: Vec<f64>,
    y_stage: Vec<f64>,
    acc: Vec<f64>,
    err: Vec<f64>,
}

/// `out = y + h sum_j a_j k_j` over a sparse row of a Butcher tableau.
fn combine(
    out: &mut [f64],
    acc: &mut [f64],
    y: &[f64],
    h: f64,
    row: &[(usize, f64)],
    k: &[Vec<f64>],
) {
    acc.fill(0.0);
    for &(j, a) in row {
        if let Some(kj) = k.get(j) {
            for (s, &v) in acc.iter_mut().zip(kj) {
                *s += a * v;
            }
        }
    }
    for ((o, &yi), &s) in out.iter_mut().zip(y).zip(acc.iter()) {
        *o = yi + h * s;
    }
}

/// `out = sum_j a_j k_j` over a sparse row.
fn accumulate(out: &mut [f64], row: &[(usize, f64)], k: &[Vec<f64>]) {
    out.fill(0.0);
    for &(j, a) in row {
        if let Some(kj) = k.get(j) {
            for (s, &v) in out.iter_mut().zip(kj) {
                *s += a * v;
            }
        }
    }
}

impl Work {
    fn new(method: Method, x0: &[f64]) -> Self {
        let n = x0.len();
        let stages = match method {
            Method::Dopri5 | Method::Radau5 | Method::Auto => 7,
            Method::Dop853 => 16,
        };
        Work {
            method,
            k: (0..stages).map(|_| vec![0.0; n]).collect(),
            y: x0.to_vec(),
            y_new: vec![0.0; n],
            y_stage: vec![0.0; n],
            acc: vec![0.0; n],
            err: vec![0.0; n],
        }
    }

    /// Rows of the dense output.
    fn dense_rows(&self) -> usize {
        match self.method {
            Method::Dopri5 | Method::Radau5 | Method::Auto => 5,
            Method::Dop853 => 8,
        }
    }

    /// Order used by the step-size control and the initial-step estimate.
    fn order(&self) -> f64 {
        match self.method {
            Method::Dopri5 | Method::Radau5 | Method::Auto => 5.0,
            Method::Dop853 => 8.0,
        }
    }

    /// Computes a step of `h` from `t` (stage 1 in `k[0]`): `y_new` and the
    /// scaled error norm (accept when at most 1).
    fn step<M: Model + ?Sized>(
        &mut self,
        rhs: &mut Rhs<'_, M>,
        t: f64,
        h: f64,
        t_cap: f64,
        tol: (f64, f64),
    ) -> Result<f64, Bad> {
        match self.method {
            Method::Dopri5 | Method::Radau5 | Method::Auto => self.step5(rhs, t, h, t_cap, tol),
            Method::Dop853 => self.step853(rhs, t, h, t_cap, tol),
        }
    }

    /// DOPRI5: stages 2..7 (the 7th is FSAL) and the 5(4) error.
    #[allow(clippy::needless_range_loop)]
    fn step5<M: Model + ?Sized>(
        &mut self,
        rhs: &mut Rhs<'_, M>,
        t: f64,
        h: f64,
        t_cap: f64,
        (rtol, atol): (f64, f64),
    ) -> Result<f64, Bad> {
        let n = self.y.len();
        let [k1, k2, k3, k4, k5, k6, k7] = match self.k.as_mut_slice() {
            [a, b, c, d, e, f, g] => [a, b, c, d, e, f, g],
            _ => return Ok(f64::NAN),
        };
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
        let mut sum = 0.0;
        for i in 0..n {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sk = atol + rtol * y[i].abs().max(yn[i].abs());
            sum += (e / sk).powi(2);
        }
        Ok(if n == 0 { 0.0 } else { (sum / n as f64).sqrt() })
    }

    /// DOP853: stages 2..12 and Hairer's combined 5th/3rd-order error
    /// (`dop853.f`: `err = h err5^2 / sqrt(n (err5^2 + 0.01 err3^2))`).
    fn step853<M: Model + ?Sized>(
        &mut self,
        rhs: &mut Rhs<'_, M>,
        t: f64,
        h: f64,
        t_cap: f64,
        (rtol, atol): (f64, f64),
    ) -> Result<f64, Bad> {
        use crate::dop853::{A, BHH, C, E5};
        for s in 1..12 {
            let (done, rest) = self.k.split_at_mut(s);
            let Some(ks) = rest.first_mut() else {
                return Ok(f64::NAN);
            };
            let row = A.get(s - 1).copied().unwrap_or_default();
            combine(&mut self.y_stage, &mut self.acc, &self.y, h, row, done);
            let c = C.get(s).copied().unwrap_or(1.0);
            let ts = if s == 11 { t + h } else { t + c * h };
            rhs.eval(ts, t_cap, &self.y_stage, ks)?;
        }
        let b = A[11];
        combine(&mut self.y_new, &mut self.acc, &self.y, h, b, &self.k);
        // `acc` holds `sum b_j k_j`; the two estimators into `y_stage` and `err`.
        accumulate(&mut self.y_stage, E5, &self.k);
        accumulate(&mut self.err, BHH, &self.k);
        let (mut err5, mut err3) = (0.0, 0.0);
        for i in 0..self.y.len() {
            let sk = atol + rtol * self.y[i].abs().max(self.y_new[i].abs());
            err3 += ((self.acc[i] - self.err[i]) / sk).powi(2);
            err5 += (self.y_stage[i] / sk).powi(2);
        }
        let n = self.y.len();
        let mut deno = err5 + 0.01 * err3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        Ok(if n == 0 {
            0.0
        } else {
            h.abs() * err5 * (1.0 / (n as f64 * deno)).sqrt()
        })
    }

    /// After acceptance: the first stage of the next step (FSAL: `f(t + h,
    /// y_new)`, already there for DOPRI5) and the dense output of the step
    /// (three more stages for DOP853).
    fn finish<M: Model + ?Sized>(
        &mut self,
        rhs: &mut Rhs<'_, M>,
        t: f64,
        h: f64,
        t_cap: f64,
        dense: &mut DenseStep,
    ) -> Result<(), Bad> {
        let n = self.y.len();
        dense.t = t;
        dense.h = h;
        dense.y_new.copy_from_slice(&self.y_new);
        match self.method {
            Method::Dopri5 | Method::Radau5 | Method::Auto => {
                let [k1, _, k3, k4, k5, k6, k7] = match self.k.as_slice() {
                    [a, b, c, d, e, f, g] => [a, b, c, d, e, f, g],
                    _ => return Ok(()),
                };
                let (r1, rest) = dense.cont.split_at_mut(n);
                let (r2, rest) = rest.split_at_mut(n);
                let (r3, rest) = rest.split_at_mut(n);
                let (r4, r5) = rest.split_at_mut(n);
                for i in 0..n {
                    let y0 = self.y[i];
                    let ydiff = self.y_new[i] - y0;
                    let bspl = h * k1[i] - ydiff;
                    r1[i] = y0;
                    r2[i] = ydiff;
                    r3[i] = bspl;
                    r4[i] = ydiff - h * k7[i] - bspl;
                    r5[i] = h
                        * (D1 * k1[i]
                            + D3 * k3[i]
                            + D4 * k4[i]
                            + D5 * k5[i]
                            + D6 * k6[i]
                            + D7 * k7[i]);
                }
            }
            Method::Dop853 => {
                use crate::dop853::{A, C, D};
                // Stage 12: f(t + h, y_new), the next step's first stage.
                {
                    let Some(k12) = self.k.get_mut(12) else {
                        return Ok(());
                    };
                    rhs.eval(t + h, t_cap, &self.y_new, k12)?;
                }
                for s in 13..16 {
                    let (done, rest) = self.k.split_at_mut(s);
                    let Some(ks) = rest.first_mut() else {
                        return Ok(());
                    };
                    let row = A.get(s - 1).copied().unwrap_or_default();
                    combine(&mut self.y_stage, &mut self.acc, &self.y, h, row, done);
                    let c = C.get(s).copied().unwrap_or(0.0);
                    rhs.eval(t + c * h, t_cap, &self.y_stage, ks)?;
                }
                let (head, tail) = dense.cont.split_at_mut(4 * n);
                for (i, &y0) in self.y.iter().enumerate().take(n) {
                    let ydiff = self.y_new[i] - y0;
                    let k1 = self
                        .k
                        .first()
                        .and_then(|k| k.get(i))
                        .copied()
                        .unwrap_or(0.0);
                    let k13 = self
                        .k
                        .get(12)
                        .and_then(|k| k.get(i))
                        .copied()
                        .unwrap_or(0.0);
                    let bspl = h * k1 - ydiff;
                    head[i] = y0;
                    head[n + i] = ydiff;
                    head[2 * n + i] = bspl;
                    head[3 * n + i] = ydiff - h * k13 - bspl;
                }
                for (row, r) in D.iter().zip(tail.chunks_exact_mut(n.max(1))) {
                    accumulate(r, row, &self.k);
                    for v in r.iter_mut() {
                        *v *= h;
                    }
                }
            }
        }
        Ok(())
    }

    /// Moves to the accepted step's end: `y = y_new`, first stage = FSAL stage.
    fn advance(&mut self) {
        std::mem::swap(&mut self.y, &mut self.y_new);
        let fsal = match self.method {
            Method::Dopri5 | Method::Radau5 | Method::Auto => 6,
            Method::Dop853 => 12,
        };
        if let Some((k1, rest)) = self.k.split_first_mut() {
            if let Some(kf) = rest.get_mut(fsal - 1) {
                std::mem::swap(k1, kf);
            }
        }
    }
}

fn validate_options(options: &Dopri5Options) -> Result<(), IntegrationError> {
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
    Ok(())
}

/// Integrates `Xdot = f(t, X, x_r(t))` from `(t0, x0)` to `t_end` with the
/// method of `options.method` (an adaptive Dormand-Prince pair, Radau IIA,
/// or `auto`), handing every accepted step's dense output to `on_step` in
/// time order; `on_step` may stop the run by returning `ControlFlow::Break`,
/// after which the statistics so far are returned. Stops and restarts
/// exactly at every input discontinuity.
pub fn integrate<M: Model + ?Sized>(
    model: &M,
    input: &dyn GuidewayInput,
    x0: &[f64],
    t0: f64,
    t_end: f64,
    options: &Dopri5Options,
    on_step: &mut dyn FnMut(&DenseStep) -> ControlFlow<()>,
) -> Result<IntegrationStats, IntegrationError> {
    validate_options(options)?;
    let stops = prepare(model, input, x0, t0, t_end)?;
    let mut rhs = Rhs {
        model,
        input,
        u: vec![0.0; model.description().input_len()],
        calls: 0,
        jacobians: 0,
    };
    let mut stats = IntegrationStats::default();
    let mut attempts = 0usize;
    let start = match options.method {
        Method::Radau5 => Some(radau::Start {
            segment: 0,
            t: t0,
            y: x0.to_vec(),
            h: options.h_initial,
            starts_segment: true,
        }),
        Method::Dopri5 | Method::Dop853 | Method::Auto => explicit(
            &mut rhs,
            &stops,
            x0,
            t0,
            options,
            &mut stats,
            &mut attempts,
            on_step,
        )?,
    };
    if let Some(start) = start {
        if options.method == Method::Auto {
            stats.stiff_from = Some(start.t);
        }
        radau::run(
            &mut rhs,
            &stops,
            start,
            options,
            &mut stats,
            &mut attempts,
            on_step,
        )?;
    }
    stats.rhs_calls = rhs.calls;
    stats.jacobian_evaluations = rhs.jacobians;
    Ok(stats)
}

/// Hairer's stiffness detection of DOPRI5 (`dopri5.f`; Hairer and Wanner
/// II, section IV.2): after an accepted step,
/// `h lambda ~ h |f(y_new) - f(y_6)| / |y_new - y_6|` (stages 7 and 6, both
/// at `t + h`) estimates the step's position on the stability boundary
/// (about 3.3 on the negative real axis); 15 such steps above 3.25 with
/// fewer than 6 below in between declare the problem stiff.
#[derive(Default)]
struct StiffnessTest {
    stiff: usize,
    non_stiff: usize,
}

impl StiffnessTest {
    /// Whether the step just accepted makes the problem stiff.
    fn stiff_after(&mut self, w: &Work, h: f64) -> bool {
        let (k6, k7) = match w.k.as_slice() {
            [_, _, _, _, _, k6, k7, ..] => (k6, k7),
            _ => return false,
        };
        let num: f64 = k7.iter().zip(k6).map(|(a, b)| (a - b).powi(2)).sum();
        let den: f64 = w
            .y_new
            .iter()
            .zip(&w.y_stage)
            .map(|(a, b)| (a - b).powi(2))
            .sum();
        let hlamb = if den > 0.0 {
            h * (num / den).sqrt()
        } else {
            0.0
        };
        if hlamb > 3.25 {
            self.non_stiff = 0;
            self.stiff += 1;
            self.stiff >= 15
        } else {
            self.non_stiff += 1;
            if self.non_stiff >= 6 {
                self.stiff = 0;
            }
            false
        }
    }
}

/// The explicit pairs' loop over the segments. Returns where Radau IIA is
/// to take over when `auto` finds the problem stiff, `None` when the run
/// ended (or `on_step` stopped it).
#[allow(clippy::too_many_arguments)]
fn explicit<M: Model + ?Sized>(
    rhs: &mut Rhs<'_, M>,
    stops: &[f64],
    x0: &[f64],
    t0: f64,
    options: &Dopri5Options,
    stats: &mut IntegrationStats,
    attempts: &mut usize,
    on_step: &mut dyn FnMut(&DenseStep) -> ControlFlow<()>,
) -> Result<Option<radau::Start>, IntegrationError> {
    let model = rhs.model;
    let detect = options.method == Method::Auto;
    let mut stiffness = StiffnessTest::default();
    let mut w = Work::new(options.method, x0);
    let order = w.order();
    // Hairer's defaults: PI control with beta = 0.04 and step ratios in
    // [0.2, 10] for DOPRI5; beta = 0 and ratios in [1/3, 6] for DOP853.
    let (beta, fac_min, fac_max) = match options.method {
        Method::Dopri5 | Method::Radau5 | Method::Auto => (
            if options.pi_control { 0.04 } else { 0.0 },
            FAC_MIN,
            FAC_MAX,
        ),
        Method::Dop853 => (0.0, 0.333, 6.0),
    };
    let expo1 = 1.0 / order - beta * 0.75;
    let tol = (options.rtol, options.atol);
    let mut dense = DenseStep::new(x0.len(), w.dense_rows());
    let mut t = t0;

    for (segment, &seg_end) in stops.iter().enumerate() {
        let t_cap = prev_float(seg_end);
        // Fresh first stage with the input valid from `t` on (post-jump).
        if let Some(k1) = w.k.first_mut() {
            rhs.eval(t, t_cap, &w.y, k1)
                .map_err(|bad| non_finite(model, bad))?;
        }
        let mut h = match (segment, options.h_initial) {
            (0, Some(h)) => h,
            _ => match w.k.as_mut_slice() {
                [k1, k2, k3, ..] => initial_step(rhs, t, t_cap, &w.y, k1, k2, k3, options, order),
                _ => options.h_max.min(seg_end - t),
            },
        };
        h = h.min(options.h_max).max(options.h_min);
        let mut facold: f64 = 1e-4;
        let mut last_rejected = false;
        dense.starts_segment = true;
        dense.t_cap = t_cap;

        while t < seg_end {
            take_attempt(attempts, options.max_steps, t)?;
            let remaining = seg_end - t;
            let last = t + 1.01 * h >= seg_end;
            if last {
                h = remaining;
            }
            let outcome = w.step(rhs, t, h, t_cap, tol);
            let err = outcome.unwrap_or(f64::NAN);
            if err.is_nan() || err > 1.0 {
                // Rejected: shrink, or give up below the floor.
                stats.rejected_steps += 1;
                let h_new = if err.is_finite() {
                    let fac11 = err.powf(expo1);
                    h / (1.0 / fac_min).min(fac11 / SAFETY)
                } else {
                    h * fac_min
                };
                let floor = options.h_min.max(10.0 * f64::EPSILON * t.abs());
                if h_new < floor && h_new < remaining {
                    return Err(match outcome {
                        Err(bad) => non_finite(model, bad),
                        Ok(_) => IntegrationError::StepSizeCollapse {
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
            let stiff = detect && stiffness.stiff_after(&w, h);
            let t_new = if last { seg_end } else { t + h };
            w.finish(rhs, t, h, t_cap, &mut dense)
                .map_err(|bad| non_finite(model, bad))?;
            dense.t_new = t_new;
            let flow = on_step(&dense);
            dense.starts_segment = false;
            if flow.is_break() {
                return Ok(None);
            }
            let fac11 = err.powf(expo1);
            let fac = (fac11 / facold.powf(beta) / SAFETY).clamp(1.0 / fac_max, 1.0 / fac_min);
            facold = err.max(1e-4);
            let mut h_new = h / fac;
            if last_rejected {
                h_new = h_new.min(h);
            }
            last_rejected = false;
            w.advance();
            t = t_new;
            h = h_new.min(options.h_max);
            if stiff {
                // Radau IIA takes over from here: within this segment, or
                // from the start of the next one.
                let at_end = t >= seg_end;
                if at_end && segment + 1 >= stops.len() {
                    return Ok(None);
                }
                return Ok(Some(radau::Start {
                    segment: if at_end { segment + 1 } else { segment },
                    t,
                    y: w.y.clone(),
                    h: (!at_end).then_some(h),
                    starts_segment: at_end,
                }));
            }
        }
    }
    Ok(None)
}

/// Integrates `Xdot = f(t, X, x_r(t))` from `(t0, x0)` to `t_end` with the
/// adaptive Dormand-Prince pair of `options.method` (5(4) by default),
/// calling `observer(t, X)` at every entry of `sample_times` (sorted, within
/// `[t0, t_end]`) in order. Stops and restarts exactly at every input
/// discontinuity.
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
    validate_options(options)?;
    prepare(model, input, x0, t0, t_end)?;
    let mut samples = Samples::new(sample_times, t0, t_end);
    while let Some(s) = samples.peek()? {
        if s > t0 {
            break;
        }
        samples.advance();
        if observer(s, x0).is_break() {
            return Ok(IntegrationStats::default());
        }
    }
    let mut failure: Option<IntegrationError> = None;
    let mut stopped = false;
    let mut x = vec![0.0; x0.len()];
    let mut last = x0.to_vec();
    let stats = integrate(model, input, x0, t0, t_end, options, &mut |step| {
        loop {
            let s = match samples.peek() {
                Ok(Some(s)) => s,
                Ok(None) => break,
                Err(e) => {
                    failure = Some(e);
                    return ControlFlow::Break(());
                }
            };
            if s > step.t_end() {
                break;
            }
            samples.advance();
            step.eval(s, &mut x);
            if observer(s, &x).is_break() {
                stopped = true;
                return ControlFlow::Break(());
            }
        }
        last.copy_from_slice(step.y_end());
        ControlFlow::Continue(())
    })?;
    if let Some(e) = failure {
        return Err(e);
    }
    if !stopped {
        // Samples at t_end not reached by rounding (cannot normally happen).
        while let Some(s) = samples.peek()? {
            samples.advance();
            if observer(s, &last).is_break() {
                break;
            }
        }
    }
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
            tyres: vec![format!("{name}_tyre")],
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
    fn radau5_meets_the_tolerance_across_the_jump() {
        // The same closed form, the step at 0.1 restarting the method. The
        // steps' end values are 5th order and meet the tolerance like
        // DOPRI5's; between them the dense output is the collocation cubic
        // (3rd order), whose error is larger at tight tolerances: it stays
        // below tol^(2/3) (measured 0.1-0.15 of it from 1e-4 to 1e-10).
        let samples = grid(2.0, 0.001);
        let mut previous = f64::INFINITY;
        let m = Oscillator {
            omega: W,
            zeta: ZETA,
        };
        for tol in [1e-4, 1e-6, 1e-8, 1e-10] {
            let options = Dopri5Options {
                method: Method::Radau5,
                rtol: tol,
                atol: tol,
                ..Default::default()
            };
            let mut at_steps: f64 = 0.0;
            integrate(&m, &step_input(U), &X0, 0.0, 2.0, &options, &mut |step| {
                let e = exact(step.t_end(), U);
                let x = step.y_end();
                for i in 0..2 {
                    at_steps = at_steps.max((x[i] - e[i]).abs() / (tol + tol * e[i].abs()));
                }
                ControlFlow::Continue(())
            })
            .unwrap();
            assert!(
                at_steps < 10.0,
                "tol {tol}: {at_steps} x tolerance at the steps"
            );
            let (stats, out) = run_dopri(U, &options, &samples);
            assert_eq!(out.len(), samples.len());
            let err = max_error(&out);
            assert!(
                err < tol.powf(2.0 / 3.0),
                "tol {tol}: dense-output error {err}, {stats:?}"
            );
            assert!(err < previous, "tol {tol}: error {err} >= {previous}");
            previous = err;
            // Finite differences: 2 right-hand sides per Jacobian.
            assert!(stats.jacobian_evaluations > 0 && stats.lu_decompositions > 0);
            assert!(stats.rhs_calls >= 3 * stats.accepted_steps + 2 * stats.jacobian_evaluations);
            assert_eq!(stats.stiff_from, None);
        }
    }

    #[test]
    fn auto_stays_explicit_on_a_non_stiff_model() {
        let samples = grid(2.0, 0.01);
        let options = Dopri5Options {
            rtol: 1e-8,
            atol: 1e-8,
            ..Default::default()
        };
        let auto = Dopri5Options {
            method: Method::Auto,
            ..options
        };
        let (a, out_a) = run_dopri(U, &options, &samples);
        let (b, out_b) = run_dopri(U, &auto, &samples);
        assert_eq!(a, b);
        assert_eq!(out_a, out_b);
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

    fn dop853(tol: f64) -> Dopri5Options {
        Dopri5Options {
            method: Method::Dop853,
            rtol: tol,
            atol: tol,
            ..Default::default()
        }
    }

    #[test]
    fn dop853_meets_the_tolerance_with_fewer_steps() {
        let samples = grid(2.0, 0.01);
        for tol in [1e-6, 1e-8, 1e-10, 1e-12] {
            let (stats, out) = run_dopri(U, &dop853(tol), &samples);
            let normalised = out
                .iter()
                .map(|(t, x)| {
                    let e = exact(*t, U);
                    (0..2)
                        .map(|i| (x[i] - e[i]).abs() / (tol + tol * e[i].abs()))
                        .fold(0.0, f64::max)
                })
                .fold(0.0, f64::max);
            // DOP853's error estimate is less tight than DOPRI5's: the global
            // error reaches about 10x the tolerance here.
            assert!(normalised < 30.0, "tol {tol}: {normalised} x tolerance");
            assert!(stats.rhs_calls >= 15 * stats.accepted_steps);
            let five = Dopri5Options {
                rtol: tol,
                atol: tol,
                ..Default::default()
            };
            let (stats5, _) = run_dopri(U, &five, &samples);
            if tol <= 1e-8 {
                assert!(
                    3 * stats.accepted_steps < stats5.accepted_steps,
                    "tol {tol}: dop853 {stats:?}, dopri5 {stats5:?}"
                );
            }
        }
    }

    /// Error at `t = 2` with a fixed step `h` (tolerances so loose that
    /// every step is accepted, the step capped at `h`).
    fn fixed_step_error(method: Method, h: f64) -> f64 {
        let options = Dopri5Options {
            method,
            rtol: 0.5,
            atol: 1e3,
            h_initial: Some(h),
            h_max: h,
            ..Default::default()
        };
        let (_, out) = run_dopri(U, &options, &[2.0]);
        let e = exact(2.0, U);
        out.iter()
            .map(|(_, x)| (x[1] - e[1]).abs().max((x[0] - e[0]).abs() / W))
            .fold(0.0, f64::max)
    }

    #[test]
    fn both_pairs_converge_at_their_order() {
        // Halving the step divides the global error by 2^p: 32 for DOPRI5,
        // 256 for DOP853 (allowing for the higher-order terms).
        for (method, order) in [(Method::Dopri5, 5.0), (Method::Dop853, 8.0)] {
            let coarse = fixed_step_error(method, 0.1);
            let fine = fixed_step_error(method, 0.05);
            let observed = (coarse / fine).log2();
            assert!(
                (observed - order).abs() < 0.6,
                "{method:?}: errors {coarse:e} -> {fine:e}, observed order {observed}"
            );
        }
    }

    #[test]
    fn dop853_dense_output_is_seventh_order_accurate() {
        let samples = grid(2.0, 0.0005);
        let (stats, out) = run_dopri(U, &dop853(1e-9), &samples);
        assert_eq!(out.len(), samples.len());
        assert!(stats.accepted_steps * 20 < samples.len(), "{stats:?}");
        // Between steps the interpolant is as good as the steps themselves.
        let err = max_error(&out);
        assert!(err < 5e-8, "dense output error {err}");
    }

    #[test]
    fn methods_parse_from_their_names() {
        assert_eq!("DOP853".parse::<Method>(), Ok(Method::Dop853));
        assert_eq!("dopri5".parse::<Method>(), Ok(Method::Dopri5));
        let e = "rk4".parse::<Method>().unwrap_err();
        assert!(e.contains("`rk4`") && e.contains("dop853"), "{e}");
        assert_eq!(Method::Dop853.name(), "dop853");
        for name in Method::NAMES {
            assert_eq!(name.parse::<Method>().map(Method::name), Ok(name));
            assert!(e.contains(name), "{e}");
        }
    }

    #[test]
    fn prev_float_is_the_neighbour_below() {
        assert!(prev_float(0.1) < 0.1);
        assert_eq!(prev_float(0.1).to_bits() + 1, 0.1f64.to_bits());
        assert!(prev_float(0.0) < 0.0);
        assert!(prev_float(-1.0) < -1.0);
    }
}
