//! What a command costs when it changes a parameter: `monorail linear` and
//! `monorail simulate` on the paper spec as the command line runs them (load,
//! derive and compile once in a `Session`, then evaluate), plain and with
//! `--set` overrides; and the same analysis at another speed on a session
//! already loaded, which costs no derivation at all.

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use divan::black_box;
use monorail::analysis::{modal_analysis, run_model};
use monorail::session::Session;
use runtime::input::lateral_step;
use runtime::simulate::SimulationOptions;

const OVERRIDES: [&str; 2] = ["Vx=25", "kp=1.3e6"];

fn overrides() -> Vec<String> {
    OVERRIDES.iter().map(|s| s.to_string()).collect()
}

fn options() -> SimulationOptions {
    SimulationOptions {
        t_end: 2.0,
        output_step: 1e-3,
        rtol: 1e-9,
        ..SimulationOptions::default()
    }
}

fn simulate(s: &Session, speed: f64) -> usize {
    let step = lateral_step(&s.coordinates()).expect("the paper spec moves along y");
    let input = s
        .through_tyres(step, speed)
        .expect("the section gain evaluates");
    let result = run_model(s, 4, speed, &input, &options()).expect("the lateral step simulates");
    result.times.len()
}

fn main() {
    divan::main();
}

/// `monorail linear paper --speed 20` and the same with `--set`.
mod linear_command {
    use super::*;

    #[divan::bench]
    fn plain() -> usize {
        let s = Session::open(Some("paper"), &[]).unwrap();
        modal_analysis(&s, black_box(20.0)).unwrap().modes.len()
    }

    #[divan::bench]
    fn with_set() -> usize {
        let s = Session::open(Some("paper"), &overrides()).unwrap();
        modal_analysis(&s, black_box(25.0)).unwrap().modes.len()
    }

    /// Another speed on a loaded session: no derivation, no compilation.
    #[divan::bench]
    fn other_speed_on_a_loaded_session(b: divan::Bencher) {
        let s = Session::open(Some("paper"), &[]).unwrap();
        b.bench(|| modal_analysis(&s, black_box(25.0)).unwrap().modes.len());
    }
}

/// `monorail simulate paper --model 4 --input lateral-step --t-end 2` and
/// the same with `--set`.
mod simulate_command {
    use super::*;

    #[divan::bench(sample_count = 20)]
    fn plain() -> usize {
        let s = Session::open(Some("paper"), &[]).unwrap();
        simulate(&s, black_box(20.0))
    }

    #[divan::bench(sample_count = 20)]
    fn with_set() -> usize {
        let s = Session::open(Some("paper"), &overrides()).unwrap();
        simulate(&s, black_box(25.0))
    }

    /// Another speed on a loaded session: the tapes are evaluated at a new
    /// parameter vector.
    #[divan::bench(sample_count = 20)]
    fn other_speed_on_a_loaded_session(b: divan::Bencher) {
        let s = Session::open(Some("paper"), &[]).unwrap();
        b.bench(|| simulate(&s, black_box(25.0)));
    }
}
