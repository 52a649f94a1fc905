//! The derived equations of every model of every shipped spec: this is what a
//! reviewer reads when the physics changes (review each `.snap` diff).

// Test helpers outside #[test] functions may unwrap: a failure is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use generator::equations::{listing, Format};
use model_spec::{embedded_spec, EMBEDDED_SPECS};

#[test]
fn equations_of_every_shipped_spec() {
    for (name, _) in EMBEDDED_SPECS {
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
