//! Modal analysis of the linear model: the state matrix of the paper's eq. (9),
//! its eigenvalues and eigenvectors, and modes named by their physics
//! (MODEL.md section 7).
//!
//! The state is `X = (qdot, q)`: the first half of an eigenvector is the
//! velocity part, the second half the displacement part (the mode shape).

use crate::model::{CoordinateInfo, CoordinateMotion};
use nalgebra::{Complex, DMatrix, DVector, Schur, SVD};
use serde::{Serialize, Serializer};

/// Relative residual `|A v - lambda v| / (|A| |v|)` above which an computed
/// eigenvector is rejected.
pub const EIGENVECTOR_RESIDUAL_TOLERANCE: f64 = 1e-8;

/// Reciprocal condition number (1-norm) of the mass matrix below which it is
/// treated as singular.
pub const MASS_RCOND_TOLERANCE: f64 = 1e-12;

/// Iteration cap of the Schur and singular-value decompositions.
const MAX_ITERATIONS: usize = 10_000;

/// Relative distance under which two eigenvalues are treated as one repeated
/// eigenvalue (their eigenvectors are then taken from successive singular
/// vectors of `A - lambda I`).
const REPEATED_EIGENVALUE_TOLERANCE: f64 = 1e-8;

/// Imaginary part, relative to `|lambda|`, under which an eigenvalue is real.
const REAL_EIGENVALUE_TOLERANCE: f64 = 1e-10;

/// An eigenvalue with its right eigenvector.
pub type EigenPair = (Complex<f64>, DVector<Complex<f64>>);

/// What can go wrong in the modal analysis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalError {
    /// A matrix that must be square is not.
    #[error("the {what} matrix must be square, got {rows}x{cols}")]
    NotSquare {
        /// Which matrix.
        what: &'static str,
        /// Its row count.
        rows: usize,
        /// Its column count.
        cols: usize,
    },
    /// Two inputs that must agree in size do not.
    #[error("size mismatch: {what} has {got} entries where {expected} are required")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The size it must have.
        expected: usize,
        /// The size it has.
        got: usize,
    },
    /// An input holds NaN or an infinity.
    #[error("the {what} holds a non-finite entry (NaN or infinity)")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// The input is empty (a model without coordinates, or no speeds).
    #[error("the {what} is empty")]
    Empty {
        /// Which input.
        what: &'static str,
    },
    /// A modal mass is not strictly positive.
    #[error(
        "the mass of coordinate {index} is {value}; modal kinetic-energy weights must be positive"
    )]
    NonPositiveMass {
        /// Index of the coordinate.
        index: usize,
        /// The offending mass.
        value: f64,
    },
    /// The mass matrix cannot be inverted.
    #[error("the mass matrix is singular or nearly so (reciprocal condition number {rcond:e}, below {MASS_RCOND_TOLERANCE:e})")]
    SingularMass {
        /// Estimated reciprocal condition number (0 when not invertible).
        rcond: f64,
    },
    /// The real Schur decomposition did not converge, or overflowed to
    /// non-finite eigenvalues (entries near the largest `f64`).
    #[error("the Schur decomposition of the {dim}x{dim} state matrix did not converge to finite eigenvalues within {MAX_ITERATIONS} iterations (are its entries overflowing?)")]
    SchurDidNotConverge {
        /// Size of the matrix.
        dim: usize,
    },
    /// The complex SVD used to find an eigenvector did not converge.
    #[error("the SVD of A - lambda I did not converge for eigenvalue {re} {im:+}i")]
    SvdDidNotConverge {
        /// Real part of the eigenvalue.
        re: f64,
        /// Imaginary part of the eigenvalue.
        im: f64,
    },
    /// An eigenvector fails its residual check.
    #[error("the eigenvector of eigenvalue {re} {im:+}i has relative residual {residual:e}, above {EIGENVECTOR_RESIDUAL_TOLERANCE:e}")]
    EigenvectorResidual {
        /// Real part of the eigenvalue.
        re: f64,
        /// Imaginary part of the eigenvalue.
        im: f64,
        /// The relative residual `|A v - lambda v| / (|A| |v|)`.
        residual: f64,
    },
    /// A user-supplied state-matrix function failed.
    #[error("building the state matrix at speed {speed} failed: {message}")]
    StateMatrix {
        /// The speed (m/s).
        speed: f64,
        /// What went wrong.
        message: String,
    },
}

fn check_square(what: &'static str, m: &DMatrix<f64>) -> Result<usize, ModalError> {
    if m.nrows() != m.ncols() {
        return Err(ModalError::NotSquare {
            what,
            rows: m.nrows(),
            cols: m.ncols(),
        });
    }
    if m.nrows() == 0 {
        return Err(ModalError::Empty { what });
    }
    if m.iter().any(|x| !x.is_finite()) {
        return Err(ModalError::NonFinite { what });
    }
    Ok(m.nrows())
}

fn check_same_size(what: &'static str, m: &DMatrix<f64>, n: usize) -> Result<(), ModalError> {
    check_square(what, m)?;
    if m.nrows() != n {
        return Err(ModalError::DimensionMismatch {
            what,
            expected: n,
            got: m.nrows(),
        });
    }
    Ok(())
}

