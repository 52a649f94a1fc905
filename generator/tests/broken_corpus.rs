//! A corpus of broken inputs, one file each in `tests/broken/`: vehicle specs
//! (`*.toml`, each the valid `tests/fixtures/mini.toml` broken in one place)
//! and guideway profiles (`*.csv`). Every file must be rejected with a
//! diagnostic, never a panic, and the rendered diagnostic (file, line,
//! column, message, hint) is kept as a reviewed insta snapshot named after
//! the file.
//!
//! A profile whose first line is `# speed: V` is parsed at forward speed `V`
//! (20 m/s otherwise).

// Test helpers outside `#[test]` functions may panic too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

const INPUTS: [&str; 3] = ["y_r", "z_r", "theta_r"];

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/broken")
}

fn corpus() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(corpus_dir())
        .expect("tests/broken exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("toml" | "csv")))
        .collect();
    files.sort();
    files
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .and_then(|n| n.to_str())
        .expect("UTF-8 file name")
        .to_string()
}

/// The rendered diagnostic of a broken spec, after checking that it names
/// this file and a line and column inside it.
fn spec_diagnostic(name: &str, text: &str) -> String {
    let err = match model_spec::load_str(name, text) {
        Err(e) => e,
        Ok(spec) => match generator::derive(&spec) {
            Err(e) => e,
            Ok(_) => panic!("{name}: the broken spec was accepted"),
        },
    };
    let location = err
        .location()
        .unwrap_or_else(|| panic!("{name}: the diagnostic has no location: {err}"));
    assert_eq!(location.file, name);
    let lines = text.lines().count().max(1);
    assert!(
        (1..=lines + 1).contains(&location.line) && location.column >= 1,
        "{name}: location {}:{} outside the file",
        location.line,
        location.column
    );
    assert!(!err.message().is_empty(), "{name}: empty message");
    let rendered = err.render(false);
    assert!(
        rendered.contains(&format!("{name}:{}:{}", location.line, location.column)),
        "{name}: {rendered}"
    );
    assert!(!rendered.contains('\u{1b}'), "{name}: colour codes");
    rendered
}

fn profile_diagnostic(name: &str, text: &str) -> String {
    let speed = text
        .lines()
        .next()
        .and_then(|l| l.strip_prefix("# speed:"))
        .map(|v| v.trim().parse::<f64>().expect("a numeric speed"))
        .unwrap_or(20.0);
    let inputs: Vec<String> = INPUTS.iter().map(|s| s.to_string()).collect();
    match runtime::input::Profile::parse(text, name, &inputs, speed) {
        Ok(_) => panic!("{name}: the broken profile was accepted"),
        Err(e) => {
            assert_eq!(e.file, name);
            assert!(e.line >= 1, "{name}: no line in {e}");
            e.to_string()
        }
    }
}

#[test]
fn the_unbroken_spec_is_valid() {
    // Each broken spec differs from this one in one place, so its error is
    // due to that edit.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mini.toml");
    let text = std::fs::read_to_string(path).expect("mini.toml");
    let spec = model_spec::load_str("mini.toml", &text).expect("mini loads");
    let d = generator::derive(&spec).expect("mini derives");
    generator::tape::tape_model(&d, 4).expect("mini compiles to a tape");
}

#[test]
fn every_broken_file_is_rejected_with_a_reviewed_diagnostic() {
    let files = corpus();
    let specs = files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .count();
    assert!(specs >= 30, "only {specs} broken specs");
    assert!(files.len() - specs >= 8, "too few broken profiles");
    for path in &files {
        let name = file_name(path);
        let stem = name.rsplit_once('.').map_or(name.as_str(), |(s, _)| s);
        let text = std::fs::read_to_string(path).expect("readable UTF-8");
        let rendered = if name.ends_with(".toml") {
            spec_diagnostic(&name, &text)
        } else {
            profile_diagnostic(&name, &text)
        };
        insta::assert_snapshot!(stem, rendered);
    }
}

#[test]
fn the_reserved_function_names_are_the_parsers_functions() {
    // The loader refuses symbols named like these; a function the parser
    // knows but the loader does not would again be accepted where declared
    // and fail at every use.
    let parser: Vec<&str> = generator::symbolic::Func::ALL
        .iter()
        .map(|f| f.name())
        .collect();
    assert_eq!(parser, model_spec::FUNCTION_NAMES);
}
