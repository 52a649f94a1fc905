//! The paper's 2 s lateral step of model 4 (`runtime::input::lateral_step`)
//! with the adaptive driver at `rtol = 1e-9` (output step 1 ms, summaries
//! on the dense output), with the generated code, the tape and the
//! hand-written model; both Dormand-Prince pairs; the previous driver's
//! work (a fixed 0.1 ms summary grid) as the baseline of the same run; and
//! the accuracy-versus-work table (printed before the timings: error of the
//! coordinates over the output grid against a converged DOP853 reference,
//! which is also written to `target/peer/rust_reference.csv` for the SciPy
//! peer `benches/peer/lateral_step.py`).

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use benchmarks::Implementations;
use divan::black_box;
use runtime::input::{lateral_step, GuidewayInput, Step, ThroughTyres};
use runtime::integrate::{dopri5_streaming, integrate, Dopri5Options, Method};
use runtime::simulate::{equilibrium_state, simulate, SimulationOptions, SimulationResult};
use runtime::{Model, TyreOutput};

/// Built per benchmark, outside the timed loop (the tape model holds a
/// `RefCell` and cannot live in a `static`).
fn imps() -> Implementations {
    Implementations::new().expect("model 4 builds")
}

fn options() -> SimulationOptions {
    SimulationOptions {
        t_end: 2.0,
        output_step: 1e-3,
        rtol: 1e-9,
        ..SimulationOptions::default()
    }
}

/// The paper's lateral step reaching the tyres through the paper spec's
/// section gain (the model's inputs are the tyres').
fn paper_step(model: &dyn Model) -> ThroughTyres<Step> {
    let step = lateral_step(&model.description().coordinates).expect("the spec moves along y");
    let gain = generated::paper::Matrices::new(&generated::paper::Params::default())
        .expect("the matrices evaluate")
        .section_gain
        .map(|row| row.to_vec());
    ThroughTyres::new(step, &gain).expect("the gain is rectangular")
}

fn run_with(model: &dyn Model, method: Method) -> SimulationResult {
    let input = paper_step(model);
    let x0 = equilibrium_state(model);
    let options = SimulationOptions {
        method,
        ..options()
    };
    simulate(model, &input, &x0, &options).expect("the lateral step simulates")
}

fn run(model: &dyn Model) -> SimulationResult {
    run_with(model, SimulationOptions::default().method)
}

/// Tolerances of the accuracy-versus-work table (`atol = rtol / 10`).
const TOLERANCES: [f64; 6] = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11];

fn at_tolerance(model: &dyn Model, method: Method, rtol: f64) -> SimulationResult {
    let input = paper_step(model);
    let x0 = equilibrium_state(model);
    let options = SimulationOptions {
        method,
        rtol,
        atol: rtol / 10.0,
        ..options()
    };
    simulate(model, &input, &x0, &options).expect("the lateral step simulates")
}

/// Largest difference of the coordinates over the output grid.
fn coordinate_error(r: &SimulationResult, reference: &SimulationResult) -> f64 {
    let n = r.description.coordinates.len();
    r.states
        .iter()
        .zip(&reference.states)
        .flat_map(|(a, b)| a[n..].iter().zip(&b[n..]).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max)
}

fn accuracy_table(model: &dyn Model) {
    let reference = at_tolerance(model, Method::Dop853, 1e-13);
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/peer");
    if std::fs::create_dir_all(&dir).is_ok() {
        let mut csv = String::from("t,y,z,theta\n");
        for (t, x) in reference.times.iter().zip(&reference.states) {
            csv.push_str(&format!("{t:e},{:e},{:e},{:e}\n", x[3], x[4], x[5]));
        }
        if let Err(e) = std::fs::write(dir.join("rust_reference.csv"), csv) {
            println!("(could not write the reference: {e})");
        }
    }
    println!(
        "accuracy versus work (coordinates, max over the 1 ms grid, against DOP853 at rtol 1e-13):"
    );
    println!("| rtol | DOPRI5 error | DOPRI5 rhs | DOP853 error | DOP853 rhs |");
    for rtol in TOLERANCES {
        let a = at_tolerance(model, Method::Dopri5, rtol);
        let b = at_tolerance(model, Method::Dop853, rtol);
        println!(
            "| {rtol:.0e} | {:.2e} | {} | {:.2e} | {} |",
            coordinate_error(&a, &reference),
            a.stats.rhs_calls,
            coordinate_error(&b, &reference),
            b.stats.rhs_calls
        );
    }
    // The summaries at the benchmark's tolerance against the reference's.
    for method in [Method::Dopri5, Method::Dop853] {
        let r = at_tolerance(model, method, 1e-9);
        let worst = r
            .summary
            .iter()
            .zip(&reference.summary)
            .map(|(a, b)| {
                let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1.0);
                rel(a.max_radial_force, b.max_radial_force)
                    .max(rel(a.min_radial_force, b.min_radial_force))
                    .max(rel(a.max_abs_lateral_force, b.max_abs_lateral_force))
            })
            .fold(0.0, f64::max);
        println!(
            "summaries at rtol 1e-9, {}: largest relative difference to the reference's {worst:.1e}",
            method.name()
        );
    }
    // The previous driver's 0.1 ms grid at the same tolerance.
    let (_, grid) = grid_driver(model);
    let worst = grid
        .chunks_exact(3)
        .zip(&reference.summary)
        .map(|(g, b)| {
            let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1.0);
            rel(g[0], b.max_radial_force)
                .max(rel(-g[1], b.min_radial_force))
                .max(rel(g[2], b.max_abs_lateral_force))
        })
        .fold(0.0, f64::max);
    println!(
        "summaries at rtol 1e-9 on the previous 0.1 ms grid: largest relative difference to the reference's {worst:.1e}"
    );
}

