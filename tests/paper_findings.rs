//! The paper's qualitative findings (MODEL.md section 7) for the shipped
//! `paper` spec with the reference parameters, checked through the library
//! (not the binary), with the numbers behind them in insta snapshots rounded
//! to 4 significant digits.
//!
//! The study is computed once, with the study's own settings (locus 4-30 m/s
//! every 0.5 m/s; transients of 2 s at rtol 1e-9), and shared by every test.

// Test helpers unwrap: any failure there is a test failure.
#![allow(clippy::unwrap_used)]

use monorail::report::format::{percent, sig};
use monorail::study::findings::{
    damping_trends, largest_deviation, max_abs_z, stability, stiffness_variation, Verdict,
};
use monorail::study::{compute, StudyData, StudyOptions, TransientKind};
use runtime::modal::mac;
use std::fmt::Write as _;
use std::sync::OnceLock;

fn study() -> &'static StudyData {
    static DATA: OnceLock<StudyData> = OnceLock::new();
    DATA.get_or_init(|| {
        let session = monorail::session::Session::open(Some("paper"), &[]).unwrap();
        compute(&session, &StudyOptions::default()).unwrap()
    })
}

fn lateral() -> &'static [runtime::simulate::SimulationResult] {
    &study()
        .transient(TransientKind::LateralStep)
        .unwrap()
        .results
}

#[test]
fn modes_at_the_reference_speed() {
    let data = study();
    assert_eq!(data.speed, 20.0);
    let names: Vec<String> = data
        .modal
        .modes
        .iter()
        .map(|m| m.name.to_string())
        .collect();
    assert_eq!(names, ["lower sway", "bounce", "upper sway"]);
    let mut text = String::new();
    for m in &data.modal.modes {
        let _ = writeln!(
            text,
            "{}: f = {} Hz, zeta = {}, roll centre = {}",
            m.name,
            sig(m.mode.frequency_hz, 4),
            sig(m.mode.damping_ratio, 4),
            m.roll_centre_height.map_or("-".into(), |h| sig(h, 4))
        );
    }
    insta::assert_snapshot!(text);
}

#[test]
fn stable_over_the_whole_speed_range() {
    let data = study();
    let locus = &data.locus;
    assert_eq!(locus.speeds.first(), Some(&4.0));
    assert_eq!(locus.speeds.last(), Some(&30.0));
    assert_eq!(locus.speeds.len(), 53);
    let s = stability(locus).unwrap();
    assert!(s.max_real_part < 0.0, "{s:?}");
    assert_eq!(data.findings.stability.verdict, Verdict::Holds);
    let mut text = String::new();
    for t in &locus.tracks {
        let worst = t
            .points
            .iter()
            .map(|m| m.mode.eigenvalue.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(worst < 0.0, "{}: {worst}", t.name);
        let _ = writeln!(
            text,
            "{}: {} points, max Re = {}",
            t.name,
            t.points.len(),
            sig(worst, 4)
        );
    }
    for l in &data.locus.limit {
        let re = l.mode.mode.eigenvalue.re;
        assert!(re < 0.0);
        let _ = writeln!(text, "limit {}: Re = {}", l.label(), sig(re, 4));
    }
    insta::assert_snapshot!(text);
}

#[test]
fn sway_damping_decreases_towards_the_limit() {
    let trends = damping_trends(&study().locus, true);
    let names: Vec<&str> = trends.iter().map(|t| t.track.as_str()).collect();
    assert_eq!(names, ["lower sway", "upper sway"]);
    let mut text = String::new();
    for t in &trends {
        assert!(t.decreases_towards_limit(), "{t:?}");
        let _ = writeln!(
            text,
            "{}: zeta {} at {} m/s -> {} at {} m/s, limit {}",
            t.track,
            sig(t.first_zeta, 4),
            t.first_speed,
            sig(t.last_zeta, 4),
            t.last_speed,
            sig(t.limit_zeta.unwrap(), 4)
        );
    }
    assert_eq!(study().findings.damping.verdict, Verdict::Holds);
    insta::assert_snapshot!(text);
}

#[test]
fn z_responds_in_models_3_and_4_only_slightly_in_2_not_in_1() {
    let z = max_abs_z(lateral()).unwrap();
    let get = |m: u8| z.iter().find(|(k, _)| *k == m).unwrap().1;
    assert!(get(1) < 1e-9, "model 1: {}", get(1));
    assert!(get(2) < get(3) && get(2) < get(4), "{z:?}");
    assert!(get(3) > 5.0 * get(2), "{z:?}");
    let text: Vec<String> = z
        .iter()
        .map(|(m, v)| format!("model {m}: max |z| = {} mm", sig(1e3 * v, 4)))
        .collect();
    insta::assert_snapshot!(text.join("\n"));
}

#[test]
fn k_sq1_constant_in_models_1_2_and_varying_in_3_4() {
    // The followed guide tyre is chosen by its role: on the paper's spec it
    // is q1.
    assert_eq!(study().roles.followed_guide.as_deref(), Some("q1"));
    assert_eq!(study().roles.opposite_guide.as_deref(), Some("q2"));
    let v = stiffness_variation(lateral(), "q1").unwrap();
    let get = |m: u8| v.iter().find(|(k, _)| *k == m).unwrap().1;
    assert!(get(1) < 1e-12 && get(2) < 1e-12, "{v:?}");
    assert!(get(3) > 0.10 && get(4) > 0.10, "{v:?}");
    let text: Vec<String> = v
        .iter()
        .map(|(m, x)| format!("model {m}: variation {} %", sig(100.0 * x, 4)))
        .collect();
    insta::assert_snapshot!(text.join("\n"));
}

#[test]
fn models_3_and_4_within_a_few_per_cent() {
    let data = study();
    let mut text = String::new();
    for t in &data.transients {
        let (d3, row) = largest_deviation(&[&t.table], 3).unwrap();
        assert!(d3.abs() < 0.03, "{}: {d3} at {row}", t.kind.key());
        let _ = writeln!(text, "{}", t.kind.key());
        for r in &t.table.rows {
            let devs: Vec<String> = r
                .deviations
                .iter()
                .map(|d| d.map_or("n/a".into(), percent))
                .collect();
            let _ = writeln!(text, "  {}: {}", r.quantity, devs.join(" "));
        }
    }
    // Models 1-2 deviate by a few per cent, up to about 10 %.
    let tables: Vec<_> = data.transients.iter().map(|t| &t.table).collect();
    let (d1, _) = largest_deviation(&tables, 1).unwrap();
    assert!((0.01..0.15).contains(&d1.abs()), "{d1}");
    insta::assert_snapshot!(text);
}

#[test]
fn tracked_locus_never_swaps_modes() {
    for t in &study().locus.tracks {
        for w in t.points.windows(2) {
            let m = mac(&w[0].mode.shape, &w[1].mode.shape);
            assert!(m > 0.9, "{}: MAC {m} between neighbours", t.name);
        }
    }
}
