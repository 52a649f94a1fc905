//! Generation of the paper spec: parse, derive, emit and format all four
//! models from the embedded spec text, and each stage alone.

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use benchmarks::{code_size, generate, paper_text};
use divan::black_box;

fn main() {
    let text = paper_text().unwrap();
    let source = generate("paper.toml", text).expect("the paper spec generates");
    let size = code_size(&source);
    println!(
        "paper spec: {} lines, {} `let` bindings emitted",
        size.lines, size.lets
    );
    divan::main();
}

/// Parse + derive + emit + format, all four models.
#[divan::bench]
fn paper_all_stages() -> String {
    generate("paper.toml", black_box(paper_text().unwrap())).unwrap()
}

mod stages {
    use super::*;

    #[divan::bench]
    fn parse() -> model_spec::LoadedSpec {
        model_spec::load_str("paper.toml", black_box(paper_text().unwrap())).unwrap()
    }

    #[divan::bench]
    fn derive(b: divan::Bencher) {
        let spec = model_spec::load_str("paper.toml", paper_text().unwrap()).unwrap();
        b.bench(|| generator::derive(black_box(&spec)).unwrap());
    }

    /// Emit and format (`prettyplease`) the four models.
    #[divan::bench]
    fn emit_and_format(b: divan::Bencher) {
        let spec = model_spec::load_str("paper.toml", paper_text().unwrap()).unwrap();
        let d = generator::derive(&spec).unwrap();
        let options = generator::EmitOptions::default();
        b.bench(|| generator::emit_spec(black_box(&d), &options).unwrap());
    }

    /// Building the runtime tape of model 4 from a derivation.
    #[divan::bench]
    fn tape_model_4(b: divan::Bencher) {
        let d = benchmarks::paper_derivation().unwrap();
        b.bench(|| generator::tape::tape_model(black_box(&d), 4).unwrap());
    }
}

/// A changed parameter (the speed of a sweep, a `--set`): derive again with
/// the spec changed, against the compiled spec, which only runs tapes.
mod changed_parameter {
    use super::*;
    use generator::compiled::CompiledSpec;

    fn spec_at(speed: f64) -> model_spec::LoadedSpec {
        let mut spec = model_spec::load_str("paper.toml", paper_text().unwrap()).unwrap();
        spec.set_parameter("Vx", speed).unwrap();
        spec
    }

    /// Derive again and build model 4's tape (what `simulate --speed` does
    /// without a compiled spec).
    #[divan::bench]
    fn rederive_and_tape_model_4(b: divan::Bencher) {
        let spec = spec_at(25.0);
        b.bench(|| {
            let d = generator::derive(black_box(&spec)).unwrap();
            generator::tape::tape_model(&d, 4).unwrap()
        });
    }

    /// The compiled spec's model 4 at the new speed.
    #[divan::bench]
    fn compiled_tape_model_4(b: divan::Bencher) {
        let c = CompiledSpec::new(&benchmarks::paper_derivation().unwrap()).unwrap();
        let mut params = c.parameters().to_vec();
        params[c.speed_index()] = 25.0;
        b.bench(|| c.tape_model(4, black_box(&params)).unwrap());
    }

    /// Model 1's matrices evaluated symbolically at the new speed (today's
    /// `Derivation::linear_matrices_at`).
    #[divan::bench]
    fn symbolic_matrices(b: divan::Bencher) {
        let d = benchmarks::paper_derivation().unwrap();
        b.bench(|| d.linear_matrices_at(black_box(Some(25.0))).unwrap());
    }

    /// The compiled spec's matrices at the new speed (checks included).
    #[divan::bench]
    fn compiled_matrices(b: divan::Bencher) {
        let c = CompiledSpec::new(&benchmarks::paper_derivation().unwrap()).unwrap();
        let mut params = c.parameters().to_vec();
        params[c.speed_index()] = 25.0;
        b.bench(|| c.linear_matrices(black_box(&params)).unwrap());
    }

    /// Compiling the spec once (all four models and the parameter tape).
    #[divan::bench]
    fn compile(b: divan::Bencher) {
        let d = benchmarks::paper_derivation().unwrap();
        b.bench(|| CompiledSpec::new(black_box(&d)).unwrap());
    }
}
