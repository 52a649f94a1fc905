//! The 15-DOF full vehicle (`model-spec/specs/full_vehicle.toml`, issue 11)
//! against the paper spec, in one run: generation of all four models (parse,
//! derive, emit, format), model 4's right-hand side at a fixed state (the
//! checked-in generated code) and a 1000-speed locus of model 1 from the
//! generated matrices. The paper's figure of each is the baseline the
//! full vehicle's is reported against (BENCHMARKS.md, "Full vehicle").

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use benchmarks::hand_full_vehicle::{DirectFullVehicle, HandFullVehicle, PairedHandFullVehicle};
use divan::black_box;
use nalgebra::DMatrix;
use runtime::locus::{sweep, Locus};
use runtime::modal::{state_matrix, ModalError};

const SPEEDS: usize = 1000;

fn speeds() -> Vec<f64> {
    (0..SPEEDS)
        .map(|i| 4.0 + 26.0 * i as f64 / (SPEEDS - 1) as f64)
        .collect()
}

fn full_text() -> &'static str {
    model_spec::EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == "full_vehicle")
        .map(|(_, t)| *t)
        .expect("the full vehicle is embedded")
}

fn matrix<const N: usize>(m: &[[f64; N]; N]) -> DMatrix<f64> {
    DMatrix::from_fn(N, N, |i, j| m[i][j])
}

/// A state of the full vehicle with every rate and coordinate away from zero
/// (a few mm and mrad, a few cm/s), and an input of a few mm.
/// A state off equilibrium and an input `u = (w, wdot)` of the 20 tyres.
fn full_state() -> ([f64; 30], [f64; 40]) {
    let n = 15;
    let x: [f64; 30] = std::array::from_fn(|k| {
        let s = if k % 2 == 0 { 1.0 } else { -1.0 };
        if k < n {
            s * 0.01 * (1.0 + k as f64 / 10.0)
        } else {
            s * 1e-3 * (1.0 + (k - n) as f64 / 10.0)
        }
    });
    let x_r: [f64; 40] = std::array::from_fn(|k| {
        if k < 20 {
            1e-3 * (k % 3) as f64
        } else {
            1e-2 * (k % 5) as f64
        }
    });
    (x, x_r)
}

fn full_locus(speeds: &[f64]) -> Locus {
    use generated::full_vehicle::{Matrices, Params};
    let mut params = Params::default();
    let m = Matrices::new(&params).unwrap();
    let masses: Vec<f64> = (0..m.mass.len()).map(|i| m.mass[i][i]).collect();
    sweep(speeds, &masses, |v| {
        params.Vx = v;
        let m = Matrices::new(&params).map_err(|e| ModalError::StateMatrix {
            speed: v,
            message: e.to_string(),
        })?;
        state_matrix(
            &matrix(&m.mass),
            &matrix(&m.total_damping),
            &matrix(&m.stiffness),
        )
    })
    .unwrap()
}

fn paper_locus(speeds: &[f64]) -> Locus {
    use generated::paper::{Matrices, Params};
    let mut params = Params::default();
    let masses = vec![params.M, params.M, params.Ix];
    sweep(speeds, &masses, |v| {
        params.Vx = v;
        let m = Matrices::new(&params).map_err(|e| ModalError::StateMatrix {
            speed: v,
            message: e.to_string(),
        })?;
        state_matrix(
            &matrix(&m.mass),
            &matrix(&m.total_damping),
            &matrix(&m.stiffness),
        )
    })
    .unwrap()
}

/// The generated model 4 and the tape of the same derivation agree at the
/// timed state before anything is timed (normwise, as `rhs.rs` checks).
fn check_agreement() -> f64 {
    use generated::full_vehicle::{Model4, Params};
    use runtime::Model;
    let spec = model_spec::load_str("full_vehicle.toml", full_text()).unwrap();
    let d = generator::derive(&spec).unwrap();
    let tape = generator::tape::tape_model(&d, 4).unwrap();
    let m = Model4::new(Params::default()).unwrap();
    let (x, x_r) = full_state();
    let generated = m.rhs(0.0, &x, &x_r);
    let mut taped = [0.0; 30];
    tape.rhs(0.0, &x, &x_r, &mut taped);
    let worst = benchmarks::normwise_difference(&generated, &taped);
    assert!(
        worst <= benchmarks::TOLERANCE,
        "generated and tape differ: {worst:e}"
    );
    // The hand-written baselines time the same quantity.
    let hand = HandFullVehicle::new(m.params(), m.derived()).rhs(&x, &x_r);
    let direct = DirectFullVehicle::new(m.params(), m.derived()).rhs(&x, &x_r);
    let paired = PairedHandFullVehicle::new(m.params(), m.derived()).rhs(&x, &x_r);
    for (name, other) in [
        ("hand-written", hand),
        ("direct", direct),
        ("paired", paired),
    ] {
        let diff = benchmarks::normwise_difference(&generated, &other);
        assert!(
            diff <= benchmarks::TOLERANCE,
            "generated and {name} differ: {diff:e}"
        );
    }
    worst
}