/// The previous driver's work: the same integration sampled on the fixed
/// 0.1 ms summary grid merged with the 1 ms output grid, a tyre-output
/// evaluation and a summary update at every instant (as `simulate` did
/// before the summaries moved to the dense output).
fn grid_driver(model: &dyn Model) -> (usize, Vec<f64>) {
    let input = paper_step(model);
    let x0 = equilibrium_state(model);
    let o = Dopri5Options {
        rtol: 1e-9,
        atol: 1e-10,
        ..Dopri5Options::default()
    };
    let n_tyres = model.description().tyres.len();
    let mut out = vec![TyreOutput::default(); n_tyres];
    let mut u = vec![0.0; model.description().input_len()];
    let mut best = vec![f64::NEG_INFINITY; 3 * n_tyres];
    let mut states = Vec::new();
    let mut tyres = Vec::new();
    let mut times = (0..=20_000).map(|i| 2.0 * (i as f64 / 20_000.0));
    let mut i = 0usize;
    dopri5_streaming(model, &input, &x0, 0.0, &mut times, 2.0, &o, &mut |t, x| {
        input.value(t, &mut u);
        model.tyre_outputs(t, x, &u, &mut out);
        for (b, o) in best.chunks_exact_mut(3).zip(&out) {
            b[0] = b[0].max(o.radial_force);
            b[1] = b[1].max(-o.radial_force);
            b[2] = b[2].max(o.lateral_force.abs());
        }
        if i.is_multiple_of(10) {
            states.push(x.to_vec());
            tyres.push(out.clone());
        }
        i += 1;
        std::ops::ControlFlow::Continue(())
    })
    .expect("the lateral step simulates");
    (states.len() + tyres.len(), best)
}

fn main() {
    let imps = &imps();
    accuracy_table(&imps.generated);
    let o = options();
    println!(
        "lateral step, model 4, t_end {} s, rtol {:e}, atol {:e}, output step {} s, summary step {} s",
        o.t_end, o.rtol, o.atol, o.output_step, o.summary_step
    );
    let models: [(&str, &dyn Model); 3] = [
        ("generated", &imps.generated),
        ("tape", &imps.tape),
        ("hand_written", &imps.hand),
    ];
    for (name, m) in models {
        for method in [Method::Dopri5, Method::Dop853] {
            let r = run_with(m, method);
            println!(
                "{name} {}: {} rhs calls, {} output samples, {:?}",
                method.name(),
                r.stats.rhs_calls,
                r.times.len(),
                r.stats
            );
        }
    }
    divan::main();
}

mod lateral_step_2s {
    use super::*;

    #[divan::bench]
    fn generated(b: divan::Bencher) {
        let imps = imps();
        b.bench_local(|| run(black_box(&imps.generated)));
    }

    #[divan::bench]
    fn tape(b: divan::Bencher) {
        let imps = imps();
        b.bench_local(|| run(black_box(&imps.tape)));
    }

    #[divan::bench]
    fn hand_written(b: divan::Bencher) {
        let imps = imps();
        b.bench_local(|| run(black_box(&imps.hand)));
    }

    /// Both pairs on the generated model.
    #[divan::bench(args = ["dopri5", "dop853"])]
    fn generated_by_method(b: divan::Bencher, method: &str) {
        let imps = imps();
        let method: Method = method.parse().unwrap();
        b.bench_local(|| run_with(black_box(&imps.generated), method));
    }

    /// DOP853 with only the first and last output samples stored: what the
    /// 2001 stored output samples cost, by difference.
    #[divan::bench]
    fn dop853_without_outputs(b: divan::Bencher) {
        let imps = imps();
        let model = &imps.generated;
        let input = paper_step(model);
        let x0 = equilibrium_state(model);
        let o = SimulationOptions {
            method: Method::Dop853,
            output_step: 2.0,
            ..options()
        };
        b.bench_local(|| simulate(black_box(model), &input, &x0, &o).unwrap());
    }

    /// Baseline: the previous driver's fixed 0.1 ms summary grid (DOPRI5).
    #[divan::bench]
    fn grid_summaries_baseline(b: divan::Bencher) {
        let imps = imps();
        b.bench_local(|| grid_driver(black_box(&imps.generated)));
    }

    /// The generated model at the tolerances of the accuracy table.
    #[divan::bench(args = TOLERANCES)]
    fn dopri5_at(b: divan::Bencher, rtol: f64) {
        let imps = imps();
        b.bench_local(|| at_tolerance(black_box(&imps.generated), Method::Dopri5, rtol));
    }

    /// The generated model at the tolerances of the accuracy table.
    #[divan::bench(args = TOLERANCES)]
    fn dop853_at(b: divan::Bencher, rtol: f64) {
        let imps = imps();
        b.bench_local(|| at_tolerance(black_box(&imps.generated), Method::Dop853, rtol));
    }

    /// The integration alone (no outputs, no summaries): what the driver
    /// adds on top of it.
    #[divan::bench(args = ["dopri5", "dop853"])]
    fn integration_only(b: divan::Bencher, method: &str) {
        let imps = imps();
        let model = &imps.generated;
        let method: Method = method.parse().unwrap();
        let input = paper_step(model);
        let x0 = equilibrium_state(model);
        let o = Dopri5Options {
            method,
            rtol: options().rtol,
            atol: options().atol,
            ..Dopri5Options::default()
        };
        b.bench_local(|| {
            integrate(black_box(model), &input, &x0, 0.0, 2.0, &o, &mut |s| {
                black_box(s.t_end());
                std::ops::ControlFlow::Continue(())
            })
            .unwrap()
        });
    }
}
