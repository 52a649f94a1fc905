//! The command line under hostile use (issue 10): closed pipes, full disks,
//! huge or diverging simulations, misleading messages, clobbered files.
//! Each test reproduces one reported failure through the built binary.

// Test helpers unwrap: any failure there is a test failure.
#![allow(clippy::unwrap_used)]

#[path = "common/cli.rs"]
mod cli;
use cli::{failure, monorail};
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};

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
        stdout.contains("step of y_r = 0.01 m (cross-section along y) at t = 0.1 s"),
        "{stdout}"
    );
}

fn simulate_args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "simulate",
        "--model",
        "1",
        "--input",
        "lateral-step",
        "--speed",
        "20",
    ];
    args.extend_from_slice(extra);
    args
}

/// `--t-end 1e5` tried to allocate 17.6 GB, `--output-step 1e-9` 4.3 GB:
/// both are refused before any work, with the number they would need.
#[test]
fn huge_sample_counts_are_refused_up_front() {
    let e = failure(&simulate_args(&["--t-end", "1e5"]));
    assert!(e.contains("needs 100000001 output samples"), "{e}");
    assert!(e.contains("--max-samples 1000000"), "{e}");
    let e = failure(&simulate_args(&["--t-end", "2", "--output-step", "1e-9"]));
    assert!(e.contains("needs 2000000001 output samples"), "{e}");
    // A coarse output stores few samples, but the summaries' detection
    // samples (1 ms apart) still cost time: 10^9 of them are refused too.
    let e = failure(&simulate_args(&["--t-end", "1e6", "--output-step", "1000"]));
    assert!(e.contains("1000000000 summary instants"), "{e}");
    assert!(e.contains("at most 100000 s"), "{e}");
    // The limit is an option.
    let out = monorail(&simulate_args(&[
        "--t-end",
        "0.2",
        "--output-step",
        "0.1",
        "--max-samples",
        "3",
    ]));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let e = failure(&simulate_args(&[
        "--t-end",
        "0.2",
        "--output-step",
        "0.1",
        "--max-samples",
        "2",
    ]));
    assert!(e.contains("needs 3 output samples"), "{e}");
}

/// `--set cp=-1e6` (model 1, combined step) grew to 5.7e111 m and exited 0.
#[test]
fn a_diverging_simulation_fails() {
    let e = failure(&[
        "simulate",
        "--model",
        "1",
        "--input",
        "combined-step",
        "--speed",
        "20",
        "--t-end",
        "2",
        "--set",
        "cp=-1e6",
    ]);
    assert!(e.contains("the simulation diverges: coordinate `z`"), "{e}");
    // The bound is the paper spec's largest length parameter, Hr = 2.4 m.
    assert!(e.contains("beyond the bound of 2.4 m"), "{e}");
}

