//! Radau IIA of order 5 for stiff models, after Hairer and Wanner's
//! `RADAU5` (E. Hairer, G. Wanner, *Solving Ordinary Differential Equations
//! II: Stiff and Differential-Algebraic Problems*, 2nd ed., Springer 1996,
//! section IV.8): three-stage collocation at the Radau points, simplified
//! Newton iterations on the stage system decoupled by the eigenvectors of
//! `A^-1` into one real and one complex linear system of the state's size,
//! the embedded error estimate filtered by `(I - h gamma0 J)^-1`, the
//! predictive (Gustafsson) step-size control, reuse of the Jacobian and of
//! the factorisations, and the collocation polynomial as dense output.
//!
//! It runs the same segments as the explicit pairs (one per input jump,
//! restarted at each) and hands each accepted step to the same callback
//! ([`DenseStep`], here a cubic), so simulations, summaries and events see
//! no difference but the polynomial.

// Index loops over the three stages and the state read as the formulas do.
#![allow(clippy::needless_range_loop)]

use crate::integrate::{
    initial_step, non_finite, prev_float, take_attempt, Bad, DenseStep, Dopri5Options,
    IntegrationError, IntegrationStats, Rhs,
};
use crate::lu::{ComplexLu, RealLu};
use crate::model::Model;
use std::ops::ControlFlow;

/// The Radau IIA (s = 3) tableau and its transformation, as data.
///
/// `A^-1 = T diag(gamma, [[alpha, -beta], [beta, alpha]]) T^-1`: the real
/// eigenvalue `gamma` and the complex pair `alpha +- i beta` of `A^-1`
/// (Hairer and Wanner II, section IV.8, eq. (8.15)-(8.16)). The values of
/// `T` and `T^-1` are those of `RADAU5`; the unit test
/// `the_transformation_diagonalises_the_inverse_tableau` checks them
/// against `A` itself.
// The published digits of T and T^-1 are kept as printed (more than f64 holds).
#[allow(clippy::excessive_precision)]
pub(crate) mod tableau {
    /// `sqrt(6)`, to full precision.
    const SQ6: f64 = 2.449_489_742_783_178;
    /// The Radau nodes `c = ((4 - sqrt 6) / 10, (4 + sqrt 6) / 10, 1)`.
    pub const C: [f64; 3] = [(4.0 - SQ6) / 10.0, (4.0 + SQ6) / 10.0, 1.0];
    /// The collocation matrix `A` (row `i`: stage `i`); the iteration uses
    /// it only through `T`, `T^-1` and the eigenvalues.
    #[cfg_attr(not(test), allow(dead_code))]
    pub const A: [[f64; 3]; 3] = [
        [
            (88.0 - 7.0 * SQ6) / 360.0,
            (296.0 - 169.0 * SQ6) / 1800.0,
            (-2.0 + 3.0 * SQ6) / 225.0,
        ],
        [
            (296.0 + 169.0 * SQ6) / 1800.0,
            (88.0 + 7.0 * SQ6) / 360.0,
            (-2.0 - 3.0 * SQ6) / 225.0,
        ],
        [(16.0 - SQ6) / 36.0, (16.0 + SQ6) / 36.0, 1.0 / 9.0],
    ];
    /// Error-estimate weights `e / gamma0` (`gamma0 = 1 / gamma`): the
    /// estimate is `(gamma I - h J)^-1 h (f(t, y) + sum_k DD_k z_k / h)`,
    /// `DD = (-(13 + 7 sqrt 6) / 3, (-13 + 7 sqrt 6) / 3, -1/3)`.
    pub const DD: [f64; 3] = [
        -(13.0 + 7.0 * SQ6) / 3.0,
        (-13.0 + 7.0 * SQ6) / 3.0,
        -1.0 / 3.0,
    ];
    /// Eigenvector matrix `T` of `A^-1` (row-major).
    pub const T: [[f64; 3]; 3] = [
        [
            9.123_239_487_089_294_279e-2,
            -0.141_255_295_020_954_208_43,
            -3.002_919_410_514_742_449_2e-2,
        ],
        [
            0.241_717_932_707_107_018_96,
            0.204_129_352_293_799_931_99,
            0.382_942_112_757_261_937_79,
        ],
        [0.966_048_182_615_092_936_19, 1.0, 0.0],
    ];
    /// `T^-1` (row-major).
    pub const TI: [[f64; 3]; 3] = [
        [
            4.325_579_890_063_155_351,
            0.339_199_251_815_809_869_54,
            0.541_770_539_935_874_871_19,
        ],
        [
            -4.178_718_591_551_904_727_3,
            -0.327_682_820_761_062_387_08,
            0.476_623_554_500_550_451_96,
        ],
        [
            -0.502_872_634_945_786_875_95,
            2.571_926_949_855_605_429_2,
            -0.596_039_204_828_224_924_97,
        ],
    ];
    /// The real eigenvalue of `A^-1`: `1 / u1`,
    /// `u1 = (6 + 81^(1/3) - 9^(1/3)) / 30`.
    pub fn gamma() -> f64 {
        let (c81, c9) = (81f64.cbrt(), 9f64.cbrt());
        30.0 / (6.0 + c81 - c9)
    }
    /// The complex pair `alpha +- i beta` of `A^-1`.
    pub fn alpha_beta() -> (f64, f64) {
        let (c81, c9) = (81f64.cbrt(), 9f64.cbrt());
        let a = (12.0 - c81 + c9) / 60.0;
        let b = (c81 + c9) * 3f64.sqrt() / 60.0;
        let m = a * a + b * b;
        (a / m, b / m)
    }
}