fn main() {
    let agreement = check_agreement();
    println!(
        "full vehicle model 4 at the timed state: generated against tape {agreement:.1e} normwise"
    );
    let source = benchmarks::generate("full_vehicle.toml", full_text()).expect("generates");
    let size = benchmarks::code_size(&source);
    let locus = full_locus(&speeds());
    println!(
        "full vehicle: {} lines, {} `let` bindings emitted; {} tracks over {SPEEDS} speeds",
        size.lines,
        size.lets,
        locus.tracks.len()
    );
    divan::main();
}

mod generation {
    use super::*;

    /// Parse + derive + emit + format, all four models of the full vehicle.
    #[divan::bench(sample_count = 10)]
    fn full_vehicle() -> String {
        benchmarks::generate("full_vehicle.toml", black_box(full_text())).unwrap()
    }

    /// The same for the paper spec (the baseline).
    #[divan::bench]
    fn paper() -> String {
        benchmarks::generate("paper.toml", black_box(benchmarks::paper_text().unwrap())).unwrap()
    }
}

mod model_4_rhs {
    use super::*;

    /// Times one right-hand side at a state after 1000 warm-up calls.
    fn time_rhs<const N: usize, const U: usize>(
        b: divan::Bencher,
        (x, x_r): ([f64; N], [f64; U]),
        rhs: impl Fn(&[f64; N], &[f64; U]) -> [f64; N] + Sync,
    ) {
        for _ in 0..1000 {
            black_box(rhs(black_box(&x), black_box(&x_r)));
        }
        b.bench(|| rhs(black_box(&x), black_box(&x_r)));
    }

    #[divan::bench]
    fn full_vehicle(b: divan::Bencher) {
        use generated::full_vehicle::{Model4, Params};
        let m = Model4::new(Params::default()).unwrap();
        time_rhs(b, full_state(), |x, u| m.rhs(black_box(0.0), x, u));
    }

    /// The same right-hand side written by hand in the Newton-Euler form
    /// with each tyre group's geometry specialised (the floor under the
    /// generated code: `benchmarks::hand_full_vehicle`).
    #[divan::bench]
    fn hand_written(b: divan::Bencher) {
        use generated::full_vehicle::{Model4, Params};
        let g = Model4::new(Params::default()).unwrap();
        let m = HandFullVehicle::new(g.params(), g.derived());
        time_rhs(b, full_state(), |x, u| m.rhs(x, u));
    }

    /// The same generated without lanes (`Builder::lanes(false)`, the
    /// values bit for bit the same: `examples/lanes-identity`).
    #[divan::bench]
    fn full_vehicle_scalar(b: divan::Bencher) {
        use lanes_identity::scalar::{Model4, Params};
        let m = Model4::new(Params::default()).unwrap();
        time_rhs(b, full_state(), |x, u| m.rhs(black_box(0.0), x, u));
    }

    /// The hand-written form with both bogies side by side on two lanes.
    #[divan::bench]
    fn paired_hand_written(b: divan::Bencher) {
        use generated::full_vehicle::{Model4, Params};
        let g = Model4::new(Params::default()).unwrap();
        let m = PairedHandFullVehicle::new(g.params(), g.derived());
        time_rhs(b, full_state(), |x, u| m.rhs(x, u));
    }

    /// The Newton-Euler form tyre by tyre and element by element, without
    /// the group algebra.
    #[divan::bench]
    fn direct(b: divan::Bencher) {
        use generated::full_vehicle::{Model4, Params};
        let g = Model4::new(Params::default()).unwrap();
        let m = DirectFullVehicle::new(g.params(), g.derived());
        time_rhs(b, full_state(), |x, u| m.rhs(x, u));
    }

    /// The paper spec's model 4 (the baseline).
    #[divan::bench]
    fn paper(b: divan::Bencher) {
        use generated::paper::{Model4, Params};
        let m = Model4::new(Params::default()).unwrap();
        time_rhs(b, benchmarks::fixed_state(), |x, u| {
            m.rhs(black_box(0.0), x, u)
        });
    }
}

mod locus_1000_speeds {
    use super::*;

    /// Matrices from the generated `Matrices::new`, eigen-analysis and
    /// tracking at each speed.
    #[divan::bench(sample_count = 10)]
    fn full_vehicle(b: divan::Bencher) {
        let speeds = speeds();
        b.bench(|| full_locus(black_box(&speeds)));
    }

    /// The same for the paper spec (the baseline).
    #[divan::bench]
    fn paper(b: divan::Bencher) {
        let speeds = speeds();
        b.bench(|| paper_locus(black_box(&speeds)));
    }

    /// What `monorail locus full_vehicle` computes after loading: the
    /// session's compiled matrices, the speeds over the cores, tracking,
    /// naming and the `Vx -> infinity` limit.
    #[divan::bench(sample_count = 10)]
    fn full_vehicle_as_monorail_locus(b: divan::Bencher) {
        let s = monorail::session::Session::open(Some("full_vehicle"), &[]).unwrap();
        let speeds = speeds();
        b.bench(|| {
            monorail::analysis::locus_analysis(&s, black_box(&speeds))
                .unwrap()
                .tracks
                .len()
        });
    }
}
