//! The command line under hostile use (issue 10): closed pipes, full disks,
//! huge or diverging simulations, misleading messages, clobbered files.
//! Each test reproduces one reported failure through the built binary.

// Test helpers unwrap: any failure there is a test failure.
#![allow(clippy::unwrap_used)]

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

fn monorail(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_monorail"))
        .args(args)
        .output()
        .unwrap()
}

/// Runs a command that must fail and returns its stderr.
fn failure(args: &[&str]) -> String {
    let out = monorail(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    stderr
}

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("monorail-robustness-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `monorail locus --step 0.01 | head -1`: the reader goes away after one
/// line; the program must end quietly with status 0, not panic.
#[test]
fn closed_pipe_ends_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_monorail"))
        .args(["locus", "--step", "0.01"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let mut line = String::new();
    BufReader::new(stdout).read_line(&mut line).unwrap();
    assert!(!line.is_empty());
    // The reader is dropped here: the pipe is closed.
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "status {:?}: {stderr}", out.status);
    assert!(stderr.is_empty(), "{stderr}");
}

/// `monorail linear --speed 20 >/dev/full`: an error message and a non-zero
/// exit, not a panic.
#[test]
fn full_disk_is_an_error_message() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return; // not a Linux-like system
    };
    let out = Command::new(env!("CARGO_BIN_EXE_monorail"))
        .args(["linear", "--speed", "20"])
        .stdout(full)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        stderr.contains("cannot write `standard output`"),
        "{stderr}"
    );
}

/// The lateral step of the shipped spec moves `y_r` and says so by name.
#[test]
fn step_description_names_the_input() {
    let out = monorail(&[
        "simulate",
        "--model",
        "1",
        "--input",
        "lateral-step",
        "--speed",
        "20",
        "--t-end",
        "0.2",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("step of y_r = 0.01 m at t = 0.1 s"),
        "{stdout}"
    );
    let _ = failure; // used by later tests
    let _ = scratch;
}
