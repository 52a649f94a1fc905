//! Modal analysis of a second-order linear model: its first-order state
//! matrix, eigenvalues with eigenvectors and rounding-error bounds, and modes
//! (a conjugate pair or a real pole each) with their shapes and energy shares.
//! Naming the modes by their physics is the caller's business.
//!
//! The state is `X = (qdot, q)`: the first half of an eigenvector is the
//! velocity part, the second half the displacement part (the mode shape).

use nalgebra::{Complex, DMatrix, DVector, Schur, SVD};

/// Relative residual `|A v - lambda v| / (|A| |v|)` above which an computed
/// eigenvector is rejected.
pub const EIGENVECTOR_RESIDUAL_TOLERANCE: f64 = 1e-8;

/// Reciprocal condition number (1-norm) of the mass matrix below which it is
/// treated as singular.
pub const MASS_RCOND_TOLERANCE: f64 = 1e-12;

/// Iteration cap of the Schur and singular-value decompositions.
const MAX_ITERATIONS: usize = 10_000;

/// Safety factor over the first-order rounding bound `dim eps |A|_F kappa` of
/// a computed eigenvalue (`kappa` its condition number): the backward error of
/// the QR iteration is a modest multiple of `dim eps |A|`, this covers it.
pub const ROUNDING_SAFETY_FACTOR: f64 = 10.0;

/// Imaginary part, relative to `|lambda|`, under which an eigenvalue is real.
const REAL_EIGENVALUE_TOLERANCE: f64 = 1e-10;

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

/// Singular vectors of `A - lambda I` for its smallest singular values.
struct NullSpace {
    /// Right singular vectors of the `count` smallest singular values,
    /// smallest first (the first is the right null vector).
    right: Vec<DVector<Complex<f64>>>,
    /// Left singular vector of the smallest singular value (the left null
    /// vector `y`, `y^H A = lambda y^H`).
    left: DVector<Complex<f64>>,
}

fn null_space(
    a: &DMatrix<Complex<f64>>,
    lambda: Complex<f64>,
    count: usize,
) -> Result<NullSpace, ModalError> {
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
        SVD::try_new(shifted, true, true, f64::EPSILON, MAX_ITERATIONS).ok_or(failed.clone())?;
    let v_t = svd.v_t.ok_or(failed.clone())?;
    let u = svd.u.ok_or(failed.clone())?;
    // Singular values are sorted in decreasing order: the smallest is last.
    let right: Vec<DVector<Complex<f64>>> = (0..count.min(v_t.nrows()))
        .map(|k| v_t.row(v_t.nrows() - 1 - k).adjoint())
        .collect();
    let last = u.ncols().checked_sub(1).ok_or(failed.clone())?;
    if right.is_empty() {
        return Err(failed);
    }
    Ok(NullSpace {
        right,
        left: u.column(last).into_owned(),
    })
}

/// Right and left null vectors of `A - lambda I` by inverse iteration (two
/// solves each with one LU factorisation of `A - lambda I` and one of its
/// adjoint; Golub and Van Loan, *Matrix Computations*, 4th ed., section
/// 7.6.1): the cheap path for a simple eigenvalue. `None` when a factor is
/// singular or a vector fails the residual check, and the SVD decides.
fn null_vectors_by_inverse_iteration(
    a: &DMatrix<Complex<f64>>,
    a_adjoint: &DMatrix<Complex<f64>>,
    norm_a: f64,
    lambda: Complex<f64>,
) -> Option<NullSpace> {
    let n = a.nrows();
    // A start vector with no special structure (not orthogonal to an
    // eigenvector of a structured matrix by accident).
    let start = DVector::from_fn(n, |i, _| {
        Complex::new(1.0 + 0.31 * i as f64, 0.17 * i as f64)
    });
    let solve = |m: &DMatrix<Complex<f64>>, shift: Complex<f64>| {
        let mut shifted = m.clone();
        for i in 0..n {
            shifted[(i, i)] -= shift;
        }
        let lu = shifted.lu();
        let mut v = start.clone();
        for _ in 0..2 {
            v = lu.solve(&v)?;
            let norm = v.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return None;
            }
            v /= Complex::new(norm, 0.0);
        }
        Some(v)
    };
    let right = solve(a, lambda)?;
    let left = solve(a_adjoint, lambda.conj())?;
    let ok = |m: &DMatrix<Complex<f64>>, l: Complex<f64>, v: &DVector<Complex<f64>>| {
        relative_residual(m, norm_a, l, v) <= EIGENVECTOR_RESIDUAL_TOLERANCE
    };
    (ok(a, lambda, &right) && ok(a_adjoint, lambda.conj(), &left)).then(|| NullSpace {
        right: vec![right],
        left,
    })
}

/// State dimension from which eigenvectors come from inverse iteration on
/// one Hessenberg form of `A` (`O(dim^2)` per eigenvalue) instead of an LU of
/// `A - lambda I` or of the pencil per eigenvalue (`O(dim^3)` each, so
/// `O(dim^4)` in all: a six-car train's 180 states). Below it, where the
/// LU path is cheap, the shipped specs keep its rounding (and the names that
/// rounding decides, docs/numerics.md).
pub const HESSENBERG_MIN_DIM: usize = 64;

/// `A = Q H Q^T` with `H` upper Hessenberg (nalgebra's Householder
/// reduction; Golub and Van Loan, section 7.4.3), computed once per matrix.
struct HessenbergForm {
    /// `Q` in complex form (the iterates are complex).
    q: DMatrix<Complex<f64>>,
    h: DMatrix<f64>,
}

/// The `k`-th start vector of inverse iteration (`k = 0`: the one of
/// [`null_vectors_by_inverse_iteration`]); different `k` are independent.
fn start_vector(n: usize, k: usize) -> DVector<Complex<f64>> {
    DVector::from_fn(n, |i, _| {
        if k == 0 {
            Complex::new(1.0 + 0.31 * i as f64, 0.17 * i as f64)
        } else {
            let t = 0.37 * ((i + 1) * (k + 1)) as f64;
            Complex::new(1.0 + t.sin(), (1.3 * t).cos())
        }
    })
}

impl HessenbergForm {
    fn new(a: &DMatrix<f64>) -> Self {
        let (q, h) = a.clone().hessenberg().unpack();
        HessenbergForm {
            q: complex_matrix(&q),
            h,
        }
    }