/// The step budget is an option and its message names it.
#[test]
fn the_step_limit_is_an_option() {
    let e = failure(&simulate_args(&["--t-end", "2", "--max-steps", "50"]));
    assert!(e.contains("more than 50 steps"), "{e}");
    assert!(e.contains("--max-steps"), "{e}");
    let out = monorail(&simulate_args(&["--t-end", "2", "--max-steps", "5000"]));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A dense profile (one row per 10 us) was restarted at every row: with a
/// budget of 5000 steps its 20001 rows failed; now the error control takes
/// the kinks.
#[test]
fn a_dense_profile_is_not_restarted_at_every_row() {
    let dir = scratch("dense");
    let path = dir.join("dense.csv");
    let mut text = String::from("t,y_r,z_r,theta_r\n");
    for i in 0..=20_000 {
        let t = i as f64 * 1e-5;
        let y = 0.01 * (2.0 * std::f64::consts::PI * 5.0 * t).sin();
        text.push_str(&format!("{t},{y},0,0\n"));
    }
    std::fs::write(&path, text).unwrap();
    let out = monorail(&[
        "simulate",
        "--model",
        "1",
        "--input",
        path.to_str().unwrap(),
        "--speed",
        "20",
        "--t-end",
        "0.2",
        "--max-steps",
        "5000",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `--atol` exists and is used: with `--rtol 1e-13` the default atol
/// (1e-10) dominates the error scale of a 1e-2 m response; lowering it
/// makes the integrator work harder.
#[test]
fn atol_is_an_option_that_matters() {
    let steps = |atol: &str| {
        let out = monorail(&simulate_args(&[
            "--t-end", "0.5", "--rtol", "1e-13", "--atol", atol, "--json",
        ]));
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["stats"]["steps"].as_u64().unwrap()
    };
    assert!(steps("1e-16") > steps("1e-10"));
    let e = failure(&simulate_args(&["--t-end", "1", "--atol", "0"]));
    assert!(e.contains("--atol must be a positive number"), "{e}");
    let help = monorail(&["simulate", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(help.contains("--atol") && help.contains("--rtol"), "{help}");
}

/// `--speed -1e-3` failed as an unknown argument `-1` with a wrong tip.
#[test]
fn negative_numbers_are_values() {
    let out = monorail(&["linear", "--speed", "-1e-3"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("Vx = -0.001 m/s"));
    let out = monorail(&["locus", "--from", "-30", "--to", "-4", "--step", "1"]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("unexpected argument"));
}

/// `--set y=1` (y is a coordinate) suggested `M`.
#[test]
fn setting_a_coordinate_says_it_is_not_a_parameter() {
    let e = failure(&["linear", "--speed", "20", "--set", "y=1"]);
    assert!(e.contains("`y` is a coordinate, not a parameter"), "{e}");
    assert!(!e.contains("did you mean `M`"), "{e}");
}

/// A file named `paper` in the working directory was read instead of the
/// embedded spec: a bare name is an embedded spec, `./paper` the file.
#[test]
fn a_bare_name_is_the_embedded_spec_and_a_path_the_file() {
    let dir = scratch("shadow");
    std::fs::write(dir.join("paper"), "this is not a spec").unwrap();
    let run = |spec: &str| {
        Command::new(env!("CARGO_BIN_EXE_monorail"))
            .args(["linear", spec, "--speed", "20"])
            .current_dir(&dir)
            .output()
            .unwrap()
    };
    let embedded = run("paper");
    assert!(
        embedded.status.success(),
        "{}",
        String::from_utf8_lossy(&embedded.stderr)
    );
    let file = run("./paper");
    assert!(!file.status.success());
    assert!(String::from_utf8_lossy(&file.stderr).contains("paper"));
    // A bare name that is no embedded spec but a file here says how to read it.
    std::fs::write(dir.join("myspec"), "x").unwrap();
    let out = run("myspec");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("write `./myspec` to read it"), "{stderr}");
    let help = monorail(&["linear", "--help"]);
    assert!(String::from_utf8_lossy(&help.stdout).contains("./paper"));
}

/// A non-UTF-8 profile was reported as "cannot write".
#[test]
fn a_non_utf8_profile_cannot_be_read() {
    let dir = scratch("latin1");
    let path = dir.join("profile.csv");
    std::fs::write(&path, b"t,y_r,z_r,theta_r\n0,0,0,0\n# caf\xe9\n1,0,0,0\n").unwrap();
    let e = failure(&[
        "simulate",
        "--model",
        "1",
        "--input",
        path.to_str().unwrap(),
        "--speed",
        "20",
        "--t-end",
        "1",
    ]);
    assert!(e.contains("cannot read"), "{e}");
    assert!(e.contains("not UTF-8"), "{e}");
    assert!(!e.contains("cannot write"), "{e}");
}

/// A spec named `lib` generated from the project root replaced the
/// hand-written `generated/src/lib.rs`: a file without the generator's
/// preamble is never overwritten.
#[test]
fn generate_never_overwrites_a_file_it_did_not_write() {
    let dir = scratch("clobber");
    let out = dir.join("generated/src");
    std::fs::create_dir_all(&out).unwrap();
    let hand_written = "//! The generated models (hand-written).\npub mod paper;\n";
    std::fs::write(out.join("lib.rs"), hand_written).unwrap();
    let paper = model_spec::EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == "paper")
        .unwrap()
        .1;
    let lib = paper.replacen("name = \"paper\"", "name = \"lib\"", 1);
    std::fs::write(dir.join("lib.toml"), lib).unwrap();
    let run = || {
        Command::new(env!("CARGO_BIN_EXE_monorail"))
            .args(["generate", "lib.toml"])
            .current_dir(&dir)
            .output()
            .unwrap()
    };
    let refused = run();
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success(), "{stderr}");
    assert!(stderr.contains("refusing to overwrite"), "{stderr}");
    assert!(stderr.contains("lib.rs"), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(out.join("lib.rs")).unwrap(),
        hand_written
    );
    // Without the hand-written file it is generated, and regenerated.
    std::fs::remove_file(out.join("lib.rs")).unwrap();
    assert!(run().status.success());
    let generated = std::fs::read_to_string(out.join("lib.rs")).unwrap();
    assert!(generated.starts_with("//! Generated by the `monorail` generator"));
    std::fs::write(out.join("lib.rs"), generated.replace("lib", "old")).unwrap();
    assert!(run().status.success());
    assert_eq!(
        std::fs::read_to_string(out.join("lib.rs")).unwrap(),
        generated
    );
}

/// The paper's spec with its coordinates declared as (z, y, theta): the
/// lateral step must still move y_r (it moved the first input, z_r, before)
/// and give the same tyre forces.
#[test]
fn steps_follow_the_axes_when_coordinates_are_reordered() {
    let paper = model_spec::EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == "paper")
        .unwrap()
        .1;
    let blocks: Vec<&str> = paper.split("[[coordinates]]").collect();
    assert_eq!(blocks.len(), 4, "three coordinate blocks expected");
    let reordered = [blocks[0], blocks[2], blocks[1], blocks[3]].join("[[coordinates]]");
    assert!(reordered.find("name = \"z\"") < reordered.find("name = \"y\""));
    let dir = scratch("reordered");
    let path = dir.join("reordered.toml");
    std::fs::write(&path, reordered).unwrap();
    let summary = |spec: &str| {
        let out = monorail(&[
            "simulate",
            spec,
            "--model",
            "4",
            "--input",
            "lateral-step",
            "--speed",
            "20",
            "--t-end",
            "1",
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        (
            v["input"].as_str().unwrap().to_string(),
            v["summary"].clone(),
        )
    };
    let (input_a, a) = summary("paper");
    let (input_b, b) = summary(path.to_str().unwrap());
    assert_eq!(
        input_a,
        "step of y_r = 0.01 m (cross-section along y) at t = 0.1 s"
    );
    assert_eq!(input_b, input_a);
    for (tyre, values) in a.as_object().unwrap() {
        for (key, x) in values.as_object().unwrap() {
            let (x, y) = (x.as_f64().unwrap(), b[tyre][key].as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-6 * x.abs().max(1.0),
                "{tyre} {key}: {x} vs {y}"
            );
        }
    }
}
