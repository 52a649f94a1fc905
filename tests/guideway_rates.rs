//! The radial dampers see the guideway's rate: a continuous cross-section
//! motion reaches each tyre as `w = G x_r` and `wdot = G xdot_r`, a step as
//! `w` alone (its rate is an impulse, absorbed by the integrator's restart).

// Test helpers outside #[test] functions may unwrap: a failure is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use monorail::analysis::run_model;
use monorail::session::Session;
use runtime::input::{lateral_step, Profile};
use runtime::simulate::{SimulationOptions, SimulationResult};

/// A 10 mm lateral ramp of the cross-section from t = 0.1 s to 0.11 s.
const RAMP: &str = "t,y_r,z_r,theta_r\n0,0,0,0\n0.1,0,0,0\n0.11,0.01,0,0\n";

fn options() -> SimulationOptions {
    SimulationOptions {
        t_end: 0.3,
        output_step: 1e-3,
        ..SimulationOptions::default()
    }
}

fn guide_force(r: &SimulationResult, tyre: &str, t: f64) -> f64 {
    let i = r.tyre_index(tyre).unwrap();
    let k = r.times.iter().position(|&s| (s - t).abs() < 1e-9).unwrap();
    r.tyre_series(i)[k].radial_force
}

#[test]
fn a_ramp_loads_the_dampers_a_step_does_not() {
    let s = Session::open(Some("paper"), &[]).unwrap();
    let names: Vec<String> = s.coordinates().iter().map(|c| c.input.clone()).collect();
    let ramp = Profile::parse(RAMP, "ramp.csv", &names, 20.0).unwrap();
    let input = s.through_tyres(ramp, 20.0).unwrap();
    let r = run_model(&s, 1, 20.0, &input, &options()).unwrap();
    // By hand, 1 ms into the ramp, before the body has moved noticeably:
    // q1's face (radial direction -y) moves away from the tyre, w_q1 = -1 mm
    // at wdot_q1 = -1 m/s, so F_q1 = F0_q + kq w + cq wdot
    // = 13542.5 - 1000 - 3000 N; the body's motion (a few micrometres by
    // then) changes this by well under 100 N. Without the rate it would be
    // 12542.5 N.
    let f0q = 3.0e4 * ((0.75f64).asin() / 2.0).tan();
    let f = guide_force(&r, "q1", 0.101);
    assert!((f - (f0q - 4000.0)).abs() < 100.0, "F_q1(0.101) = {f}");
    let f = guide_force(&r, "q2", 0.101);
    assert!((f - (f0q + 4000.0)).abs() < 100.0, "F_q2(0.101) = {f}");
    // After the ramp the rate is zero again: the damper force is the body's.
    let q1_min = r.tyre_summary("q1").unwrap().min_radial_force;
    assert!(q1_min < f0q - 4000.0, "{q1_min}");

    // The paper's step: the same 10 mm, but no rate (the impulse is the
    // restart). 1 ms after it, F_q1 = F0_q - kq * 10 mm plus the body's
    // response, never the 10^4 N of a damper seeing 1 m/s.
    let step = s
        .through_tyres(lateral_step(&s.coordinates()).unwrap(), 20.0)
        .unwrap();
    let r = run_model(&s, 1, 20.0, &step, &options()).unwrap();
    let f = guide_force(&r, "q1", 0.101);
    assert!((f - (f0q - 1.0e4)).abs() < 1500.0, "F_q1(0.101) = {f}");
}
