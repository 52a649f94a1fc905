//! The generated right-hand sides and tyre outputs agree with direct
//! evaluation of the symbolic expressions, and with the tape, at random states.

// Test helpers outside #[test] functions may unwrap: a failure is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{derivation, Rng};
use generator::derive::Derivation;
use runtime::{Model, TyreOutput};
use std::collections::BTreeMap;

/// A state within the range the paper's transients explore (a few cm, a few
/// hundredths of a radian, rates to match) and guideway deviations of 10 mm.
/// A random state and input `u = (w, wdot)` of the six tyres.
fn random_state(rng: &mut Rng) -> ([f64; 6], [f64; 12]) {
    let x = [
        rng.uniform(-0.2, 0.2),
        rng.uniform(-0.2, 0.2),
        rng.uniform(-0.1, 0.1),
        rng.uniform(-0.02, 0.02),
        rng.uniform(-0.02, 0.02),
        rng.uniform(-0.01, 0.01),
    ];
    let x_r: [f64; 12] = std::array::from_fn(|k| {
        if k < 6 {
            rng.uniform(-0.01, 0.01)
        } else {
            rng.uniform(-0.1, 0.1)
        }
    });
    (x, x_r)
}

fn env(d: &Derivation, x: &[f64; 6], x_r: &[f64; 12]) -> BTreeMap<String, f64> {
    let mut values = d.values().expect("definitions evaluate");
    for (i, c) in d.vehicle.coordinates.iter().enumerate() {
        values.insert(format!("{}dot", c.name), x[i]);
        values.insert(c.name.clone(), x[3 + i]);
    }
    for (name, &u) in d.vehicle.guideway_input_names().into_iter().zip(x_r) {
        values.insert(name, u);
    }
    values
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(scale)
}

