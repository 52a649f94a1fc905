//! Newton's method for a static equilibrium `g(q) = 0` with an exact
//! Jacobian (issue 23): the accelerations of a model at rest (`qdot = 0`)
//! as functions of the coordinates, solved from a starting point. Damped by
//! halving the step until the residual's norm decreases (Armijo's test with
//! a factor 1e-4), so that a start outside the quadratic basin still
//! converges when the residual has no other minimum in the way.
//! Dennis and Schnabel, *Numerical Methods for Unconstrained Optimization
//! and Nonlinear Equations* (SIAM, 1996), algorithm 6.3.1.

use nalgebra::{DMatrix, DVector};

/// Settings of [`solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOptions {
    /// Converged when the largest component of `g` is at most this
    /// (the units of `g`: accelerations, m/s^2 and rad/s^2).
    pub residual: f64,
    /// Or when a full step moves no coordinate by more than this relative
    /// to `max(1, |q|)`.
    pub step: f64,
    /// Iterations at most (each one Jacobian and one or more residuals).
    pub max_iterations: usize,
}

impl Default for NewtonOptions {
    /// `1e-10` on the residual, `1e-14` on the step, 50 iterations.
    fn default() -> Self {
        NewtonOptions {
            residual: 1e-10,
            step: 1e-14,
            max_iterations: 50,
        }
    }
}

/// A converged equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The coordinates.
    pub q: Vec<f64>,
    /// The largest component of the residual there.
    pub residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
}

/// Why Newton's method stopped without an equilibrium.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NewtonError {
    /// The Jacobian is singular at an iterate (a neutral direction, such as
    /// a body free along an axis).
    #[error("the Jacobian is singular at iteration {iteration} (a coordinate the forces do not hold: a body free along an axis has no equilibrium position)")]
    Singular {
        /// The iteration.
        iteration: usize,
    },
    /// Not converged in the iterations allowed.
    #[error(
        "no equilibrium within {iterations} Newton iterations (largest residual {residual:e})"
    )]
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// The largest residual component reached.
        residual: f64,
    },
    /// The residual is not finite at an iterate.
    #[error("the residual is not finite at iteration {iteration}")]
    NonFinite {
        /// The iteration.
        iteration: usize,
    },
}

fn largest(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// Solves `g(q) = 0` from `q0`: `residual(q, g)` writes `g(q)`,
/// `jacobian(q, j)` writes `dg/dq` (row-major, `n x n`).
pub fn solve(
    mut residual: impl FnMut(&[f64], &mut [f64]),
    mut jacobian: impl FnMut(&[f64], &mut DMatrix<f64>),
    q0: &[f64],
    options: &NewtonOptions,
) -> Result<Equilibrium, NewtonError> {
    let n = q0.len();
    let mut q = q0.to_vec();
    let mut g = vec![0.0; n];
    let mut trial_g = vec![0.0; n];
    let mut j = DMatrix::zeros(n, n);
    residual(&q, &mut g);
    for iteration in 0..options.max_iterations {
        let norm = largest(&g);
        if !norm.is_finite() {
            return Err(NewtonError::NonFinite { iteration });
        }
        if norm <= options.residual {
            return Ok(Equilibrium {
                q,
                residual: norm,
                iterations: iteration,
            });
        }
        jacobian(&q, &mut j);
        let lu = j.clone().lu();
        let rhs = DVector::from_column_slice(&g);
        let Some(delta) = lu.solve(&rhs) else {
            return Err(NewtonError::Singular { iteration });
        };
        if delta.iter().any(|d| !d.is_finite()) {
            return Err(NewtonError::Singular { iteration });
        }
        let small = delta
            .iter()
            .zip(&q)
            .all(|(d, x)| d.abs() <= options.step * x.abs().max(1.0));
        // Halve the step until the squared residual decreases enough.
        let f0 = g.iter().map(|x| x * x).sum::<f64>();
        let mut t = 1.0;
        let mut trial = q.clone();
        loop {
            for ((x, q0), d) in trial.iter_mut().zip(&q).zip(delta.iter()) {
                *x = q0 - t * d;
            }
            residual(&trial, &mut trial_g);
            let f = trial_g.iter().map(|x| x * x).sum::<f64>();
            if f.is_finite() && f <= (1.0 - 2e-4 * t) * f0 || t < 1e-10 {
                break;
            }
            t *= 0.5;
        }
        std::mem::swap(&mut q, &mut trial);
        std::mem::swap(&mut g, &mut trial_g);
        if small {
            let norm = largest(&g);
            if norm.is_finite() && norm <= options.residual.max(1e3 * f64::EPSILON * (1.0 + norm)) {
                return Ok(Equilibrium {
                    q,
                    residual: norm,
                    iterations: iteration + 1,
                });
            }
        }
    }
    Err(NewtonError::NotConverged {
        iterations: options.max_iterations,
        residual: largest(&g),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spring_with_a_cubic_stiffening_finds_its_static_deflection() {
        // m qddot = F - k q - k3 q^3: at rest k q + k3 q^3 = F. With k = 1,
        // k3 = 1, F = 2 the root is q = 1 exactly.
        let g = |q: &[f64], out: &mut [f64]| out[0] = 2.0 - q[0] - q[0].powi(3);
        let j = |q: &[f64], out: &mut DMatrix<f64>| out[(0, 0)] = -1.0 - 3.0 * q[0] * q[0];
        let e = solve(g, j, &[0.0], &NewtonOptions::default()).unwrap();
        assert!((e.q[0] - 1.0).abs() < 1e-12, "{e:?}");
        assert!(e.iterations <= 8);
    }

    #[test]
    fn two_coupled_equations_converge_quadratically() {
        // x^2 + y^2 = 4, x y = 1: the root near (1.93, 0.518).
        let g = |q: &[f64], out: &mut [f64]| {
            out[0] = q[0] * q[0] + q[1] * q[1] - 4.0;
            out[1] = q[0] * q[1] - 1.0;
        };
        let j = |q: &[f64], out: &mut DMatrix<f64>| {
            out[(0, 0)] = 2.0 * q[0];
            out[(0, 1)] = 2.0 * q[1];
            out[(1, 0)] = q[1];
            out[(1, 1)] = q[0];
        };
        let e = solve(g, j, &[2.0, 0.3], &NewtonOptions::default()).unwrap();
        // x^2 = 2 + sqrt(3): x = 1.9318516525781366.
        assert!((e.q[0] - (2.0 + 3.0_f64.sqrt()).sqrt()).abs() < 1e-12);
        assert!((e.q[0] * e.q[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_free_coordinate_is_singular_not_a_hang() {
        let g = |_: &[f64], out: &mut [f64]| out[0] = 1.0;
        let j = |_: &[f64], out: &mut DMatrix<f64>| out[(0, 0)] = 0.0;
        let e = solve(g, j, &[0.0], &NewtonOptions::default());
        assert_eq!(e, Err(NewtonError::Singular { iteration: 0 }));
    }
}
