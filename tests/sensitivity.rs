//! `d lambda / d p` of model 1's modes (issue 23) against central finite
//! differences of the eigenvalues themselves.

// Test helpers unwrap: any failure there is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use monorail::analysis::modal_analysis;
use monorail::sensitivity::sensitivities;
use monorail::session::Session;
use nalgebra::Complex;

/// The eigenvalues of model 1 with `name` set to `value`, at `speed`.
fn eigenvalues(spec: &str, name: &str, value: f64, speed: f64) -> Vec<Complex<f64>> {
    let s = Session::open(Some(spec), &[format!("{name}={value:e}")]).unwrap();
    modal_analysis(&s, speed)
        .unwrap()
        .modes
        .iter()
        .map(|m| m.mode.eigenvalue)
        .collect()
}

fn nearest(list: &[Complex<f64>], to: Complex<f64>) -> Complex<f64> {
    *list
        .iter()
        .min_by(|a, b| (*a - to).norm().total_cmp(&(*b - to).norm()))
        .unwrap()
}

#[test]
fn eigenvalue_derivatives_match_finite_differences() {
    for (spec, speed, names) in [
        ("paper", 20.0, &["kq", "M", "Ix", "c1q", "cp", "Vx"][..]),
        ("full_vehicle", 20.0, &["ksy", "Mc", "cd", "kq"][..]),
    ] {
        let s = Session::open(Some(spec), &[]).unwrap();
        let exact = sensitivities(&s, speed).unwrap();
        for name in names {
            let k = exact
                .parameters
                .iter()
                .position(|(p, _)| p == name)
                .unwrap();
            let p = exact.parameters[k].1;
            let h = 1e-5 * p.abs();
            let (up, down) = if *name == "Vx" {
                (Vec::new(), Vec::new())
            } else {
                (
                    eigenvalues(spec, name, p + h, speed),
                    eigenvalues(spec, name, p - h, speed),
                )
            };
            for m in &exact.modes {
                let lambda = m.mode.mode.eigenvalue;
                let (a, b) = if *name == "Vx" {
                    let at = |v: f64| {
                        modal_analysis(&s, v)
                            .unwrap()
                            .modes
                            .iter()
                            .map(|m| m.mode.eigenvalue)
                            .collect::<Vec<_>>()
                    };
                    (nearest(&at(p + h), lambda), nearest(&at(p - h), lambda))
                } else {
                    (nearest(&up, lambda), nearest(&down, lambda))
                };
                let difference = (a - b) / (2.0 * h);
                let d = m.eigenvalue[k];
                // The differences' own error: the eigenvalues' rounding
                // (about 1e-13 |lambda|) over the step h = 1e-5 p.
                let tolerance = 1e-5 * d.norm() + 1e-8 * lambda.norm() / p.abs();
                assert!(
                    (difference - d).norm() <= tolerance,
                    "{spec} {} d/d{name}: exact {d} against {difference}",
                    m.mode.name
                );
            }
        }
    }
}
