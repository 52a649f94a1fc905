//! Trains built from a car template (docs/spec.md section 10): the shipped
//! `train` derives and its modes are named by car and body; ride comfort is
//! rated at each car's own points; a car taken out of the train is its
//! template with the train's values of its parameters.

// Test helpers unwrap: any failure there is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use model_spec::load_file;
use monorail::comfort::default_points;
use monorail::session::Session;
use std::path::Path;

/// The two-car train of the generator's composition test: two cars of the
/// two-body vehicle, the second with its own car-body mass (14 000 kg).
fn two_cars() -> Session {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("generator/tests/fixtures/train/two_car_train.toml");
    let spec = load_file(&path).unwrap_or_else(|e| panic!("{}", e.render(false)));
    Session::new(spec, &[]).unwrap()
}

#[test]
fn comfort_is_rated_at_each_cars_own_points_front_to_back() {
    let s = two_cars();
    let points = default_points(&s).unwrap();
    let named: Vec<(String, String)> = points
        .iter()
        .map(|p| (p.name.clone(), p.body.clone()))
        .collect();
    // Each car of the two-body vehicle has its car body and its bogie at the
    // same station: one point, its car body's CoM; car 1 leads.
    assert_eq!(
        named,
        vec![
            ("car1_CoM".to_string(), "car1_car".to_string()),
            ("car2_CoM".to_string(), "car2_car".to_string()),
        ]
    );
}

#[test]
fn a_car_alone_is_its_template_with_the_trains_values() {
    let s = two_cars();
    let alone = s.instance_alone("car2").unwrap();
    // The template loaded on its own with the instance's override.
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("generator/tests/fixtures/train/two_body_car.toml");
    let template = load_file(&path).unwrap();
    let by_hand = Session::new(template, &["Mc=14000".to_string()]).unwrap();
    assert_eq!(alone.params, by_hand.params);
    let a = alone.compiled.linear_matrices(&alone.params).unwrap();
    let b = by_hand.compiled.linear_matrices(&by_hand.params).unwrap();
    assert_eq!(a.mass, b.mass);
    assert_eq!(a.stiffness, b.stiffness);
    // A train-wide override reaches every car taken out of it.
    let set = Session::new(s.derivation.spec.clone(), &["kp=1.5e6".to_string()]).unwrap();
    let car1 = set.instance_alone("car1").unwrap();
    let index = car1.compiled.index("kp").unwrap();
    assert_eq!(car1.params[index], 1.5e6);
    assert!(s.instance_alone("car9").is_err());
}

#[test]
fn the_shipped_train_has_its_modes_named_by_car_and_body() {
    let s = Session::open(Some("train"), &[]).unwrap();
    assert_eq!(s.coordinates().len(), 60);
    assert_eq!(s.tyres().len(), 80);
    let m = monorail::analysis::modal_analysis(&s, s.speed()).unwrap();
    let names: Vec<String> = m.modes.iter().map(|n| n.name.to_string()).collect();
    // The empty trailing car (its own car-body mass and inertia) has modes of
    // its own; the loaded cars' car bodies and each car's bogies share theirs.
    assert!(
        names.iter().any(|n| n == "car4 car-body bounce"),
        "{names:?}"
    );
    assert!(
        names
            .iter()
            .any(|n| n.starts_with("car-bodies of car1 and car2, ")),
        "{names:?}"
    );
    assert!(
        names
            .iter()
            .any(|n| n.starts_with("bogies of car3, ") && n.contains("phase")),
        "{names:?}"
    );
    let mut sorted = names.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), names.len(), "names are unique: {names:?}");
    assert!(m.modes.iter().all(|n| n.mode.eigenvalue.re < 0.0));
}
