//! What an inertia tensor must satisfy to be one of a rigid body (issue 24):
//! the moments a body's kinetic energy uses must all be given, the tensor
//! (over the given moments) must be positive definite, and its principal
//! moments must satisfy the triangle inequality (each at most the sum of the
//! other two: `I_1 + I_2 - I_3 = 2 ∫ z'^2 dm >= 0` in the principal frame).
//!
//! The rule is evaluated twice: at the reference parameters when the spec is
//! resolved (`vehicle.rs`), and at every parameter set a command runs with
//! (`CompiledSpec::check`, after `--set`). Both report through
//! [`InertiaFault::error`], located at the body's `inertia` table.

use model_spec::{InertiaEntry, LoadedSpec, SpecError};
use std::fmt::Write as _;

/// Relative tolerance of the triangle inequality: a flat plate has
/// `I_3 = I_1 + I_2` exactly, which rounding may exceed by a few ulp.
pub const TRIANGLE_TOLERANCE: f64 = 1e-9;

/// Why a body's inertia tensor cannot be a rigid body's.
#[derive(Debug, Clone, PartialEq)]
pub enum InertiaFault {
    /// The body has two or more rotations, so every body axis's moment
    /// enters its kinetic energy away from equilibrium, but `missing` are
    /// not given (they would be 0).
    Missing {
        rotations: Vec<char>,
        missing: Vec<char>,
    },
    /// The tensor over the given moments is not positive definite.
    NotPositiveDefinite { eigenvalues: Vec<f64> },
    /// The principal moments violate the triangle inequality.
    Triangle { moments: [f64; 3] },
}

const AXES: [char; 3] = ['x', 'y', 'z'];

/// The fault of a tensor `tensor` (all nine entries, 0 where not given) of a
/// body that rotates about `rotations` (indices 0-2) and whose moments
/// `given[k]` are written in the spec.
pub fn inertia_fault(
    tensor: &[[f64; 3]; 3],
    given: [bool; 3],
    rotations: &[usize],
) -> Option<InertiaFault> {
    if rotations.len() >= 2 && given.iter().any(|g| !g) {
        return Some(InertiaFault::Missing {
            rotations: rotations.iter().map(|&k| AXES[k]).collect(),
            missing: (0..3).filter(|&k| !given[k]).map(|k| AXES[k]).collect(),
        });
    }
    let axes: Vec<usize> = (0..3).filter(|&k| given[k]).collect();
    if axes.is_empty() {
        return None;
    }
    let sub: Vec<Vec<f64>> = axes
        .iter()
        .map(|&i| axes.iter().map(|&j| tensor[i][j]).collect())
        .collect();
    let eigenvalues = symmetric_eigenvalues(sub);
    if eigenvalues.iter().any(|l| !l.is_finite() || *l <= 0.0) {
        return Some(InertiaFault::NotPositiveDefinite { eigenvalues });
    }
    if let [a, b, c] = eigenvalues[..] {
        if c > (a + b) * (1.0 + TRIANGLE_TOLERANCE) {
            return Some(InertiaFault::Triangle { moments: [a, b, c] });
        }
    }
    None
}

/// The eigenvalues of a small symmetric matrix, ascending (cyclic Jacobi).
pub fn symmetric_eigenvalues(mut a: Vec<Vec<f64>>) -> Vec<f64> {
    let n = a.len();
    for _sweep in 0..64 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        let scale: f64 = (0..n).map(|i| a[i][i] * a[i][i]).sum::<f64>() + off;
        if off.is_nan() || off <= f64::EPSILON * f64::EPSILON * scale {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut() {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = c * akp - s * akq;
                    row[q] = s * akp + c * akq;
                }
                let (row_p, row_q) = (a[p].clone(), a[q].clone());
                for (k, (apk, aqk)) in row_p.into_iter().zip(row_q).enumerate() {
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
            }
        }
    }
    let mut l: Vec<f64> = (0..n).map(|i| a[i][i]).collect();
    l.sort_by(f64::total_cmp);
    l
}

fn numbers(v: &[f64]) -> String {
    let mut s = String::new();
    for (k, x) in v.iter().enumerate() {
        let _ = write!(s, "{}{}", if k == 0 { "" } else { ", " }, round(*x));
    }
    s
}

/// Six significant digits, so that `-1` reads `-1`, not `-0.9999999999999996`.
fn round(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let digits = 6 - 1 - x.abs().log10().floor() as i32;
    let f = 10f64.powi(digits.clamp(-300, 300));
    (x * f).round() / f
}

