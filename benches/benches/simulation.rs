//! The paper's 2 s lateral step of model 4 (`runtime::input::lateral_step`)
//! with the adaptive DOPRI5 driver at `rtol = 1e-9` (output step 1 ms,
//! summary step 0.1 ms), with the generated code, the tape and the
//! hand-written model.

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use benchmarks::Implementations;
use divan::black_box;
use runtime::input::{lateral_step, ThroughTyres};
use runtime::simulate::{equilibrium_state, simulate, SimulationOptions, SimulationResult};
use runtime::Model;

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
        summary_step: 1e-4,
        ..SimulationOptions::default()
    }
}

fn run(model: &dyn Model) -> SimulationResult {
    let step = lateral_step(&model.description().coordinates).expect("the spec moves along y");
    // The step reaches the tyres through the section gain of the paper spec.
    let gain = generated::paper::Matrices::new(&generated::paper::Params::default())
        .expect("the matrices evaluate")
        .section_gain
        .map(|row| row.to_vec());
    let input = ThroughTyres::new(step, &gain).expect("the gain is rectangular");
    let x0 = equilibrium_state(model);
    simulate(model, &input, &x0, &options()).expect("the lateral step simulates")
}

fn main() {
    let imps = &imps();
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
        let r = run(m);
        println!(
            "{name}: {} rhs calls, {} output samples, {:?}",
            r.stats.rhs_calls,
            r.times.len(),
            r.stats
        );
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
}
