//! Scaling with the tyre count: synthetic straddle specs with 6 to 96 tyres
//! (`benchmarks::synthetic`): generation (parse, derive, emit, format all
//! four models), the emitted code size, and the right-hand side of model 4
//! evaluated by the tape (the synthetic specs' generated code is not
//! compiled).

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use benchmarks::synthetic::{spec_text, TYRE_COUNTS};
use benchmarks::{code_size, fixed_state, generate};
use divan::black_box;
use runtime::{Model, TyreOutput};

fn text(tyres: usize) -> String {
    spec_text(tyres / 6)
}

fn main() {
    println!("tyres | lines | lets | lines/tyre | lets/tyre");
    for tyres in TYRE_COUNTS {
        let source = generate(&format!("straddle_{tyres}.toml"), &text(tyres)).unwrap();
        let s = code_size(&source);
        println!(
            "{tyres} | {} | {} | {:.1} | {:.1}",
            s.lines,
            s.lets,
            s.lines as f64 / tyres as f64,
            s.lets as f64 / tyres as f64
        );
    }
    divan::main();
}

/// Parse + derive + emit + format all four models.
#[divan::bench(args = TYRE_COUNTS, sample_count = 10)]
fn generation(b: divan::Bencher, tyres: usize) {
    let t = text(tyres);
    b.bench(|| generate("straddle.toml", black_box(&t)).unwrap());
}

/// Parse + derive only.
#[divan::bench(args = TYRE_COUNTS, sample_count = 10)]
fn derive(b: divan::Bencher, tyres: usize) {
    let t = text(tyres);
    b.bench(|| {
        let spec = model_spec::load_str("straddle.toml", black_box(&t)).unwrap();
        generator::derive(&spec).unwrap()
    });
}

/// Model 4's right-hand side, tape evaluation.
#[divan::bench(args = TYRE_COUNTS)]
fn tape_rhs(b: divan::Bencher, tyres: usize) {
    let spec = model_spec::load_str("straddle.toml", &text(tyres)).unwrap();
    let d = generator::derive(&spec).unwrap();
    let m = generator::tape::tape_model(&d, 4).unwrap();
    let (x, _) = fixed_state();
    // The model's input `(w, wdot)`: two per tyre.
    let x_r = vec![1e-3; 2 * tyres];
    let mut out = [0.0; 6];
    b.bench_local(|| {
        m.rhs(black_box(0.0), black_box(&x), black_box(&x_r), &mut out);
        black_box(out)
    });
}

/// Model 4's tyre outputs, tape evaluation.
#[divan::bench(args = TYRE_COUNTS)]
fn tape_tyre_outputs(b: divan::Bencher, tyres: usize) {
    let spec = model_spec::load_str("straddle.toml", &text(tyres)).unwrap();
    let d = generator::derive(&spec).unwrap();
    let m = generator::tape::tape_model(&d, 4).unwrap();
    let (x, _) = fixed_state();
    // The model's input `(w, wdot)`: two per tyre.
    let x_r = vec![1e-3; 2 * tyres];
    let mut out = vec![TyreOutput::default(); tyres];
    b.bench_local(|| {
        m.tyre_outputs(black_box(0.0), black_box(&x), black_box(&x_r), &mut out);
        black_box(out[0])
    });
}