/// 1-norm (largest absolute column sum).
fn norm_1(m: &DMatrix<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Inverts the mass matrix, refusing a singular or badly conditioned one.
fn invert_mass(mass: &DMatrix<f64>) -> Result<DMatrix<f64>, ModalError> {
    check_square("mass", mass)?;
    let inv = mass
        .clone()
        .lu()
        .try_inverse()
        .ok_or(ModalError::SingularMass { rcond: 0.0 })?;
    let rcond = 1.0 / (norm_1(mass) * norm_1(&inv));
    if !rcond.is_finite() || rcond < MASS_RCOND_TOLERANCE || inv.iter().any(|x| !x.is_finite()) {
        return Err(ModalError::SingularMass {
            rcond: if rcond.is_finite() { rcond } else { 0.0 },
        });
    }
    Ok(inv)
}

/// The state matrix of the paper's eq. (9), `A = [[-M^-1 C, -M^-1 K], [I, 0]]`,
/// for the state `X = (qdot, q)`. Pass `Cbar = C - C_nc / |Vx|` as `damping`
/// for the speed-dependent model, or `C` for the `Vx -> inf` limit (eq. 13).
pub fn state_matrix(
    mass: &DMatrix<f64>,
    damping: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
) -> Result<DMatrix<f64>, ModalError> {
    let n = check_square("mass", mass)?;
    check_same_size("damping", damping, n)?;
    check_same_size("stiffness", stiffness, n)?;
    let inv = invert_mass(mass)?;
    let mc = -(&inv * damping);
    let mk = -(&inv * stiffness);
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, 0), (n, n)).copy_from(&mc);
    a.view_mut((0, n), (n, n)).copy_from(&mk);
    a.view_mut((n, 0), (n, n)).fill_with_identity();
    Ok(a)
}

/// The input matrix of eq. (9), `[[M^-1 K], [0]]` (`2n x n`), multiplying the
/// guideway deviations `x_r`.
pub fn input_matrix(
    mass: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
) -> Result<DMatrix<f64>, ModalError> {
    let n = check_square("mass", mass)?;
    check_same_size("stiffness", stiffness, n)?;
    let inv = invert_mass(mass)?;
    let mut b = DMatrix::zeros(2 * n, n);
    b.view_mut((0, 0), (n, n)).copy_from(&(&inv * stiffness));
    Ok(b)
}

fn complex_matrix(a: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    a.map(|x| Complex::new(x, 0.0))
}

/// `|A v - lambda v| / (|A| |v|)` with Frobenius / Euclidean norms.
fn relative_residual(
    a: &DMatrix<Complex<f64>>,
    norm_a: f64,
    lambda: Complex<f64>,
    v: &DVector<Complex<f64>>,
) -> f64 {
    let r = a * v - v * lambda;
    let scale = norm_a.max(f64::MIN_POSITIVE) * v.norm();
    if scale > 0.0 {
        r.norm() / scale
    } else {
        f64::INFINITY
    }
}

/// The right singular vectors of `A - lambda I` belonging to its `count`
/// smallest singular values, smallest first (the first is the null vector).
fn null_vectors(
    a: &DMatrix<Complex<f64>>,
    lambda: Complex<f64>,
    count: usize,
) -> Result<Vec<DVector<Complex<f64>>>, ModalError> {
    let n = a.nrows();
    let mut shifted = a.clone();
    for i in 0..n {
        shifted[(i, i)] -= lambda;
    }
    let failed = ModalError::SvdDidNotConverge {
        re: lambda.re,
        im: lambda.im,
    };
    let svd =
        SVD::try_new(shifted, false, true, f64::EPSILON, MAX_ITERATIONS).ok_or(failed.clone())?;
    let v_t = svd.v_t.ok_or(failed)?;
    // Singular values are sorted in decreasing order: the smallest is last.
    Ok((0..count.min(v_t.nrows()))
        .map(|k| v_t.row(v_t.nrows() - 1 - k).adjoint())
        .collect())
}

