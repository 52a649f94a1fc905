//! The implicit integrator on a stiff vehicle (issue 23): the full vehicle
//! with its air springs laterally nearly rigid and overdamped (`--set
//! ksy=1e10 --set csy=1e8`: stiff), and nearly rigid with the shipped
//! damping (`--set ksy=1e10`: a ringing 340 Hz joint mode), a 1 s lateral
//! step of model 4 at 20 m/s, `rtol = 1e-8`, `atol = 1e-10` (the command
//! line's defaults), on the session's tape as `monorail simulate` runs it
//! (the session opened once, outside the timings). Printed before the
//! timings: each method's steps, rejected steps, right-hand sides,
//! Jacobians and LU factorisations, and its error against a converged
//! DOP853 reference (rtol 1e-12); the ratios of the same run.
//!
//! The SciPy peer (`benches/peer/radau_scipy.py`) integrates a linear
//! system: the stiff model's Jacobian `A` at rest and the constant forcing
//! `c = f(x_0, u_step)` after the step, `x' = A x + c` for 0.9 s, which this
//! benchmark writes (for the stiff case) to `target/peer/stiff_linear.csv` and also integrates
//! itself with Radau IIA given the exact Jacobian `A` (a `Linear` model), so
//! the two implementations are compared on the same equations.

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use divan::black_box;
use monorail::commands::simulate::{resolve_input, simulate_session, SimulateArgs};
use monorail::session::Session;
use runtime::input::{GuidewayInput, Steps};
use runtime::integrate::{integrate, Dopri5Options, IntegrationStats, Method};
use runtime::simulate::SimulationResult;
use runtime::{Model, ModelDescription, TapeModel, TyreOutput};
use std::ops::ControlFlow;

/// The stiff case (the test fixture of tests/implicit.rs).
const STIFF: [&str; 2] = ["ksy=1e10", "csy=1e8"];
/// The ringing case: stiff springs, light damping.
const RINGING: [&str; 1] = ["ksy=1e10"];
const METHODS: [Method; 4] = [Method::Dopri5, Method::Dop853, Method::Radau5, Method::Auto];

fn args(method: Method, rtol: f64, atol: f64) -> SimulateArgs {
    SimulateArgs {
        model: 4,
        t_end: 1.0,
        rtol,
        atol,
        method,
        ..SimulateArgs::default()
    }
}

fn session(overrides: &[&str]) -> Session {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Session::open(Some("full_vehicle"), &overrides).unwrap()
}

fn simulate(s: &Session, method: Method) -> SimulationResult {
    simulate_session(s, &args(method, 1e-8, 1e-10)).unwrap()
}

/// Largest difference of the coordinates over the 1 ms output grid.
fn coordinate_error(r: &SimulationResult, reference: &SimulationResult) -> f64 {
    let n = r.description.coordinates.len();
    r.states
        .iter()
        .zip(&reference.states)
        .flat_map(|(a, b)| a[n..].iter().zip(&b[n..]).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max)
}

/// `x' = A x + c` with its exact Jacobian `A` (row-major), the state laid
/// out as the vehicle's.
struct Linear {
    description: ModelDescription,
    a: Vec<f64>,
    c: Vec<f64>,
}

impl Model for Linear {
    fn description(&self) -> ModelDescription {
        self.description.clone()
    }
    fn rhs(&self, _t: f64, x: &[f64], _u: &[f64], dx: &mut [f64]) {
        let n = x.len();
        for (i, d) in dx.iter_mut().enumerate() {
            let row = &self.a[i * n..(i + 1) * n];
            *d = self.c[i] + row.iter().zip(x).map(|(a, x)| a * x).sum::<f64>();
        }
    }
    fn tyre_outputs(&self, _: f64, _: &[f64], _: &[f64], _: &mut [TyreOutput]) {}
    fn jacobian(&self, _t: f64, _x: &[f64], _u: &[f64], jac: &mut [f64]) -> bool {
        jac.copy_from_slice(&self.a);
        true
    }
}

