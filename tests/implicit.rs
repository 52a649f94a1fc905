//! The implicit integrator (Radau IIA, `--method radau5`) and the stiffness
//! switch (`--method auto`) on the shipped specs: against the explicit
//! DOPRI5 on non-stiff runs (paper, full vehicle), and on a stiff one (the
//! full vehicle with nearly rigid air springs laterally, `ksy = 1e10 N/m`)
//! against a converged DOP853 reference, with the work each needs.

// Test helpers unwrap: any failure there is a test failure.
#![allow(clippy::unwrap_used)]

#[path = "common/cli.rs"]
mod cli;
use cli::{failure, monorail};
use monorail::commands::simulate::{simulate_spec, SimulateArgs};
use runtime::integrate::Method;
use runtime::simulate::SimulationResult;

/// The stiff case: the full vehicle's air springs laterally 1e10 N/m and
/// 1e8 N s/m, a nearly rigid, overdamped joint between the bogies and the
/// car body (eigenvalues near -c/m = -2e4 1/s, and -k/c = -100 1/s).
const STIFF: [&str; 2] = ["ksy=1e10", "csy=1e8"];
/// The same stiffness with the shipped damping (5e3 N s/m): the joint's
/// 340 Hz mode is excited by the step and rings (damping ratio 4e-4) above
/// the tolerance for the whole run, so any method must resolve it.
const RINGING: [&str; 1] = ["ksy=1e10"];

fn run(spec: &str, overrides: &[&str], method: Method, rtol: f64, atol: f64) -> SimulationResult {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let args = SimulateArgs {
        model: 4,
        t_end: 1.0,
        rtol,
        atol,
        method,
        ..SimulateArgs::default()
    };
    simulate_spec(Some(spec), &overrides, &args).unwrap()
}

/// Largest difference of the coordinates (m or rad) over the output samples.
fn coordinate_difference(a: &SimulationResult, b: &SimulationResult) -> f64 {
    assert_eq!(a.times, b.times);
    let n = a.description.coordinates.len();
    a.states
        .iter()
        .zip(&b.states)
        .flat_map(|(x, y)| (n..2 * n).map(move |k| (x[k] - y[k]).abs()))
        .fold(0.0, f64::max)
}

/// Largest relative difference of the summaries' force extremes, relative
/// to each tyre's largest radial force.
fn summary_difference(a: &SimulationResult, b: &SimulationResult) -> f64 {
    a.summary
        .iter()
        .zip(&b.summary)
        .map(|(x, y)| {
            let scale = x.max_radial_force.abs();
            [
                (x.max_radial_force - y.max_radial_force).abs(),
                (x.min_radial_force - y.min_radial_force).abs(),
                (x.max_abs_lateral_force - y.max_abs_lateral_force).abs(),
            ]
            .into_iter()
            .fold(0.0, f64::max)
                / scale
        })
        .fold(0.0, f64::max)
}

#[test]
fn radau5_agrees_with_dopri5_on_the_non_stiff_specs() {
    for spec in ["paper", "full_vehicle"] {
        let explicit = run(spec, &[], Method::Dopri5, 1e-9, 1e-11);
        let implicit = run(spec, &[], Method::Radau5, 1e-9, 1e-11);
        let dq = coordinate_difference(&explicit, &implicit);
        let ds = summary_difference(&explicit, &implicit);
        eprintln!(
            "{spec}: coordinates {dq:e}, summaries {ds:e}\n  dopri5 {:?}\n  radau5 {:?}",
            explicit.stats, implicit.stats
        );
        // The responses are about 1e-2 m: agreement to 1e-4 of them.
        assert!(dq < 1e-6, "{spec}: coordinates differ by {dq:e}");
        assert!(ds < 1e-6, "{spec}: summaries differ by {ds:e}");
        assert_eq!(explicit.lift_off.len(), implicit.lift_off.len(), "{spec}");
        assert!(implicit.stats.jacobian_evaluations > 0);
        // `auto` does not find them stiff: it is DOPRI5, bit for bit.
        let auto = run(spec, &[], Method::Auto, 1e-9, 1e-11);
        assert_eq!(auto.stats.stiff_from, None, "{spec}: {:?}", auto.stats);
        assert_eq!(auto.states, explicit.states, "{spec}");
    }
}

