//! Ride comfort: (a) the linear model's spectral integration and (b) a
//! time-domain simulation of model 1 on a realisation of the same spectra
//! agree within a tolerance derived from the record length.

// Test helpers outside test functions may unwrap: a failure is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use monorail::comfort::{
    default_points, effective_bandwidth, points_of, spectral, time_domain, ComfortInputs,
    Realisation,
};
use monorail::session::Session;

/// The class-A inputs of these tests, 400 frequencies.
fn inputs() -> ComfortInputs {
    ComfortInputs::iso8608_class_a(400)
}

/// Model 1 of the paper at 20 m/s, at the CoM and at a floor point off the
/// roll axis. The simulation's `a_w^2` is a time average over `T = 60 s`
/// (62 s less the 2 s start from rest) of a process whose weighted spectrum
/// has the effective bandwidth `B_e = (int G)^2 / int G^2`: its relative
/// standard deviation is `1 / sqrt(B_e T)` (Bendat & Piersol 2010, eq.
/// 8.128), that of `a_w` half of it. Three standard deviations, plus 2 %
/// for the Welch estimate's resolution (0.1 Hz bins against resonances of
/// about 1 Hz width) and the central differences, is the tolerance. The
/// same holds for Sperling's index, whose band powers enter to the power
/// 0.15.
#[test]
fn spectral_and_time_domain_comfort_agree_on_model_1() {
    let s = Session::open(Some("paper"), &[]).unwrap();
    let points = points_of(
        &s,
        &["CoM=0,0,0".to_string(), "floor_side=0,1.0,0.8".to_string()],
    )
    .unwrap();
    let speed = 20.0;
    let record = 60.0;
    let a = spectral(&s, &[speed], &points, &inputs()).unwrap();
    let realisation = Realisation {
        duration: record + 2.0,
        seed: 11,
        components: 300,
    };
    let b = time_domain(&s, 1, speed, &points, &inputs(), &realisation).unwrap();
    for ((x, y), p) in a.iter().zip(&b).zip(&points) {
        for (vertical, (aw_a, aw_b), (wz_a, wz_b)) in [
            (
                true,
                (x.a_w_vertical, y.a_w_vertical),
                (x.wz_vertical, y.wz_vertical),
            ),
            (
                false,
                (x.a_w_lateral, y.a_w_lateral),
                (x.wz_lateral, y.wz_lateral),
            ),
        ] {
            let be = effective_bandwidth(&s, speed, p, &inputs(), vertical).unwrap();
            let tolerance = 3.0 * 0.5 / (be * record).sqrt() + 0.02;
            assert!(
                (aw_b / aw_a - 1.0).abs() < tolerance,
                "{} vertical {vertical}: a_w {aw_a} (spectral) vs {aw_b} (simulated), tolerance {tolerance}",
                p.name
            );
            assert!(
                (wz_b / wz_a - 1.0).abs() < tolerance,
                "{} vertical {vertical}: Wz {wz_a} vs {wz_b}, tolerance {tolerance}",
                p.name
            );
        }
    }
}

#[test]
fn comfort_gets_worse_with_speed_on_a_power_law_guideway() {
    // Phi ~ Omega^-2: the time spectrum S(f) = 2 pi Phi(2 pi f / V) / V
    // grows like V, so every a_w grows with the speed.
    let s = Session::open(Some("paper"), &[]).unwrap();
    let values = spectral(
        &s,
        &[10.0, 20.0, 30.0],
        &default_points(&s).unwrap(),
        &inputs(),
    )
    .unwrap();
    for pair in values.windows(2) {
        assert!(pair[1].a_w_vertical > pair[0].a_w_vertical, "{pair:?}");
        assert!(pair[1].a_w_lateral > pair[0].a_w_lateral, "{pair:?}");
    }
}