    /// `count` orthonormal vectors spanning the near null space of
    /// `A - lambda I` (the eigenvectors of a cluster of `count` eigenvalues
    /// at `lambda`): two steps of inverse iteration on a block of start
    /// vectors, orthonormalised (modified Gram-Schmidt) after each, `O(count
    /// n^2)` where the SVD of `A - lambda I` costs `O(n^3)`. `None` when a
    /// pivot is zero or the block loses rank.
    fn subspace(&self, lambda: Complex<f64>, count: usize) -> Option<Vec<DVector<Complex<f64>>>> {
        let n = self.h.nrows();
        let lu = HessenbergLu::new(&self.h, lambda)?;
        let mut block: Vec<DVector<Complex<f64>>> = (0..count)
            .map(|k| self.q.tr_mul(&start_vector(n, k)))
            .collect();
        for _ in 0..2 {
            for v in &mut block {
                lu.solve(v);
            }
            for k in 0..block.len() {
                let (done, rest) = block.split_at_mut(k);
                let v = &mut rest[0];
                for u in done.iter() {
                    let c = u.dotc(v);
                    v.axpy(-c, u, Complex::new(1.0, 0.0));
                }
                let norm = v.norm();
                if !(norm.is_finite() && norm > 0.0) {
                    return None;
                }
                *v /= Complex::new(norm, 0.0);
            }
        }
        Some(block.iter().map(|v| &self.q * v).collect())
    }
}

/// The LU factors of `H - lambda I` for upper Hessenberg `H`, with partial
/// pivoting between neighbouring rows (the only rows a column's elimination
/// touches): `O(n^2)`. Row-major, so that the eliminations and the
/// substitutions run along contiguous rows.
struct HessenbergLu {
    n: usize,
    /// `U` row by row (`u[i * n + j]`, upper triangle read only).
    u: Vec<Complex<f64>>,
    /// Row `k` and `k + 1` exchanged before eliminating column `k`.
    swapped: Vec<bool>,
    /// The multiplier eliminating `(k + 1, k)`.
    multiplier: Vec<Complex<f64>>,
}

impl HessenbergLu {
    /// `None` when a pivot is exactly zero.
    fn new(h: &DMatrix<f64>, lambda: Complex<f64>) -> Option<Self> {
        let n = h.nrows();
        let mut u = vec![Complex::new(0.0, 0.0); n * n];
        for i in 0..n {
            for j in i.saturating_sub(1)..n {
                u[i * n + j] = Complex::new(h[(i, j)], 0.0);
            }
            u[i * n + i] -= lambda;
        }
        let mut swapped = vec![false; n];
        let mut multiplier = vec![Complex::new(0.0, 0.0); n];
        for k in 0..n.saturating_sub(1) {
            let (upper, lower) = u.split_at_mut((k + 1) * n);
            let (row, next) = (&mut upper[k * n..], &mut lower[..n]);
            if next[k].norm() > row[k].norm() {
                swapped[k] = true;
                row[k..].swap_with_slice(&mut next[k..]);
            }
            let pivot = row[k];
            if pivot.norm() == 0.0 {
                return None;
            }
            let l = next[k] / pivot;
            multiplier[k] = l;
            for (x, &r) in next[k + 1..].iter_mut().zip(&row[k + 1..]) {
                *x -= l * r;
            }
        }
        (n == 0 || u[n * n - 1].norm() > 0.0).then_some(HessenbergLu {
            n,
            u,
            swapped,
            multiplier,
        })
    }

    fn row(&self, i: usize) -> &[Complex<f64>] {
        &self.u[i * self.n..(i + 1) * self.n]
    }

    /// Solves `(H - lambda I) x = b` in place.
    fn solve(&self, b: &mut DVector<Complex<f64>>) {
        let n = self.n;
        for k in 0..n.saturating_sub(1) {
            if self.swapped[k] {
                b.swap_rows(k, k + 1);
            }
            let bk = b[k];
            b[k + 1] -= self.multiplier[k] * bk;
        }
        for i in (0..n).rev() {
            let row = self.row(i);
            let mut x = b[i];
            for (u, &y) in row[i + 1..].iter().zip(&b.as_slice()[i + 1..]) {
                x -= u * y;
            }
            b[i] = x / row[i];
        }
    }

    /// Solves `(H - lambda I)^H x = b` in place: `U^H y = b` (by rows of
    /// `U`: each solved entry is taken out of the later ones), then the
    /// eliminations' adjoints in reverse order.
    fn solve_adjoint(&self, b: &mut DVector<Complex<f64>>) {
        let n = self.n;
        for j in 0..n {
            let row = self.row(j);
            let y = b[j] / row[j].conj();
            b[j] = y;
            for (x, u) in b.as_mut_slice()[j + 1..].iter_mut().zip(&row[j + 1..]) {
                *x -= u.conj() * y;
            }
        }
        for k in (0..n.saturating_sub(1)).rev() {
            let bk1 = b[k + 1];
            b[k] -= self.multiplier[k].conj() * bk1;
            if self.swapped[k] {
                b.swap_rows(k, k + 1);
            }
        }
    }
}

/// Right and left null vectors of `A - lambda I` by two steps of inverse
/// iteration each on the Hessenberg form (Golub and Van Loan, section
/// 7.6.1, as [`null_vectors_by_inverse_iteration`] but `O(n^2)` per
/// eigenvalue): `A - lambda I = Q (H - lambda I) Q^T`, so the iterates live
/// in `Q`'s coordinates and are mapped back once. `None` when a pivot is
/// zero or a vector fails the residual check on `a` (its complex form `ac`).
fn null_vectors_by_hessenberg(
    form: &HessenbergForm,
    ac: &DMatrix<Complex<f64>>,
    norm_a: f64,
    lambda: Complex<f64>,
) -> Option<NullSpace> {
    let n = ac.nrows();
    let lu = HessenbergLu::new(&form.h, lambda)?;
    let qc = &form.q;
    let start = qc.tr_mul(&start_vector(n, 0));
    let iterate = |adjoint: bool| {
        let mut v = start.clone();
        for _ in 0..2 {
            if adjoint {
                lu.solve_adjoint(&mut v);
            } else {
                lu.solve(&mut v);
            }
            let norm = v.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return None;
            }
            v /= Complex::new(norm, 0.0);
        }
        Some(qc * v)
    };
    let right = iterate(false)?;
    let left = iterate(true)?;
    let ok = |l: Complex<f64>, v: &DVector<Complex<f64>>, adjoint: bool| {
        let r = if adjoint {
            ac.ad_mul(v) - v * l
        } else {
            ac * v - v * l
        };
        let scale = norm_a.max(f64::MIN_POSITIVE) * v.norm();
        scale > 0.0 && r.norm() / scale <= EIGENVECTOR_RESIDUAL_TOLERANCE
    };
    (ok(lambda, &right, false) && ok(lambda.conj(), &left, true)).then(|| NullSpace {
        right: vec![right],
        left,
    })
}

/// The condition number `1 / |y^H x|` of a simple eigenvalue with unit left
/// and right eigenvectors `y`, `x` (infinite when they are orthogonal, as for
/// a defective eigenvalue).
fn condition(left: &DVector<Complex<f64>>, right: &DVector<Complex<f64>>) -> f64 {
    let overlap = left.dotc(right).norm() / (left.norm() * right.norm());
    if overlap > 0.0 {
        (1.0 / overlap).max(1.0)
    } else {
        f64::INFINITY
    }
}

