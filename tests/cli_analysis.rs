//! The analysis commands through the built binary: JSON shapes of `linear`,
//! `locus` and `simulate`, and a clear non-zero exit for each bad input.

// Test helpers unwrap: any failure there is a test failure.
#![allow(clippy::unwrap_used)]

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

fn monorail(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_monorail"))
        .args(args)
        .output()
        .unwrap()
}

fn json(args: &[&str]) -> Value {
    let out = monorail(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Runs a command that must fail and returns its stderr.
fn failure(args: &[&str]) -> String {
    let out = monorail(args);
    assert!(!out.status.success(), "{args:?} succeeded");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn temp_file(name: &str, contents: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("monorail-cli-{}-{name}", std::process::id()));
    std::fs::write(&path, contents).unwrap();
    path
}

#[test]
fn linear_json() {
    let v = json(&["linear", "--speed", "20", "--json"]);
    assert_eq!(v["speed"], 20.0);
    let m = &v["matrices"];
    for key in ["M", "C", "K", "Cnc", "Cbar", "A"] {
        assert!(m[key].is_array(), "missing {key}");
    }
    let a = m["A"].as_array().unwrap();
    assert_eq!(a.len(), 6);
    assert!(a.iter().all(|row| row.as_array().unwrap().len() == 6));
    assert_eq!(m["M"].as_array().unwrap().len(), 3);
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 3);
    for mode in modes {
        for key in [
            "name",
            "eigenvalue",
            "frequency_hz",
            "damping_ratio",
            "shape",
        ] {
            assert!(!mode[key].is_null(), "mode lacks {key}");
        }
        assert!(mode["eigenvalue"][0].as_f64().unwrap() < 0.0, "{mode}");
        for c in ["y", "z", "theta"] {
            assert_eq!(mode["shape"][c].as_array().unwrap().len(), 2);
        }
    }
}

#[test]
fn linear_text_names_the_modes() {
    let out = monorail(&["linear", "--speed", "20"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for word in [
        "lower sway",
        "bounce",
        "upper sway",
        "Cbar",
        "A (state matrix",
    ] {
        assert!(text.contains(word), "{word} missing:\n{text}");
    }
}

#[test]
fn locus_json() {
    let v = json(&[
        "locus", "--from", "4", "--to", "30", "--step", "2", "--json",
    ]);
    let speeds = v["speeds"].as_array().unwrap();
    assert_eq!(speeds.len(), 14);
    assert_eq!(speeds.last().unwrap().as_f64(), Some(30.0));
    let tracks = v["tracks"].as_array().unwrap();
    assert!(tracks.len() >= 3);
    for t in tracks {
        assert!(t["name"].is_string());
        for p in t["points"].as_array().unwrap() {
            assert!(p["eigenvalue"][0].as_f64().unwrap() < 0.0);
            assert!(p["speed"].is_number());
        }
    }
    assert_eq!(v["limit"].as_array().unwrap().len(), 3);
}

#[test]
fn locus_csv() {
    let path = std::env::temp_dir().join(format!("monorail-cli-{}-locus.csv", std::process::id()));
    let out = monorail(&[
        "locus",
        "--from",
        "10",
        "--to",
        "12",
        "--step",
        "1",
        "--csv",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let csv = std::fs::read_to_string(&path).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("speed,mode,re,im,frequency_hz,damping_ratio")
    );
    assert_eq!(lines.count(), 9);
    let _ = std::fs::remove_file(path);
}

#[test]
fn simulate_json() {
    let v = json(&[
        "simulate",
        "--model",
        "4",
        "--input",
        "lateral-step",
        "--speed",
        "20",
        "--t-end",
        "0.5",
        "--json",
    ]);
    for key in [
        "model", "speed", "input", "samples", "tyres", "summary", "lift_off", "stats",
    ] {
        assert!(!v[key].is_null(), "missing {key}");
    }
    assert_eq!(v["model"], 4);
    let t = v["samples"]["t"].as_array().unwrap();
    assert_eq!(t.len(), 501);
    for c in ["y", "z", "theta"] {
        assert_eq!(v["samples"][c].as_array().unwrap().len(), 501);
    }
    for key in ["radial_force", "lateral_force", "cornering_stiffness"] {
        assert_eq!(v["tyres"]["q1"][key].as_array().unwrap().len(), 501);
    }
    for key in [
        "max_radial_force",
        "min_radial_force",
        "max_abs_lateral_force",
    ] {
        assert!(v["summary"]["p1"][key].is_number());
    }
    for key in ["steps", "rejected_steps", "rhs_calls"] {
        assert!(v["stats"][key].as_u64().unwrap() > 0 || key == "rejected_steps");
    }
    assert!(v["lift_off"].as_array().unwrap().is_empty());
}

#[test]
fn simulate_csv_profile_and_summary() {
    let profile = temp_file("ok.csv", "t,y_r,z_r,theta_r\n0,0,0,0\n0.1,0.005,0,0\n");
    let csv = std::env::temp_dir().join(format!("monorail-cli-{}-sim.csv", std::process::id()));
    let out = monorail(&[
        "simulate",
        "paper_rigid",
        "--model",
        "3",
        "--input",
        profile.to_str().unwrap(),
        "--speed",
        "15",
        "--t-end",
        "0.2",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("max F_r") && text.contains("Integrator"),
        "{text}"
    );
    let data = std::fs::read_to_string(&csv).unwrap();
    assert!(
        data.starts_with("t,y,z,theta,F_r_p1,F_s_p1,k_s_p1,"),
        "{data}"
    );
    assert_eq!(data.lines().count(), 202);
    let _ = std::fs::remove_file(profile);
    let _ = std::fs::remove_file(csv);
}

const SIM: [&str; 9] = [
    "simulate",
    "--model",
    "4",
    "--input",
    "lateral-step",
    "--speed",
    "20",
    "--t-end",
    "0.5",
];

fn with(replace: &[(&str, &str)]) -> Vec<String> {
    let mut args: Vec<String> = SIM.iter().map(|s| s.to_string()).collect();
    for (flag, value) in replace {
        let i = args.iter().position(|a| a == flag).unwrap();
        args[i + 1] = value.to_string();
    }
    args
}

fn failure_of(args: &[String]) -> String {
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    failure(&refs)
}

#[test]
fn unknown_model_number() {
    let err = failure_of(&with(&[("--model", "7")]));
    assert!(err.contains("there is no model 7"), "{err}");
}

#[test]
fn zero_speed() {
    let err = failure_of(&with(&[("--speed", "0")]));
    assert!(err.contains("speed must be a non-zero"), "{err}");
    let err = failure(&["linear", "--speed", "0"]);
    assert!(err.contains("speed must be a non-zero"), "{err}");
}

#[test]
fn negative_time() {
    let err = failure_of(&with(&[("--t-end", "-1")]));
    assert!(err.contains("--t-end must be a positive time"), "{err}");
}

#[test]
fn malformed_profile() {
    let path = temp_file("bad.csv", "t,y_r,z_r,theta_r\n0,0,0,0\n0.5,abc,0,0\n");
    let p = path.to_str().unwrap().to_string();
    let err = failure_of(&with(&[("--input", &p)]));
    assert!(err.contains(&format!("{p}:3:5")), "{err}");
    assert!(err.contains("`abc` is not a number"), "{err}");
    let _ = std::fs::remove_file(path);
}

#[test]
fn unknown_input_name() {
    let err = failure_of(&with(&[("--input", "no-such-input")]));
    assert!(err.contains("unknown input `no-such-input`"), "{err}");
}

#[test]
fn unknown_parameter() {
    let mut args = with(&[]);
    args.extend(["--set".to_string(), "Q=1".to_string()]);
    let err = failure_of(&args);
    assert!(err.contains("unknown parameter `Q`"), "{err}");
}

#[test]
fn bad_locus_ranges() {
    let err = failure(&["locus", "--from", "0"]);
    assert!(err.contains("--from must be a positive"), "{err}");
    let err = failure(&["locus", "--from", "10", "--to", "5"]);
    assert!(err.contains("must not be below"), "{err}");
    let err = failure(&["locus", "--step", "0"]);
    assert!(err.contains("--step must be positive"), "{err}");
}