fn check(name: &str, models: [&dyn Model; 4]) {
    let d = derivation(name);
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    for (k, model) in models.iter().enumerate() {
        let number = (k + 1) as u8;
        let m = d.model(number).expect("model exists");
        let tape = generator::tape::tape_model(&d, number).expect("tape compiles");
        for _ in 0..200 {
            let (x, x_r) = random_state(&mut rng);
            let values = env(&d, &x, &x_r);
            let expected = d
                .vehicle
                .ctx
                .eval_many(&m.rhs, &|n| values.get(n).copied())
                .expect("evaluates");
            let mut generated = [0.0; 6];
            model.rhs(0.0, &x, &x_r, &mut generated);
            let mut taped = [0.0; 6];
            tape.rhs(0.0, &x, &x_r, &mut taped);
            // The accelerations are sums of tyre forces of order 1e4-1e5 N over
            // masses of order 1e4 kg that cancel at equilibrium: each term is
            // at least of order 1 m/s^2 (gravity alone is 9.81), so "1e-12
            // relative" is measured against that size, not the residual sum.
            let scale = 1.0;
            for i in 0..6 {
                assert!(
                    close(generated[i], expected[i], scale),
                    "{name} model {number} rhs[{i}]: generated {} symbolic {}",
                    generated[i],
                    expected[i]
                );
                assert!(
                    close(taped[i], expected[i], scale),
                    "{name} model {number} rhs[{i}]: tape {} symbolic {}",
                    taped[i],
                    expected[i]
                );
            }
            let mut outputs = [TyreOutput::default(); 6];
            model.tyre_outputs(0.0, &x, &x_r, &mut outputs);
            let mut tape_outputs = [TyreOutput::default(); 6];
            tape.tyre_outputs(0.0, &x, &x_r, &mut tape_outputs);
            for (t, q) in m.tyres.iter().enumerate() {
                let roots = [q.radial_force, q.lateral_force, q.cornering_stiffness];
                let e = d
                    .vehicle
                    .ctx
                    .eval_many(&roots, &|n| values.get(n).copied())
                    .expect("evaluates");
                let o = outputs[t];
                let p = tape_outputs[t];
                for (got, tape_got, want) in [
                    (o.radial_force, p.radial_force, e[0]),
                    (o.lateral_force, p.lateral_force, e[1]),
                    (o.cornering_stiffness, p.cornering_stiffness, e[2]),
                ] {
                    assert!(
                        close(got, want, 1e-6),
                        "{name} model {number} tyre {t}: generated {got} symbolic {want}"
                    );
                    assert!(
                        close(tape_got, want, 1e-6),
                        "{name} model {number} tyre {t}: tape {tape_got} symbolic {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn paper_generated_code_matches_symbolic_evaluation() {
    use generated::paper::*;
    let p = Params::default();
    let m1 = Model1::new(p).expect("finite");
    let m2 = Model2::new(p).expect("finite");
    let m3 = Model3::new(p).expect("finite");
    let m4 = Model4::new(p).expect("finite");
    check("paper", [&m1, &m2, &m3, &m4]);
}

#[test]
fn rigid_generated_code_matches_symbolic_evaluation() {
    use generated::paper_rigid::*;
    let p = Params::default();
    let m1 = Model1::new(p).expect("finite");
    let m2 = Model2::new(p).expect("finite");
    let m3 = Model3::new(p).expect("finite");
    let m4 = Model4::new(p).expect("finite");
    check("paper_rigid", [&m1, &m2, &m3, &m4]);
}

#[test]
fn suspended_generated_code_matches_symbolic_evaluation() {
    use generated::suspended::*;
    let p = Params::default();
    let m1 = Model1::new(p).expect("finite");
    let m2 = Model2::new(p).expect("finite");
    let m3 = Model3::new(p).expect("finite");
    let m4 = Model4::new(p).expect("finite");
    check("suspended", [&m1, &m2, &m3, &m4]);
}

#[test]
fn generated_matrices_match_the_symbolic_ones() {
    let d = derivation("paper");
    let numeric = d.linear_matrices_at(None).expect("evaluates");
    let m = generated::paper::Matrices::new(&generated::paper::Params::default()).expect("finite");
    let rows = |m: &[[f64; 3]]| m.iter().map(|r| r.to_vec()).collect::<Vec<_>>();
    let wide = |m: &[[f64; 6]]| m.iter().map(|r| r.to_vec()).collect::<Vec<_>>();
    let pairs = [
        (rows(&m.mass), &numeric.mass),
        (rows(&m.damping), &numeric.damping),
        (rows(&m.stiffness), &numeric.stiffness),
        (rows(&m.slip_damping), &numeric.slip_damping),
        (rows(&m.total_damping), &numeric.total_damping),
        (wide(&m.input_stiffness), &numeric.input_stiffness),
        (wide(&m.input_damping), &numeric.input_damping),
        (rows(&m.section_gain), &numeric.section_gain),
    ];
    for (g, s) in pairs {
        assert_eq!(g.len(), s.len());
        for (i, (gr, sr)) in g.iter().zip(s).enumerate() {
            assert_eq!(gr.len(), sr.len());
            for (j, (a, b)) in gr.iter().zip(sr).enumerate() {
                assert!(close(*a, *b, 1e-9), "entry {i},{j}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn non_finite_parameters_are_caught_when_the_model_is_built() {
    use generated::paper::*;
    // kappa > 1: asin is undefined, so the eq. (12) preload is NaN.
    let p = Params {
        kappa: 1.5,
        ..Params::default()
    };
    let err = Model4::new(p).expect_err("must not build");
    assert_eq!(err.name, "F0_q");
}

/// Parameter sets away from the spec's: a different speed, stiffer guide
/// tyres, a heavier body (every preload follows through the definitions).
fn other_parameter_sets() -> Vec<Vec<(&'static str, f64)>> {
    vec![
        vec![("Vx", 7.5)],
        vec![("Vx", -31.0), ("kp", 4.0e5)],
        vec![("Vx", 12.0), ("M", 9000.0), ("c1q", 1.1e5)],
    ]
}

#[test]
fn the_compiled_spec_equals_a_derivation_with_the_parameters_set() {
    use generator::compiled::CompiledSpec;
    let d = derivation("paper");
    let compiled = CompiledSpec::new(&d).expect("compiles");
    assert_eq!(
        compiled.parameter_names()[compiled.speed_index()],
        "Vx",
        "the speed parameter"
    );
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for set in other_parameter_sets() {
        let mut params = compiled.parameters().to_vec();
        let mut spec = d.spec.clone();
        for &(name, value) in &set {
            compiled.set(&mut params, name, value).expect("a parameter");
            spec.set_parameter(name, value).expect("a parameter");
        }
        let again = generator::derive(&spec).expect("derives");

        let symbolic = again.linear_matrices_at(None).expect("evaluates");
        let numeric = compiled.linear_matrices(&params).expect("valid parameters");
        let pairs = [
            (&numeric.mass, &symbolic.mass),
            (&numeric.damping, &symbolic.damping),
            (&numeric.stiffness, &symbolic.stiffness),
            (&numeric.slip_damping, &symbolic.slip_damping),
            (&numeric.total_damping, &symbolic.total_damping),
            (&numeric.input_stiffness, &symbolic.input_stiffness),
        ];
        for (c, s) in pairs {
            for (row_c, row_s) in c.iter().zip(s) {
                for (a, b) in row_c.iter().zip(row_s) {
                    assert!(close(*a, *b, 0.0), "{set:?}: compiled {a} vs symbolic {b}");
                }
            }
        }

        for number in 1..=4u8 {
            let taped = compiled
                .tape_model(number, &params)
                .expect("valid parameters");
            let rederived = generator::tape::tape_model(&again, number).expect("compiles");
            for _ in 0..50 {
                let (x, x_r) = random_state(&mut rng);
                let mut a = [0.0; 6];
                let mut b = [0.0; 6];
                taped.rhs(0.0, &x, &x_r, &mut a);
                rederived.rhs(0.0, &x, &x_r, &mut b);
                for i in 0..6 {
                    assert!(close(a[i], b[i], 1.0), "{set:?} model {number} rhs[{i}]");
                }
                let mut ta = [TyreOutput::default(); 6];
                let mut tb = [TyreOutput::default(); 6];
                taped.tyre_outputs(0.0, &x, &x_r, &mut ta);
                rederived.tyre_outputs(0.0, &x, &x_r, &mut tb);
                for (p, q) in ta.iter().zip(&tb) {
                    assert!(close(p.radial_force, q.radial_force, 1.0));
                    assert!(close(p.lateral_force, q.lateral_force, 1.0));
                    assert!(close(p.cornering_stiffness, q.cornering_stiffness, 1.0));
                }
            }
        }
    }
}

#[test]
fn the_compiled_spec_agrees_with_the_generated_code_at_other_parameters() {
    use generator::compiled::CompiledSpec;
    let d = derivation("paper");
    let compiled = CompiledSpec::new(&d).expect("compiles");
    let mut rng = Rng(0x1234_5678_9abc_def1);
    for set in other_parameter_sets() {
        let mut params = compiled.parameters().to_vec();
        let mut p = generated::paper::Params::default();
        for &(name, value) in &set {
            compiled.set(&mut params, name, value).expect("a parameter");
            assert!(p.set(name, value));
        }
        let generated = generated::paper::Model4::new(p).expect("finite");
        let taped = compiled.tape_model(4, &params).expect("valid parameters");
        for _ in 0..50 {
            let (x, x_r) = random_state(&mut rng);
            let g = generated.rhs(0.0, &x, &x_r);
            let mut t = [0.0; 6];
            taped.rhs(0.0, &x, &x_r, &mut t);
            for i in 0..6 {
                assert!(
                    close(g[i], t[i], 1.0),
                    "{set:?} rhs[{i}]: {} vs {}",
                    g[i],
                    t[i]
                );
            }
        }
        let m = generated::paper::Matrices::new(&p).expect("finite");
        let numeric = compiled.linear_matrices(&params).expect("valid parameters");
        for (g, c) in m.stiffness.iter().zip(&numeric.stiffness) {
            for (a, b) in g.iter().zip(c) {
                assert!(close(*a, *b, 1e-9), "{set:?}: stiffness {a} vs {b}");
            }
        }
    }
}
