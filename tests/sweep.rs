//! `monorail sweep`: a parallel sweep equals the serial one exactly, each row
//! is what `simulate` and `linear` say at that point, a failing point keeps
//! its row, and a bad plan is refused with its file:line:col.

// Test helpers unwrap: any failure there is a test failure.
#![allow(clippy::unwrap_used)]

#[path = "common/cli.rs"]
mod cli;
use cli::{failure, monorail};
use monorail::session::Session;
use monorail::sweep::{parse_csv_plan, parse_toml_plan, run, to_csv, Cell};

const GRID: &str = "
[grid]
M = [13000, 15000]
Vx = [10, 20, 30]

[simulate]
model = 2
t_end = 0.5

[linear]
";

#[test]
fn a_parallel_sweep_equals_the_serial_one_bit_for_bit() {
    let base = Session::open(Some("paper"), &[]).unwrap();
    let plan = parse_toml_plan(GRID, "grid.toml").unwrap();
    assert_eq!(plan.points.len(), 6);
    let serial = run(&base, &plan, Some(1)).unwrap();
    let parallel = run(&base, &plan, Some(2)).unwrap();
    assert_eq!(serial, parallel);
    assert_eq!(
        to_csv(&base, &plan, &serial).unwrap(),
        to_csv(&base, &plan, &parallel).unwrap()
    );
    // Plan order: the last axis fastest, numbered from 1.
    let order: Vec<(usize, f64, f64)> = serial
        .iter()
        .map(|r| (r.point, r.values.0[0].1, r.values.0[1].1))
        .collect();
    assert_eq!(order[0], (1, 13000.0, 10.0));
    assert_eq!(order[1], (2, 13000.0, 20.0));
    assert_eq!(order[3], (4, 15000.0, 10.0));
    assert!(
        serial.iter().all(|r| r.cells[0] == Cell::Empty),
        "{serial:?}"
    );
}

/// Equal up to the last bit or two: serde_json's default float parser is
/// not correctly rounded (it can land one ulp off the printed number).
fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 2.0 * f64::EPSILON * b.abs()
}

/// The field of `column` in the CSV row `row` (1-based data row).
fn field(table: &str, row: usize, column: &str) -> String {
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == column).unwrap();
    lines
        .nth(row - 1)
        .unwrap()
        .split(',')
        .nth(k)
        .unwrap()
        .to_string()
}