/// An eigenvalue of a real matrix with its right eigenvector and how far
/// rounding may have moved it.
#[derive(Debug, Clone, PartialEq)]
pub struct EigenPair {
    /// The eigenvalue, as the Schur decomposition (or, when its eigenvector
    /// needed it, a Rayleigh-quotient refinement) gives it.
    pub value: Complex<f64>,
    /// Right eigenvector of unit norm.
    pub vector: DVector<Complex<f64>>,
    /// Condition number `1 / |y^H x|` (unit left and right eigenvectors;
    /// infinite for a defective eigenvalue). For the copies of a repeated
    /// eigenvalue, the largest over the copies.
    pub condition: f64,
    /// Bound on the rounding error of `value`: [`ROUNDING_SAFETY_FACTOR`]
    /// times the smaller of the first-order bound `dim eps |A|_F condition`
    /// and `sqrt(dim eps) |A|_F` (how far a double defective eigenvalue
    /// moves; defective eigenvalues of higher order are not covered). Two
    /// eigenvalues closer than the sum of their bounds cannot be told apart;
    /// one within its bound of zero cannot be told from zero.
    pub error_bound: f64,
}

/// The eigenvalues of the real matrix `a` from its real Schur form
/// (nalgebra's implicit double-shift QR iteration; Golub and Van Loan,
/// *Matrix Computations*, 4th ed., section 7.5), complex ones in
/// conjugate pairs; an error when the iteration does not converge to finite
/// values.
fn schur_eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, ModalError> {
    let n = check_square("state", a)?;
    if let Some(values) = schur_values(a) {
        return Ok(values);
    }
    // A finite matrix on which the iteration stalls: a nilpotent one, such
    // as the state matrix `[[0, 0], [I, 0]]` of a vehicle with no stiffness
    // or damping at all (issue 24), gives the shifted QR step no shift to
    // work with. The zero matrix has only zero eigenvalues; otherwise the
    // eigenvalues of `A + sigma I` (sigma a fraction of |A|_F, irrational so
    // that it meets no eigenvalue of a structured matrix) less sigma: the
    // same eigenvalues to a rounding of about eps |A|, within their bounds.
    if a.iter().all(|x| x.is_finite()) {
        let norm = a.norm();
        if norm == 0.0 {
            return Ok(vec![Complex::new(0.0, 0.0); n]);
        }
        if norm.is_finite() {
            let sigma = norm * std::f64::consts::FRAC_1_SQRT_2;
            let shifted = a + DMatrix::identity(n, n) * sigma;
            if let Some(values) = schur_values(&shifted) {
                return Ok(values
                    .into_iter()
                    .map(|l| l - Complex::new(sigma, 0.0))
                    .collect());
            }
        }
    }
    Err(ModalError::SchurDidNotConverge { dim: n })
}

/// The eigenvalues from the real Schur form, when it converges to finite
/// values.
fn schur_values(a: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let schur = Schur::try_new(a.clone(), f64::EPSILON, MAX_ITERATIONS)?;
    let values: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    let finite = values.iter().all(|l| l.re.is_finite() && l.im.is_finite());
    (values.len() == a.nrows() && finite).then_some(values)
}

/// The rounding bound of [`EigenPair::error_bound`] of an eigenvalue with
/// condition number `condition` of a `dim x dim` matrix of Frobenius norm
/// `norm_a`: [`ROUNDING_SAFETY_FACTOR`] times the smaller of
/// `dim eps |A|_F condition` and `sqrt(dim eps) |A|_F`. A (nearly)
/// defective eigenvalue has a huge first-order condition number but moves by
/// only about `sqrt(eps) |A|` (a double root splits as the square root of the
/// perturbation): the bound never exceeds that.
fn rounding_bound(dim: usize, norm_a: f64, condition: f64) -> f64 {
    let unit_bound = ROUNDING_SAFETY_FACTOR * dim as f64 * f64::EPSILON * norm_a;
    let defective_bound = ROUNDING_SAFETY_FACTOR * (dim as f64 * f64::EPSILON).sqrt() * norm_a;
    (unit_bound * condition).min(defective_bound)
}