fn list(v: &[char]) -> String {
    v.iter()
        .map(|c| format!("`{c}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl InertiaFault {
    /// The located error for body `body` (index in the spec's body list),
    /// `when` saying at which parameters ("at the reference parameters").
    pub fn error(&self, spec: &LoadedSpec, body: usize, when: &str) -> SpecError {
        let list_of_bodies = spec.spec.body_list();
        let (name, b) = match list_of_bodies.get(body) {
            Some(&(name, b)) => (name, Some(b)),
            None => ("?", None),
        };
        let who = if spec.spec.body.is_some() {
            "the body".to_string()
        } else {
            format!("body `{name}`")
        };
        let (message, help) = match self {
            InertiaFault::Missing { rotations, missing } => (
                format!(
                    "{who} rotates about {}, so every moment of inertia enters its kinetic \
                     energy, but its `inertia` has no {}",
                    list(rotations),
                    list(missing)
                ),
                format!(
                    "add {} to `inertia`: with two or more rotations the body-frame angular \
                     velocity has a component about every body axis away from equilibrium (roll \
                     and yaw: `psidot sin(theta)` about y), and a missing moment would be 0 \
                     (docs/spec.md section 9)",
                    missing
                        .iter()
                        .map(|c| format!("`{c} = \"<expression>\"`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ),
            InertiaFault::NotPositiveDefinite { eigenvalues } => (
                format!(
                    "the inertia tensor of {who} is not positive definite {when}: its eigenvalues \
                     are {}",
                    numbers(eigenvalues)
                ),
                "a mass distribution has positive principal moments: check the products of \
                 inertia (tensor entries, `xy` = -∫ x y dm), which must be small enough beside \
                 the moments"
                    .to_string(),
            ),
            InertiaFault::Triangle { moments } => (
                format!(
                    "the principal moments of inertia of {who} {when}, {}, violate the triangle \
                     inequality: {} > {} + {}",
                    numbers(moments),
                    round(moments[2]),
                    round(moments[0]),
                    round(moments[1])
                ),
                "no mass distribution has them: each principal moment is at most the sum of the \
                 other two (equal for a flat plate)"
                    .to_string(),
            ),
        };
        // The `inertia` table: its first entry (a moment before a product).
        let span = b.and_then(|b| {
            [
                InertiaEntry::X,
                InertiaEntry::Y,
                InertiaEntry::Z,
                InertiaEntry::Xy,
                InertiaEntry::Xz,
                InertiaEntry::Yz,
            ]
            .iter()
            .find_map(|e| b.inertia.get(e))
            .map(|e| e.span())
            .or_else(|| Some(b.mass.span()))
        });
        match span {
            Some(span) => spec.error_at(span, message, Some(help)),
            None => SpecError::general(message, Some(help)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tensor: `x = y = z = 1, xy = 2` has eigenvalues
    /// `1 - 2`, `1`, `1 + 2` (the xy block `[[1, 2], [2, 1]]` has 1 -+ 2).
    #[test]
    fn indefinite_tensor() {
        let t = [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        match inertia_fault(&t, [true; 3], &[0, 1, 2]) {
            Some(InertiaFault::NotPositiveDefinite { eigenvalues }) => {
                for (l, want) in eigenvalues.iter().zip([-1.0, 1.0, 3.0]) {
                    assert!((l - want).abs() < 1e-12, "{eigenvalues:?}");
                }
            }
            other => panic!("{other:?}"),
        }
    }

    /// Principal moments 1, 1, 3: 3 > 1 + 1.
    #[test]
    fn triangle_inequality() {
        let t = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]];
        assert_eq!(
            inertia_fault(&t, [true; 3], &[0]),
            Some(InertiaFault::Triangle {
                moments: [1.0, 1.0, 3.0]
            })
        );
        // A flat plate (2 = 1 + 1) and a box are bodies.
        let plate = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]];
        assert_eq!(inertia_fault(&plate, [true; 3], &[0, 1, 2]), None);
        // A rotated rod-free box: moments 2, 3, 4 with a product 0.5 in xy.
        let boxed = [[2.0, 0.5, 0.0], [0.5, 3.0, 0.0], [0.0, 0.0, 4.0]];
        assert_eq!(inertia_fault(&boxed, [true; 3], &[0, 1, 2]), None);
    }

    /// Roll and yaw without `y`: refused; one rotation needs its own moment
    /// only (the paper's `inertia = { x = "Ix" }`).
    #[test]
    fn missing_moments() {
        let t = [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(
            inertia_fault(&t, [true, false, true], &[0, 2]),
            Some(InertiaFault::Missing {
                rotations: vec!['x', 'z'],
                missing: vec!['y']
            })
        );
        let roll = [[25_000.0, 0.0, 0.0], [0.0; 3], [0.0; 3]];
        assert_eq!(inertia_fault(&roll, [true, false, false], &[0]), None);
    }

    #[test]
    fn eigenvalues_of_a_known_matrix() {
        // [[2, 1], [1, 2]]: 1 and 3.
        let l = symmetric_eigenvalues(vec![vec![2.0, 1.0], vec![1.0, 2.0]]);
        assert!((l[0] - 1.0).abs() < 1e-14 && (l[1] - 3.0).abs() < 1e-14);
        assert_eq!(round(-0.999_999_999_999_999_6), -1.0);
    }
}