use tableau::{C, DD, T, TI};

/// Most simplified-Newton iterations per step (`RADAU5`'s `NIT`).
const MAX_NEWTON: usize = 7;
/// Reuse the Jacobian when the Newton contraction `theta` stays below this
/// (`RADAU5`'s `THET`).
const THETA_REUSE: f64 = 1e-3;
/// Keep the step (and the factorisations) when the new one is within this
/// ratio of it (`RADAU5`'s `QUOT1`, `QUOT2`).
const KEEP_STEP: (f64, f64) = (1.0, 1.2);
/// Safety factor and bounds of the step ratio (`RADAU5`: `SAFE`, `FAC1`,
/// `FAC2`): `h_new / h` in `[1/5, 8]`.
const SAFETY: f64 = 0.9;
const FAC_LEFT: f64 = 5.0;
const FAC_RIGHT: f64 = 1.0 / 8.0;

/// Where a Radau run begins: a segment index, its time and state, and
/// whether that instant starts the segment (a fresh start after a jump) or
/// continues one handed over by the explicit method (`auto`).
pub(crate) struct Start {
    pub segment: usize,
    pub t: f64,
    pub y: Vec<f64>,
    /// The step to try first when continuing a segment.
    pub h: Option<f64>,
    pub starts_segment: bool,
}

/// The state Jacobian at `(t, y)` into `jac` (row-major): the model's own,
/// or forward differences with Hairer's increment
/// `sqrt(eps max(1e-5, |y_j|))` (`n` right-hand sides, counted).
#[allow(clippy::too_many_arguments)]
fn jacobian<M: Model + ?Sized>(
    rhs: &mut Rhs<'_, M>,
    t: f64,
    t_cap: f64,
    y: &[f64],
    f0: &[f64],
    jac: &mut [f64],
    ytmp: &mut [f64],
    ftmp: &mut [f64],
) -> Result<(), Bad> {
    let n = y.len();
    let ti = t.min(t_cap);
    rhs.input.value(ti, &mut rhs.u);
    if rhs.model.jacobian(ti, y, &rhs.u, jac) {
        rhs.jacobians += 1;
        return match jac.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(k) => Err(Bad {
                time: ti,
                index: k / n.max(1),
                value: jac.get(k).copied().unwrap_or(f64::NAN),
            }),
        };
    }
    rhs.jacobians += 1;
    ytmp.copy_from_slice(y);
    for j in 0..n {
        let yj = y[j];
        let delta = (f64::EPSILON * yj.abs().max(1e-5)).sqrt();
        ytmp[j] = yj + delta;
        rhs.eval(t, t_cap, ytmp, ftmp)?;
        for i in 0..n {
            jac[i * n + j] = (ftmp[i] - f0[i]) / delta;
        }
        ytmp[j] = yj;
    }
    Ok(())
}

/// RMS norm of `v` scaled by `scal`.
fn rms(v: &[f64], scal: &[f64]) -> f64 {
    let n = v.len().max(1) as f64;
    (v.iter()
        .zip(scal)
        .map(|(x, s)| (x / s).powi(2))
        .sum::<f64>()
        / n)
        .sqrt()
}