/// All eigenvalues of the real matrix `a` (from its real Schur form) with
/// their right eigenvectors, each the null vector of `A - lambda I` computed
/// in complex arithmetic and checked by its relative residual
/// `|A v - lambda v| / (|A| |v|)` against [`EIGENVECTOR_RESIDUAL_TOLERANCE`].
/// Complex eigenvalues come in conjugate pairs; the eigenvectors have unit
/// norm. Eigenvalues closer than the sum of their rounding bounds (see
/// [`EigenPair::error_bound`]) are copies of one repeated eigenvalue: they get
/// independent eigenvectors (successive singular vectors of one SVD) when the
/// eigenspace allows, and the copies of a defective one (a Jordan block, e.g.
/// a critically damped mode) share its single eigenvector. Every eigenvalue
/// keeps its own computed value.
pub fn eigen(a: &DMatrix<f64>) -> Result<Vec<EigenPair>, ModalError> {
    let n = check_square("state", a)?;
    let values = schur_eigenvalues(a)?;
    let ac = complex_matrix(a);
    let norm_a = a.norm();
    let bound_of = |condition: f64| rounding_bound(n, norm_a, condition);
    // The null space at each computed value: its right vector is the
    // eigenvector of a simple eigenvalue, and with the left one it gives the
    // condition number, hence the rounding bound.
    let ac_adjoint = ac.adjoint();
    let form = (n >= HESSENBERG_MIN_DIM).then(|| HessenbergForm::new(a));
    let spaces: Vec<NullSpace> = values
        .iter()
        .map(|&l| {
            let fast = match &form {
                Some(form) => null_vectors_by_hessenberg(form, &ac, norm_a, l),
                None => null_vectors_by_inverse_iteration(&ac, &ac_adjoint, norm_a, l),
            };
            match fast {
                Some(space) => Ok(space),
                None => null_space(&ac, l, 1),
            }
        })
        .collect::<Result<_, _>>()?;
    let conditions: Vec<f64> = spaces
        .iter()
        .map(|s| condition(&s.left, &s.right[0]))
        .collect();
    let bounds: Vec<f64> = conditions.iter().map(|&k| bound_of(k)).collect();
    // Group the copies of repeated eigenvalues under the first of them.
    let mut leader = vec![0usize; n];
    let mut rank_in_group = vec![0usize; n];
    let mut group_size = vec![0usize; n];
    for i in 0..n {
        let first = (0..i)
            .find(|&j| leader[j] == j && (values[j] - values[i]).norm() <= bounds[j] + bounds[i]);
        let l = first.unwrap_or(i);
        leader[i] = l;
        rank_in_group[i] = group_size[l];
        group_size[l] += 1;
    }
    let mut group_condition = vec![0.0f64; n];
    for i in 0..n {
        group_condition[leader[i]] = group_condition[leader[i]].max(conditions[i]);
    }
    let mut out = Vec::with_capacity(n);
    let mut group_vectors: Vec<Option<Vec<DVector<Complex<f64>>>>> = vec![None; n];
    for i in 0..n {
        let l = leader[i];
        let missing = ModalError::SvdDidNotConverge {
            re: values[i].re,
            im: values[i].im,
        };
        let mut lambda = values[i];
        let mut v = if group_size[l] > 1 {
            if group_vectors[l].is_none() {
                let block = form
                    .as_ref()
                    .and_then(|form| form.subspace(values[l], group_size[l]));
                group_vectors[l] = Some(match block {
                    Some(vectors) => vectors,
                    None => null_space(&ac, values[l], group_size[l])?.right,
                });
            }
            group_vectors[l]
                .as_ref()
                .and_then(|vs| vs.get(rank_in_group[i]))
                .cloned()
                .ok_or(missing)?
        } else {
            spaces[i].right[0].clone()
        };
        let mut residual = relative_residual(&ac, norm_a, lambda, &v);
        if residual > EIGENVECTOR_RESIDUAL_TOLERANCE && group_size[l] > 1 {
            // A defective (non-diagonalisable) repeated eigenvalue has fewer
            // eigenvectors than copies: the copy gets the null vector itself.
            v = spaces[i].right[0].clone();
            residual = relative_residual(&ac, norm_a, lambda, &v);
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
            let Some(w) = null_space(&ac, refined, 1)?.right.pop() else {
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
        let condition = if group_size[l] > 1 {
            group_condition[l]
        } else {
            conditions[i]
        };
        out.push(EigenPair {
            value: lambda,
            vector: v,
            condition,
            error_bound: bound_of(condition),
        });
    }
    Ok(out)
}

/// What kind of pole a mode is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Pole {
    /// A complex-conjugate pair (represented by the member with `Im > 0`).
    Oscillatory,
    /// A real eigenvalue away from zero (an overdamped or divergent pole).
    Real,
    /// An eigenvalue within its rounding bound of zero: a neutral
    /// (rigid-body) mode, reported as exactly 0.
    Zero,
}

/// Whether a mode decays, grows or neither, within its rounding bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Stability {
    /// `Re(lambda) < -bound`: decays.
    Stable,
    /// `|Re(lambda)| <= bound`: neither decays nor grows (a neutral mode, or an
    /// undamped oscillation).
    Marginal,
    /// `Re(lambda) > bound`: grows.
    Unstable,
}

/// One mode of the linear model: a complex-conjugate pair of eigenvalues
/// (represented by the member with positive imaginary part), one real
/// eigenvalue (an overdamped or divergent pole), or one eigenvalue that is
/// zero within its rounding bound (a neutral mode).
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// The eigenvalue, `Im >= 0`; exactly 0 for a [`Pole::Zero`].
    pub eigenvalue: Complex<f64>,
    /// Rounding bound of the eigenvalue ([`EigenPair::error_bound`]).
    pub error_bound: f64,
    /// Natural frequency `|lambda| / 2 pi` (Hz).
    pub frequency_hz: f64,
    /// `-Re(lambda) / |lambda|`: 1 for a negative real pole, -1 for a positive
    /// one, 0 for a pole at the origin.
    pub damping_ratio: f64,
    /// Oscillatory pair, real pole or zero.
    pub pole: Pole,
    /// Decays, grows or neither (within the rounding bound).
    pub stability: Stability,
    /// Displacement part (the `q` half) of the eigenvector, normalised so that
    /// its largest-magnitude component is `1 + 0i`, in coordinate order.
    pub shape: Vec<Complex<f64>>,
    /// Share of the modal kinetic energy `m_i |shape_i|^2` carried by each
    /// coordinate; sums to 1.
    pub kinetic_energy_fractions: Vec<f64>,
}