#[test]
fn a_row_is_what_simulate_and_linear_say_at_that_point() {
    let dir = std::env::temp_dir().join(format!("monorail-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plan = dir.join("plan.csv");
    std::fs::write(&plan, "M,Vx\n13000,10\n15000,25\n").unwrap();
    let out = dir.join("out.csv");
    let run = monorail(&[
        "sweep",
        "paper",
        "--plan",
        plan.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--model",
        "3",
        "--t-end",
        "0.4",
        "--linear",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(String::from_utf8_lossy(&run.stdout).contains("2 points, 0 failed"));
    let table = std::fs::read_to_string(&out).unwrap();
    let sim = monorail(&[
        "simulate",
        "paper",
        "--set",
        "M=15000",
        "--model",
        "3",
        "--input",
        "lateral-step",
        "--speed",
        "25",
        "--t-end",
        "0.4",
        "--json",
    ]);
    assert!(sim.status.success());
    let sim: serde_json::Value = serde_json::from_slice(&sim.stdout).unwrap();
    let tyres = sim["summary"].as_object().unwrap();
    assert!(!tyres.is_empty());
    for (tyre, s) in tyres {
        for what in [
            "max_radial_force",
            "min_radial_force",
            "max_abs_lateral_force",
        ] {
            let swept: f64 = field(&table, 2, &format!("{tyre}.{what}")).parse().unwrap();
            let cli = s[what].as_f64().unwrap();
            assert!(same(swept, cli), "{tyre}.{what}: {swept} vs {cli}");
        }
    }
    let lin = monorail(&[
        "linear", "paper", "--set", "M=15000", "--speed", "25", "--json",
    ]);
    let lin: serde_json::Value = serde_json::from_slice(&lin.stdout).unwrap();
    let least = lin["modes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["pole"] != "neutral")
        .map(|m| m["damping_ratio"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    let swept: f64 = field(&table, 2, "min_damping_ratio").parse().unwrap();
    assert!(same(swept, least), "{swept} vs {least}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failing_point_keeps_its_row_and_the_sweep_goes_on() {
    let base = Session::open(Some("paper"), &[]).unwrap();
    let mut plan = parse_csv_plan("M,Vx\n14000,20\n-5,20\n14000,15\n", "p.csv").unwrap();
    plan.analyses.linear = true;
    let rows = run(&base, &plan, None).unwrap();
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[0].cells[0], Cell::Empty);
    match &rows[1].cells[0] {
        // The spec error, located in the spec, on one line.
        Cell::Text(e) => {
            assert!(e.contains("paper.toml:") && e.contains("mass"), "{e}");
            assert!(!e.contains('\n'));
        }
        other => panic!("{other:?}"),
    }
    assert!(rows[1].cells[1..].iter().all(|c| *c == Cell::Empty));
    assert!(matches!(rows[2].cells[1], Cell::Number(z) if z > 0.0));
}

#[test]
fn a_sample_is_reproducible_and_stays_in_its_ranges() {
    let text = "[sample]\ncount = 50\nseed = 3\n[sample.uniform]\nkp = [8e5, 1.2e6]\n\n[linear]\n";
    let a = parse_toml_plan(text, "s.toml").unwrap();
    let b = parse_toml_plan(text, "s.toml").unwrap();
    assert_eq!(a, b);
    assert_eq!(a.points.len(), 50);
    assert!(a.points.iter().all(|p| (8e5..=1.2e6).contains(&p.0[0].1)));
    let distinct: std::collections::BTreeSet<u64> =
        a.points.iter().map(|p| p.0[0].1.to_bits()).collect();
    assert_eq!(distinct.len(), 50);
}

#[test]
fn a_grid_is_ordered_by_parameter_name_whatever_the_file_order() {
    let text = "[grid]\nVx = [10, 20]\nM = [14000, 15000]\n[linear]\n";
    let plan = parse_toml_plan(text, "g.toml").unwrap();
    assert_eq!(plan.parameters, ["M", "Vx"]);
    assert_eq!(
        plan.points[1].0,
        [("M".to_string(), 14000.0), ("Vx".to_string(), 20.0)]
    );
}

#[test]
fn a_list_of_points_keeps_its_order() {
    let text = "[[points]]\nM = 14000\nVx = 10\n[[points]]\nVx = 20\nM = 15000\n[linear]\n";
    let plan = parse_toml_plan(text, "p.toml").unwrap();
    assert_eq!(plan.parameters, ["M", "Vx"]);
    assert_eq!(
        plan.points[1].0,
        [("M".to_string(), 15000.0), ("Vx".to_string(), 20.0)]
    );
}

#[test]
fn bad_plans_are_refused_with_their_place() {
    let e = parse_toml_plan("[grid]\nM = \"heavy\"\n[linear]\n", "bad.toml").unwrap_err();
    assert!(e.to_string().starts_with("bad.toml:2:1: grid `M`"), "{e}");
    let e = parse_toml_plan("[grid\nM = 1\n", "syntax.toml").unwrap_err();
    assert!(e.to_string().starts_with("syntax.toml:1:"), "{e}");
    let e = parse_csv_plan("M,Vx\n14000,fast\n", "bad.csv").unwrap_err();
    assert!(e.to_string().starts_with("bad.csv:2:2: `fast`"), "{e}");
    let e = parse_toml_plan("[grid]\nM = [1]\n[[points]]\nM = 1\n", "two.toml").unwrap_err();
    assert!(e.to_string().contains("exactly one of"), "{e}");
    let e = parse_toml_plan("[[points]]\nM = 1\n[[points]]\nVx = 2\n", "gap.toml").unwrap_err();
    assert!(e.to_string().contains("point 1 does not set `Vx`"), "{e}");
    let e = parse_toml_plan("[grid]\nM = [1]\n[simulate]\nmodel = 7\n", "m.toml").unwrap_err();
    assert!(
        e.to_string().starts_with("m.toml:4:1: `model` must be"),
        "{e}"
    );
    let e =
        parse_toml_plan("[grid]\nM = [1]\n[simulate]\nmethod = \"rk4\"\n", "i.toml").unwrap_err();
    assert!(
        e.to_string()
            .starts_with("i.toml:4:1: unknown integration method `rk4`"),
        "{e}"
    );
    let p = parse_toml_plan(
        "[grid]\nM = [1]\n[simulate]\nmethod = \"dop853\"\n",
        "ok.toml",
    )
    .unwrap();
    assert_eq!(
        p.analyses.simulate.map(|s| s.method),
        Some(runtime::integrate::Method::Dop853)
    );
}

#[test]
fn the_command_refuses_a_coordinate_and_an_empty_analysis() {
    let dir = std::env::temp_dir().join(format!("monorail-sweep-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plan = dir.join("plan.toml");
    let out = dir.join("out.csv");
    std::fs::write(&plan, "[grid]\ny = [1, 2]\n[linear]\n").unwrap();
    let args = [
        "sweep",
        "--plan",
        plan.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    let e = failure(&args);
    assert!(e.contains("`y` is a coordinate, not a parameter"), "{e}");
    std::fs::write(&plan, "[grid]\nM = [14000]\n").unwrap();
    let e = failure(&args);
    assert!(e.contains("runs nothing"), "{e}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