/// The stiff model's tape and the linear system about rest after the step
/// (the Jacobian by central differences of the tape, step 1e-7 of each
/// state's scale).
fn linearised() -> Linear {
    let session = session(&STIFF);
    let params = session.params_at_speed(20.0).unwrap();
    let model: TapeModel = session.compiled.tape_model(4, &params).unwrap();
    let description = model.description();
    let input = resolve_input(&session, "lateral-step", &description, 20.0).unwrap();
    let mut u = vec![0.0; description.input_len()];
    input.value(0.5, &mut u);
    let n = description.state_len();
    let x0 = vec![0.0; n];
    let mut c = vec![0.0; n];
    model.rhs(0.5, &x0, &u, &mut c);
    let mut a = vec![0.0; n * n];
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        let h = 1e-7;
        let mut x = x0.clone();
        x[j] = h;
        model.rhs(0.5, &x, &u, &mut fp);
        x[j] = -h;
        model.rhs(0.5, &x, &u, &mut fm);
        for i in 0..n {
            a[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    Linear { description, a, c }
}

/// Writes `A` and `c` for the SciPy peer: a header `n`, then `n` rows of
/// `A` and one row of `c`.
fn export(linear: &Linear) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/peer");
    let n = linear.c.len();
    let mut csv = format!("{n}\n");
    for row in linear.a.chunks_exact(n).chain([linear.c.as_slice()]) {
        let line: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
        csv.push_str(&line.join(","));
        csv.push('\n');
    }
    if std::fs::create_dir_all(&dir).is_err()
        || std::fs::write(dir.join("stiff_linear.csv"), csv).is_err()
    {
        println!("(could not write target/peer/stiff_linear.csv)");
    }
}

fn integrate_linear(linear: &Linear, method: Method) -> (IntegrationStats, Vec<f64>) {
    let options = Dopri5Options {
        method,
        rtol: 1e-8,
        atol: 1e-10,
        ..Dopri5Options::default()
    };
    let x0 = vec![0.0; linear.c.len()];
    let mut end = x0.clone();
    let stats = integrate(linear, &Steps(vec![]), &x0, 0.0, 0.9, &options, &mut |s| {
        end.copy_from_slice(s.y_end());
        ControlFlow::Continue(())
    })
    .unwrap();
    (stats, end)
}

fn table(name: &str, overrides: &[&str]) {
    let s = session(overrides);
    let reference = simulate_session(&s, &args(Method::Dop853, 1e-12, 1e-14)).unwrap();
    println!(
        "{name}: full vehicle ({}), model 4, 1 s lateral step, rtol 1e-8, atol 1e-10; error: coordinates against DOP853 at rtol 1e-12 ({} rhs)",
        overrides.join(", "),
        reference.stats.rhs_calls
    );
    println!("| method | steps | rejected | rhs | Jacobians | LUs | error (m, rad) |");
    let mut rhs = Vec::new();
    for method in METHODS {
        let r = simulate(&s, method);
        println!(
            "| {} | {} | {} | {} | {} | {} | {:.2e} |{}",
            method.name(),
            r.stats.accepted_steps,
            r.stats.rejected_steps,
            r.stats.rhs_calls,
            r.stats.jacobian_evaluations,
            r.stats.lu_decompositions,
            coordinate_error(&r, &reference),
            r.stats
                .stiff_from
                .map(|t| format!(" switched at {t:.4} s"))
                .unwrap_or_default()
        );
        rhs.push(r.stats.rhs_calls);
    }
    println!(
        "rhs ratio dopri5 / radau5 = {:.1}, dopri5 / auto = {:.1}",
        rhs[0] as f64 / rhs[2] as f64,
        rhs[0] as f64 / rhs[3] as f64
    );
}

fn report() {
    table("stiff", &STIFF);
    table("ringing", &RINGING);
    let linear = linearised();
    export(&linear);
    for method in [Method::Dopri5, Method::Radau5] {
        let (stats, end) = integrate_linear(&linear, method);
        println!(
            "linearised, {} (exact Jacobian for radau5): {stats:?}",
            method.name()
        );
        if method == Method::Radau5 {
            // For the peer: this run's work and end state.
            let line: Vec<String> = end.iter().map(|v| format!("{v:e}")).collect();
            let text = format!(
                "steps,rejected,rhs,jacobians,lus\n{},{},{},{},{}\n{}\n",
                stats.accepted_steps,
                stats.rejected_steps,
                stats.rhs_calls,
                stats.jacobian_evaluations,
                stats.lu_decompositions,
                line.join(",")
            );
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../target/peer/stiff_linear_rust.csv");
            if std::fs::write(path, text).is_err() {
                println!("(could not write target/peer/stiff_linear_rust.csv)");
            }
        }
    }
}

fn main() {
    report();
    divan::main();
}

mod stiff_full_vehicle_1s {
    use super::*;

    /// Each method on the stiff vehicle, as `monorail simulate` runs it
    /// after opening the session (outputs and summaries included).
    #[divan::bench(args = ["dopri5", "dop853", "radau5", "auto"], sample_count = 5)]
    fn stiff(b: divan::Bencher, method: &str) {
        let method: Method = method.parse().unwrap();
        let s = session(&STIFF);
        b.bench_local(|| simulate(&s, black_box(method)));
    }

    /// DOPRI5 and Radau IIA on the ringing vehicle.
    #[divan::bench(args = ["dopri5", "radau5"], sample_count = 5)]
    fn ringing(b: divan::Bencher, method: &str) {
        let method: Method = method.parse().unwrap();
        let s = session(&RINGING);
        b.bench_local(|| simulate(&s, black_box(method)));
    }

    /// The linearised system, integration only, Radau IIA with the exact
    /// Jacobian: the same equations as the SciPy peer.
    #[divan::bench(sample_count = 20)]
    fn linear_radau5(b: divan::Bencher) {
        let linear = linearised();
        b.bench_local(|| integrate_linear(black_box(&linear), Method::Radau5));
    }

    /// The linearised system with DOPRI5.
    #[divan::bench(sample_count = 5)]
    fn linear_dopri5(b: divan::Bencher) {
        let linear = linearised();
        b.bench_local(|| integrate_linear(black_box(&linear), Method::Dopri5));
    }
}