/// All eigenvalues of the real matrix `a` (from its real Schur form) with
/// their right eigenvectors, each the null vector of `A - lambda I` computed
/// in complex arithmetic and checked by its relative residual
/// `|A v - lambda v| / (|A| |v|)` against [`EIGENVECTOR_RESIDUAL_TOLERANCE`].
/// Complex eigenvalues come in conjugate pairs; the eigenvectors have unit
/// norm. A repeated eigenvalue gets independent eigenvectors when its
/// eigenspace allows; the copies of a defective one (a Jordan block, e.g. a
/// critically damped mode) share its single eigenvector.
pub fn eigen(a: &DMatrix<f64>) -> Result<Vec<EigenPair>, ModalError> {
    let n = check_square("state", a)?;
    let schur = Schur::try_new(a.clone(), f64::EPSILON, MAX_ITERATIONS)
        .ok_or(ModalError::SchurDidNotConverge { dim: n })?;
    let values: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    if values.len() != n
        || values
            .iter()
            .any(|l| !l.re.is_finite() || !l.im.is_finite())
    {
        return Err(ModalError::SchurDidNotConverge { dim: n });
    }
    let ac = complex_matrix(a);
    let norm_a = a.norm();
    let close = |x: Complex<f64>, y: Complex<f64>| {
        let scale = x.norm().max(norm_a).max(f64::MIN_POSITIVE);
        (x - y).norm() <= REPEATED_EIGENVALUE_TOLERANCE * scale
    };
    // Group repeated eigenvalues: each group takes successive singular
    // vectors of one SVD, taken at the group's first member.
    let mut leader = vec![0usize; n];
    let mut rank_in_group = vec![0usize; n];
    let mut group_size = vec![0usize; n];
    for i in 0..n {
        let first = (0..i).find(|&j| leader[j] == j && close(values[j], values[i]));
        let l = first.unwrap_or(i);
        leader[i] = l;
        rank_in_group[i] = group_size[l];
        group_size[l] += 1;
    }
    let mut out = Vec::with_capacity(n);
    let mut group_vectors: Vec<Option<Vec<DVector<Complex<f64>>>>> = vec![None; n];
    for i in 0..n {
        let l = leader[i];
        let (mut lambda, mut v) = if group_size[l] > 1 {
            if group_vectors[l].is_none() {
                group_vectors[l] = Some(null_vectors(&ac, values[l], group_size[l])?);
            }
            let vector = group_vectors[l]
                .as_ref()
                .and_then(|vs| vs.get(rank_in_group[i]))
                .cloned()
                .ok_or(ModalError::SvdDidNotConverge {
                    re: values[i].re,
                    im: values[i].im,
                })?;
            (values[l], vector)
        } else {
            let vector =
                null_vectors(&ac, values[i], 1)?
                    .pop()
                    .ok_or(ModalError::SvdDidNotConverge {
                        re: values[i].re,
                        im: values[i].im,
                    })?;
            (values[i], vector)
        };
        let mut residual = relative_residual(&ac, norm_a, lambda, &v);
        if residual > EIGENVECTOR_RESIDUAL_TOLERANCE && group_size[l] > 1 {
            // A defective (non-diagonalisable) repeated eigenvalue has fewer
            // eigenvectors than copies: the copy gets the null vector itself.
            if let Some(w) = null_vectors(&ac, values[i], 1)?.pop() {
                lambda = values[i];
                v = w;
                residual = relative_residual(&ac, norm_a, lambda, &v);
            }
        }
        // A few Rayleigh-quotient refinements of a simple eigenvalue whose
        // Schur value is not accurate enough for its null vector to pass.
        let mut tries = 0;
        while residual > EIGENVECTOR_RESIDUAL_TOLERANCE && tries < 3 && group_size[l] == 1 {
            let vv = v.dotc(&v);
            if vv.norm() == 0.0 {
                break;
            }
            let refined = v.dotc(&(&ac * &v)) / vv;
            let Some(w) = null_vectors(&ac, refined, 1)?.pop() else {
                break;
            };
            lambda = refined;
            v = w;
            residual = relative_residual(&ac, norm_a, lambda, &v);
            tries += 1;
        }
        if !residual.is_finite() || residual > EIGENVECTOR_RESIDUAL_TOLERANCE {
            return Err(ModalError::EigenvectorResidual {
                re: lambda.re,
                im: lambda.im,
                residual,
            });
        }
        out.push((lambda, v));
    }
    Ok(out)
}

fn serialize_complex<S: Serializer>(c: &Complex<f64>, s: S) -> Result<S::Ok, S::Error> {
    [c.re, c.im].serialize(s)
}

fn serialize_complex_vec<S: Serializer>(v: &[Complex<f64>], s: S) -> Result<S::Ok, S::Error> {
    let pairs: Vec<[f64; 2]> = v.iter().map(|c| [c.re, c.im]).collect();
    pairs.serialize(s)
}

/// One mode of the linear model: a complex-conjugate pair of eigenvalues
/// (represented by the member with positive imaginary part) or one real
/// eigenvalue (an overdamped pole).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// Physical name (MODEL.md section 7), unique within one call of [`modes`].
    pub name: String,
    /// The eigenvalue (serialised as `[re, im]`), `Im >= 0`.
    #[serde(serialize_with = "serialize_complex")]
    pub eigenvalue: Complex<f64>,
    /// Natural frequency `|lambda| / 2 pi` (Hz).
    pub frequency_hz: f64,
    /// `-Re(lambda) / |lambda|`: 1 for a negative real pole, -1 for a positive
    /// one, 0 for a pole at the origin.
    pub damping_ratio: f64,
    /// Whether the eigenvalue is real (an overdamped or divergent pole).
    pub overdamped: bool,
    /// Displacement part (the `q` half) of the eigenvector, normalised so that
    /// its largest-magnitude component is `1 + 0i`; serialised as `[re, im]`
    /// pairs, in coordinate order.
    #[serde(serialize_with = "serialize_complex_vec")]
    pub shape: Vec<Complex<f64>>,
    /// For a sway mode, the height `Re(y / theta)` of the roll centre above the
    /// CoM (m): the point that does not move laterally.
    pub roll_centre_height: Option<f64>,
    /// Share of the modal kinetic energy `m_i |shape_i|^2` carried by each
    /// coordinate; sums to 1.
    pub kinetic_energy_fractions: Vec<f64>,
}

