//! Lift-off: the paper spec with every guide and stabilising tyre made
//! unilateral (`contact_model = "unilateral"`), under a 40 mm lateral step.
//! The guide tyres' preload deflection is F0_q / kq = 13.5 mm and the
//! stabilising tyres' F0_r / kr the same, so a 40 mm step of `y_r` unloads
//! the tyres on one side completely: with a unilateral contact their radial
//! force is clamped at exactly zero and they carry no slip force; with the
//! paper's bilateral contact the force goes negative and the run reports
//! lift-off events.

// Test helpers outside `#[test]` functions may panic too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use generator::tape::tape_model;
use runtime::input::{Step, ThroughTyres};
use runtime::simulate::{simulate, SimulationOptions, SimulationResult};
use runtime::TapeModel;

const STEP_TIME: f64 = 0.1;
const STEP: f64 = 0.04;

fn paper_text() -> String {
    model_spec::EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == "paper")
        .map(|(_, t)| t.to_string())
        .expect("paper spec")
}

/// The paper spec with `contact_model = "unilateral"` on the q and r tyres.
fn unilateral_text() -> String {
    let mut out = String::new();
    let mut inserted = 0;
    for line in paper_text().lines() {
        out.push_str(line);
        out.push('\n');
        if line == "pair = \"q\"" || line == "pair = \"r\"" {
            out.push_str("contact_model = \"unilateral\"\n");
            inserted += 1;
        }
    }
    assert_eq!(inserted, 4, "q1, q2, r1, r2");
    out
}

/// Model 4 and its section gain `G` (tyres x coordinates).
fn model_of(text: &str) -> (TapeModel, Vec<Vec<f64>>) {
    let spec = model_spec::load_str("paper_unilateral.toml", text).expect("spec loads");
    let d = generator::derive(&spec).expect("spec derives");
    let gain = d.linear_matrices_at(None).expect("evaluates").section_gain;
    (tape_model(&d, 4).expect("tape"), gain)
}

fn run((model, gain): &(TapeModel, Vec<Vec<f64>>)) -> SimulationResult {
    // A lateral step of the cross-section, through the tyres' geometry.
    let step = Step {
        time: STEP_TIME,
        amplitude: vec![STEP, 0.0, 0.0],
        // The coordinates only name the step in its description.
        coordinates: vec![],
    };
    let input = ThroughTyres::new(step, gain).expect("rectangular");
    let options = SimulationOptions {
        t_end: 0.6,
        ..SimulationOptions::default()
    };
    simulate(model, &input, &[0.0; 6], &options).expect("the run finishes")
}

/// The guide-tyre preload of eq. (12), by hand: c2q tan(asin(kappa)/2).
fn guide_preload() -> f64 {
    3.0e4 * (0.75f64.asin() / 2.0).tan()
}

#[test]
fn unilateral_tyres_lift_off_with_zero_force_and_zero_slip_force() {
    let model = model_of(&unilateral_text());
    let result = run(&model);
    assert!(result.times.len() > 500);
    for (t, x) in result.times.iter().zip(&result.states) {
        assert!(
            x.iter().all(|v| v.is_finite()),
            "state not finite at {t}: {x:?}"
        );
    }
    let unilateral = ["q1", "q2", "r1", "r2"];
    let mut lifted = Vec::new();
    for name in unilateral {
        let i = result.tyre_index(name).expect("tyre");
        let series = result.tyre_series(i);
        let mut airborne_samples = 0;
        for ((t, o), x) in result.times.iter().zip(&series).zip(&result.states) {
            assert!(
                o.radial_force >= 0.0,
                "{name}: F_r = {} at {t}",
                o.radial_force
            );
            if *t < STEP_TIME {
                // At rest in equilibrium before the step: the preload.
                assert!(
                    (o.radial_force - guide_preload()).abs() < 1e-6 * guide_preload(),
                    "{name}: F_r = {} at rest",
                    o.radial_force
                );
                assert!(o.cornering_stiffness > 0.0);
            }
            if o.radial_force == 0.0 {
                airborne_samples += 1;
                assert_eq!(o.cornering_stiffness, 0.0, "{name} at {t}");
                assert_eq!(o.lateral_force, 0.0, "{name} at {t}: state {x:?}");
            }
        }
        if airborne_samples > 0 {
            lifted.push(name);
        }
    }
    // The step moves the guideway towards +y: the beam pulls away from the
    // tyres on its -y face (q1 and r1), whose compression jumps from
    // F0/k = 13.5 mm to 13.5 - 40 mm < 0, so they lift off at the step
    // instant itself (the tyres on the +y face may lift later, when the body
    // rebounds).
    for name in ["q1", "r1"] {
        assert!(lifted.contains(&name), "lifted: {lifted:?}");
        let first = result
            .lift_off
            .iter()
            .find(|l| l.tyre == name)
            .unwrap_or_else(|| panic!("no lift-off event for {name}: {:?}", result.lift_off));
        assert_eq!(first.time, STEP_TIME, "{first:?}");
    }
    for name in ["q2", "r2"] {
        if let Some(l) = result.lift_off.iter().find(|l| l.tyre == name) {
            assert!(l.time > STEP_TIME, "{l:?}");
        }
    }
    // Nothing lifts before the step.
    assert!(result.lift_off.iter().all(|l| l.time >= STEP_TIME));
    let q1 = result.tyre_summary("q1").expect("summary");
    assert_eq!(q1.min_radial_force, 0.0);
}

#[test]
fn bilateral_paper_spec_reports_lift_off_under_the_same_step() {
    let model = model_of(&paper_text());
    let result = run(&model);
    for x in &result.states {
        assert!(x.iter().all(|v| v.is_finite()));
    }
    assert!(!result.lift_off.is_empty(), "no lift-off reported");
    let q1 = result.tyre_summary("q1").expect("summary");
    // Bilateral: the spring pulls, the radial force goes negative.
    assert!(q1.min_radial_force < 0.0, "{q1:?}");
    let first = result.lift_off.first().expect("an event");
    assert!(first.time >= STEP_TIME, "{first:?}");
    assert!(
        result.lift_off.iter().any(|l| l.tyre == "q1"),
        "{:?}",
        result.lift_off
    );
}
