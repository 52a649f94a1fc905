//! Eigenvalues (with their rounding bounds) and tracked modes of model 1 at
//! 1000 speeds from 4 to 30 m/s (`runtime::locus::sweep`, tracking by an
//! optimal assignment; naming the tracks is the CLI's and not timed), with the numeric matrices at each speed from
//! the generated `Matrices::new` or from the symbolic
//! `Derivation::linear_matrices_at`; and the matrices alone, to separate
//! their cost from the eigen-analysis.

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use divan::black_box;
use generated::paper::{Matrices, Params};
use generator::Derivation;
use nalgebra::DMatrix;
use runtime::locus::{sweep, Locus};
use runtime::modal::{state_matrix, ModalError};
use std::sync::OnceLock;

const SPEEDS: usize = 1000;

fn speeds() -> Vec<f64> {
    (0..SPEEDS)
        .map(|i| 4.0 + 26.0 * i as f64 / (SPEEDS - 1) as f64)
        .collect()
}

fn derivation() -> &'static Derivation {
    static D: OnceLock<Derivation> = OnceLock::new();
    D.get_or_init(|| benchmarks::paper_derivation().expect("the paper spec derives"))
}

fn fixed(m: &[[f64; 3]; 3]) -> DMatrix<f64> {
    DMatrix::from_fn(3, 3, |i, j| m[i][j])
}

fn nested(m: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(m.len(), m.len(), |i, j| m[i][j])
}

fn masses() -> Vec<f64> {
    let p = Params::default();
    vec![p.M, p.M, p.Ix]
}

fn generated_state_matrix(params: &mut Params, v: f64) -> Result<DMatrix<f64>, ModalError> {
    params.Vx = v;
    let m = Matrices::new(params).map_err(|e| ModalError::StateMatrix {
        speed: v,
        message: e.to_string(),
    })?;
    state_matrix(
        &fixed(&m.mass),
        &fixed(&m.total_damping),
        &fixed(&m.stiffness),
    )
}

fn symbolic_state_matrix(v: f64) -> Result<DMatrix<f64>, ModalError> {
    let m = derivation()
        .linear_matrices_at(Some(v))
        .map_err(|e| ModalError::StateMatrix {
            speed: v,
            message: e.to_string(),
        })?;
    state_matrix(
        &nested(&m.mass),
        &nested(&m.total_damping),
        &nested(&m.stiffness),
    )
}

fn generated_sweep(speeds: &[f64], masses: &[f64]) -> Locus {
    let mut params = Params::default();
    sweep(speeds, masses, |v| generated_state_matrix(&mut params, v)).unwrap()
}

fn main() {
    let (speeds, masses) = (speeds(), masses());
    let a = generated_sweep(&speeds, &masses);
    let b = sweep(&speeds, &masses, symbolic_state_matrix).unwrap();
    // Both paths must give the same locus before either is timed.
    assert_eq!(a.tracks.len(), b.tracks.len());
    for (k, (ta, tb)) in a.tracks.iter().zip(&b.tracks).enumerate() {
        assert_eq!(ta.speeds, tb.speeds);
        for (pa, pb) in ta.points.iter().zip(&tb.points) {
            let d = (pa.eigenvalue - pb.eigenvalue).norm() / pa.eigenvalue.norm();
            assert!(d < 1e-9, "track {k}: {d:e}");
        }
    }
    let lengths: Vec<_> = a
        .tracks
        .iter()
        .map(|t| t.points.len().to_string())
        .collect();
    println!("{SPEEDS} speeds, track lengths: {}", lengths.join(", "));
    divan::main();
}

mod sweep_1000_speeds {
    use super::*;

    /// Matrices from the generated `Matrices::new` at each speed.
    #[divan::bench]
    fn generated_matrices(b: divan::Bencher) {
        let (speeds, masses) = (speeds(), masses());
        b.bench(|| generated_sweep(black_box(&speeds), &masses));
    }

    /// Matrices from the symbolic `linear_matrices_at` at each speed.
    #[divan::bench]
    fn symbolic_matrices(b: divan::Bencher) {
        let (speeds, masses) = (speeds(), masses());
        let _ = derivation();
        b.bench(|| sweep(black_box(&speeds), &masses, symbolic_state_matrix).unwrap());
    }
}

mod matrices_only_1000_speeds {
    use super::*;

    #[divan::bench]
    fn generated(b: divan::Bencher) {
        let speeds = speeds();
        b.bench(|| {
            let mut params = Params::default();
            let mut acc = 0.0;
            for &v in black_box(&speeds) {
                params.Vx = v;
                acc += Matrices::new(&params).unwrap().total_damping[0][0];
            }
            acc
        });
    }

    #[divan::bench]
    fn symbolic(b: divan::Bencher) {
        let speeds = speeds();
        let d = derivation();
        b.bench(|| {
            let mut acc = 0.0;
            for &v in black_box(&speeds) {
                acc += d.linear_matrices_at(Some(v)).unwrap().total_damping[0][0];
            }
            acc
        });
    }

    /// `A(Vx)` from the generated matrices (the sweep minus the eigen-analysis
    /// and tracking).
    #[divan::bench]
    fn generated_state_matrices(b: divan::Bencher) {
        let speeds = speeds();
        b.bench(|| {
            let mut params = Params::default();
            let mut acc = 0.0;
            for &v in black_box(&speeds) {
                acc += generated_state_matrix(&mut params, v).unwrap()[(0, 0)];
            }
            acc
        });
    }
}

/// Where the sweep's time goes, on the 1000 state matrices computed once:
/// the real Schur form alone (the floor of the eigenvalue algorithm), the
/// eigen-analysis with eigenvectors and rounding bounds (`modal::eigen`),
/// and the whole sweep minus those (modes and tracking) by difference.
mod breakdown_1000_matrices {
    use super::*;

    fn matrices() -> Vec<DMatrix<f64>> {
        let mut params = Params::default();
        speeds()
            .into_iter()
            .map(|v| generated_state_matrix(&mut params, v).unwrap())
            .collect()
    }

    /// nalgebra's real Schur decomposition and its eigenvalues only.
    #[divan::bench]
    fn schur_eigenvalues_only(b: divan::Bencher) {
        let ms = matrices();
        b.bench(|| {
            let mut acc = 0.0;
            for a in black_box(&ms) {
                let s = nalgebra::Schur::try_new(a.clone(), f64::EPSILON, 1000).unwrap();
                acc += s.complex_eigenvalues()[0].re;
            }
            acc
        });
    }

    /// Eigenvalues, right eigenvectors (SVD null vectors), condition numbers
    /// (left eigenvectors) and rounding bounds.
    #[divan::bench]
    fn eigen_with_vectors_and_bounds(b: divan::Bencher) {
        let ms = matrices();
        b.bench(|| {
            let mut acc = 0.0;
            for a in black_box(&ms) {
                acc += runtime::modal::eigen(a).unwrap()[0].condition;
            }
            acc
        });
    }
}
