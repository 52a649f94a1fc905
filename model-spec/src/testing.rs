//! Test support: a small valid spec and helpers to break it in one place.

// Test helpers outside `#[test]` functions may panic too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::diagnostic::SpecError;
use crate::load::{load_str, LoadedSpec};

pub(crate) const MINI: &str = r#"name = "mini"
speed = "V"

[[coordinates]]
name = "y"
motion = "translation"
axis = "y"
input = "y_r"

[[parameters]]
name = "V"
value = 10

[[parameters]]
name = "kp"
value = 1.0e6

[[derived]]
name = "F0"
value = "2*kp"

[body]
mass = "100"

[[tyres]]
name = "t1"
pair = "t"
contact = { z = -1 }
radial_direction = { y = 1 }
slip_direction = { z = 1 }
stiffness = "kp"
damping = 'kp*1e-3'
preload = "F0"
cornering = { kind = "constant", value = "1e5" }
slip = { kinematics = "given", velocity = """
ydot + 2*y""" }
"#;

pub(crate) fn mini() -> LoadedSpec {
    load_str("mini.toml", MINI).unwrap()
}

/// Asserts message, line and column of a load error of `text`.
pub(crate) fn assert_error(text: &str, message: &str, line: usize, column: usize) -> SpecError {
    let e = match load_str("t.toml", text) {
        Ok(_) => panic!("expected an error: {message}"),
        Err(e) => e,
    };
    assert_eq!(e.message(), message, "full error: {}", e.render(false));
    let loc = e.location().unwrap();
    assert_eq!(
        (loc.file.as_str(), loc.line, loc.column),
        ("t.toml", line, column),
        "{}",
        e.render(false)
    );
    e
}

/// `MINI` with `from` replaced by `to` (which must occur).
pub(crate) fn edit(from: &str, to: &str) -> String {
    assert!(MINI.contains(from), "{from}");
    MINI.replacen(from, to, 1)
}