/// Normalises `v` so that its largest-magnitude component is `1 + 0i`.
fn normalise(v: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let mut best = Complex::new(0.0, 0.0);
    for c in v {
        if c.norm() > best.norm() {
            best = *c;
        }
    }
    if best.norm() == 0.0 {
        return v.to_vec();
    }
    v.iter().map(|c| c / best).collect()
}

fn find_coordinate(coordinates: &[CoordinateInfo], motion: CoordinateMotion) -> Option<usize> {
    coordinates.iter().position(|c| c.motion == motion)
}

/// Name and roll-centre height of a mode from its shape and energy shares.
fn physical_name(
    coordinates: &[CoordinateInfo],
    shape: &[Complex<f64>],
    fractions: &[f64],
) -> (String, Option<f64>) {
    let dominant = fractions
        .iter()
        .enumerate()
        .fold(None, |best: Option<(usize, f64)>, (i, &f)| match best {
            Some((_, bf)) if bf >= f => best,
            _ => Some((i, f)),
        })
        .map(|(i, _)| i);
    let vertical = find_coordinate(coordinates, CoordinateMotion::Translation('z'));
    if vertical.is_some() && vertical == dominant {
        return ("bounce".to_string(), None);
    }
    let lateral = find_coordinate(coordinates, CoordinateMotion::Translation('y'));
    let roll = find_coordinate(coordinates, CoordinateMotion::Rotation('x'));
    if let (Some(iy), Some(ith)) = (lateral, roll) {
        if let (Some(y), Some(theta)) = (shape.get(iy), shape.get(ith)) {
            let largest = shape.iter().map(|c| c.norm()).fold(0.0, f64::max);
            if theta.norm() > 1e-12 * largest {
                let h = (y / theta).re;
                let name = if h < 0.0 { "lower sway" } else { "upper sway" };
                return (name.to_string(), Some(h));
            }
        }
    }
    let name = dominant
        .and_then(|i| coordinates.get(i))
        .map(|c| format!("{} mode", c.name))
        .unwrap_or_else(|| "mode".to_string());
    (name, None)
}

/// The modes of the state matrix `a` (`2n x 2n`, state `(qdot, q)`): one per
/// complex-conjugate pair and one per real eigenvalue, sorted by frequency,
/// named by their physics (MODEL.md section 7, from the coordinate roles
/// only). `masses` are the modal kinetic-energy weights (the diagonal of `M`).
/// Real poles get " (overdamped)" (negative), " (divergent)" (positive) or
/// " (neutral)" (zero) appended; repeated names get " 2", " 3", ... in order
/// of frequency.
pub fn modes(
    a: &DMatrix<f64>,
    coordinates: &[CoordinateInfo],
    masses: &[f64],
) -> Result<Vec<Mode>, ModalError> {
    let n = coordinates.len();
    if n == 0 {
        return Err(ModalError::Empty {
            what: "coordinate list",
        });
    }
    let dim = check_square("state", a)?;
    if dim != 2 * n {
        return Err(ModalError::DimensionMismatch {
            what: "state matrix (rows)",
            expected: 2 * n,
            got: dim,
        });
    }
    if masses.len() != n {
        return Err(ModalError::DimensionMismatch {
            what: "mass list",
            expected: n,
            got: masses.len(),
        });
    }
    if let Some((index, &value)) = masses
        .iter()
        .enumerate()
        .find(|(_, m)| !(m.is_finite() && **m > 0.0))
    {
        return Err(ModalError::NonPositiveMass { index, value });
    }
    let mut out = Vec::new();
    for (lambda, v) in eigen(a)? {
        let magnitude = lambda.norm();
        let real = lambda.im.abs() <= REAL_EIGENVALUE_TOLERANCE * magnitude;
        if !real && lambda.im < 0.0 {
            continue; // the conjugate partner carries this mode
        }
        let lambda = if real {
            Complex::new(lambda.re, 0.0)
        } else {
            lambda
        };
        let q: Vec<Complex<f64>> = v.iter().skip(n).copied().collect();
        let shape = normalise(&q);
        let energies: Vec<f64> = shape
            .iter()
            .zip(masses)
            .map(|(c, m)| m * c.norm_sqr())
            .collect();
        let total: f64 = energies.iter().sum();
        let fractions: Vec<f64> = if total > 0.0 {
            energies.iter().map(|e| e / total).collect()
        } else {
            vec![0.0; n]
        };
        let (mut name, roll_centre_height) = physical_name(coordinates, &shape, &fractions);
        if real {
            name.push_str(if lambda.re < 0.0 {
                " (overdamped)"
            } else if lambda.re > 0.0 {
                " (divergent)"
            } else {
                " (neutral)"
            });
        }
        let damping_ratio = if magnitude > 0.0 {
            -lambda.re / magnitude
        } else {
            0.0
        };
        out.push(Mode {
            name,
            eigenvalue: lambda,
            frequency_hz: magnitude / (2.0 * std::f64::consts::PI),
            damping_ratio,
            overdamped: real,
            shape,
            roll_centre_height,
            kinetic_energy_fractions: fractions,
        });
    }
    out.sort_by(|x, y| {
        x.frequency_hz
            .total_cmp(&y.frequency_hz)
            .then(x.eigenvalue.re.total_cmp(&y.eigenvalue.re))
    });
    make_names_unique(&mut out);
    Ok(out)
}

