//! The analysis commands through the built binary: JSON shapes of `linear`,
//! `locus` and `simulate`, and a clear non-zero exit for each bad input.

// Test helpers unwrap: any failure there is a test failure.
#![allow(clippy::unwrap_used)]

#[path = "common/cli.rs"]
mod cli;
use cli::{failure, monorail};
use serde_json::Value;
use std::path::PathBuf;

fn json(args: &[&str]) -> Value {
    let out = monorail(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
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
    for key in ["M", "C", "K", "Cnc", "Cbar", "K_input", "A"] {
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

#[test]
fn simulate_method_dop853_agrees_with_dopri5_on_other_work() {
    let run = |method: &str| {
        let mut args = SIM.to_vec();
        args.extend(["--method", method, "--json"]);
        json(&args)
    };
    let (a, b) = (run("dopri5"), run("dop853"));
    let y = |v: &Value| -> Vec<f64> {
        v["samples"]["y"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (ya, yb) = (y(&a), y(&b));
    let scale = ya.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(scale > 1e-3, "the step moves the body: {scale}");
    // Both at rtol 1e-8: the two methods' responses agree far below 1e-6 of it.
    for (p, q) in ya.iter().zip(&yb) {
        assert!((p - q).abs() <= 1e-6 * scale, "dopri5 {p}, dop853 {q}");
    }
    // They are different integrators: different right-hand-side counts.
    assert_ne!(a["stats"]["rhs_calls"], b["stats"]["rhs_calls"]);
}

#[test]
fn unknown_method() {
    let mut args = with(&[]);
    args.extend(["--method".to_string(), "rk4".to_string()]);
    let err = failure_of(&args);
    assert!(err.contains("unknown integration method `rk4`"), "{err}");
    assert!(err.contains("dop853"), "{err}");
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

/// Each argument of the range gets its own message (`--to nan` used to be
/// reported as a bad `--from`).
#[test]
fn each_range_argument_has_its_own_message() {
    let err = failure(&["locus", "--to", "nan"]);
    assert!(
        err.contains("--to must be a finite number, got NaN"),
        "{err}"
    );
    assert!(!err.contains("--from"), "{err}");
    let err = failure(&["locus", "--step", "inf"]);
    assert!(
        err.contains("--step must be a positive finite number"),
        "{err}"
    );
    let err = failure(&["locus", "--from", "nan"]);
    assert!(
        err.contains("--from must be a positive finite number"),
        "{err}"
    );
}

/// `linear --json` names the coordinates and tyres and carries every matrix,
/// including the input matrices `K_input`, `C_input` (coordinates x tyres)
/// and the section gain `G` (tyres x coordinates), so that the model
/// `M qdd + Cbar qd + K q = K_input w + C_input wdot` can be built from the
/// output alone. Hand-derived for the paper spec below; through the
/// cross-section `K_input G` is `K` of eq. (3) (no given slip velocity has a
/// coordinate-dependent term that survives at rest).
#[test]
fn linear_json_names_coordinates_and_has_the_input_matrices() {
    let v = json(&["linear", "--speed", "20", "--json"]);
    let coords: Vec<(&str, &str, &str, &str)> = v["coordinates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["name"].as_str().unwrap(),
                c["motion"].as_str().unwrap(),
                c["axis"].as_str().unwrap(),
                c["input"].as_str().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        coords,
        [
            ("y", "translation", "y", "y_r"),
            ("z", "translation", "z", "z_r"),
            ("theta", "rotation", "x", "theta_r")
        ]
    );
    // Tyre gradients g = d(dS)/d(y, z, theta) by hand (MODEL.md section 3):
    // p1 (0, -1, b), p2 (0, -1, -b), q1 (1, 0, Hq), q2 (-1, 0, -Hq),
    // r1 (1, 0, Hr), r2 (-1, 0, -Hr). The radial force F = F0 + k (g.q + w)
    // + c (g.qdot + wdot) gives Q = -F g: column t of K_input is -k_t g_t,
    // of C_input -c_t g_t; a cross-section motion gives w_t = -g_t . x_r.
    let tyres: Vec<&str> = v["tyres"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap())
        .collect();
    assert_eq!(tyres, ["p1", "p2", "q1", "q2", "r1", "r2"]);
    let (kp, kq, kr, b, hq, hr) = (1.2e6, 1e6, 1e6, 0.25, 1.5, 2.4);
    let (cp, cq, cr) = (5e3, 3e3, 3e3);
    let g = [
        [0.0, -1.0, b],
        [0.0, -1.0, -b],
        [1.0, 0.0, hq],
        [-1.0, 0.0, -hq],
        [1.0, 0.0, hr],
        [-1.0, 0.0, -hr],
    ];
    let k = [kp, kp, kq, kq, kr, kr];
    let c = [cp, cp, cq, cq, cr, cr];
    let close = |name: &str, got: &Value, want: &[Vec<f64>]| {
        assert_eq!(got.as_array().unwrap().len(), want.len(), "{name} rows");
        for (i, row) in want.iter().enumerate() {
            assert_eq!(
                got[i].as_array().unwrap().len(),
                row.len(),
                "{name} columns"
            );
            for (j, w) in row.iter().enumerate() {
                let x = got[i][j].as_f64().unwrap();
                assert!(
                    (x - w).abs() <= 1e-9 * w.abs().max(1.0),
                    "{name}[{i}][{j}] = {x}, want {w}"
                );
            }
        }
    };
    let by_tyre = |gain: &[f64; 6]| -> Vec<Vec<f64>> {
        (0..3)
            .map(|i| (0..6).map(|t| -gain[t] * g[t][i]).collect())
            .collect()
    };
    close("K_input", &v["matrices"]["K_input"], &by_tyre(&k));
    close("C_input", &v["matrices"]["C_input"], &by_tyre(&c));
    let gain: Vec<Vec<f64>> = g.iter().map(|r| r.iter().map(|x| -x).collect()).collect();
    close("G", &v["matrices"]["G"], &gain);
    // Through the cross-section, K_input G = K (paper eq. 3).
    let off = 2.0 * (hq * kq + hr * kr);
    let want = [
        [2.0 * (kq + kr), 0.0, off],
        [0.0, 2.0 * kp, 0.0],
        [off, 0.0, 2.0 * (hq * hq * kq + hr * hr * kr + b * b * kp)],
    ];
    let kg: Vec<Vec<f64>> = (0..3)
        .map(|i| {
            (0..3)
                .map(|j| (0..6).map(|t| -k[t] * g[t][i] * gain[t][j]).sum())
                .collect()
        })
        .collect();
    for (i, row) in want.iter().enumerate() {
        for (j, w) in row.iter().enumerate() {
            assert!(
                (kg[i][j] - w).abs() <= 1e-9 * w.abs().max(1.0),
                "K_input G [{i}][{j}]"
            );
        }
    }
}

/// A mode has one JSON shape: the same keys in `linear` and in every point
/// and limit pole of `locus` (which add only `speed` and `track`).
#[test]
fn a_mode_looks_the_same_in_linear_and_locus() {
    let keys = |v: &Value| -> Vec<String> {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    let linear = json(&["linear", "--speed", "20", "--json"]);
    let mode = keys(&linear["modes"][0]);
    for key in [
        "name",
        "physics",
        "pole",
        "ordinal",
        "eigenvalue",
        "stability",
        "shape",
    ] {
        assert!(mode.iter().any(|k| k == key), "mode lacks {key}: {mode:?}");
    }
    let locus = json(&[
        "locus", "--from", "19", "--to", "20", "--step", "1", "--json",
    ]);
    let point = locus["tracks"][0]["points"][1].clone();
    let mut with_speed = mode.clone();
    with_speed.push("speed".into());
    with_speed.sort();
    assert_eq!(keys(&point), with_speed);
    let mut with_track = mode.clone();
    with_track.push("track".into());
    with_track.sort();
    assert_eq!(keys(&locus["limit"][0]), with_track);
    // The point at 20 m/s is the linear mode at 20 m/s.
    let lower = locus["tracks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["name"] == "lower sway")
        .unwrap();
    assert_eq!(
        lower["points"][1]["eigenvalue"],
        linear["modes"][0]["eigenvalue"]
    );
    assert_eq!(lower["points"][1]["shape"], linear["modes"][0]["shape"]);
}

fn modes_at(args: &[&str]) -> Vec<Value> {
    let mut all = vec!["linear", "--json"];
    all.extend_from_slice(args);
    json(&all)["modes"].as_array().unwrap().clone()
}

/// At 0.1 mm/s three distinct slow real poles (about -3.1e-5, -6.7e-4 and
/// -1.3e-3 1/s) used to be reported as one value three times.
#[test]
fn distinct_slow_poles_at_a_tiny_speed() {
    let modes = modes_at(&["--speed", "1e-4"]);
    let mut slow: Vec<f64> = modes
        .iter()
        .map(|m| m["eigenvalue"][0].as_f64().unwrap())
        .filter(|re| re.abs() < 1.0)
        .collect();
    slow.sort_by(|a, b| b.total_cmp(a));
    assert_eq!(slow.len(), 3, "{slow:?}");
    for (got, want) in slow.iter().zip([-3.1e-5, -6.7e-4, -1.3e-3]) {
        assert!((got / want - 1.0).abs() < 0.05, "{got} vs {want}");
    }
}

/// Round-off at 1 nm/s and the zero eigenvalue of `kp = 0` are neutral
/// modes, never "divergent".
#[test]
fn zero_eigenvalues_are_neutral_not_divergent() {
    for args in [
        vec!["--speed", "1e-9"],
        vec!["--speed", "20", "--set", "kp=0"],
    ] {
        let modes = modes_at(&args);
        for m in &modes {
            assert_ne!(m["pole"], "divergent", "{args:?}: {m}");
            assert_ne!(m["stability"], "unstable", "{args:?}: {m}");
        }
        let neutral: Vec<&Value> = modes.iter().filter(|m| m["pole"] == "neutral").collect();
        assert!(!neutral.is_empty(), "{args:?}: no neutral mode");
        for m in neutral {
            assert_eq!(m["eigenvalue"][0], 0.0);
            assert_eq!(m["stability"], "marginal");
            assert!(m["name"].as_str().unwrap().ends_with("(neutral)"), "{m}");
        }
    }
    // kp = 0: the zero eigenvalue is the vertical rigid-body motion.
    let modes = modes_at(&["--speed", "20", "--set", "kp=0"]);
    assert_eq!(modes[0]["name"], "bounce (neutral)");
}

/// A coordinate that no tyre restrains (a free longitudinal `x`) has a
/// double zero eigenvalue: two neutral modes, not an oscillation at
/// 4e-10 Hz.
#[test]
fn a_free_coordinate_is_neutral_not_a_slow_oscillation() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/model-spec/specs/paper.toml"
    ))
    .unwrap()
    .replacen(
        "[[parameters]]",
        "[[coordinates]]\nname = \"x\"\nmotion = \"translation\"\naxis = \"x\"\n\
         input = \"x_r\"\nunit = \"m\"\nmeaning = \"free longitudinal motion\"\n\n[[parameters]]",
        1,
    );
    let path = temp_file("free_x.toml", &text);
    let modes = modes_at(&[path.to_str().unwrap(), "--speed", "20"]);
    let names: Vec<&str> = modes.iter().map(|m| m["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "longitudinal (neutral)",
            "longitudinal (neutral) 2",
            "lower sway",
            "bounce",
            "upper sway"
        ]
    );
    for m in &modes[..2] {
        assert_eq!(m["frequency_hz"], 0.0);
    }
    let _ = std::fs::remove_file(path);
}

/// `locus --csv FILE` says when it replaces an existing file.
#[test]
fn locus_csv_says_when_it_replaces_a_file() {
    let path = temp_file("replace.csv", "old contents\n");
    let p = path.to_str().unwrap();
    let args = [
        "locus", "--from", "10", "--to", "11", "--step", "1", "--csv", p,
    ];
    let out = monorail(&args);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(&format!("wrote {p} (replacing the existing file)")),
        "{text}"
    );
    std::fs::remove_file(&path).unwrap();
    let out = monorail(&args);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains(&format!("wrote {p}")), "{text}");
    let _ = std::fs::remove_file(path);
}