/// The work vectors of one run.
struct Work {
    n: usize,
    y: Vec<f64>,
    f0: Vec<f64>,
    z: [Vec<f64>; 3],
    w: [Vec<f64>; 3],
    f: [Vec<f64>; 3],
    ytmp: Vec<f64>,
    ftmp: Vec<f64>,
    scal: Vec<f64>,
    jac: Vec<f64>,
    e1: RealLu,
    e2: ComplexLu,
}

impl Work {
    fn new(y: Vec<f64>) -> Self {
        let n = y.len();
        let v = || vec![0.0; n];
        Work {
            n,
            y,
            f0: v(),
            z: [v(), v(), v()],
            w: [v(), v(), v()],
            f: [v(), v(), v()],
            ytmp: v(),
            ftmp: v(),
            scal: v(),
            jac: vec![0.0; n * n],
            e1: RealLu::new(n),
            e2: ComplexLu::new(n),
        }
    }

    /// Forms and factors `E1 = gamma/h I - J` and `E2 = (alpha + i beta)/h I - J`.
    fn factor(&mut self, h: f64) -> bool {
        let n = self.n;
        let fac1 = tableau::gamma() / h;
        let (alpha, beta) = tableau::alpha_beta();
        let (alphn, betan) = (alpha / h, beta / h);
        let m = self.e1.matrix_mut();
        for (k, (e, &j)) in m.iter_mut().zip(&self.jac).enumerate() {
            *e = if k % (n + 1) == 0 { fac1 - j } else { -j };
        }
        let (re, im) = self.e2.matrix_mut();
        for (k, ((r, i), &j)) in re.iter_mut().zip(im.iter_mut()).zip(&self.jac).enumerate() {
            let diagonal = k % (n + 1) == 0;
            *r = if diagonal { alphn - j } else { -j };
            *i = if diagonal { betan } else { 0.0 };
        }
        self.e1.factor() && self.e2.factor()
    }
}

/// Why a step attempt did not produce an error estimate: the Newton
/// iteration failed (shrink by the factor), or a stage was not finite.
enum Failed {
    Newton(f64),
    Stage(Bad),
}

/// State of the simplified Newton iteration carried between steps.
struct Newton {
    faccon: f64,
    theta: f64,
    fnewt: f64,
}

