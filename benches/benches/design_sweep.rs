//! The Rust side of the Python package's timings and the design-study sweep
//! (issue 13): one `simulate` call on a loaded session as the package makes
//! it (`simulate_session`, model 4, lateral step, 2 s), the baseline of the
//! Python call's overhead; and a 16-point `monorail sweep` plan (simulation
//! and modes at each point) serially and on two threads, for the throughput
//! of the cores against serial.

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use divan::black_box;
use monorail::commands::simulate::{simulate_session, SimulateArgs};
use monorail::session::Session;
use monorail::sweep::{parse_toml_plan, run, Plan};
use std::sync::OnceLock;

fn session() -> &'static Session {
    static S: OnceLock<Session> = OnceLock::new();
    S.get_or_init(|| Session::open(Some("paper"), &[]).expect("the paper spec loads"))
}

/// 16 points: four guide-tyre stiffnesses by four speeds, each a 1 s
/// model-4 lateral step and the modes.
fn plan() -> &'static Plan {
    static P: OnceLock<Plan> = OnceLock::new();
    P.get_or_init(|| {
        parse_toml_plan(
            "[grid]\nkq = [1.0e6, 1.2e6, 1.4e6, 1.6e6]\nVx = [10, 15, 20, 25]\n\
             [simulate]\nmodel = 4\nt_end = 1.0\n[linear]\n",
            "bench.toml",
        )
        .expect("the bench plan parses")
    })
}

fn main() {
    divan::main();
}

/// `Vehicle.simulate(4, "lateral-step", 20, 2)` without Python: the call the
/// package makes with the interpreter lock released.
#[divan::bench]
fn simulate_call() -> usize {
    let args = SimulateArgs::default();
    simulate_session(session(), black_box(&args))
        .unwrap()
        .times
        .len()
}

/// The 16-point plan on one thread and on two.
#[divan::bench(args = [1, 2])]
fn sweep_16_points(jobs: usize) -> usize {
    run(session(), plan(), Some(jobs)).unwrap().len()
}
