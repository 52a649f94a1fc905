//! Numerical faults of specs and runs are reported as errors that say what
//! and where, never as a panic or silently wrong numbers: a right-hand side
//! that is not finite, and a zero forward speed set after loading.

// Test helpers outside `#[test]` functions may panic too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use generator::tape::tape_model;
use runtime::input::Steps;
use runtime::integrate::{dopri5, Dopri5Options, IntegrationError};
use runtime::simulate::{simulate, SimulationError, SimulationOptions};

fn paper() -> model_spec::LoadedSpec {
    model_spec::embedded_spec("paper")
        .expect("embedded")
        .expect("loads")
}

#[test]
fn a_slip_velocity_dividing_by_zero_makes_the_rhs_non_finite() {
    // q2's slip velocity of the paper spec is
    // `zdot + thetadot*((B - y) + Hq^2/(B - y))`: at y = B it divides by zero.
    // Its slip force acts along z, so the z equation (state component 1,
    // the rate `zdot`) is the first non-finite one; the y equation is not
    // touched by it.
    let d = generator::derive(&paper()).expect("derives");
    let model = tape_model(&d, 4).expect("tape");
    let b = 0.425;
    // (ydot, zdot, thetadot, y, z, theta)
    let x0 = [0.0, 0.0, 0.1, b, 0.0, 0.0];
    // The integrator alone reports the right-hand side.
    let err = dopri5(
        &model,
        &Steps(vec![]),
        &x0,
        0.0,
        &[],
        1.0,
        &Dopri5Options::default(),
        &mut |_, _| {},
    )
    .expect_err("the integration cannot start");
    match &err {
        IntegrationError::NonFiniteRhs {
            time, index, name, ..
        } => {
            assert_eq!(*time, 0.0);
            assert_eq!(*index, 1);
            assert_eq!(name, "zdot");
        }
        other => panic!("expected a non-finite right-hand side, got {other:?}"),
    }
    let message = err.to_string();
    assert!(message.contains("zdot"), "{message}");
    // A simulation samples the tyre outputs first and names the tyre: q2's
    // slip velocity, hence its lateral force, is infinite.
    let err = simulate(&model, &Steps(vec![]), &x0, &SimulationOptions::default())
        .expect_err("the run cannot start");
    match &err {
        SimulationError::NonFiniteTyreOutput {
            tyre,
            time,
            quantity,
            value,
        } => {
            assert_eq!(tyre, "q2");
            assert_eq!(*time, 0.0);
            assert_eq!(*quantity, "lateral force");
            assert!(!value.is_finite());
        }
        other => panic!("expected a non-finite tyre output, got {other:?}"),
    }
    // The other tyres are fine there: q1's slip velocity divides by B + y.
    let mut outputs = vec![runtime::TyreOutput::default(); 6];
    runtime::Model::tyre_outputs(&model, 0.0, &x0, &[0.0; 3], &mut outputs);
    assert!(outputs[2].lateral_force.is_finite(), "{:?}", outputs[2]);
}

#[test]
fn a_zero_speed_set_after_loading_is_refused_by_the_generator() {
    let mut spec = paper();
    spec.set_parameter("Vx", 0.0).expect("Vx is a parameter");
    let err = match generator::derive(&spec) {
        Err(e) => e,
        Ok(_) => panic!("derived at zero speed"),
    };
    assert!(err.message().contains("`Vx`"), "{err}");
    assert!(err.message().contains("is set to 0"), "{err}");
    // The file says 20 m/s, so the error points at `speed = "Vx"`, the line
    // that makes `Vx` the speed, rather than at the value in the file.
    let location = err.location().expect("a location");
    let line = spec
        .source
        .text
        .lines()
        .position(|l| l == "speed = \"Vx\"")
        .expect("speed line")
        + 1;
    assert_eq!(location.line, line, "{err}");
    // A negative speed is a valid forward speed (slip forces use |Vx|).
    let mut spec = paper();
    spec.set_parameter("Vx", -20.0).expect("settable");
    assert!(generator::derive(&spec).is_ok());
}