/// One attempt of a step of `h` from `(t, w.y)`: the Newton iterations on
/// the stage increments `z` (starting values in `w.z`), then the scaled
/// error estimate. Returns `(err, iterations)`.
#[allow(clippy::too_many_arguments)]
fn attempt<M: Model + ?Sized>(
    rhs: &mut Rhs<'_, M>,
    w: &mut Work,
    newton: &mut Newton,
    t: f64,
    h: f64,
    t_cap: f64,
    refine_error: bool,
) -> Result<(f64, usize), Failed> {
    let n = w.n;
    let fac1 = tableau::gamma() / h;
    let (alpha, beta) = tableau::alpha_beta();
    let (alphn, betan) = (alpha / h, beta / h);
    // w = T^-1 z.
    for i in 0..n {
        let (z1, z2, z3) = (w.z[0][i], w.z[1][i], w.z[2][i]);
        for k in 0..3 {
            w.w[k][i] = TI[k][0] * z1 + TI[k][1] * z2 + TI[k][2] * z3;
        }
    }
    newton.faccon = newton.faccon.max(f64::EPSILON).powf(0.8);
    newton.theta = THETA_REUSE;
    let mut dynold = 0.0;
    let mut thqold = 0.0;
    let mut iterations = 0;
    loop {
        if iterations >= MAX_NEWTON {
            return Err(Failed::Newton(0.5));
        }
        // The stages' right-hand sides.
        for k in 0..3 {
            for i in 0..n {
                w.ytmp[i] = w.y[i] + w.z[k][i];
            }
            rhs.eval(t + C[k] * h, t_cap, &w.ytmp, &mut w.f[k])
                .map_err(Failed::Stage)?;
        }
        // Transformed residuals: (T^-1 F)_k - (Lambda / h) w.
        for i in 0..n {
            let (f1, f2, f3) = (w.f[0][i], w.f[1][i], w.f[2][i]);
            let a: [f64; 3] =
                std::array::from_fn(|k| TI[k][0] * f1 + TI[k][1] * f2 + TI[k][2] * f3);
            let (w1, w2, w3) = (w.w[0][i], w.w[1][i], w.w[2][i]);
            // The increments are solved in place of the stage values.
            w.f[0][i] = a[0] - fac1 * w1;
            w.f[1][i] = a[1] - (alphn * w2 - betan * w3);
            w.f[2][i] = a[2] - (betan * w2 + alphn * w3);
        }
        let [d1, d2, d3] = &mut w.f;
        w.e1.solve(d1);
        w.e2.solve(d2, d3);
        iterations += 1;
        let dyno = {
            let s: f64 = (0..3)
                .map(|k| {
                    w.f[k]
                        .iter()
                        .zip(&w.scal)
                        .map(|(d, s)| (d / s).powi(2))
                        .sum::<f64>()
                })
                .sum();
            (s / (3 * n).max(1) as f64).sqrt()
        };
        if !dyno.is_finite() {
            return Err(Failed::Newton(0.5));
        }
        if iterations > 1 && iterations < MAX_NEWTON {
            let thq = dyno / dynold;
            newton.theta = if iterations == 2 {
                thq
            } else {
                (thq * thqold).sqrt()
            };
            thqold = thq;
            if newton.theta < 0.99 {
                newton.faccon = newton.theta / (1.0 - newton.theta);
                let left = (MAX_NEWTON - 1 - iterations) as i32;
                let dyth = newton.faccon * dyno * newton.theta.powi(left) / newton.fnewt;
                if dyth >= 1.0 {
                    // Predicted not to converge in the iterations left.
                    let qnewt = dyth.clamp(1e-4, 20.0);
                    return Err(Failed::Newton(0.8 * qnewt.powf(-1.0 / (4.0 + left as f64))));
                }
            } else {
                return Err(Failed::Newton(0.5));
            }
        }
        dynold = dyno.max(f64::EPSILON);
        for i in 0..n {
            for k in 0..3 {
                w.w[k][i] += w.f[k][i];
            }
            let (w1, w2, w3) = (w.w[0][i], w.w[1][i], w.w[2][i]);
            for k in 0..3 {
                w.z[k][i] = T[k][0] * w1 + T[k][1] * w2 + T[k][2] * w3;
            }
        }
        if newton.faccon * dyno <= newton.fnewt {
            break;
        }
    }
    // Error estimate: (gamma/h I - J)^-1 (f(t, y) + sum DD_k z_k / h).
    for i in 0..n {
        let e = (DD[0] * w.z[0][i] + DD[1] * w.z[1][i] + DD[2] * w.z[2][i]) / h;
        w.f[1][i] = e;
        w.f[0][i] = w.f0[i] + e;
    }
    w.e1.solve(&mut w.f[0]);
    let mut err = rms(&w.f[0], &w.scal);
    if err >= 1.0 && refine_error {
        // Hairer's second estimate after a rejection or on the first step:
        // one more right-hand side at y + err, which damps the stiff
        // components the first one overestimates.
        for i in 0..n {
            w.ytmp[i] = w.y[i] + w.f[0][i];
        }
        rhs.eval(t, t_cap, &w.ytmp, &mut w.ftmp)
            .map_err(Failed::Stage)?;
        for i in 0..n {
            w.f[0][i] = w.ftmp[i] + w.f[1][i];
        }
        w.e1.solve(&mut w.f[0]);
        err = rms(&w.f[0], &w.scal);
    }
    if !err.is_finite() {
        return Err(Failed::Newton(0.5));
    }
    Ok((err.max(1e-10), iterations))
}

/// Fills the dense output of the accepted step `[t, t + h]` (the cubic
/// through `y` at the step's start and `y + z_k` at `t + c_k h`, in Newton
/// form about `s = (t' - t_new) / h`: see [`DenseStep::eval`]).
fn fill_dense(dense: &mut DenseStep, w: &Work, t: f64, h: f64) {
    let n = w.n;
    let (c1, c2) = (C[0], C[1]);
    let (c1m1, c2m1, c1mc2) = (c1 - 1.0, c2 - 1.0, c1 - c2);
    dense.t = t;
    dense.h = h;
    let (y0, rest) = dense.cont.split_at_mut(n);
    let (r1, rest) = rest.split_at_mut(n);
    let (r2, r3) = rest.split_at_mut(n);
    for i in 0..n {
        let (z1, z2, z3) = (w.z[0][i], w.z[1][i], w.z[2][i]);
        y0[i] = w.y[i];
        dense.y_new[i] = w.y[i] + z3;
        r1[i] = (z2 - z3) / c2m1;
        let ak = (z1 - z2) / c1mc2;
        let acont3 = (ak - z1 / c1) / c2;
        r2[i] = (ak - r1[i]) / c1m1;
        r3[i] = r2[i] - acont3;
    }
}

