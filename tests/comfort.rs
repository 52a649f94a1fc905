//! Ride comfort: (a) the linear model's spectral integration and (b) a
//! time-domain simulation of model 1 on a realisation of the same spectra
//! agree within a tolerance derived from the record length.

// Test helpers outside test functions may unwrap: a failure is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use monorail::comfort::{
    default_points, points_of, spectral, speed_model, surfaces, time_domain, BodyPoint,
    ComfortInputs, Realisation,
};
use monorail::session::Session;
use runtime::comfort::{RandomProfile, WD, WK};
use std::f64::consts::PI;

/// The relative standard deviation of the simulated `a_w` over the random
/// phases of the realisation (docs/comfort.md, "The scatter of the
/// time-domain estimate"). The weighted acceleration at the point is a sum
/// of cosines `sum_p c_p cos(2 pi f_p t + xi_p)`, one per component `p` of
/// every surface, `c_p = |W(f_p) H_p(f_p)| A_p` with the realisation's
/// amplitudes `A_p` (not random) and the phases `xi_p` independent and
/// uniform. Welch's estimate of the mean square averages `a^2` with the
/// kernel of its overlapping Hann segments, whose Fourier transform is
/// `V(d) = (1/K sum_s e^(2 pi i d t_s)) (sum_n w_n^2 e^(2 pi i d n dt) /
/// sum_n w_n^2)`; so `m^ = sum_p c_p^2/2 + sum_{p<q} c_p c_q Re(e^(i(xi_p -
/// xi_q)) V(f_p - f_q))` and, the pair terms being uncorrelated with
/// variance `(c_p c_q |V|)^2 / 2`, `Var(m^) = sum_{p<q} (c_p c_q V)^2 / 2`.
/// `a_w = sqrt(m^)`: half the relative deviation.
fn phase_scatter(
    s: &Session,
    speed: f64,
    point: &BodyPoint,
    realisation: &Realisation,
    vertical: bool,
) -> f64 {
    let inputs = inputs();
    let m = speed_model(s, speed).unwrap();
    let row = point.row(&s.coordinates(), if vertical { 2 } else { 1 });
    let weighting = if vertical { WK } else { WD };
    let band = inputs.grid(speed);
    let (lo, hi) = (band[0], band[band.len() - 1]);
    // The components of every surface inside the band: (index on the
    // realisation's wavenumber grid, c). Every surface has the same grid, so
    // two components are `(k_p - k_q) df` apart, `df = Vx dOmega / (2 pi)`.
    let mut components = Vec::new();
    let mut df = 0.0;
    for surface in surfaces(s).unwrap() {
        let profile = RandomProfile::new(
            inputs.spectrum(&surface),
            inputs.wavelengths.0,
            inputs.wavelengths.1,
            realisation.components,
            realisation.seed,
        );
        df = (profile.wavenumbers[1] - profile.wavenumbers[0]) * speed / (2.0 * PI);
        for (k, (omega, a)) in profile
            .wavenumbers
            .iter()
            .zip(&profile.amplitudes)
            .enumerate()
        {
            let f = omega * speed / (2.0 * PI);
            if f >= lo && f <= hi {
                let h = m.acceleration(&row, &surface, f).unwrap();
                components.push((k, weighting.gain(f) * h.norm() * a));
            }
        }
    }
    // Welch's segments: 4096 samples every 2.5 ms, 50 % overlap, over the
    // record less the 2 s start (and the two samples the central
    // differences lose).
    let (dt, segment) = (2.5e-3, 4096usize);
    let samples =
        ((realisation.duration / dt) as usize + 1).saturating_sub(2 + (2.0 / dt) as usize);
    let count = (samples - segment) / (segment / 2) + 1;
    let window: Vec<f64> = (0..segment)
        .map(|k| (0.5 - 0.5 * (2.0 * PI * k as f64 / segment as f64).cos()).powi(2))
        .collect();
    let power: f64 = window.iter().sum();
    let kernel: Vec<f64> = (0..realisation.components)
        .map(|shift| {
            let d = shift as f64 * df;
            let (mut re, mut im) = (0.0, 0.0);
            for (n, w) in window.iter().enumerate() {
                let x = 2.0 * PI * d * n as f64 * dt;
                re += w * x.cos();
                im += w * x.sin();
            }
            let (mut cr, mut ci) = (0.0, 0.0);
            for k in 0..count {
                let x = 2.0 * PI * d * (k * segment / 2) as f64 * dt;
                cr += x.cos();
                ci += x.sin();
            }
            (re * re + im * im).sqrt() / power * (cr * cr + ci * ci).sqrt() / count as f64
        })
        .collect();
    let mean: f64 = components.iter().map(|(_, c)| c * c / 2.0).sum();
    let mut variance = 0.0;
    for (i, (kp, cp)) in components.iter().enumerate() {
        for (kq, cq) in &components[i + 1..] {
            let v = kernel[kp.abs_diff(*kq)];
            variance += (cp * cq * v).powi(2) / 2.0;
        }
    }
    0.5 * variance.sqrt() / mean
}

/// The class-A inputs of these tests, 400 frequencies.
fn inputs() -> ComfortInputs {
    ComfortInputs::iso8608_class_a(400)
}

/// Model 1 of the paper at 20 m/s, at the CoM and at a floor point off the
/// roll axis. The simulation's `a_w` scatters about the spectral value only
/// through the realisation's random phases: [`phase_scatter`] gives its
/// standard deviation, 1.8-2.5 % here (the Gaussian-process bound
/// `1 / (2 sqrt(B_e T))` of Bendat & Piersol, which the test used before
/// issue 24, is 4.0-5.4 %: 2-5 times the scatter measured over twelve
/// seeds, 1.1-2.0 %). Three standard deviations, plus 3 % for the Welch
/// estimate's bias (0.1 Hz bins against resonances of about 1 Hz width:
/// -3 % on the floor point's lateral a_w, averaged over the twelve seeds)
/// and the central differences, is the tolerance (8.5-10.5 %, against
/// 14-18 % with the Gaussian bound). The same holds for Sperling's
/// index, whose band powers enter to the power 0.15.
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
            let sigma = phase_scatter(&s, speed, p, &realisation, vertical);
            assert!(sigma > 0.01 && sigma < 0.03, "{}: {sigma}", p.name);
            let tolerance = 3.0 * sigma + 0.03;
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
