//! Spec composition (docs/spec.md section 10): a train of two cars instanced
//! from a car template derives exactly what the same train written out item
//! by item derives; its coupler's entries of model 1's matrices derived by
//! hand; and a fault in the template reported in the template, naming the
//! instance.
//!
//! # The coupler, by hand
//!
//! The car template is the two-body vehicle of `two_body.rs`: its car body
//! has lateral, vertical and roll motion (`y_c`, `z_c`, `theta_c`), CoM at
//! height `hc`. The coupler is a bushing between car 1's and car 2's car
//! bodies at `(-Lcar/2, 0, hk)`, stiffness and damping along y and z, no
//! preload. With roll only, a body point at the arm `d = (d_x, d_y, d_z)`
//! moves to first order by `(0, y - theta d_z, z + theta d_y)`; both arms
//! have `d_y = 0`, `d_z = hk - hc`. Per axis `delta_a = e_a . (Delta_2 -
//! Delta_1)`:
//!
//! - `delta_y = (y_c2 + (hc - hk) theta_c2) - (y_c1 + (hc - hk) theta_c1)`,
//!   gradient over `(y_c1, theta_c1, y_c2, theta_c2)`: `(-1, -e, 1, e)` with
//!   `e = hc - hk`;
//! - `delta_z = z_c2 - z_c1`, gradient over `(z_c1, z_c2)`: `(-1, 1)`.
//!
//! `K = k_y g_y g_y^T + k_z g_z g_z^T` (no preload, so no geometric
//! stiffness), `C` the same with the dampings. The block of car 1's rows and
//! car 2's columns has nothing else in it (no other element joins the cars):
//! `K[y_c1, y_c2] = -kcy`, `K[y_c1, theta_c2] = -kcy e`,
//! `K[theta_c1, y_c2] = -kcy e`, `K[theta_c1, theta_c2] = -kcy e^2`,
//! `K[z_c1, z_c2] = -kcz`, and every other entry of the block 0.

// Test helpers unwrap: a failure there is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use generator::compiled::CompiledSpec;
use generator::{derive, emit_spec, Derivation, EmitOptions};
use model_spec::{load_file, LoadedSpec};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/train")
        .join(name)
}

fn load(name: &str) -> LoadedSpec {
    match load_file(&fixture(name)) {
        Ok(s) => s,
        Err(e) => panic!("{}", e.render(false)),
    }
}

fn derivation(spec: &LoadedSpec) -> Derivation {
    match derive(spec) {
        Ok(d) => d,
        Err(e) => panic!("{}", e.render(false)),
    }
}

/// The index of coordinate `name` in the state.
fn coordinate(d: &Derivation, name: &str) -> usize {
    d.vehicle
        .coordinates
        .iter()
        .position(|c| c.name == name)
        .unwrap_or_else(|| panic!("no coordinate {name}"))
}