impl Mode {
    /// Whether the pole is real (overdamped, divergent or zero).
    pub fn is_real(&self) -> bool {
        self.pole != Pole::Oscillatory
    }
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

/// Checks the inputs of [`modes`]: `masses` non-empty, finite and positive,
/// `a` square of twice their count. Returns the coordinate count `n`.
fn check_modes_input(a: &DMatrix<f64>, masses: &[f64]) -> Result<usize, ModalError> {
    let n = masses.len();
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
    if let Some((index, &value)) = masses
        .iter()
        .enumerate()
        .find(|(_, m)| !(m.is_finite() && **m > 0.0))
    {
        return Err(ModalError::NonPositiveMass { index, value });
    }
    Ok(n)
}

/// The mode of eigenvalue `lambda` (rounding bound `bound`) with
/// displacement part `q` of its eigenvector (any scale), or `None` for the
/// `Im < 0` member of a complex pair (its partner carries the mode).
fn mode_of(lambda: Complex<f64>, bound: f64, q: &[Complex<f64>], masses: &[f64]) -> Option<Mode> {
    let zero = lambda.norm() <= bound;
    let real = zero || lambda.im.abs() <= REAL_EIGENVALUE_TOLERANCE * lambda.norm();
    if !real && lambda.im < 0.0 {
        return None; // the conjugate partner carries this mode
    }
    let (lambda, pole) = if zero {
        (Complex::new(0.0, 0.0), Pole::Zero)
    } else if real {
        (Complex::new(lambda.re, 0.0), Pole::Real)
    } else {
        (lambda, Pole::Oscillatory)
    };
    let stability = if lambda.re < -bound {
        Stability::Stable
    } else if lambda.re > bound {
        Stability::Unstable
    } else {
        Stability::Marginal
    };
    let magnitude = lambda.norm();
    let shape = normalise(q);
    let energies: Vec<f64> = shape
        .iter()
        .zip(masses)
        .map(|(c, m)| m * c.norm_sqr())
        .collect();
    let total: f64 = energies.iter().sum();
    let fractions: Vec<f64> = if total > 0.0 {
        energies.iter().map(|e| e / total).collect()
    } else {
        vec![0.0; masses.len()]
    };
    let damping_ratio = if magnitude > 0.0 {
        -lambda.re / magnitude
    } else {
        0.0
    };
    Some(Mode {
        eigenvalue: lambda,
        error_bound: bound,
        frequency_hz: magnitude / (2.0 * std::f64::consts::PI),
        damping_ratio,
        pole,
        stability,
        shape,
        kinetic_energy_fractions: fractions,
    })
}

/// Sorts modes by frequency, then real part.
fn sort_modes(out: &mut [Mode]) {
    out.sort_by(|x, y| {
        x.frequency_hz
            .total_cmp(&y.frequency_hz)
            .then(x.eigenvalue.re.total_cmp(&y.eigenvalue.re))
    });
}

/// The modes of the state matrix `a` (`2n x 2n`, state `(qdot, q)`): one per
/// complex-conjugate pair, one per real eigenvalue and one per eigenvalue
/// within its rounding bound of zero, sorted by frequency (then real part).
/// `masses` are the modal kinetic-energy weights (the diagonal of `M`), one
/// per coordinate.
///
/// The eigenvalues are those of the real Schur form of `a`. When `a` has the
/// layout of [`state_matrix`] (`[[A11, A12], [I, 0]]`) and its eigenvalues
/// are simple, each mode's eigenvectors come from the `n x n` quadratic
/// pencil `P(lambda) = lambda^2 I - lambda A11 - A12` ([`modes_by_pencil`]):
/// one per mode (not per eigenvalue), at an eighth of the cost of the
/// `2n x 2n` problem. Otherwise (another layout, repeated, defective,
/// nearly real or zero complex eigenvalues, or a vector failing its residual
/// check) they come from [`eigen`], as in [`modes_full`]. Both give the same
/// modes to rounding.
pub fn modes(a: &DMatrix<f64>, masses: &[f64]) -> Result<Vec<Mode>, ModalError> {
    check_modes_input(a, masses)?;
    match modes_by_pencil(a, masses)? {
        Some(out) => Ok(out),
        None => modes_full(a, masses),
    }
}

/// [`modes`] with every eigenvector and condition number from [`eigen`]
/// (`2n x 2n` null vectors of `A - lambda I`, right and left, for every
/// eigenvalue): the reference the pencil path of [`modes`] is checked
/// against, and its fallback.
pub fn modes_full(a: &DMatrix<f64>, masses: &[f64]) -> Result<Vec<Mode>, ModalError> {
    let n = check_modes_input(a, masses)?;
    let mut out = Vec::new();
    for pair in eigen(a)? {
        let q: Vec<Complex<f64>> = pair.vector.iter().skip(n).copied().collect();
        out.extend(mode_of(pair.value, pair.error_bound, &q, masses));
    }
    sort_modes(&mut out);
    Ok(out)
}

/// A complex matrix.
type ComplexMatrix = DMatrix<Complex<f64>>;

/// The blocks `A11` and `A12` of a state matrix `[[A11, A12], [I, 0]]`
/// (`n x n` blocks, the lower ones exactly the identity and zero), in
/// complex form, or `None` for another layout.
fn companion_blocks(a: &DMatrix<f64>, n: usize) -> Option<(ComplexMatrix, ComplexMatrix)> {
    for i in 0..n {
        for j in 0..n {
            let identity = if i == j { 1.0 } else { 0.0 };
            if a[(n + i, j)] != identity || a[(n + i, n + j)] != 0.0 {
                return None;
            }
        }
    }
    Some((
        DMatrix::from_fn(n, n, |i, j| Complex::new(a[(i, j)], 0.0)),
        DMatrix::from_fn(n, n, |i, j| Complex::new(a[(i, n + j)], 0.0)),
    ))
}

/// A unit null vector of the square complex matrix `m` by two steps of
/// inverse iteration from one LU factorisation (Golub and Van Loan, section
/// 7.6.1), from the start vector of [`null_vectors_by_inverse_iteration`],
/// solved in place; `None` when the factor is exactly singular or the
/// iterate not finite.
fn null_vector_by_lu(m: DMatrix<Complex<f64>>) -> Option<DVector<Complex<f64>>> {
    let n = m.nrows();
    let lu = m.lu();
    let mut v = DVector::from_fn(n, |i, _| {
        Complex::new(1.0 + 0.31 * i as f64, 0.17 * i as f64)
    });
    for _ in 0..2 {
        if !lu.solve_mut(&mut v) {
            return None;
        }
        let norm = v.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        v /= Complex::new(norm, 0.0);
    }
    Some(v)
}

/// The eigenvectors of a simple eigenvalue `lambda` of `A = [[A11, A12],
/// [I, 0]]` (`a11`, `a12` its blocks in complex form, `norm_a = |A|_F`) from
/// the quadratic pencil `P(lambda) = lambda^2 I - lambda A11 - A12`: the
/// right eigenvector is `x = (lambda q, q)` with `P q = 0`, the left one
/// `y = (w, (conj(lambda) I - A11^H) w)` with `P^H w = 0`, and
/// `y^H x = w^H P'(lambda) q` with `P' = 2 lambda I - A11` (Tisseur and
/// Meerbergen, "The quadratic eigenvalue problem", SIAM Review 43(2), 2001:
/// the linearisation's eigenvectors and an eigenvalue's condition). Returns
/// `q` and the condition number `|x| |y| / |y^H x|` (at least 1), or `None`
/// when `P` is exactly singular or either vector fails
/// [`EIGENVECTOR_RESIDUAL_TOLERANCE`] on `A`: the
/// residual of `x` is `|P q| / (|A| |x|)` (the lower block of `A x -
/// lambda x` vanishes), that of `y` is `|P^H w| / (|A| |y|)`.
fn pencil_vectors(
    a11: &DMatrix<Complex<f64>>,
    a12: &DMatrix<Complex<f64>>,
    norm_a: f64,
    lambda: Complex<f64>,
) -> Option<(DVector<Complex<f64>>, f64)> {
    let n = a11.nrows();
    let lambda2 = lambda * lambda;
    let p = DMatrix::from_fn(n, n, |i, j| {
        let e = -(a11[(i, j)] * lambda) - a12[(i, j)];
        if i == j {
            e + lambda2
        } else {
            e
        }
    });
    let p_adjoint = p.adjoint();
    let q = null_vector_by_lu(p.clone())?;
    let w = null_vector_by_lu(p_adjoint.clone())?;
    // w2 = conj(lambda) w - A11^H w.
    let mut w2 = a11.ad_mul(&w);
    w2.zip_apply(&w, |x, wi| *x = wi * lambda.conj() - *x);
    // Unit q and w: |x| = sqrt(1 + |lambda|^2), |y| = sqrt(1 + |w2|^2).
    let norm_x = (1.0 + lambda.norm_sqr()).sqrt();
    let norm_y = (1.0 + w2.norm_squared()).sqrt();
    let scale = norm_a.max(f64::MIN_POSITIVE);
    let right_residual = (&p * &q).norm() / (scale * norm_x);
    let left_residual = (&p_adjoint * &w).norm() / (scale * norm_y);
    let passes = |r: f64| r.is_finite() && r <= EIGENVECTOR_RESIDUAL_TOLERANCE;
    if !(passes(right_residual) && passes(left_residual)) {
        return None;
    }
    // P'(lambda) q = 2 lambda q - A11 q.
    let mut derivative = a11 * &q;
    derivative.zip_apply(&q, |x, qi| *x = qi * (lambda * 2.0) - *x);
    let overlap = w.dotc(&derivative).norm() / (norm_x * norm_y);
    let condition = if overlap > 0.0 {
        (1.0 / overlap).max(1.0)
    } else {
        f64::INFINITY
    };
    Some((q, condition))
}

/// [`modes`] by the quadratic pencil ([`pencil_vectors`]), one pencil per
/// mode: the eigenvalues of the real Schur form of `a`, then for each real
/// eigenvalue and each complex pair (its `Im > 0` member; the `Im < 0` one
/// has the conjugate vectors and the same condition number) the shape and
/// condition number, hence the rounding bound of [`eigen`]. `None` when
/// [`eigen`] must decide: `a` is not `[[A11, A12], [I, 0]]`, a complex
/// eigenvalue lacks its exact conjugate, is nearly real or within its bound
/// of zero, two eigenvalues are closer than the sum of their bounds (a
/// repeated eigenvalue), or a vector fails its residual check.
fn modes_by_pencil(a: &DMatrix<f64>, masses: &[f64]) -> Result<Option<Vec<Mode>>, ModalError> {
    let n = masses.len();
    let dim = 2 * n;
    let Some((a11, a12)) = companion_blocks(a, n) else {
        return Ok(None);
    };
    let values = schur_eigenvalues(a)?;
    let norm_a = a.norm();
    // A large state: the vectors of `A` itself from its Hessenberg form,
    // `O(dim^2)` each, instead of an `O(n^3)` pencil LU per mode.
    let large = (dim >= HESSENBERG_MIN_DIM).then(|| (HessenbergForm::new(a), complex_matrix(a)));
    let vectors = |lambda: Complex<f64>| match &large {
        Some((form, ac)) => null_vectors_by_hessenberg(form, ac, norm_a, lambda).map(|s| {
            let condition = condition(&s.left, &s.right[0]);
            (s.right[0].rows(n, n).into_owned(), condition)
        }),
        None => pencil_vectors(&a11, &a12, norm_a, lambda),
    };
    // Condition number and displacement vector of each eigenvalue with
    // Im >= 0; the Im < 0 members take their partner's condition number.
    let mut conditions = vec![f64::NAN; dim];
    let mut shapes: Vec<Option<DVector<Complex<f64>>>> = vec![None; dim];
    for (i, &lambda) in values.iter().enumerate() {
        if lambda.im != 0.0 && lambda.im.abs() <= REAL_EIGENVALUE_TOLERANCE * lambda.norm() {
            return Ok(None);
        }
        if lambda.im >= 0.0 {
            let Some((q, condition)) = vectors(lambda) else {
                return Ok(None);
            };
            conditions[i] = condition;
            shapes[i] = Some(q);
        }
    }
    for (i, &lambda) in values.iter().enumerate() {
        if lambda.im < 0.0 {
            let Some(j) = values.iter().position(|&m| m == lambda.conj()) else {
                return Ok(None);
            };
            conditions[i] = conditions[j];
        }
    }
    let bounds: Vec<f64> = conditions
        .iter()
        .map(|&k| rounding_bound(dim, norm_a, k))
        .collect();
    for i in 0..dim {
        for j in 0..i {
            if (values[j] - values[i]).norm() <= bounds[j] + bounds[i] {
                return Ok(None); // a repeated eigenvalue: eigen() groups it
            }
        }
        if values[i].im != 0.0 && values[i].norm() <= bounds[i] {
            return Ok(None); // a complex pair at zero: two neutral modes
        }
    }
    let mut out = Vec::with_capacity(dim);
    for ((&lambda, &bound), q) in values.iter().zip(&bounds).zip(&shapes) {
        if let Some(q) = q {
            out.extend(mode_of(lambda, bound, q.as_slice(), masses));
        }
    }
    sort_modes(&mut out);
    Ok(Some(out))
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
    fn state_matrix_layout() {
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
        let mut eig: Vec<Complex<f64>> = eigen(&a).unwrap().into_iter().map(|e| e.value).collect();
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
            for e in eigen(&a).unwrap() {
                let r = relative_residual(&ac, a.norm(), e.value, &e.vector);
                assert!(r < 1e-10, "residual {r} for {}", e.value);
                assert!(e.vector.norm() > 0.5);
                assert!(e.condition >= 1.0 && e.error_bound > 0.0);
            }
        }
    }

