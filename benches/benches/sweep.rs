//! The modes of model 1 at 1000 speeds from 4 to 30 m/s, tracked
//! (`runtime::locus`) and named (`study::modes::name_tracks`, as `monorail
//! locus` names them), with the numeric matrices at each speed from the
//! generated `Matrices::new` or from the symbolic
//! `Derivation::linear_matrices_at`; the matrices alone, to separate their
//! cost from the eigen-analysis; `monorail locus`'s own analysis on a
//! session; and a breakdown. Baseline in the same run: the full path
//! (`modal::modes_full`: every eigenvector and condition number from the
//! `2n x 2n` null vectors of `A - lambda I`), against the pencil path of
//! `modal::modes`, serial and spread over the cores.

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use divan::black_box;
use generated::paper::{Matrices, Params};
use generator::Derivation;
use monorail::analysis::{locus_analysis, sweep_parallel};
use monorail::session::Session;
use monorail::study::modes::{name_tracks, NamedTrack};
use nalgebra::DMatrix;
use runtime::locus::{sweep, track, Locus};
use runtime::modal::{modes, modes_full, state_matrix, ModalError, Mode};
use runtime::CoordinateInfo;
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

/// The baseline: every speed's modes by the full path, then the tracking.
fn generated_sweep_full(speeds: &[f64], masses: &[f64]) -> Locus {
    let mut params = Params::default();
    let per_speed: Vec<Vec<Mode>> = speeds
        .iter()
        .map(|&v| modes_full(&generated_state_matrix(&mut params, v).unwrap(), masses).unwrap())
        .collect();
    track(speeds, per_speed).unwrap()
}

/// The pencil path with the speeds spread over the cores.
/// As `monorail locus` computes it (`analysis::sweep_parallel`).
fn generated_sweep_parallel(speeds: &[f64], masses: &[f64]) -> Locus {
    sweep_parallel(speeds, masses, |v| {
        generated_state_matrix(&mut Params::default(), v)
    })
    .unwrap()
}

fn coordinates() -> Vec<CoordinateInfo> {
    generator::tape::description(derivation(), 1).coordinates
}

fn named(coordinates: &[CoordinateInfo], locus: Locus) -> Vec<NamedTrack> {
    name_tracks(coordinates, locus)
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
    // The pencil path, serial and parallel, gives the full path's locus:
    // the same tracks, names and eigenvalues, shapes to rounding.
    let coords = coordinates();
    let full = named(&coords, generated_sweep_full(&speeds, &masses));
    let fast = named(&coords, a.clone());
    assert_eq!(generated_sweep_parallel(&speeds, &masses), a);
    assert_eq!(full.len(), fast.len());
    for (tf, tp) in full.iter().zip(&fast) {
        assert_eq!(tf.name, tp.name);
        assert_eq!(tf.speeds, tp.speeds);
        for (pf, pp) in tf.points.iter().zip(&tp.points) {
            assert_eq!(pf.name, pp.name);
            assert_eq!(pf.mode.eigenvalue, pp.mode.eigenvalue);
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

    /// Baseline: the full path (`modes_full`), tracked and named.
    #[divan::bench]
    fn full_path_named(b: divan::Bencher) {
        let (speeds, masses, coords) = (speeds(), masses(), coordinates());
        b.bench(|| named(&coords, generated_sweep_full(black_box(&speeds), &masses)));
    }

    /// The pencil path (`modes`), serial, tracked and named.
    #[divan::bench]
    fn pencil_path_named(b: divan::Bencher) {
        let (speeds, masses, coords) = (speeds(), masses(), coordinates());
        b.bench(|| named(&coords, generated_sweep(black_box(&speeds), &masses)));
    }

    /// The pencil path over the cores (`analysis::sweep_parallel`), tracked
    /// and named.
    #[divan::bench]
    fn pencil_path_parallel_named(b: divan::Bencher) {
        let (speeds, masses, coords) = (speeds(), masses(), coordinates());
        b.bench(|| {
            named(
                &coords,
                generated_sweep_parallel(black_box(&speeds), &masses),
            )
        });
    }

    /// `monorail locus --from 4 --to 30` at 1000 speeds without the output:
    /// `analysis::locus_analysis` on a session (matrices from the compiled
    /// tapes, the parallel pencil path, naming, the eq. (13) limit).
    #[divan::bench]
    fn monorail_locus_analysis(b: divan::Bencher) {
        let speeds = speeds();
        let session = Session::open(None, &[]).unwrap();
        b.bench(|| locus_analysis(&session, black_box(&speeds)).unwrap());
    }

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

    /// The modes by the pencil path (`modal::modes`): eigenvalues, one
    /// `n x n` pencil per mode for its shape and condition number.
    #[divan::bench]
    fn modes_pencil_path(b: divan::Bencher) {
        let (ms, masses) = (matrices(), masses());
        b.bench(|| {
            let mut acc = 0.0;
            for a in black_box(&ms) {
                acc += modes(a, &masses).unwrap()[0].error_bound;
            }
            acc
        });
    }

    /// The modes by the full path (`modal::modes_full`).
    #[divan::bench]
    fn modes_full_path(b: divan::Bencher) {
        let (ms, masses) = (matrices(), masses());
        b.bench(|| {
            let mut acc = 0.0;
            for a in black_box(&ms) {
                acc += modes_full(a, &masses).unwrap()[0].error_bound;
            }
            acc
        });
    }

    /// The tracking alone, on the 1000 speeds' modes computed once.
    #[divan::bench]
    fn tracking_only(b: divan::Bencher) {
        let (speeds, masses) = (speeds(), masses());
        let per_speed: Vec<Vec<Mode>> = matrices()
            .iter()
            .map(|a| modes(a, &masses).unwrap())
            .collect();
        b.bench(|| track(black_box(&speeds), per_speed.clone()).unwrap());
    }

    /// Cloning the 1000 speeds' modes (what `tracking_only` and
    /// `naming_only` pay to own their input, to subtract).
    #[divan::bench]
    fn clone_of_the_modes(b: divan::Bencher) {
        let masses = masses();
        let per_speed: Vec<Vec<Mode>> = matrices()
            .iter()
            .map(|a| modes(a, &masses).unwrap())
            .collect();
        b.bench(|| black_box(&per_speed).clone());
    }

    /// The naming alone (`name_tracks`), on the tracked locus computed once.
    #[divan::bench]
    fn naming_only(b: divan::Bencher) {
        let locus = generated_sweep(&speeds(), &masses());
        let coords = coordinates();
        b.bench(|| named(&coords, black_box(&locus).clone()));
    }

    /// Eigenvalues, right eigenvectors (null vectors of `A - lambda I`),
    /// condition numbers (left eigenvectors) and rounding bounds: the full
    /// path's `modal::eigen`.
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
