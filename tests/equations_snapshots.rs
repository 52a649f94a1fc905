//! The derived equations of every model of every shipped spec: this is what a
//! reviewer reads when the physics changes (review each `.snap` diff).

// Test helpers outside #[test] functions may unwrap: a failure is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use generator::equations::{listing, Format};
use model_spec::{embedded_spec, CHECKED_IN_SPECS};

#[test]
fn equations_of_every_shipped_spec() {
    // The train's listing is its four cars' and couplers' (some 6 800
    // lines, not reviewable as a snapshot); its equations are tested as
    // the train written out (generator/tests/train_composition.rs).
    for name in CHECKED_IN_SPECS {
        let spec = embedded_spec(name).expect("embedded").expect("loads");
        let d = generator::derive(&spec).expect("derives");
        insta::assert_snapshot!(format!("equations_{name}"), listing(&d, &[], Format::Text));
    }
}

#[test]
fn latex_listing_of_model_1() {
    let spec = embedded_spec("paper").expect("embedded").expect("loads");
    let d = generator::derive(&spec).expect("derives");
    insta::assert_snapshot!(
        "equations_paper_model1_latex",
        listing(&d, &[1], Format::Latex)
    );
}

#[test]
fn the_listing_shows_what_the_plan_reuses_and_shares() {
    let spec = embedded_spec("paper").expect("embedded").expect("loads");
    let d = generator::derive(&spec).expect("derives");
    let text = listing(&d, &[1], Format::Text);
    // Each tyre's compression is the body's motion plus its own guideway
    // input, and its rate carries the guideway's rate: the two side faces
    // may move independently, so q2's compression is no longer q1's negation.
    assert!(text.contains("dS_q1 = Hq*theta + w_q1 + y\n"), "{text}");
    assert!(text.contains("dS_q2 = -Hq*theta + w_q2 - y\n"), "{text}");
    assert!(
        text.contains("dSdot_q1 = Hq*thetadot + wdot_q1 + ydot\n"),
        "{text}"
    );
    // In model 1 both running tyres have the same slip velocity law.
    assert!(text.contains("V_s_p2 = V_s_p1 = "), "{text}");
    // A fresh stage is not marked as a reuse.
    assert!(!text.contains("dS_q2 = -dS_q1"), "{text}");
}
