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
