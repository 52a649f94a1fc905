//! Ride comfort (issue 12): on the paper spec, the spectral comfort sweep of
//! model 1 over 53 speeds (4-30 m/s every 0.5 m/s) and 1000 frequencies per
//! speed at the CoM, against the modal sweep over the same speeds (the
//! baseline, measured in the same run); and a 60 s simulation of model 4 on
//! a random profile (1000 cosines per surface) with the comfort numbers,
//! for the paper spec and for the 15-DOF full vehicle.

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use divan::black_box;
use monorail::analysis::modal_analysis;
use monorail::comfort::{default_points, spectral, time_domain, ComfortInputs, Realisation};
use monorail::session::Session;

fn main() {
    divan::main();
}

fn inputs() -> ComfortInputs {
    ComfortInputs::iso8608_class_a(1000)
}

fn speeds() -> Vec<f64> {
    (0..53).map(|k| 4.0 + 0.5 * f64::from(k)).collect()
}

/// The spectral sweep: 53 speeds x 1000 frequencies x 2 surfaces.
#[divan::bench(sample_count = 10)]
fn spectral_sweep_53_speeds_1000_frequencies(b: divan::Bencher) {
    let s = Session::open(Some("paper"), &[]).unwrap();
    let (speeds, inputs, points) = (speeds(), inputs(), default_points(&s).unwrap());
    b.bench(|| {
        spectral(&s, black_box(&speeds), &points, &inputs)
            .unwrap()
            .len()
    });
}

/// The baseline: the modal analysis at the same 53 speeds.
#[divan::bench(sample_count = 10)]
fn modal_sweep_53_speeds(b: divan::Bencher) {
    let s = Session::open(Some("paper"), &[]).unwrap();
    let speeds = speeds();
    b.bench(|| {
        speeds
            .iter()
            .map(|&v| modal_analysis(&s, black_box(v)).unwrap().modes.len())
            .sum::<usize>()
    });
}

/// 60 s of model 4 on a random profile, with the comfort numbers.
#[divan::bench(sample_count = 3)]
fn random_profile_60s_model4(b: divan::Bencher) {
    let s = Session::open(Some("paper"), &[]).unwrap();
    let (inputs, points) = (inputs(), default_points(&s).unwrap());
    let realisation = Realisation {
        duration: 60.0,
        seed: 1,
        components: 1000,
    };
    b.bench(|| {
        time_domain(&s, 4, black_box(20.0), &points, &inputs, &realisation)
            .unwrap()
            .len()
    });
}

/// 60 s of the full vehicle's model 4 (15 DOF, 20 tyres) on a random
/// profile, with the comfort numbers at its three default car-body points
/// (target < 1 s).
#[divan::bench(sample_count = 3)]
fn full_vehicle_random_profile_60s_model4(b: divan::Bencher) {
    let s = Session::open(Some("full_vehicle"), &[]).unwrap();
    let (inputs, points) = (inputs(), default_points(&s).unwrap());
    let realisation = Realisation {
        duration: 60.0,
        seed: 1,
        components: 1000,
    };
    b.bench(|| {
        time_domain(&s, 4, black_box(20.0), &points, &inputs, &realisation)
            .unwrap()
            .len()
    });
}
