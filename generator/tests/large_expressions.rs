//! Large spec expressions go through loading and derivation in near-linear
//! time (issue 10: a sum of 10^5 terms took 47 s in the parser; with that
//! fixed, locating each of its 10^5 symbols in the file took another 91 s,
//! quadratic in the expression's length). No timing is asserted: a quadratic
//! step makes this test take minutes, which is what shows it. The values are
//! checked against sums written by hand.

// Test helpers outside #[test] functions may unwrap: a failure is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use model_spec::{load_str, EMBEDDED_SPECS};

const PRELOAD: &str = "value = \"M*g/2\"";

fn paper_text() -> String {
    EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == "paper")
        .map(|(_, t)| t.to_string())
        .expect("paper spec")
}

fn paper_with_preload(expression: &str) -> model_spec::LoadedSpec {
    let text = paper_text();
    assert!(text.contains(PRELOAD));
    let edited = text.replacen(PRELOAD, &format!("value = \"{expression}\""), 1);
    load_str("large.toml", &edited).unwrap()
}

/// `F0_p = M*g/2 + (0*b + 1*b + ... + (n-1)*b) - b*n*(n-1)/2`: 10^5 symbol
/// occurrences whose sum is exactly zero, so the spec's equilibrium holds.
#[test]
fn a_preload_of_a_hundred_thousand_terms_loads_and_derives() {
    let n: u64 = 100_000;
    let terms: Vec<String> = (0..n).map(|i| format!("{i}*b")).collect();
    let total = n * (n - 1) / 2;
    let expression = format!("M*g/2 + {} - {total}*b", terms.join(" + "));
    let spec = paper_with_preload(&expression);
    let d = generator::derive(&spec).unwrap();
    let values = d.values().unwrap();
    let expected = 14000.0 * 9.81 / 2.0;
    let f0 = values["F0_p"];
    assert!(
        (f0 - expected).abs() <= 1e-9 * expected,
        "{f0} vs {expected}"
    );
}

/// A stiffness with a 30th power of a six-term sum (issue 10: expanded
/// without limit, 2 GB after 60 s) derives, and the model-1 stiffness keeps
/// its value: `kp (1 + 1e-30 (b + B + Hq + Hr + z0 + kappa)^30)` with the
/// paper's values, `(0.25 + 0.425 + 1.5 + 2.4 + 1.2 + 0.75)^30 = 6.525^30`.
#[test]
fn a_thirtieth_power_of_a_sum_in_a_stiffness_derives() {
    let text = paper_text();
    let plain = "stiffness = \"kp\"";
    assert!(text.contains(plain));
    let edited = text.replace(
        plain,
        "stiffness = \"kp*(1 + 1e-30*(b + B + Hq + Hr + z0 + kappa)^30)\"",
    );
    let spec = load_str("power.toml", &edited).unwrap();
    let d = generator::derive(&spec).unwrap();
    let m = d.linear_matrices_at(None).unwrap();
    let factor = 1.0 + 1e-30 * 6.525f64.powi(30);
    // K[z][z] of the paper: two running tyres, 2 kp, scaled by the factor.
    let expected = 2.0 * 1.2e6 * factor;
    let kzz = m.stiffness[1][1];
    assert!(
        (kzz - expected).abs() <= 1e-9 * expected,
        "{kzz} vs {expected}"
    );
}
