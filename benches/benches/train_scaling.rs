//! Scaling with the size of the vehicle (issue 21): trains of 1 to 12
//! full-vehicle cars written out body by body (`benchmarks::train`, 3 to 36
//! bodies, 20 to 240 tyres): generation of all four models (parse, derive,
//! emit, format), derivation alone, and the compiled spec with model 1's
//! matrices. `main` first prints one timed generation per train, its ratio
//! to the single car and the fitted growth exponent; the plot in
//! BENCHMARKS.md comes from `cargo run --release -p benchmarks --example
//! train_scaling_plot`.

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use benchmarks::train::{train_text, CAR_COUNTS};
use benchmarks::{code_size, generate};
use divan::black_box;

fn main() {
    let rows = benchmarks::train::time_generation(&CAR_COUNTS, 1).unwrap();
    println!("cars | bodies | lines | generation, processor (s) | ratio to 1 car");
    for r in &rows {
        println!(
            "{} | {} | {} | {:.3} | {:.2}",
            r.cars,
            3 * r.cars,
            r.lines,
            r.seconds,
            r.seconds / rows[0].seconds
        );
    }
    println!(
        "growth exponent (least squares of log time on log bodies): {:.2}",
        benchmarks::train::growth_exponent(&rows)
    );
    divan::main();
}

/// Parse + derive + emit + format all four models.
#[divan::bench(args = CAR_COUNTS, sample_count = 3, sample_size = 1)]
fn generation(b: divan::Bencher, cars: usize) {
    let t = train_text(cars).unwrap();
    b.bench(|| {
        let source = generate("train.toml", black_box(&t)).unwrap();
        code_size(&source)
    });
}

/// Parse + derive only.
#[divan::bench(args = CAR_COUNTS, sample_count = 3, sample_size = 1)]
fn derive(b: divan::Bencher, cars: usize) {
    let t = train_text(cars).unwrap();
    b.bench(|| {
        let spec = model_spec::load_str("train.toml", black_box(&t)).unwrap();
        generator::derive(&spec).unwrap()
    });
}

/// The compiled spec (every model's tapes) and model 1's matrices at the
/// spec's parameters.
#[divan::bench(args = CAR_COUNTS, sample_count = 3, sample_size = 1)]
fn compiled_matrices(b: divan::Bencher, cars: usize) {
    let spec = benchmarks::train::load(cars).unwrap();
    let d = generator::derive(&spec).unwrap();
    b.bench(|| {
        let c = generator::compiled::CompiledSpec::new(black_box(&d)).unwrap();
        c.linear_matrices(c.parameters()).unwrap()
    });
}
