//! The `monorail` binary as the command-line tests run it.

use std::process::{Command, Output};

/// Runs the built `monorail` binary with `args`.
pub fn monorail(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_monorail"))
        .args(args)
        .output()
        .unwrap()
}

/// Runs a command that must fail (and not panic) and returns its stderr.
pub fn failure(args: &[&str]) -> String {
    let out = monorail(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    stderr
}