/// The generated module without its header (which names the spec file).
fn code(d: &Derivation) -> String {
    let options = EmitOptions::default();
    let text = match emit_spec(d, &options) {
        Ok(t) => t,
        Err(e) => panic!("{e}"),
    };
    text.lines()
        .skip_while(|l| l.starts_with("//!"))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn instanced_train_generates_the_code_of_the_train_written_out() {
    let instanced = derivation(&load("two_car_train.toml"));
    let written = derivation(&load("two_car_train_written_out.toml"));
    let (a, b) = (code(&instanced), code(&written));
    assert!(
        a.contains("car2_Mc"),
        "the override is a parameter of its own"
    );
    if a != b {
        let first = a
            .lines()
            .zip(b.lines())
            .position(|(x, y)| x != y)
            .unwrap_or(0);
        panic!(
            "generated code differs from line {first}:\ninstanced: {}\nwritten:   {}",
            a.lines().nth(first).unwrap_or(""),
            b.lines().nth(first).unwrap_or("")
        );
    }
}

#[test]
fn instanced_train_has_the_matrices_of_the_train_written_out_bit_for_bit() {
    let instanced = derivation(&load("two_car_train.toml"));
    let written = derivation(&load("two_car_train_written_out.toml"));
    let compiled_a = CompiledSpec::new(&instanced).unwrap();
    let compiled_b = CompiledSpec::new(&written).unwrap();
    assert_eq!(compiled_a.parameter_names(), compiled_b.parameter_names());
    let a = compiled_a.linear_matrices(compiled_a.parameters()).unwrap();
    let b = compiled_b.linear_matrices(compiled_b.parameters()).unwrap();
    for (x, y) in [
        (&a.mass, &b.mass),
        (&a.stiffness, &b.stiffness),
        (&a.damping, &b.damping),
        (&a.total_damping, &b.total_damping),
        (&a.input_stiffness, &b.input_stiffness),
    ] {
        let bits =
            |m: &Vec<Vec<f64>>| -> Vec<u64> { m.iter().flatten().map(|v| v.to_bits()).collect() };
        assert_eq!(bits(x), bits(y));
    }
}

#[test]
fn coupler_entries_of_model_1_derived_by_hand() {
    let spec = load("two_car_train.toml");
    let d = derivation(&spec);
    let compiled = CompiledSpec::new(&d).unwrap();
    let m = compiled.linear_matrices(compiled.parameters()).unwrap();
    let index = |name: &str| coordinate(&d, name);
    let car1 = ["car1_y_c", "car1_z_c", "car1_theta_c"].map(index);
    let car2 = ["car2_y_c", "car2_z_c", "car2_theta_c"].map(index);
    // Reference values of two_car_train.toml and two_body_car.toml.
    let (kcy, kcz, ccy, ccz, hk, hc) = (1.0e6, 2.0e6, 1.0e4, 2.0e4, 0.9, 1.6);
    let e = hc - hk;
    let hand = |ky: f64, kz: f64| {
        [
            [-ky, 0.0, -ky * e],
            [0.0, -kz, 0.0],
            [-ky * e, 0.0, -ky * e * e],
        ]
    };
    for (matrix, expected) in [(&m.stiffness, hand(kcy, kcz)), (&m.damping, hand(ccy, ccz))] {
        for (r, &i) in car1.iter().enumerate() {
            for (c, &j) in car2.iter().enumerate() {
                let (got, want) = (matrix[i][j], expected[r][c]);
                assert!(
                    (got - want).abs() <= 1e-9 * want.abs().max(1.0),
                    "entry ({}, {}): {got} against {want} by hand",
                    d.vehicle.coordinates[i].name,
                    d.vehicle.coordinates[j].name
                );
                assert_eq!(matrix[j][i].to_bits(), got.to_bits(), "symmetric");
            }
        }
    }
    // The bogies of different cars are joined by nothing.
    let bogie1 = index("car1_y_b");
    let bogie2 = index("car2_y_b");
    assert_eq!(m.stiffness[bogie1][bogie2], 0.0);
}

#[test]
fn overridden_car_body_mass_and_what_follows_from_it_are_the_instances_own() {
    let spec = load("two_car_train.toml");
    let d = derivation(&spec);
    let compiled = CompiledSpec::new(&d).unwrap();
    let m = compiled.linear_matrices(compiled.parameters()).unwrap();
    let index = |name: &str| coordinate(&d, name);
    assert_eq!(m.mass[index("car1_y_c")][index("car1_y_c")], 10000.0);
    assert_eq!(m.mass[index("car2_y_c")][index("car2_y_c")], 14000.0);
    let values = d.vehicle.values();
    assert_eq!(values["P"], 10000.0 * 9.81 / 2.0);
    assert_eq!(values["car2_P"], 14000.0 * 9.81 / 2.0);
    assert!(
        !values.contains_key("car2_F0_q"),
        "F0_q does not depend on Mc"
    );
    let region = spec.instance_of_body("car2_car").unwrap();
    assert_eq!(region.name, "car2");
    assert_eq!(region.overrides, vec!["Mc".to_string()]);
}

/// Copies the fixtures into a fresh directory with the template changed.
fn broken_template(find: &str, replace: &str) -> (PathBuf, String) {
    let dir = std::env::temp_dir().join(format!(
        "monorail-train-{}-{}",
        std::process::id(),
        find.len()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let template = std::fs::read_to_string(fixture("two_body_car.toml")).unwrap();
    assert!(template.contains(find));
    let broken = template.replacen(find, replace, 1);
    std::fs::write(dir.join("two_body_car.toml"), &broken).unwrap();
    std::fs::copy(
        fixture("two_car_train.toml"),
        dir.join("two_car_train.toml"),
    )
    .unwrap();
    (dir, broken)
}

#[test]
fn a_bad_expression_in_the_template_is_reported_in_the_template_naming_the_instance() {
    let (dir, text) = broken_template("stiffness = \"kp\"", "stiffness = \"kpp\"");
    let spec = load_file(&dir.join("two_car_train.toml")).unwrap();
    let err = match derive(&spec) {
        Ok(_) => panic!("an unknown symbol must be refused"),
        Err(e) => e,
    };
    let loc = err.location().unwrap();
    let line = text.lines().position(|l| l.contains("\"kpp\"")).unwrap() + 1;
    assert!(loc.file.ends_with("two_body_car.toml"), "{}", loc.file);
    assert_eq!(loc.line, line);
    assert_eq!(
        loc.column,
        text.lines().nth(line - 1).unwrap().find("kpp").unwrap() + 1
    );
    assert_eq!(err.message(), "in instance `car1`: unknown symbol `kpp`");
    assert_eq!(err.help(), Some("did you mean `kp`?"));
    let _ = std::fs::remove_dir_all(dir);
}

/// The train's surge: coordinates of the assembly's own on the instances'
/// car bodies (`axis = "x"`), on which the coupler's x stiffness acts. By
/// hand, with `delta_x = x_c2 - x_c1` (no pitch or yaw, so no arm enters),
/// `K[x_c1, x_c2] = -kcx`; on `x_c1` also act the two air springs of its
/// own car to its bogie (no x coordinate, so fixed along x): `K[x_c1, x_c1]
/// = kcx + 2 kx`.
#[test]
fn surge_coordinates_of_the_train_carry_the_couplers_x_stiffness() {
    let spec = load("two_car_train_surge.toml");
    let d = derivation(&spec);
    let compiled = CompiledSpec::new(&d).unwrap();
    let m = compiled.linear_matrices(compiled.parameters()).unwrap();
    let index = |name: &str| coordinate(&d, name);
    let (x1, x2) = (index("car1_x_c"), index("car2_x_c"));
    // The assembly's own coordinates come after the instances'.
    assert_eq!((x1, x2), (12, 13));
    let (kcx, kx) = (5.0e6, 2.0e5);
    assert_eq!(m.stiffness[x1][x2], -kcx);
    assert!((m.stiffness[x1][x1] - (kcx + 2.0 * kx)).abs() < 1e-6);
    assert_eq!(m.mass[x2][x2], 14000.0);
}

#[test]
fn the_builder_reruns_when_a_template_changes() {
    let modules = generator::builder::Builder::new()
        .spec(fixture("two_car_train.toml"))
        .models(&[1])
        .generate()
        .unwrap();
    assert_eq!(modules[0].templates, vec![fixture("two_body_car.toml")]);
}
