//! Undefined constant arithmetic in a spec expression is an error at the
//! undefined operation's file:line:col, saying which operation is undefined;
//! it is never simplified away (issue 10: `F0_p = "M*g/2*(1 + 0/0)"` used to
//! be accepted with `0/0` taken as 0).

// Test helpers outside #[test] functions may unwrap: a failure is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use model_spec::{load_str, SpecError, EMBEDDED_SPECS};

const PRELOAD: &str = "value = \"M*g/2\"";

fn paper_text() -> String {
    EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == "paper")
        .map(|(_, t)| t.to_string())
        .expect("paper spec")
}

fn error_of(text: &str) -> SpecError {
    match load_str("bad.toml", text) {
        Err(e) => e,
        Ok(spec) => match generator::derive(&spec) {
            Err(e) => e,
            Ok(_) => panic!("the spec was accepted"),
        },
    }
}

/// The paper spec with the running-tyre preload `M*g/2` replaced by
/// `expression`, the error for it, and the 1-based line and column where
/// `operation` (a part of `expression`) starts in the file.
fn check(expression: &str, operation: &str, says: &str) {
    let text = paper_text();
    assert!(text.contains(PRELOAD));
    let edited = text.replacen(PRELOAD, &format!("value = \"{expression}\""), 1);
    let err = error_of(&edited);
    let string_start = text.find(PRELOAD).unwrap() + "value = \"".len();
    let offset = string_start + expression.find(operation).expect("operation in expression");
    let before = &edited[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    let location = err
        .location()
        .unwrap_or_else(|| panic!("no location in `{err}`"));
    assert_eq!(location.file, "bad.toml", "{err}");
    assert_eq!(
        (location.line, location.column),
        (line, column),
        "{expression}: {err}"
    );
    assert!(
        err.message()
            .contains(&format!("`{operation}` is undefined")),
        "{expression}: {}",
        err.message()
    );
    assert!(
        err.message().contains(says),
        "{expression}: {}",
        err.message()
    );
    assert!(err.help().is_some());
}

#[test]
fn division_by_zero_in_a_preload() {
    check("M*g/2*(1 + 0/0)", "0/0", "division by zero");
    check("M*g/2*(1 + 0*(1/0))", "1/0", "division by zero");
    check("M*g/2 + (M-M)/(M-M)", "(M-M)/(M-M)", "division by zero");
}

#[test]
fn functions_outside_their_domain_in_a_preload() {
    check("M*g/2 + 0*ln(0)", "ln(0)", "ln of 0 is undefined");
    check("M*g/2 + 0*asin(2)", "asin(2)", "asin of 2 is undefined");
    check("M*g/2 + sqrt(-1)*0", "sqrt(-1)", "sqrt of -1 is undefined");
    check("M*g/2 + ln(0) - ln(0)", "ln(0)", "ln of 0 is undefined");
}

#[test]
fn the_same_arithmetic_with_symbols_is_accepted() {
    // `M - M` cancels symbolically; only constant operations are undefined.
    let text = paper_text().replacen(PRELOAD, "value = \"M*g/2 + 0*(M - M)\"", 1);
    let spec = load_str("ok.toml", &text).unwrap();
    assert!(generator::derive(&spec).is_ok());
}