/// Runs Radau IIA from `start` through the remaining segments (`stops`: the
/// segment ends), handing each accepted step to `on_step`. Returns `true`
/// when `on_step` stopped the run.
pub(crate) fn run<M: Model + ?Sized>(
    rhs: &mut Rhs<'_, M>,
    stops: &[f64],
    start: Start,
    options: &Dopri5Options,
    stats: &mut IntegrationStats,
    attempts: &mut usize,
    on_step: &mut dyn FnMut(&DenseStep) -> ControlFlow<()>,
) -> Result<bool, IntegrationError> {
    let model = rhs.model;
    let n = start.y.len();
    // RADAU5's tolerances: the method's error behaves as tol^(3/2) of the
    // requested one, so rtol' = 0.1 rtol^(2/3), atol' = rtol' atol / rtol.
    let rtol = 0.1 * options.rtol.powf(2.0 / 3.0);
    let atol = rtol * options.atol / options.rtol;
    let mut newton = Newton {
        faccon: 1.0,
        theta: THETA_REUSE,
        fnewt: (10.0 * f64::EPSILON / rtol).max(0.03f64.min(rtol.sqrt())),
    };
    let mut t = start.t;
    let mut w = Work::new(start.y);
    let mut dense = DenseStep::new(n, 4);
    for (segment, &seg_end) in stops.iter().enumerate().skip(start.segment) {
        let t_cap = prev_float(seg_end);
        let continuing = segment == start.segment && !start.starts_segment;
        rhs.eval(t, t_cap, &w.y, &mut w.f0)
            .map_err(|bad| non_finite(model, bad))?;
        let mut h = match (continuing, start.h, segment) {
            (true, Some(h), _) => h,
            (false, Some(h), 0) => h,
            _ => {
                let [a, b, _] = &mut w.f;
                initial_step(rhs, t, t_cap, &w.y, &w.f0, a, b, options, 5.0)
            }
        };
        h = h.min(options.h_max).max(options.h_min);
        dense.starts_segment = !continuing;
        dense.t_cap = t_cap;
        let mut need_jacobian = true;
        let mut jacobian_fresh = false;
        let mut factored_h = f64::NAN;
        let mut first = true;
        let mut reject = false;
        let mut previous_h = 0.0;
        let mut accepted_here = 0usize;
        let (mut h_acc, mut err_acc) = (h, 1e-2);
        while t < seg_end {
            take_attempt(attempts, options.max_steps, t)?;
            let remaining = seg_end - t;
            let last = t + 1.01 * h >= seg_end;
            if last {
                h = remaining;
            }
            if need_jacobian {
                let (jac, ytmp, ftmp) = (&mut w.jac, &mut w.ytmp, &mut w.ftmp);
                jacobian(rhs, t, t_cap, &w.y, &w.f0, jac, ytmp, ftmp)
                    .map_err(|bad| non_finite(model, bad))?;
                need_jacobian = false;
                jacobian_fresh = true;
                factored_h = f64::NAN;
            }
            let mut failure: Option<Failed> = None;
            if h != factored_h {
                stats.lu_decompositions += 1;
                if w.factor(h) {
                    factored_h = h;
                } else {
                    factored_h = f64::NAN;
                    failure = Some(Failed::Newton(0.5));
                }
            }
            for (i, s) in w.scal.iter_mut().enumerate() {
                *s = atol + rtol * w.y[i].abs();
            }
            // Starting values: zero, or the last step's collocation
            // polynomial extrapolated.
            if first || previous_h == 0.0 {
                for z in &mut w.z {
                    z.fill(0.0);
                }
            } else {
                let (c1m1, c2m1) = (C[0] - 1.0, C[1] - 1.0);
                let [_, r1, r2, r3] = crate::integrate::rows::<4>(&dense.cont, n);
                let ratio = h / previous_h;
                for k in 0..3 {
                    let s = C[k] * ratio;
                    for i in 0..n {
                        w.z[k][i] = s * (r1[i] + (s - c2m1) * (r2[i] + (s - c1m1) * r3[i]));
                    }
                }
            }
            let outcome = match failure {
                Some(f) => Err(f),
                None => attempt(rhs, &mut w, &mut newton, t, h, t_cap, first || reject),
            };
            let floor = options.h_min.max(10.0 * f64::EPSILON * t.abs());
            let (err, iterations) = match outcome {
                Ok(v) => v,
                Err(f) => {
                    // Unexpected rejection: the Newton iteration failed or
                    // a stage left the model's domain.
                    stats.rejected_steps += 1;
                    let (factor, bad) = match f {
                        Failed::Newton(q) => (q, None),
                        Failed::Stage(b) => (0.5, Some(b)),
                    };
                    let h_new = h * factor;
                    if h_new < floor && h_new < remaining {
                        return Err(match bad {
                            Some(b) => non_finite(model, b),
                            None => IntegrationError::StepSizeCollapse {
                                time: t,
                                step: h_new,
                                h_min: options.h_min,
                            },
                        });
                    }
                    h = h_new;
                    reject = true;
                    need_jacobian = !jacobian_fresh;
                    continue;
                }
            };
            let fac = SAFETY
                .min(SAFETY * (1 + 2 * MAX_NEWTON) as f64 / (iterations + 2 * MAX_NEWTON) as f64);
            let quot = (err.powf(0.25) / fac).clamp(FAC_RIGHT, FAC_LEFT);
            let mut h_new = h / quot;
            if err < 1.0 {
                // Accepted.
                stats.accepted_steps += 1;
                accepted_here += 1;
                first = false;
                if accepted_here > 1 {
                    // Gustafsson's predictive controller.
                    let facgus = ((h_acc / h) * (err * err / err_acc).powf(0.25) / SAFETY)
                        .clamp(FAC_RIGHT, FAC_LEFT);
                    h_new = h / quot.max(facgus);
                }
                h_acc = h;
                err_acc = err.max(1e-2);
                let t_new = if last { seg_end } else { t + h };
                fill_dense(&mut dense, &w, t, h);
                dense.t_new = t_new;
                std::mem::swap(&mut w.y, &mut dense.y_new);
                dense.y_new.copy_from_slice(&w.y);
                rhs.eval(t_new, t_cap, &w.y, &mut w.f0)
                    .map_err(|bad| non_finite(model, bad))?;
                let flow = on_step(&dense);
                dense.starts_segment = false;
                if flow.is_break() {
                    return Ok(true);
                }
                t = t_new;
                previous_h = h;
                h_new = h_new.min(options.h_max);
                if reject {
                    h_new = h_new.min(h);
                }
                reject = false;
                jacobian_fresh = false;
                let qt = h_new / h;
                if !(newton.theta <= THETA_REUSE && qt >= KEEP_STEP.0 && qt <= KEEP_STEP.1) {
                    h = h_new;
                    if newton.theta > THETA_REUSE {
                        need_jacobian = true;
                    }
                }
            } else {
                stats.rejected_steps += 1;
                h_new = if first { 0.1 * h } else { h_new };
                if h_new < floor && h_new < remaining {
                    return Err(IntegrationError::StepSizeCollapse {
                        time: t,
                        step: h_new,
                        h_min: options.h_min,
                    });
                }
                h = h_new;
                reject = true;
                need_jacobian = !jacobian_fresh;
            }
        }
    }
    Ok(false)
}

