//! The checked-in generated code: a snapshot of every file, and a staleness
//! test that fails (printing the command that regenerates it) when a file
//! differs from what the generator produces now.

// Test helpers outside #[test] functions may unwrap: a failure is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use monorail::commands::generate::{generate_embedded, DEFAULT_OUT, REGENERATE};
use std::path::Path;

#[test]
fn checked_in_generated_code_is_up_to_date() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut stale = Vec::new();
    for file in generate_embedded().expect("the embedded specs generate") {
        let path = root.join(DEFAULT_OUT).join(&file.file_name);
        let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
        if on_disk != file.contents {
            stale.push(path.display().to_string());
        }
    }
    assert!(
        stale.is_empty(),
        "stale generated files: {}\nregenerate them with `{REGENERATE}` and review the diff",
        stale.join(", ")
    );
}

#[test]
fn snapshot_of_every_generated_file() {
    for file in generate_embedded().expect("the embedded specs generate") {
        insta::assert_snapshot!(format!("generated_{}", file.file_name), file.contents);
    }
}

#[test]
fn generation_is_byte_identical_across_runs() {
    let first = generate_embedded().expect("generates");
    let second = generate_embedded().expect("generates");
    for (a, b) in first.iter().zip(&second) {
        assert_eq!(
            a.contents, b.contents,
            "{} differs between runs",
            a.file_name
        );
    }
}