    #[test]
    fn repeated_eigenvalues_get_independent_eigenvectors() {
        let a = state_matrix(&diag(&[1.0, 1.0]), &diag(&[0.2, 0.2]), &diag(&[4.0, 4.0])).unwrap();
        let eig = eigen(&a).unwrap();
        let upper: Vec<_> = eig.iter().filter(|e| e.value.im > 0.0).collect();
        assert_eq!(upper.len(), 2);
        let shape = |v: &DVector<Complex<f64>>| vec![v[2], v[3]];
        let m = mac(&shape(&upper[0].vector), &shape(&upper[1].vector));
        assert!(m < 1e-6, "MAC between the two copies {m}");
    }

    #[test]
    fn defective_eigenvalue_shares_its_eigenvector() {
        // Critically damped oscillator: m = 1, c = 2, k = 1 (lambda = -1, twice).
        let a = state_matrix(&diag(&[1.0]), &diag(&[2.0]), &diag(&[1.0])).unwrap();
        let eig = eigen(&a).unwrap();
        assert_eq!(eig.len(), 2);
        for e in &eig {
            assert!(
                (e.value - Complex::new(-1.0, 0.0)).norm() < 1e-6,
                "{}",
                e.value
            );
            // v = (lambda q, q): qdot = -q.
            assert!((e.vector[0] + e.vector[1]).norm() < 1e-6);
            // Rounding splits a Jordan block by about sqrt(eps): the bound,
            // from the near-infinite condition number, covers the split.
            assert!(e.error_bound >= (eig[0].value - eig[1].value).norm() / 2.0);
        }
        let modes = modes(&a, &[1.0]).unwrap();
        assert_eq!(modes.len(), 2);
        assert!(modes
            .iter()
            .all(|m| m.pole == Pole::Real && m.stability == Stability::Stable));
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
        let modes = modes(&two_oscillators(), &[2.0, 1.0]).unwrap();
        assert_eq!(modes.len(), 3);
        // Sorted by frequency: 1/(2 pi), 2/(2 pi), 4/(2 pi).
        assert_eq!(modes[0].pole, Pole::Real);
        assert!(modes[0].is_real());
        assert_close(modes[0].eigenvalue.re, -1.0, 1e-10);
        assert_close(modes[0].damping_ratio, 1.0, 1e-12);
        assert_close(
            modes[0].frequency_hz,
            1.0 / (2.0 * std::f64::consts::PI),
            1e-12,
        );
        assert_eq!(modes[1].pole, Pole::Oscillatory);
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
        assert_eq!(modes[2].pole, Pole::Real);
        assert_close(modes[2].eigenvalue.re, -4.0, 1e-10);
        assert_close(modes[2].damping_ratio, 1.0, 1e-12);
        assert!(modes.iter().all(|m| m.stability == Stability::Stable));
    }