#[cfg(test)]
mod tests {
    use super::tableau::*;
    use crate::input::Steps;
    use crate::integrate::{integrate, Dopri5Options, IntegrationError, IntegrationStats, Method};
    use crate::lu::RealLu;
    use crate::model::{CoordinateInfo, CoordinateMotion, Model, ModelDescription, TyreOutput};
    use std::ops::ControlFlow;

    fn coordinates(n: usize) -> ModelDescription {
        ModelDescription {
            spec: "test".into(),
            model: 1,
            coordinates: (0..n)
                .map(|k| CoordinateInfo {
                    name: format!("q{k}"),
                    motion: CoordinateMotion::Translation('z'),
                    input: format!("q{k}_r"),
                    body: "body".into(),
                })
                .collect(),
            tyres: vec![],
            elements: vec![],
        }
    }

    /// Van der Pol's equation `y1' = y2, y2' = mu (1 - y1^2) y2 - y1`, with
    /// its exact Jacobian when `exact` (else finite differences).
    struct VanDerPol {
        mu: f64,
        exact: bool,
    }

    impl Model for VanDerPol {
        fn description(&self) -> ModelDescription {
            coordinates(1)
        }
        fn rhs(&self, _t: f64, y: &[f64], _u: &[f64], d: &mut [f64]) {
            d[0] = y[1];
            d[1] = self.mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
        }
        fn tyre_outputs(&self, _: f64, _: &[f64], _: &[f64], _: &mut [TyreOutput]) {}
        fn jacobian(&self, _t: f64, y: &[f64], _u: &[f64], j: &mut [f64]) -> bool {
            if self.exact {
                j.copy_from_slice(&[
                    0.0,
                    1.0,
                    -2.0 * self.mu * y[0] * y[1] - 1.0,
                    self.mu * (1.0 - y[0] * y[0]),
                ]);
            }
            self.exact
        }
    }

