//! The command line under hostile use, third round (issue 24): the
//! several-body surfaces, the new commands (`frf`, `comfort`, `sweep`,
//! `study`) and outputs that must never overwrite an input. Each test
//! reproduces one reported family through the built binary.

// Test helpers unwrap: any failure there is a test failure.
#![allow(clippy::unwrap_used)]

#[path = "common/cli.rs"]
mod cli;
use cli::{failure, monorail};
use std::path::{Path, PathBuf};

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("monorail-round3-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
        .display()
        .to_string()
}

/// A diagnostic's text on one line: the renderer wraps long messages.
fn flat(text: &str) -> String {
    text.split_whitespace()
        .filter(|w| *w != "│")
        .collect::<Vec<_>>()
        .join(" ")
}

/// [`failure`], flattened.
fn refused(args: &[&str]) -> String {
    flat(&failure(args))
}

fn stdout(args: &[&str]) -> String {
    let out = monorail(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{args:?}: {stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The magnitudes of one curve of `frf --json`.
fn curve(json: &serde_json::Value, point: &str, axis: &str, surface: &str) -> Vec<f64> {
    json["responses"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["point"] == point && r["axis"] == axis && r["surface"] == surface)
        .unwrap_or_else(|| panic!("no curve {point} {axis} {surface}"))["magnitude"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

// --- Bodies ---------------------------------------------------------------

/// A heavy body without coordinates (ballast) is never the default body of
/// `comfort` and `frf` (every a_w and Wz was exactly 0), nor a point's.
#[test]
fn a_ballast_body_is_not_the_default_body() {
    let dir = scratch("ballast");
    let text = std::fs::read_to_string(fixture("heave_pitch.toml"))
        .unwrap()
        .replace(
            "[body]\nmass = \"M\"",
            "[[bodies]]\nname = \"ballast\"\nmass = \"100*M\"\n\n[[bodies]]\nname = \"car\"\nmass = \"M\"",
        )
        .replace("input = \"z_r\"", "input = \"z_r\"\nbody = \"car\"")
        .replace("input = \"phi_r\"", "input = \"phi_r\"\nbody = \"car\"")
        .replace("pair = \"p\"", "pair = \"p\"\nbody = \"car\"");
    let spec = dir.join("ballast.toml");
    std::fs::write(&spec, text).unwrap();
    let spec = spec.display().to_string();
    let json: serde_json::Value = serde_json::from_str(&stdout(&[
        "frf",
        &spec,
        "--speed",
        "20",
        "--frequencies",
        "5",
        "--json",
    ]))
    .unwrap();
    let bodies: Vec<&str> = json["responses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["body"].as_str().unwrap())
        .collect();
    assert!(
        !bodies.is_empty() && bodies.iter().all(|b| *b == "car"),
        "{bodies:?}"
    );
    let heave = curve(&json, "CoM", "z", "z_r");
    assert!(heave.iter().all(|m| *m > 0.0), "{heave:?}");
    let text = stdout(&["comfort", &spec, "--from", "20", "--to", "20"]);
    assert!(text.contains("CoM@car"), "{text}");
    assert!(!text.contains("@ballast"), "{text}");
    let e = refused(&["frf", &spec, "--speed", "20", "--point", "p@ballast=0,0,1"]);
    assert!(e.contains("which has no coordinates"), "{e}");
}

/// The inertia rules hold for `--set` values too: principal moments that
/// violate the triangle inequality are refused, naming the body.
#[test]
fn an_impossible_inertia_set_on_the_command_line_is_refused() {
    let e = refused(&["linear", "full_vehicle", "--speed", "20", "--set", "Icz=1"]);
    assert!(
        e.contains("principal moments of inertia of body `car_body` for these parameters"),
        "{e}"
    );
    assert!(e.contains("violate the triangle inequality"), "{e}");
    assert!(e.contains("full_vehicle.toml:471:"), "{e}");
}

// --- Tyres ----------------------------------------------------------------

/// `--set c2q=-3e4` makes the guide tyres' preload negative: `linear`
/// reported modes while `simulate` reported lift-off at t = 0. Both refuse.
#[test]
fn a_tyre_pulling_at_rest_is_refused_everywhere() {
    for args in [
        &["linear", "--speed", "20", "--set", "c2q=-3e4"][..],
        &[
            "simulate",
            "--model",
            "4",
            "--input",
            "lateral-step",
            "--speed",
            "20",
            "--t-end",
            "0.1",
            "--set",
            "c2q=-3e4",
        ][..],
    ] {
        let e = refused(args);
        assert!(
            e.contains("tyre `q1`: its radial force at rest is -"),
            "{e}"
        );
        assert!(e.contains("not positive"), "{e}");
        assert!(e.contains("paper.toml:223:"), "{e}");
    }
}

/// No stiffness or damping at all: the state matrix `[[0, 0], [I, 0]]` has
/// only zero eigenvalues, reported as rigid-body modes (it was a Schur
/// "overflow").
#[test]
fn a_vehicle_without_stiffness_has_rigid_body_modes() {
    let mut args = vec!["linear", "--speed", "20"];
    for p in ["kp", "kq", "kr", "cp", "cq", "cr", "c1p", "c1q", "c1r"] {
        args.push("--set");
        args.push(Box::leak(format!("{p}=0").into_boxed_str()));
    }
    let text = stdout(&args);
    assert!(!text.contains("did not converge"), "{text}");
    assert_eq!(
        text.matches("neutral (rigid-body) mode").count(),
        6,
        "{text}"
    );
}

// --- frf ------------------------------------------------------------------

/// One argument grammar: `frf --speed -20` was "unexpected argument". A
/// negative speed is running backwards (towards -x): the full vehicle is
/// symmetric fore and aft, so its point over the rear bogie at -20 m/s
/// responds as the point over the front bogie at +20 m/s.
#[test]
fn a_negative_speed_runs_backwards() {
    let at = |speed: &str| -> serde_json::Value {
        serde_json::from_str(&stdout(&[
            "frf",
            "full_vehicle",
            "--speed",
            speed,
            "--frequencies",
            "7",
            "--json",
        ]))
        .unwrap()
    };
    let (forward, backward) = (at("20"), at("-20"));
    for (axis, surface) in [("z", "z_fb_r+z_rb_r"), ("y", "y_fb_r+y_rb_r")] {
        let front = curve(&forward, "over_front_bogie", axis, surface);
        let rear = curve(&backward, "over_rear_bogie", axis, surface);
        for (a, b) in front.iter().zip(&rear) {
            assert!(
                (a - b).abs() <= 1e-9 * a.abs(),
                "{axis}: {front:?} {rear:?}"
            );
        }
        // Not merely the same curve: the front point differs backwards.
        let front_backward = curve(&backward, "over_front_bogie", axis, surface);
        assert!(front
            .iter()
            .zip(&front_backward)
            .any(|(a, b)| (a - b).abs() > 1e-3 * a.abs()));
    }
    // The paper's tyres all sit at x = 0: the same response either way.
    let paper = |speed: &str| stdout(&["frf", "--speed", speed, "--frequencies", "5"]);
    assert_eq!(
        paper("20").replace("Vx = 20", "Vx = ?"),
        paper("-20").replace("Vx = -20", "Vx = ?")
    );
}

/// A point at 1e308 m gave exit 0 and `null`s in the JSON; two points of
/// one name gave CSV columns that could not be told apart; an overflow was
/// blamed on "an undamped resonance or a rigid-body mode".
#[test]
fn frf_refuses_non_finite_results_duplicate_points_and_names_overflows() {
    let e = refused(&[
        "frf",
        "--speed",
        "20",
        "--point",
        "a=1e308,1e308,0",
        "--json",
    ]);
    assert!(
        e.contains("is not finite at") && e.contains("it overflows"),
        "{e}"
    );
    let e = refused(&[
        "frf", "--speed", "20", "--point", "a=0,0,1", "--point", "a=1,0,0",
    ]);
    assert!(e.contains("two points are named `a`"), "{e}");
    for args in [
        &["frf", "--speed", "20", "--to-hz", "1e300"][..],
        &["frf", "--speed", "1e-300"][..],
    ] {
        let e = refused(args);
        assert!(
            e.contains("the dynamic stiffness overflows"),
            "{args:?}: {e}"
        );
        assert!(!e.contains("resonance"), "{args:?}: {e}");
    }
}

// --- comfort --------------------------------------------------------------

/// `--duration 1e9` and `1e6` aborted on terabyte allocations: refused
/// before any work, naming the limit. `--waviness` outside (0, 10] and an
/// amplitude that overflows are refused instead of printing `inf`.
#[test]
fn comfort_checks_its_limits_and_its_results() {
    for d in ["1e9", "1e6", "2401"] {
        let e = refused(&["comfort", "--model", "1", "--duration", d]);
        assert!(e.contains("longer than the limit of 2400 s"), "{d}: {e}");
    }
    // One Welch segment (10.24 s) must fit: 10 s was accepted, then refused.
    for d in ["10", "-5", "inf"] {
        let e = refused(&["comfort", "--model", "1", "--duration", d]);
        assert!(e.contains("--duration must be at least 11 s"), "{d}: {e}");
    }
    for w in ["0", "-3", "400", "NaN"] {
        let e = refused(&["comfort", "--waviness", w, "--from", "20", "--to", "20"]);
        assert!(e.contains("--waviness must be in (0, 10]"), "{w}: {e}");
    }
    let out = monorail(&[
        "comfort",
        "--phi0-vertical",
        "1e300",
        "--from",
        "20",
        "--to",
        "20",
        "--json",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(stderr.contains("overflows"), "{stderr}");
    assert!(!String::from_utf8_lossy(&out.stdout).contains("null"));
}

// --- sweep ----------------------------------------------------------------

/// An unknown parameter names the plan's file, line and column; a CSV plan
/// with a repeated column is refused.
#[test]
fn sweep_plan_errors_are_located() {
    let dir = scratch("plan");
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, "[grid]\nkq = [1e6]\nkz = [1, 2]\n").unwrap();
    let out = dir.join("out.csv");
    let e = refused(&[
        "sweep",
        "--plan",
        plan.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--linear",
    ]);
    assert!(
        e.contains(&format!("{}:3:1: unknown parameter `kz`", plan.display())),
        "{e}"
    );
    let csv = dir.join("plan.csv");
    std::fs::write(&csv, "kq,cq,kq\n1e6,2e3,2e6\n").unwrap();
    let e = refused(&[
        "sweep",
        "--plan",
        csv.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--linear",
    ]);
    assert!(
        e.contains("plan.csv:1:3: column 3 repeats `kq` (column 1)"),
        "{e}"
    );
    assert!(!out.exists());
}

// --- Inputs overwritten by outputs ------------------------------------------

/// `sweep --out` onto the plan or the spec, `simulate --csv` onto the spec
/// or the profile, and the other commands' outputs onto the spec are
/// refused before any work, and the input is left as it was.
#[test]
fn no_output_overwrites_an_input() {
    let dir = scratch("inputs");
    let spec = dir.join("spec.toml");
    let original = std::fs::read_to_string(fixture("heave_pitch.toml")).unwrap();
    std::fs::write(&spec, &original).unwrap();
    let plan = dir.join("plan.toml");
    let plan_text = "[grid]\nk = [1e6, 2e6]\n";
    std::fs::write(&plan, plan_text).unwrap();
    let profile = dir.join("profile.csv");
    let profile_text = "t,z_r,phi_r\n0,0,0\n1,0.01,0\n";
    std::fs::write(&profile, profile_text).unwrap();
    let (s, p, f) = (
        spec.to_str().unwrap(),
        plan.to_str().unwrap(),
        profile.to_str().unwrap(),
    );
    // The same file through another path still counts.
    let s_again = format!("{}/./spec.toml", dir.display());
    let trains =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("generator/tests/fixtures/train");
    for file in ["two_car_train.toml", "two_body_car.toml"] {
        std::fs::copy(trains.join(file), dir.join(file)).unwrap();
    }
    let train = dir.join("two_car_train.toml").display().to_string();
    let template = dir.join("two_body_car.toml").display().to_string();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["sweep", s, "--plan", p, "--out", p, "--linear"],
            "is the plan",
        ),
        (
            vec!["sweep", s, "--plan", p, "--out", &s_again, "--linear"],
            "is the spec being swept",
        ),
        (
            vec![
                "simulate", s, "--model", "1", "--input", f, "--speed", "20", "--t-end", "0.5",
                "--csv", s,
            ],
            "is the spec",
        ),
        (
            vec![
                "simulate", s, "--model", "1", "--input", f, "--speed", "20", "--t-end", "0.5",
                "--csv", f,
            ],
            "is the guideway profile",
        ),
        (vec!["locus", s, "--csv", s], "is the spec"),
        (vec!["frf", s, "--speed", "20", "--svg", s], "is the spec"),
        (vec!["frf", s, "--speed", "20", "--csv", s], "is the spec"),
        (vec!["comfort", s, "--csv", s], "is the spec"),
        // A train's car template is an input too (docs/spec.md section 10).
        (
            vec!["locus", &train, "--csv", &template],
            "is a template of the spec",
        ),
        (
            vec!["sweep", &train, "--plan", p, "--out", &template, "--linear"],
            "is a template of the spec",
        ),
    ];
    for (args, what) in cases {
        let e = refused(&args);
        assert!(e.contains(what), "{args:?}: {e}");
        assert!(
            e.contains("writing it would replace the input"),
            "{args:?}: {e}"
        );
    }
    // A spec named like a study output, inside the study's directory.
    let report = dir.join("report.md");
    std::fs::write(&report, &original).unwrap();
    let e = refused(&[
        "study",
        report.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(e.contains("is the spec"), "{e}");
    assert_eq!(std::fs::read_to_string(&report).unwrap(), original);
    assert_eq!(std::fs::read_to_string(&spec).unwrap(), original);
    assert_eq!(std::fs::read_to_string(&plan).unwrap(), plan_text);
    assert_eq!(std::fs::read_to_string(&profile).unwrap(), profile_text);
}

// --- study ----------------------------------------------------------------

/// A valid spec without a lateral coordinate: the study skips the lateral
/// and combined transients with their reason instead of failing as a whole.
#[test]
fn the_study_skips_transients_a_spec_cannot_have() {
    let dir = scratch("study");
    let out = dir.join("study");
    let text = stdout(&[
        "study",
        &fixture("heave_pitch.toml"),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(text.contains("Study of `heave_pitch`"), "{text}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains(
            "## Transient: lateral step (Table 2)\n\nSkipped: the lateral step moves the input \
             of every coordinate that translates along y, but the spec has no coordinate \
             translating along y"
        ),
        "{report}"
    );
    assert!(report.contains("## Transient: combined lateral and vertical step (Table 3)"));
    // The sections it can have are there.
    assert!(report.contains("Ride comfort"), "{report}");
}

// --- Documentation that holds -------------------------------------------

/// docs/output.md: `K_input G` is the tyres' radial stiffness, so it is `K`
/// on the paper (tyres only) and not on the full vehicle, whose air springs
/// add 3.7e7 N/m that no tyre input carries.
#[test]
fn input_stiffness_through_the_section_is_the_tyres_stiffness() {
    let largest_difference = |spec: &str| -> f64 {
        let json: serde_json::Value =
            serde_json::from_str(&stdout(&["linear", spec, "--speed", "20", "--json"])).unwrap();
        let m = &json["matrices"];
        let rows = |name: &str| -> Vec<Vec<f64>> {
            m[name]
                .as_array()
                .unwrap()
                .iter()
                .map(|r| {
                    r.as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x.as_f64().unwrap())
                        .collect()
                })
                .collect()
        };
        let (k, k_input, g) = (rows("K"), rows("K_input"), rows("G"));
        let mut largest = 0.0f64;
        for (i, row) in k.iter().enumerate() {
            for (j, kij) in row.iter().enumerate() {
                let through: f64 = (0..g.len()).map(|t| k_input[i][t] * g[t][j]).sum();
                largest = largest.max((kij - through).abs());
            }
        }
        largest
    };
    assert!(largest_difference("paper") <= 1e-6);
    let full = largest_difference("full_vehicle");
    assert!((full / 3.72e7 - 1.0).abs() < 0.01, "{full}");
}
