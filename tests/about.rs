//! `linear --about` (issue 23): models 2-4 linearised by their exact
//! Jacobian about the static equilibrium or a given state. At rest on every
//! shipped car the Jacobian of every complete model is model 1's state
//! matrix (docs/spec.md section 4 says when they differ).

// Test helpers unwrap: any failure there is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use monorail::about::{linearise, About};
use monorail::session::Session;

#[test]
fn the_complete_models_at_rest_linearise_to_model_1() {
    for spec in ["paper", "paper_rigid", "suspended", "full_vehicle"] {
        let s = Session::open(Some(spec), &[]).unwrap();
        let speed = s.speed();
        let a1 = monorail::analysis::modal_analysis(&s, speed)
            .unwrap()
            .state_matrix;
        for model in 2..=4 {
            let about = linearise(&s, model, speed, &About::Equilibrium).unwrap();
            // q = 0 is the equilibrium the generator checks: no iteration.
            assert_eq!(
                about.newton.map(|(k, _)| k),
                Some(0),
                "{spec} model {model}"
            );
            assert!(about.state.iter().all(|&x| x == 0.0));
            let scale = a1.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            let worst = (&about.state_matrix - &a1).abs().max();
            assert!(worst <= 1e-12 * scale, "{spec} model {model}: {worst:e}");
            assert_eq!(about.modes.len(), a1.nrows() / 2);
        }
    }
}

#[test]
fn a_given_state_is_read_by_name_and_changes_the_linear_model() {
    let s = Session::open(Some("full_vehicle"), &[]).unwrap();
    let dir = std::env::temp_dir().join(format!("monorail-about-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("state.json");
    std::fs::write(
        &file,
        r#"{"y_cb": 0.01, "theta_fb": 0.02, "psi_rbdot": 0.1}"#,
    )
    .unwrap();
    let about = About::read(&file, &s).unwrap();
    let About::State(x) = &about else {
        panic!("a state")
    };
    let names: Vec<String> = s.coordinates().iter().map(|c| c.name.clone()).collect();
    let n = names.len();
    let at = |name: &str| names.iter().position(|c| c == name).unwrap();
    assert_eq!(x[n + at("y_cb")], 0.01);
    assert_eq!(x[n + at("theta_fb")], 0.02);
    assert_eq!(x[at("psi_rb")], 0.1);
    assert_eq!(x.iter().filter(|v| **v != 0.0).count(), 3);
    let a = linearise(&s, 4, s.speed(), &about).unwrap();
    let rest = linearise(&s, 4, s.speed(), &About::Equilibrium).unwrap();
    assert!((&a.state_matrix - &rest.state_matrix).abs().max() > 0.0);
    std::fs::write(&file, r#"{"y_c": 0.01}"#).unwrap();
    let err = About::read(&file, &s).unwrap_err().to_string();
    assert!(
        err.contains("`y_c`") && err.contains("not a coordinate"),
        "{err}"
    );
    let err = linearise(&s, 1, s.speed(), &About::Equilibrium)
        .unwrap_err()
        .to_string();
    assert!(err.contains("models 2-4"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}