    /// Robertson's chemical kinetics (Hairer and Wanner II, section IV.1,
    /// eq. (1.4)), with a constant fourth component so that the state has
    /// the `(qdot, q)` layout's even length.
    struct Robertson;

    impl Model for Robertson {
        fn description(&self) -> ModelDescription {
            coordinates(2)
        }
        fn rhs(&self, _t: f64, y: &[f64], _u: &[f64], d: &mut [f64]) {
            d[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
            d[1] = 0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] * y[1];
            d[2] = 3e7 * y[1] * y[1];
            d[3] = 0.0;
        }
        fn tyre_outputs(&self, _: f64, _: &[f64], _: &[f64], _: &mut [TyreOutput]) {}
    }

    fn run(
        model: &dyn Model,
        y0: &[f64],
        t_end: f64,
        options: &Dopri5Options,
    ) -> (Vec<f64>, IntegrationStats) {
        let mut y = y0.to_vec();
        let stats = integrate(
            model,
            &Steps(vec![]),
            y0,
            0.0,
            t_end,
            options,
            &mut |step| {
                y.copy_from_slice(step.y_end());
                ControlFlow::Continue(())
            },
        )
        .unwrap();
        (y, stats)
    }

    /// Van der Pol with `mu = 1e3` from `(2, 0)` to `t = 2000` (about 1.2
    /// periods of the relaxation oscillation): the reference of the Bari
    /// test set's VDPOL problem (F. Mazzia, C. Magherini, *Test Set for
    /// Initial Value Problem Solvers*, release 2.4, 2008: `eps = 1e-6`, which
    /// is this problem in the time `t / mu` with `y2` scaled by `mu`),
    /// `y(2) = (1.706167732170483, -0.8928097010247975)`, reproduced by
    /// SciPy's Radau at `rtol = 1e-12` to 1e-11.
    #[test]
    fn van_der_pol_mu_1000_matches_the_test_set_reference() {
        let reference = [1.706_167_732_170_483, -0.892_809_701_024_797_5e-3];
        for exact in [true, false] {
            let model = VanDerPol { mu: 1e3, exact };
            let options = Dopri5Options {
                method: Method::Radau5,
                rtol: 1e-8,
                atol: 1e-8,
                ..Default::default()
            };
            let (y, stats) = run(&model, &[2.0, 0.0], 2000.0, &options);
            let e0 = (y[0] - reference[0]).abs();
            let e1 = (y[1] - reference[1]).abs() / reference[1].abs();
            assert!(e0 < 1e-5 && e1 < 1e-5, "exact {exact}: {y:?}, {stats:?}");
            // Few steps whatever the stiffness (DOPRI5 would need about 1e6).
            assert!(stats.accepted_steps < 3000, "{stats:?}");
            if exact {
                assert!(stats.jacobian_evaluations > 0);
            }
        }
    }