#[test]
fn radau5_converges_on_the_stiff_vehicle_with_ten_times_fewer_right_hand_sides() {
    // The converged reference is Radau IIA itself at rtol 1e-12 (an explicit
    // one costs half a million right-hand sides here); DOPRI5 at the
    // command line's tolerances agreeing with it to 1e-8 m checks it
    // independently (measured: 1e-14 between DOPRI5 and a DOP853 reference
    // at rtol 1e-12, 1.3e-9 for Radau IIA, over 1 s).
    let reference = run("full_vehicle", &STIFF, Method::Radau5, 1e-12, 1e-14);
    let explicit = run("full_vehicle", &STIFF, Method::Dopri5, 1e-8, 1e-10);
    let implicit = run("full_vehicle", &STIFF, Method::Radau5, 1e-8, 1e-10);
    let auto = run("full_vehicle", &STIFF, Method::Auto, 1e-8, 1e-10);
    let de = coordinate_difference(&reference, &explicit);
    let di = coordinate_difference(&reference, &implicit);
    let da = coordinate_difference(&reference, &auto);
    let si = summary_difference(&reference, &implicit);
    eprintln!(
        "stiff: dopri5 {de:e} {:?}\n  radau5 {di:e} (summaries {si:e}) {:?}\n  auto {da:e} {:?}\n  reference {:?}",
        explicit.stats, implicit.stats, auto.stats, reference.stats
    );
    assert!(de < 1e-8, "the reference differs from DOPRI5 by {de:e}");
    assert!(di < 1e-7, "radau5 differs from the reference by {di:e}");
    assert!(si < 1e-6, "radau5's summaries differ by {si:e}");
    assert!(da < 1e-7, "auto differs from the reference by {da:e}");
    assert!(
        10 * implicit.stats.rhs_calls <= explicit.stats.rhs_calls,
        "radau5 {:?} against dopri5 {:?}",
        implicit.stats,
        explicit.stats
    );
    // `auto` switches just after the step at 0.1 s and is about as cheap.
    let from = auto.stats.stiff_from.unwrap();
    assert!((0.1..0.2).contains(&from), "{:?}", auto.stats);
    assert!(10 * auto.stats.rhs_calls <= explicit.stats.rhs_calls);
}

#[test]
fn the_command_line_takes_every_method_and_reports_the_implicit_work() {
    for method in ["radau5", "auto"] {
        let out = monorail(&[
            "simulate",
            "paper",
            "--model",
            "4",
            "--input",
            "lateral-step",
            "--speed",
            "20",
            "--t-end",
            "0.5",
            "--method",
            method,
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{method}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let stats = &json["stats"];
        assert!(stats["steps"].as_u64().unwrap() > 0, "{method}: {stats}");
        // Radau's counters only where it ran: `auto` stays explicit here.
        assert_eq!(
            stats.get("jacobians").is_some(),
            method == "radau5",
            "{stats}"
        );
        assert!(stats.get("stiff_from").is_none(), "{stats}");
    }
    let stderr = failure(&[
        "simulate",
        "paper",
        "--model",
        "4",
        "--input",
        "lateral-step",
        "--speed",
        "20",
        "--t-end",
        "0.5",
        "--method",
        "rk4",
    ]);
    assert!(
        stderr.contains("radau5") && stderr.contains("auto"),
        "{stderr}"
    );
}

#[test]
fn radau5_converges_on_the_ringing_joint_too() {
    let reference = run("full_vehicle", &RINGING, Method::Dop853, 1e-12, 1e-14);
    let explicit = run("full_vehicle", &RINGING, Method::Dopri5, 1e-8, 1e-10);
    let implicit = run("full_vehicle", &RINGING, Method::Radau5, 1e-8, 1e-10);
    let de = coordinate_difference(&reference, &explicit);
    let di = coordinate_difference(&reference, &implicit);
    eprintln!(
        "ringing: dopri5 {de:e} {:?}\n  radau5 {di:e} {:?}",
        explicit.stats, implicit.stats
    );
    assert!(di < 1e-6, "radau5 differs from the reference by {di:e}");
}

#[test]
fn a_sweep_plan_names_the_implicit_methods() {
    for (name, method) in [("radau5", Method::Radau5), ("auto", Method::Auto)] {
        let plan = format!("[grid]\nM = [1]\n[simulate]\nmethod = \"{name}\"\n");
        let p = monorail::sweep::parse_toml_plan(&plan, "plan.toml").unwrap();
        assert_eq!(p.analyses.simulate.map(|s| s.method), Some(method));
    }
    let e = monorail::sweep::parse_toml_plan("[grid]\nM = [1]\n[simulate]\nmethod = 5\n", "n.toml")
        .unwrap_err();
    assert!(e.to_string().contains("radau5"), "{e}");
}