    #[test]
    fn modes_checks_its_inputs() {
        let a = two_oscillators();
        assert!(matches!(
            modes(&a, &[1.0, 1.0, 1.0]),
            Err(ModalError::DimensionMismatch { .. })
        ));
        assert!(matches!(modes(&a, &[]), Err(ModalError::Empty { .. })));
        assert!(matches!(
            modes(&a, &[1.0, -1.0]),
            Err(ModalError::NonPositiveMass { index: 1, .. })
        ));
    }

    #[test]
    fn paper_reference_model_at_20_m_per_s_is_stable() {
        let modes = modes(&paper_a(20.0), &[MASS, MASS, IX]).unwrap();
        assert_eq!(modes.len(), 3);
        assert!(modes
            .iter()
            .all(|m| m.pole == Pole::Oscillatory && m.stability == Stability::Stable));
        for e in eigen(&paper_a(20.0)).unwrap() {
            assert!(e.value.re < 0.0, "unstable eigenvalue {}", e.value);
            assert!(e.error_bound < 1e-9 * e.value.norm(), "{e:?}");
        }
    }

    /// At 0.1 mm/s the slip damping `C_nc / |Vx|` dominates `A` (|A| ~ 1e6)
    /// and three slow real poles of order `Vx K / C_nc` are distinct:
    /// -3.1e-5, -6.7e-4 and -1.3e-3 (1/s). A tolerance against |A| alone
    /// merged them into one value.
    #[test]
    fn slow_poles_at_a_tiny_speed_stay_distinct() {
        let a = paper_a(1e-4);
        let modes = modes(&a, &[MASS, MASS, IX]).unwrap();
        let slow: Vec<f64> = modes
            .iter()
            .filter(|m| m.frequency_hz < 1.0)
            .map(|m| m.eigenvalue.re)
            .collect();
        assert_eq!(slow.len(), 3, "{modes:?}");
        for (got, want) in slow.iter().zip([-3.1e-5, -6.7e-4, -1.3e-3]) {
            assert!((got / want - 1.0).abs() < 0.05, "{got} vs {want}");
        }
        assert!(modes.iter().all(|m| m.stability == Stability::Stable));
    }

    /// At 1 nm/s the slow poles (about -3e-10 1/s) are below the rounding
    /// bound of a matrix with |A| ~ 1e11: neutral, never "divergent".
    #[test]
    fn round_off_at_a_vanishing_speed_is_neutral_not_divergent() {
        let modes = modes(&paper_a(1e-9), &[MASS, MASS, IX]).unwrap();
        assert!(
            modes.iter().all(|m| m.stability != Stability::Unstable),
            "{modes:?}"
        );
        let zeros: Vec<&Mode> = modes.iter().filter(|m| m.pole == Pole::Zero).collect();
        assert!(!zeros.is_empty());
        for m in zeros {
            assert_eq!(m.eigenvalue, Complex::new(0.0, 0.0));
            assert_eq!(m.stability, Stability::Marginal);
            assert_eq!(m.frequency_hz, 0.0);
        }
    }

    /// A coordinate with damping but no stiffness has eigenvalues 0 and
    /// -c/m: the zero is a neutral mode, not a divergent one.
    #[test]
    fn a_zero_eigenvalue_is_neutral() {
        let a = state_matrix(&diag(&[1.0, 2.0]), &diag(&[0.4, 3.0]), &diag(&[4.0, 0.0])).unwrap();
        let modes = modes(&a, &[1.0, 2.0]).unwrap();
        assert_eq!(modes[0].pole, Pole::Zero);
        assert_eq!(modes[0].stability, Stability::Marginal);
        assert!(modes[0].kinetic_energy_fractions[1] > 0.999);
        assert_eq!(modes[1].pole, Pole::Real);
        assert_close(modes[1].eigenvalue.re, -1.5, 1e-10);
        assert_eq!(modes[2].pole, Pole::Oscillatory);
        assert!(modes.iter().all(|m| m.stability != Stability::Unstable));
    }