/// Appends " 2", " 3", ... to the second and later modes sharing a name.
pub(crate) fn make_names_unique(modes: &mut [Mode]) {
    let mut seen: Vec<String> = Vec::new();
    for mode in modes.iter_mut() {
        let base = mode.name.clone();
        let mut name = base.clone();
        let mut k = 1;
        while seen.contains(&name) {
            k += 1;
            name = format!("{base} {k}");
        }
        seen.push(name.clone());
        mode.name = name;
    }
}

/// Modal assurance criterion `|a^H b|^2 / ((a^H a)(b^H b))` between two shapes
/// (1: same shape, 0: orthogonal). 0 when either is zero or their lengths
/// differ.
pub fn mac(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    if a.len() != b.len() {
        return 0.0;
    }
    let ab: Complex<f64> = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let aa: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let bb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    if aa > 0.0 && bb > 0.0 {
        ab.norm_sqr() / (aa * bb)
    } else {
        0.0
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn coords_yzt() -> Vec<CoordinateInfo> {
        vec![
            CoordinateInfo {
                name: "y".into(),
                motion: CoordinateMotion::Translation('y'),
                input: "y_r".into(),
            },
            CoordinateInfo {
                name: "z".into(),
                motion: CoordinateMotion::Translation('z'),
                input: "z_r".into(),
            },
            CoordinateInfo {
                name: "theta".into(),
                motion: CoordinateMotion::Rotation('x'),
                input: "theta_r".into(),
            },
        ]
    }

    /// Reference parameters of MODEL.md section 8.
    pub(crate) const MASS: f64 = 14000.0;
    pub(crate) const IX: f64 = 25000.0;

    /// `(M, C, K, C_nc)` of the paper's model 1 written by hand from MODEL.md
    /// section 6 (paper eq. 3 with the corrected third row of `K`, and the
    /// `C_nc` printed under eq. 8 for the paper's kinematics).
    pub(crate) fn paper_mck() -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let (z0, b, bb, hq, hr) = (1.2, 0.25, 0.425, 1.5, 2.4);
        let (kp, cp, kq, cq, kr, cr) = (1.2e6, 5e3, 1e6, 3e3, 1e6, 3e3);
        let (ksp, ksq, ksr) = (314311.1, 90000.0, 90000.0);
        let m = DMatrix::from_diagonal(&DVector::from_vec(vec![MASS, MASS, IX]));
        let c = DMatrix::from_row_slice(
            3,
            3,
            &[
                2.0 * (cq + cr),
                0.0,
                2.0 * (hq * cq + hr * cr),
                0.0,
                2.0 * cp,
                0.0,
                2.0 * (hq * cq + hr * cr),
                0.0,
                2.0 * (hq * hq * cq + hr * hr * cr + b * b * cp),
            ],
        );
        let k = DMatrix::from_row_slice(
            3,
            3,
            &[
                2.0 * (kq + kr),
                0.0,
                2.0 * (hq * kq + hr * kr),
                0.0,
                2.0 * kp,
                0.0,
                2.0 * (hq * kq + hr * kr),
                0.0,
                2.0 * (hq * hq * kq + hr * hr * kr + b * b * kp),
            ],
        );
        let cnc = DMatrix::from_row_slice(
            3,
            3,
            &[
                -2.0 * ksp,
                0.0,
                2.0 * ksp * (z0 + b * b / z0),
                0.0,
                -2.0 * (ksq + ksr),
                0.0,
                -2.0 * ksp * z0,
                0.0,
                2.0 * ksp * (z0 * z0 + b * b)
                    - 2.0 * ksq * (bb * bb + hq * hq)
                    - 2.0 * ksr * (bb * bb + hr * hr),
            ],
        );
        (m, c, k, cnc)
    }

    /// `A(Vx)` of eq. (9) with `Cbar = C - C_nc / |Vx|`.
    pub(crate) fn paper_a(vx: f64) -> DMatrix<f64> {
        let (m, c, k, cnc) = paper_mck();
        let cbar = &c - &cnc / vx.abs();
        state_matrix(&m, &cbar, &k).unwrap()
    }

    /// The `Vx -> inf` limit, eq. (13).
    pub(crate) fn paper_a_limit() -> DMatrix<f64> {
        let (m, c, k, _) = paper_mck();
        state_matrix(&m, &c, &k).unwrap()
    }

    fn diag(v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_diagonal(&DVector::from_vec(v.to_vec()))
    }

    fn assert_close(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
    }

    #[test]
    fn state_and_input_matrix_layout() {
        let m = diag(&[2.0, 4.0]);
        let c = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        let k = DMatrix::from_row_slice(2, 2, &[10.0, 20.0, 30.0, 40.0]);
        let a = state_matrix(&m, &c, &k).unwrap();
        let expected = DMatrix::from_row_slice(
            4,
            4,
            &[
                -0.5, -1.0, -5.0, -10.0, //
                -0.75, -1.0, -7.5, -10.0, //
                1.0, 0.0, 0.0, 0.0, //
                0.0, 1.0, 0.0, 0.0,
            ],
        );
        assert!((a - expected).norm() < 1e-14);
        let b = input_matrix(&m, &k).unwrap();
        let expected_b = DMatrix::from_row_slice(4, 2, &[5.0, 10.0, 7.5, 10.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((b - expected_b).norm() < 1e-14);
    }

    #[test]
    fn singular_and_malformed_mass_matrices_are_errors() {
        let k = diag(&[1.0, 1.0]);
        let singular = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(matches!(
            state_matrix(&singular, &k, &k),
            Err(ModalError::SingularMass { .. })
        ));
        assert!(matches!(
            state_matrix(&diag(&[1.0, 1e-20]), &k, &k),
            Err(ModalError::SingularMass { .. })
        ));
        assert!(matches!(
            input_matrix(&diag(&[1.0, 0.0]), &k),
            Err(ModalError::SingularMass { .. })
        ));
        let err = state_matrix(&diag(&[1.0, 0.0]), &k, &k).unwrap_err();
        assert!(err.to_string().contains("singular"), "{err}");
        assert!(matches!(
            state_matrix(&DMatrix::zeros(2, 3), &k, &k),
            Err(ModalError::NotSquare { .. })
        ));
        assert!(matches!(
            state_matrix(&diag(&[1.0, 1.0, 1.0]), &k, &k),
            Err(ModalError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            state_matrix(&diag(&[1.0, f64::NAN]), &k, &k),
            Err(ModalError::NonFinite { .. })
        ));
        assert!(matches!(
            eigen(&DMatrix::zeros(0, 0)),
            Err(ModalError::Empty { .. })
        ));
    }

    /// Two uncoupled oscillators: m = 2, c = 1.6, k = 8 (w = 2, zeta = 0.2,
    /// lambda = -0.4 +/- 1.959592i) and m = 1, c = 5, k = 4 (lambda = -1, -4).
    fn two_oscillators() -> DMatrix<f64> {
        state_matrix(&diag(&[2.0, 1.0]), &diag(&[1.6, 5.0]), &diag(&[8.0, 4.0])).unwrap()
    }

    #[test]
    fn eigenvalues_of_uncoupled_oscillators_match_closed_form() {
        let a = two_oscillators();
        let mut eig: Vec<Complex<f64>> = eigen(&a).unwrap().into_iter().map(|e| e.0).collect();
        eig.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        let wd = 2.0 * (1.0f64 - 0.04).sqrt();
        let expected = [
            Complex::new(-4.0, 0.0),
            Complex::new(-1.0, 0.0),
            Complex::new(-0.4, -wd),
            Complex::new(-0.4, wd),
        ];
        for (got, want) in eig.iter().zip(&expected) {
            assert!((got - want).norm() < 1e-10, "{got} vs {want}");
        }
    }

    #[test]
    fn eigenvectors_pass_residual_check() {
        for a in [
            two_oscillators(),
            paper_a(4.0),
            paper_a(20.0),
            paper_a_limit(),
        ] {
            let ac = complex_matrix(&a);
            for (lambda, v) in eigen(&a).unwrap() {
                let r = relative_residual(&ac, a.norm(), lambda, &v);
                assert!(r < 1e-10, "residual {r} for {lambda}");
                assert!(v.norm() > 0.5);
            }
        }
    }

    #[test]
    fn repeated_eigenvalues_get_independent_eigenvectors() {
        let a = state_matrix(&diag(&[1.0, 1.0]), &diag(&[0.2, 0.2]), &diag(&[4.0, 4.0])).unwrap();
        let eig = eigen(&a).unwrap();
        let upper: Vec<_> = eig.iter().filter(|e| e.0.im > 0.0).collect();
        assert_eq!(upper.len(), 2);
        let shape = |v: &DVector<Complex<f64>>| vec![v[2], v[3]];
        let m = mac(&shape(&upper[0].1), &shape(&upper[1].1));
        assert!(m < 1e-6, "MAC between the two copies {m}");
    }

    #[test]
    fn defective_eigenvalue_shares_its_eigenvector() {
        // Critically damped oscillator: m = 1, c = 2, k = 1 (lambda = -1, twice).
        let a = state_matrix(&diag(&[1.0]), &diag(&[2.0]), &diag(&[1.0])).unwrap();
        let eig = eigen(&a).unwrap();
        assert_eq!(eig.len(), 2);
        for (lambda, v) in &eig {
            assert!((lambda - Complex::new(-1.0, 0.0)).norm() < 1e-6, "{lambda}");
            // v = (lambda q, q): qdot = -q.
            assert!((v[0] + v[1]).norm() < 1e-6);
        }
        let coords = &coords_yzt()[1..2];
        let modes = modes(&a, coords, &[1.0]).unwrap();
        let names: Vec<&str> = modes.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["bounce (overdamped)", "bounce (overdamped) 2"]);
    }

    #[test]
    fn residual_failure_is_reported_with_the_eigenvalue() {
        let err = ModalError::EigenvectorResidual {
            re: -1.0,
            im: 2.0,
            residual: 1e-3,
        };
        let text = err.to_string();
        assert!(text.contains("-1 +2i") && text.contains("1e-3"), "{text}");
    }

    #[test]
    fn modes_of_uncoupled_oscillators() {
        let coords = vec![
            CoordinateInfo {
                name: "x1".into(),
                motion: CoordinateMotion::Translation('x'),
                input: "x1_r".into(),
            },
            CoordinateInfo {
                name: "psi".into(),
                motion: CoordinateMotion::Rotation('z'),
                input: "psi_r".into(),
            },
        ];
        let modes = modes(&two_oscillators(), &coords, &[2.0, 1.0]).unwrap();
        assert_eq!(modes.len(), 3);
        // Sorted by frequency: 1/(2 pi), 2/(2 pi), 4/(2 pi).
        assert_eq!(modes[0].name, "psi mode (overdamped)");
        assert!(modes[0].overdamped);
        assert_close(modes[0].eigenvalue.re, -1.0, 1e-10);
        assert_close(modes[0].damping_ratio, 1.0, 1e-12);
        assert_close(
            modes[0].frequency_hz,
            1.0 / (2.0 * std::f64::consts::PI),
            1e-12,
        );
        assert_eq!(modes[1].name, "x1 mode");
        assert!(!modes[1].overdamped);
        assert_close(modes[1].damping_ratio, 0.2, 1e-10);
        assert_close(
            modes[1].frequency_hz,
            2.0 / (2.0 * std::f64::consts::PI),
            1e-10,
        );
        assert!(modes[1].eigenvalue.im > 0.0);
        assert_close(modes[1].shape[0].re, 1.0, 1e-12);
        assert_close(modes[1].shape[0].im, 0.0, 1e-12);
        assert!(modes[1].shape[1].norm() < 1e-10);
        assert_close(modes[1].kinetic_energy_fractions[0], 1.0, 1e-12);
        assert_eq!(modes[2].name, "psi mode (overdamped) 2");
        assert_close(modes[2].eigenvalue.re, -4.0, 1e-10);
        assert_close(modes[2].damping_ratio, 1.0, 1e-12);
        assert!(modes.iter().all(|m| m.roll_centre_height.is_none()));
    }

    #[test]
    fn modes_checks_its_inputs() {
        let a = two_oscillators();
        let coords = coords_yzt();
        assert!(matches!(
            modes(&a, &coords, &[1.0, 1.0, 1.0]),
            Err(ModalError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            modes(&a, &coords[..2], &[1.0]),
            Err(ModalError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            modes(&a, &coords[..2], &[1.0, -1.0]),
            Err(ModalError::NonPositiveMass { index: 1, .. })
        ));
    }

    /// Hand-made (y, z, theta) system: one lateral spring k at 1 m below the
    /// CoM (arm `y + theta`), a roll spring, a vertical spring; m = Ix = 1.
    /// Stiffness `[[100, 0, 100], [0, 50, 0], [100, 0, 110]]`. The slow y-theta
    /// mode rolls about a point below the CoM; z is uncoupled (bounce).
    #[test]
    fn naming_on_hand_made_three_dof_system() {
        let k = DMatrix::from_row_slice(
            3,
            3,
            &[100.0, 0.0, 100.0, 0.0, 50.0, 0.0, 100.0, 0.0, 110.0],
        );
        let c = &k * 0.01;
        let a = state_matrix(&diag(&[1.0, 1.0, 1.0]), &c, &k).unwrap();
        let modes = modes(&a, &coords_yzt(), &[1.0, 1.0, 1.0]).unwrap();
        let names: Vec<&str> = modes.iter().map(|m| m.name.as_str()).collect();
        // Undamped frequencies: square roots of the eigenvalues of
        // [[100,100],[100,110]] (105 -/+ sqrt(10025): 4.87508 and 205.12492)
        // and of 50: 0.3514, 1.1254, 2.2795 Hz.
        assert_eq!(names, ["lower sway", "bounce", "upper sway"]);
        let lower = &modes[0];
        let h = lower.roll_centre_height.unwrap();
        // (100 - lambda1) y + 100 theta = 0: y/theta = -100 / (100 - lambda1).
        let lambda1 = 105.0 - 10025f64.sqrt();
        assert_close(h, -100.0 / (100.0 - lambda1), 1e-6);
        assert_close(
            lower.frequency_hz,
            lambda1.sqrt() / (2.0 * std::f64::consts::PI),
            1e-9,
        );
        let upper = &modes[2];
        let hu = upper.roll_centre_height.unwrap();
        // M-orthogonality with m = Ix: h_lower * h_upper = -Ix / m = -1.
        assert_close(h * hu, -1.0, 1e-6);
        assert!(modes[1].kinetic_energy_fractions[1] > 0.999);
        assert!(modes[1].roll_centre_height.is_none());
        for m in &modes {
            assert_close(m.kinetic_energy_fractions.iter().sum::<f64>(), 1.0, 1e-12);
        }
        assert_close(
            modes[1].frequency_hz,
            50f64.sqrt() / (2.0 * std::f64::consts::PI),
            1e-4,
        );
    }

    /// Bounce is chosen from kinetic energy, not from the raw shape: a z-heavy
    /// shape with a large roll angle in rad still counts as roll when Ix is
    /// large.
    #[test]
    fn bounce_uses_kinetic_energy_weights() {
        let coords = coords_yzt();
        let shape = [
            Complex::new(0.0, 0.0),
            Complex::new(1.0, 0.0),
            Complex::new(0.5, 0.0),
        ];
        let (name, _) = physical_name(&coords, &shape, &[0.0, 0.8, 0.2]);
        assert_eq!(name, "bounce");
        let (name, h) = physical_name(&coords, &shape, &[0.0, 0.2, 0.8]);
        assert_eq!(name, "upper sway");
        assert_eq!(h, Some(0.0));
    }

    #[test]
    fn paper_reference_model_at_20_m_per_s() {
        let modes = modes(&paper_a(20.0), &coords_yzt(), &[MASS, MASS, IX]).unwrap();
        for m in &modes {
            eprintln!(
                "{:>12}: lambda = {:.4} {:+.4}i, f = {:.4} Hz, zeta = {:.4}, h = {:?}, shape = {:?}",
                m.name, m.eigenvalue.re, m.eigenvalue.im, m.frequency_hz, m.damping_ratio,
                m.roll_centre_height, m.shape
            );
        }
        for (lambda, _) in eigen(&paper_a(20.0)).unwrap() {
            assert!(lambda.re < 0.0, "unstable eigenvalue {lambda}");
        }
        let find = |name: &str| modes.iter().find(|m| m.name == name);
        let lower = find("lower sway").expect("a lower sway mode");
        assert!(
            (lower.frequency_hz - 0.55).abs() < 0.15 * 0.55,
            "lower sway at {} Hz",
            lower.frequency_hz
        );
        let h = lower.roll_centre_height.unwrap();
        assert!((-3.0..-1.0).contains(&h), "lower sway roll centre at {h} m");
        let upper = find("upper sway").expect("an upper sway mode");
        assert!(
            (upper.frequency_hz - 4.8).abs() < 0.15 * 4.8,
            "upper sway at {} Hz",
            upper.frequency_hz
        );
        assert!(upper.roll_centre_height.unwrap() > 0.0);
        let bounce = find("bounce").expect("a bounce mode");
        assert!(bounce.kinetic_energy_fractions[1] > 0.99);
        assert_eq!(modes.len(), 3);
    }

    #[test]
    fn eigen_reports_non_convergence_instead_of_panicking() {
        // No finite matrix of moderate size is known to make the shifted QR
        // iteration exceed its iteration budget, so the path is reached by
        // overflow: entries near f64::MAX give non-finite intermediate
        // values, which the decomposition reports as non-convergence.
        let big = f64::MAX;
        for (a, dim) in [
            (DMatrix::from_row_slice(2, 2, &[big, -big, big, big]), 2),
            (
                DMatrix::from_row_slice(3, 3, &[big, big, 0.0, -big, big, big, 0.0, big, -big]),
                3,
            ),
        ] {
            match eigen(&a) {
                Err(ModalError::SchurDidNotConverge { dim: d }) => assert_eq!(d, dim),
                other => panic!("expected non-convergence, got {other:?}"),
            }
        }
        // Eigenvalues 0 and 2 f64::MAX (infinite): an error, not a panic.
        assert!(eigen(&DMatrix::from_row_slice(2, 2, &[big, big, big, big])).is_err());
        let e = ModalError::SchurDidNotConverge { dim: 6 };
        assert_eq!(
            e.to_string(),
            "the Schur decomposition of the 6x6 state matrix did not converge to finite \
             eigenvalues within 10000 iterations (are its entries overflowing?)"
        );
    }

    #[test]
    fn mac_properties() {
        let a = [Complex::new(1.0, 0.0), Complex::new(0.5, 0.2)];
        let b: Vec<_> = a.iter().map(|c| c * Complex::new(0.0, -3.0)).collect();
        assert_close(mac(&a, &b), 1.0, 1e-12);
        assert_eq!(mac(&a, &[Complex::new(1.0, 0.0)]), 0.0);
        let o = [Complex::new(0.0, 0.0), Complex::new(1.0, 0.0)];
        let p = [Complex::new(1.0, 0.0), Complex::new(0.0, 0.0)];
        assert_eq!(mac(&o, &p), 0.0);
    }
}