    /// Robertson's problem to `t = 40`: `y = (0.7158270687193,
    /// 9.185534764e-6, 0.2841637457)` (the reference quoted with the problem
    /// in Hairer and Wanner II, section IV.10; SciPy's Radau at
    /// `rtol = 1e-12, atol = 1e-16` gives the same digits).
    #[test]
    fn robertson_matches_the_reference() {
        let reference = [0.715_827_068_719_3, 9.185_534_764e-6, 0.284_163_745_7];
        let options = Dopri5Options {
            method: Method::Radau5,
            rtol: 1e-8,
            atol: 1e-12,
            ..Default::default()
        };
        let (y, stats) = run(&Robertson, &[1.0, 0.0, 0.0, 0.0], 40.0, &options);
        for k in 0..3 {
            let e = (y[k] - reference[k]).abs() / reference[k];
            assert!(
                e < 1e-6,
                "component {k}: {y:?} against {reference:?}, {stats:?}"
            );
        }
        assert!(stats.accepted_steps < 200, "{stats:?}");
        // `auto` finds it stiff early and needs far fewer right-hand sides
        // than DOPRI5 alone.
        let dopri = Dopri5Options {
            method: Method::Dopri5,
            ..options
        };
        let auto = Dopri5Options {
            method: Method::Auto,
            ..options
        };
        let (y_d, explicit) = run(&Robertson, &[1.0, 0.0, 0.0, 0.0], 40.0, &dopri);
        let (y_a, switched) = run(&Robertson, &[1.0, 0.0, 0.0, 0.0], 40.0, &auto);
        let from = switched.stiff_from.unwrap();
        assert!(from > 0.0 && from < 40.0, "{switched:?}");
        assert!(
            switched.rhs_calls * 10 < explicit.rhs_calls,
            "{switched:?} {explicit:?}"
        );
        for k in 0..3 {
            assert!(
                (y_d[k] - reference[k]).abs() / reference[k] < 1e-5,
                "{y_d:?}"
            );
            assert!(
                (y_a[k] - reference[k]).abs() / reference[k] < 1e-5,
                "{y_a:?}"
            );
        }
    }

    fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
    }

    #[test]
    fn the_transformation_diagonalises_the_inverse_tableau() {
        // A^-1 T, column by column.
        let mut lu = RealLu::new(3);
        for (i, row) in A.iter().enumerate() {
            lu.matrix_mut()[3 * i..3 * i + 3].copy_from_slice(row);
        }
        assert!(lu.factor());
        let mut ainv_t = [[0.0; 3]; 3];
        for j in 0..3 {
            let mut col = [T[0][j], T[1][j], T[2][j]];
            lu.solve(&mut col);
            for i in 0..3 {
                ainv_t[i][j] = col[i];
            }
        }
        let lambda = mul(&TI, &ainv_t);
        let (alpha, beta) = alpha_beta();
        let expected = [[gamma(), 0.0, 0.0], [0.0, alpha, -beta], [0.0, beta, alpha]];
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (lambda[i][j] - expected[i][j]).abs() < 1e-12,
                    "T^-1 A^-1 T = {lambda:?}"
                );
            }
        }
        let identity = mul(&T, &TI);
        for i in 0..3 {
            for j in 0..3 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((identity[i][j] - e).abs() < 1e-14, "T T^-1 = {identity:?}");
            }
        }
        // The collocation conditions: row sums of A are the nodes, the last
        // row the weights (stiffly accurate).
        for i in 0..3 {
            let s: f64 = A[i].iter().sum();
            assert!((s - C[i]).abs() < 1e-15);
        }
    }

    /// `y' = -y`, whose right-hand side is NaN after `t = 0.5`.
    struct Poisoned;

    impl Model for Poisoned {
        fn description(&self) -> ModelDescription {
            coordinates(1)
        }
        fn rhs(&self, t: f64, y: &[f64], _u: &[f64], d: &mut [f64]) {
            let bad = if t > 0.5 { f64::NAN } else { 0.0 };
            d[0] = -y[0] + bad;
            d[1] = -y[1];
        }
        fn tyre_outputs(&self, _: f64, _: &[f64], _: &[f64], _: &mut [TyreOutput]) {}
    }

    #[test]
    fn the_step_budget_and_non_finite_values_stop_radau_as_they_stop_dopri5() {
        let options = Dopri5Options {
            method: Method::Radau5,
            max_steps: 10,
            rtol: 1e-8,
            atol: 1e-12,
            ..Default::default()
        };
        let y0 = [1.0, 0.0, 0.0, 0.0];
        let e = integrate(
            &Robertson,
            &Steps(vec![]),
            &y0,
            0.0,
            40.0,
            &options,
            &mut |_| ControlFlow::Continue(()),
        )
        .unwrap_err();
        assert!(
            matches!(e, IntegrationError::TooManySteps { max_steps: 10, .. }),
            "{e}"
        );
        let options = Dopri5Options {
            method: Method::Radau5,
            ..Default::default()
        };
        let e = integrate(
            &Poisoned,
            &Steps(vec![]),
            &[1.0, 1.0],
            0.0,
            1.0,
            &options,
            &mut |_| ControlFlow::Continue(()),
        )
        .unwrap_err();
        match e {
            IntegrationError::NonFiniteRhs { time, index, .. } => {
                assert_eq!(index, 0);
                assert!((time - 0.5).abs() < 1e-6, "{time}");
            }
            other => panic!("{other}"),
        }
    }
}
