//! Replays, in plain `cargo test`, inputs for the two fuzz targets of `fuzz/`
//! (see docs/fuzzing.md) through the same checks: the committed fuzz seeds
//! and every file of `tests/fuzz-regressions/` (`expr-*.txt` for the
//! expression parser, `spec-*.toml` for the spec loader). That folder holds
//! crashing inputs once fixed, and hand-written hostile inputs (deep
//! nesting, overflowing folds, non-ASCII text, large sums and products,
//! expansions past the budget, undefined constants).

// Test helpers outside `#[test]` functions may panic too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use generator::symbolic::{parse, Context, MAX_EXPAND_WORK};
use runtime::Model;

/// The `expression_parser` target: whatever parses prints and re-parses to
/// the same node; evaluation and LaTeX printing do not panic; an undefined
/// result is located and never evaluates to a number; expansion stays
/// within its node budget.
fn check_expression(text: &str) {
    let mut ctx = Context::new();
    let Ok(parsed) = parse(&mut ctx, text) else {
        return;
    };
    for (name, range) in &parsed.symbols {
        assert_eq!(text.get(range.clone()), Some(name.as_str()));
    }
    let printed = ctx.display(parsed.expr);
    let back = parse(&mut ctx, &printed)
        .unwrap_or_else(|e| panic!("{text:?} printed as {printed:?} does not parse: {e}"));
    assert_eq!(back.expr, parsed.expr, "{text:?} printed as {printed:?}");
    assert_eq!(
        parsed.undefined.is_some(),
        ctx.is_undefined(parsed.expr),
        "{text:?}"
    );
    if let Some((_, range)) = &parsed.undefined {
        assert!(text.get(range.clone()).is_some_and(|s| !s.is_empty()));
        assert!(ctx.eval(parsed.expr, &|_| Some(0.5)).is_err(), "{text:?}");
    }
    let _ = ctx.eval(parsed.expr, &|_| Some(0.5));
    let _ = ctx.eval(parsed.expr, &|_| Some(0.0));
    let _ = ctx.latex(parsed.expr);
    let before = ctx.len();
    let expanded = ctx.expand(parsed.expr);
    assert!(
        ctx.len() - before <= 4 * MAX_EXPAND_WORK,
        "expansion of {text:?} over budget"
    );
    assert_eq!(ctx.is_undefined(expanded), ctx.is_undefined(parsed.expr));
}

/// The `spec_loader` target: load, derive, emit, build the model-4 tape and
/// evaluate it once at the zero state. Returns whether the spec got through
/// to the evaluation.
fn check_spec(text: &str) -> bool {
    let Ok(spec) = model_spec::load_str("fuzz.toml", text) else {
        return false;
    };
    let Ok(derivation) = generator::derive(&spec) else {
        return false;
    };
    let _ = generator::emit_spec(&derivation, &generator::EmitOptions::default());
    let Ok(model) = generator::tape::tape_model(&derivation, 4) else {
        return false;
    };
    let description = model.description();
    let state = vec![0.0; description.state_len()];
    let input = vec![0.0; description.input_len()];
    let mut dstate = vec![0.0; description.state_len()];
    model.rhs(0.0, &state, &input, &mut dstate);
    let mut tyres = vec![runtime::TyreOutput::default(); description.tyres.len()];
    model.tyre_outputs(0.0, &state, &input, &mut tyres);
    true
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("entry").path())
        .filter(|p| p.is_file())
        .collect();
    out.sort();
    out
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn name_of(p: &Path) -> String {
    p.file_name()
        .and_then(|n| n.to_str())
        .unwrap_or_default()
        .to_string()
}

#[test]
fn regression_inputs_do_not_panic() {
    let dir = root().join("tests/fuzz-regressions");
    let mut expressions = 0;
    let mut specs = 0;
    for path in files(&dir) {
        let name = name_of(&path);
        let bytes = std::fs::read(&path).expect("readable");
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        if name.starts_with("expr-") {
            check_expression(text);
            expressions += 1;
        } else if name.starts_with("spec-") {
            check_spec(text);
            specs += 1;
        } else {
            panic!("{name}: name it expr-* or spec-*");
        }
    }
    assert!(expressions >= 1 && specs >= 1, "{expressions} {specs}");
}

#[test]
fn fuzz_seeds_pass_the_target_checks() {
    let seeds = root().join("../fuzz/seeds");
    for path in files(&seeds.join("expression_parser")) {
        let text = std::fs::read_to_string(&path).expect("UTF-8 seed");
        check_expression(&text);
    }
    // The shipped specs go all the way through.
    let spec_seeds = files(&seeds.join("spec_loader"));
    assert_eq!(spec_seeds.len(), 2);
    for path in spec_seeds {
        let text = std::fs::read_to_string(&path).expect("UTF-8 seed");
        assert!(check_spec(&text), "{}", path.display());
    }
}

#[test]
fn hostile_nesting_is_an_error_not_a_stack_overflow() {
    let mut ctx = Context::new();
    let deep = format!("{}x{}", "(".repeat(5000), ")".repeat(5000));
    let err = parse(&mut ctx, &deep).expect_err("too deep");
    assert!(
        err.message.contains("deep") || err.message.contains("nest"),
        "{err}"
    );
}