    /// A coordinate with neither stiffness nor damping (a free rigid-body
    /// motion) has a double zero eigenvalue (a Jordan block), which rounding
    /// splits into a pair at about +/- sqrt(eps)|A| i: two neutral modes, not
    /// an oscillation at a fraction of a nanohertz.
    #[test]
    fn a_free_coordinate_is_two_neutral_modes_not_an_oscillation() {
        let m = diag(&[3.0, 14000.0]);
        let c = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 6000.0]);
        let k = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 2.4e6]);
        let a = state_matrix(&m, &c, &k).unwrap();
        let modes = modes(&a, &[3.0, 14000.0]).unwrap();
        let zeros: Vec<&Mode> = modes.iter().filter(|m| m.pole == Pole::Zero).collect();
        assert_eq!(zeros.len(), 2, "{modes:?}");
        for z in zeros {
            assert!(z.kinetic_energy_fractions[0] > 0.999);
            assert_eq!(z.frequency_hz, 0.0);
        }
        assert!(modes.iter().all(|m| m.stability != Stability::Unstable));
    }

    /// Issue 24: no stiffness and no damping at all, `A = [[0, 0], [I,
    /// 0]]` (nilpotent, all eigenvalues 0), stalled the Schur iteration and
    /// was reported as an overflow. Every mode is a rigid-body (zero) mode.
    #[test]
    fn no_stiffness_and_no_damping_are_rigid_body_modes() {
        for n in [1, 3, 6] {
            let m = diag(&vec![1000.0; n]);
            let zero = DMatrix::zeros(n, n);
            let a = state_matrix(&m, &zero, &zero).unwrap();
            let values = schur_eigenvalues(&a).unwrap();
            assert_eq!(values.len(), 2 * n);
            let modes = modes(&a, &vec![1000.0; n]).unwrap();
            assert!(!modes.is_empty());
            assert!(
                modes.iter().all(|m| m.pole == Pole::Zero),
                "n = {n}: {modes:?}"
            );
            assert!(modes.iter().all(|m| m.stability != Stability::Unstable));
        }
        assert_eq!(
            schur_eigenvalues(&DMatrix::zeros(4, 4)).unwrap(),
            vec![Complex::new(0.0, 0.0); 4]
        );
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

    /// The pencil path serves the paper's model at every speed of its
    /// sweep and gives the full path's modes: the same eigenvalues (one
    /// Schur form), shapes and shares to rounding, bounds to 1e-6.
    #[test]
    fn pencil_path_gives_the_full_paths_modes_on_the_paper_model() {
        let masses = [MASS, MASS, IX];
        for i in 0..=52 {
            let a = paper_a(4.0 + 0.5 * f64::from(i));
            let fast = modes_by_pencil(&a, &masses).unwrap().expect("pencil path");
            let full = modes_full(&a, &masses).unwrap();
            assert_eq!(fast.len(), full.len());
            for (p, f) in fast.iter().zip(&full) {
                assert_eq!(p.eigenvalue, f.eigenvalue);
                assert_eq!((p.pole, p.stability), (f.pole, f.stability));
                assert!((p.error_bound / f.error_bound - 1.0).abs() < 1e-6);
                for (x, y) in p.shape.iter().zip(&f.shape) {
                    assert!((x - y).norm() < 1e-10, "{x} vs {y}");
                }
            }
        }
    }

    /// A chain of `n` unequal masses between springs and dampers (a train's
    /// shape of matrix), as a state matrix of `2 n` states.
    fn chain(n: usize) -> (DMatrix<f64>, Vec<f64>) {
        let masses: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * i as f64).collect();
        let mut k = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(n, n);
        for i in 0..n {
            let (ki, ci) = (100.0 + 7.0 * i as f64, 0.5 + 0.01 * i as f64);
            k[(i, i)] += ki;
            c[(i, i)] += ci;
            if i + 1 < n {
                k[(i, i)] += ki;
                k[(i + 1, i + 1)] += ki;
                k[(i, i + 1)] -= ki;
                k[(i + 1, i)] -= ki;
            }
        }
        let m = DMatrix::from_diagonal(&DVector::from_vec(masses.clone()));
        (state_matrix(&m, &c, &k).unwrap(), masses)
    }

    /// The Hessenberg LU solves both systems as a dense solve does.
    #[test]
    fn hessenberg_lu_solves_and_solves_the_adjoint() {
        let (a, _) = chain(5);
        let form = HessenbergForm::new(&a);
        let h = &form.h;
        assert!((0..10usize).all(|i| (0..i.saturating_sub(1)).all(|j| h[(i, j)] == 0.0)));
        let back = &form.q * complex_matrix(h) * form.q.adjoint() - complex_matrix(&a);
        assert!(back.norm() < 1e-12 * a.norm());
        let lambda = Complex::new(0.3, 1.7);
        let lu = HessenbergLu::new(h, lambda).unwrap();
        let shifted = complex_matrix(h) - DMatrix::identity(10, 10) * lambda;
        let b = DVector::from_fn(10, |i, _| Complex::new(i as f64 - 3.0, 0.5));
        let mut x = b.clone();
        lu.solve(&mut x);
        assert!((&shifted * &x - &b).norm() < 1e-12 * b.norm() * shifted.norm() * x.norm());
        let mut y = b.clone();
        lu.solve_adjoint(&mut y);
        assert!((shifted.ad_mul(&y) - &b).norm() < 1e-12 * b.norm() * shifted.norm() * y.norm());
    }

    /// The block inverse iteration finds a repeated eigenvalue's
    /// eigenspace: two uncoupled copies of one chain have every eigenvalue
    /// twice, and the two vectors it gives are orthonormal eigenvectors.
    #[test]
    fn the_block_iteration_spans_a_repeated_eigenspace() {
        let (one, _) = chain(3);
        let n = one.nrows();
        let a = DMatrix::from_fn(2 * n, 2 * n, |i, j| {
            if i / n == j / n {
                one[(i % n, j % n)]
            } else {
                0.0
            }
        });
        let form = HessenbergForm::new(&a);
        let ac = complex_matrix(&a);
        let lambda = schur_eigenvalues(&one).unwrap()[0];
        let vs = form.subspace(lambda, 2).unwrap();
        assert_eq!(vs.len(), 2);
        for v in &vs {
            assert!(relative_residual(&ac, a.norm(), lambda, v) < 1e-10);
            assert!((v.norm() - 1.0).abs() < 1e-12);
        }
        assert!(vs[0].dotc(&vs[1]).norm() < 1e-12);
    }

    /// On a state above [`HESSENBERG_MIN_DIM`] the Hessenberg vectors are
    /// the LU path's to rounding: the same eigenvalues (one Schur form),
    /// shapes within 1e-9, condition numbers within 1e-6.
    #[test]
    fn hessenberg_vectors_are_the_lu_paths() {
        let (a, masses) = chain(HESSENBERG_MIN_DIM / 2 + 3);
        let fast = modes(&a, &masses).unwrap();
        assert_eq!(fast.len(), masses.len());
        let ac = complex_matrix(&a);
        let norm_a = a.norm();
        let form = HessenbergForm::new(&a);
        for m in &fast {
            let lu = null_vectors_by_inverse_iteration(&ac, &ac.adjoint(), norm_a, m.eigenvalue)
                .unwrap();
            let h = null_vectors_by_hessenberg(&form, &ac, norm_a, m.eigenvalue).unwrap();
            assert!(mac(lu.right[0].as_slice(), h.right[0].as_slice()) > 1.0 - 1e-9);
            let (kl, kh) = (
                condition(&lu.left, &lu.right[0]),
                condition(&h.left, &h.right[0]),
            );
            assert!((kl / kh - 1.0).abs() < 1e-6, "{kl} vs {kh}");
            let q: Vec<Complex<f64>> = lu.right[0].iter().skip(masses.len()).copied().collect();
            for (x, y) in normalise(&q).iter().zip(&m.shape) {
                assert!((x - y).norm() < 1e-9, "{x} vs {y}");
            }
        }
        let full = modes_full(&a, &masses).unwrap();
        for (p, f) in fast.iter().zip(&full) {
            assert_eq!(p.eigenvalue, f.eigenvalue);
            assert!((p.error_bound / f.error_bound - 1.0).abs() < 1e-6);
        }
    }

    /// Repeated, defective and zero eigenvalues and another layout of `A`
    /// go to the full path.
    #[test]
    fn the_pencil_path_leaves_hard_cases_to_the_full_path() {
        let repeated =
            state_matrix(&diag(&[1.0, 1.0]), &diag(&[0.2, 0.2]), &diag(&[4.0, 4.0])).unwrap();
        let critical = state_matrix(&diag(&[1.0]), &diag(&[2.0]), &diag(&[1.0])).unwrap();
        let free =
            state_matrix(&diag(&[1.0, 2.0]), &diag(&[0.0, 3.0]), &diag(&[0.0, 4.0])).unwrap();
        for a in [repeated, critical, free] {
            let n = a.nrows() / 2;
            let masses = vec![1.0; n];
            assert_eq!(modes_by_pencil(&a, &masses).unwrap(), None);
            assert_eq!(
                modes(&a, &masses).unwrap(),
                modes_full(&a, &masses).unwrap()
            );
        }
        let mut other = two_oscillators();
        other[(3, 3)] = 0.5;
        assert_eq!(modes_by_pencil(&other, &[2.0, 1.0]).unwrap(), None);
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
