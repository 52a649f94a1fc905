//! Model 1's matrices against matrices written by hand from paper.md eq. (3)
//! and MODEL.md section 6, for both shipped kinematics: equal symbolically
//! (after expansion) and numerically at random parameter points.

// Test helpers outside #[test] functions may unwrap: a failure is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{derivation, generated_matrices, pair_stiffness_map, parse_matrix, Rng};
use generator::derive::Derivation;
use generator::symbolic::{parse, ExprId};
use model_spec::embedded_spec;
use std::collections::BTreeMap;

/// Hand-written matrices, as strings of the spec's expression language.
/// `ksp`, `ksq`, `ksr` are the pairs' cornering stiffnesses at preload.
struct Hand {
    mass: [[&'static str; 3]; 3],
    damping: [[&'static str; 3]; 3],
    stiffness: [[&'static str; 3]; 3],
    slip_damping: [[&'static str; 3]; 3],
}

// Paper eq. (3), with the third row of K corrected by symmetry (MODEL.md section 3).
const M: [[&str; 3]; 3] = [["M", "0", "0"], ["0", "M", "0"], ["0", "0", "Ix"]];
const C: [[&str; 3]; 3] = [
    ["2*(cq + cr)", "0", "2*(Hq*cq + Hr*cr)"],
    ["0", "2*cp", "0"],
    ["2*(Hq*cq + Hr*cr)", "0", "2*(Hq^2*cq + Hr^2*cr + b^2*cp)"],
];
const K: [[&str; 3]; 3] = [
    ["2*(kq + kr)", "0", "2*(Hq*kq + Hr*kr)"],
    ["0", "2*kp", "0"],
    ["2*(Hq*kq + Hr*kr)", "0", "2*(Hq^2*kq + Hr^2*kr + b^2*kp)"],
];

/// The C_nc printed under paper eq. (8) (paper kinematics).
const PAPER: Hand = Hand {
    mass: M,
    damping: C,
    stiffness: K,
    slip_damping: [
        ["-2*ksp", "0", "2*ksp*(z0 + b^2/z0)"],
        ["0", "-2*(ksq + ksr)", "0"],
        [
            "-2*ksp*z0",
            "0",
            "2*ksp*(z0^2 + b^2) - 2*ksq*(B^2 + Hq^2) - 2*ksr*(B^2 + Hr^2)",
        ],
    ],
};

/// MODEL.md section 6, rigid-body kinematics.
const RIGID: Hand = Hand {
    mass: M,
    damping: C,
    stiffness: K,
    slip_damping: [
        ["-2*ksp", "0", "-2*ksp*z0"],
        ["0", "-2*(ksq + ksr)", "0"],
        ["-2*ksp*z0", "0", "-(2*ksp*z0^2 + 2*(ksq + ksr)*B^2)"],
    ],
};

fn hand_matrices(d: &mut Derivation, hand: &Hand) -> Vec<(&'static str, Vec<Vec<ExprId>>)> {
    let mass = parse_matrix(d, &hand.mass);
    let damping = parse_matrix(d, &hand.damping);
    let stiffness = parse_matrix(d, &hand.stiffness);
    let slip = parse_matrix(d, &hand.slip_damping);
    // Cbar = C - C_nc / |Vx|, by hand.
    let ctx = &mut d.vehicle.ctx;
    let speed = parse(ctx, "abs(Vx)").expect("parses").expr;
    let total: Vec<Vec<ExprId>> = damping
        .iter()
        .zip(&slip)
        .map(|(rc, rn)| {
            rc.iter()
                .zip(rn)
                .map(|(&c, &n)| {
                    let q = ctx.div(n, speed);
                    ctx.sub(c, q)
                })
                .collect()
        })
        .collect();
    vec![
        ("M", mass),
        ("C", damping.clone()),
        ("K", stiffness.clone()),
        ("C_nc", slip),
        ("Cbar", total),
        // A rigid motion of the cross-section: the radial forces depend on
        // `q - x_r` and their dampers on `qdot - xdot_r`.
        ("K_input G", stiffness),
        ("C_input G", damping),
    ]
}

fn symbolic_equality(name: &str, hand: &Hand) {
    let mut d = derivation(name);
    let map = pair_stiffness_map(&mut d);
    let generated = generated_matrices(&mut d);
    let expected = hand_matrices(&mut d, hand);
    for ((label, g), (_, h)) in generated.iter().zip(&expected) {
        for i in 0..3 {
            for j in 0..3 {
                let ctx = &mut d.vehicle.ctx;
                let gij = ctx.substitute(g[i][j], &map);
                let diff = ctx.sub(gij, h[i][j]);
                let diff = ctx.expand(diff);
                assert_eq!(
                    ctx.as_const(diff),
                    Some(0.0),
                    "{name}: {label}[{i}][{j}]: generated `{}` but by hand `{}`",
                    ctx.display(gij),
                    ctx.display(h[i][j])
                );
            }
        }
    }
}

#[test]
fn paper_kinematics_matrices_equal_the_hand_derived_ones_symbolically() {
    symbolic_equality("paper", &PAPER);
}

#[test]
fn rigid_kinematics_matrices_equal_the_hand_derived_ones_symbolically() {
    symbolic_equality("paper_rigid", &RIGID);
}

fn numeric_equality(name: &str, hand: &Hand) {
    let reference = derivation(name);
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for point in 0..25 {
        // Every parameter scaled by a random factor in [0.5, 1.5]; kappa kept below 1.
        let mut spec = embedded_spec(name).expect("embedded").expect("loads");
        let mut values = BTreeMap::new();
        for p in &reference.vehicle.parameters {
            let factor = rng.uniform(0.5, 1.5);
            let value = if p.name == "kappa" {
                rng.uniform(0.2, 0.95)
            } else {
                p.value * factor
            };
            spec.set_parameter(&p.name, value).expect("known parameter");
            values.insert(p.name.clone(), value);
        }
        let mut d = generator::derive(&spec).expect("derives");
        // By hand: preloads (MODEL.md section 3) and eq. (10) at the preload.
        let v = |n: &str| values[n];
        let f0p = v("M") * v("g") / 2.0;
        let f0q = v("c2q") * ((v("kappa")).asin() / 2.0).tan();
        let f0r = v("c2r") * ((v("kappa")).asin() / 2.0).tan();
        let law = |c1: f64, c2: f64, f: f64| c1 * (2.0 * (f / c2).atan()).sin();
        let mut env = values.clone();
        env.insert("ksp".into(), law(v("c1p"), v("c2p"), f0p));
        env.insert("ksq".into(), law(v("c1q"), v("c2q"), f0q));
        env.insert("ksr".into(), law(v("c1r"), v("c2r"), f0r));
        let generated_env = d.values().expect("definitions evaluate");
        let generated = generated_matrices(&mut d);
        let expected = hand_matrices(&mut d, hand);
        let ctx = &d.vehicle.ctx;
        for ((label, g), (_, h)) in generated.iter().zip(&expected) {
            for i in 0..3 {
                for j in 0..3 {
                    let gv = ctx
                        .eval(g[i][j], &|n| generated_env.get(n).copied())
                        .expect("generated evaluates");
                    let hv = ctx
                        .eval(h[i][j], &|n| env.get(n).copied())
                        .expect("hand evaluates");
                    let scale = gv.abs().max(hv.abs()).max(1e-300);
                    assert!(
                        (gv - hv).abs() <= 1e-12 * scale,
                        "{name} point {point}: {label}[{i}][{j}] generated {gv} by hand {hv}"
                    );
                }
            }
        }
    }
}

#[test]
fn paper_kinematics_matrices_equal_the_hand_derived_ones_at_random_parameters() {
    numeric_equality("paper", &PAPER);
}

#[test]
fn rigid_kinematics_matrices_equal_the_hand_derived_ones_at_random_parameters() {
    numeric_equality("paper_rigid", &RIGID);
}

#[test]
fn reference_preloads_and_stiffnesses_match_model_md() {
    // MODEL.md section 8: F0_p = 68670 N, F0_q = F0_r = 13542.49 N,
    // ksp = 314311.1 N/rad, ksq = ksr = 90000 N/rad.
    let d = derivation("paper");
    let values = d.values().expect("evaluates");
    let close = |name: &str, expected: f64, tol: f64| {
        let got = values[name];
        assert!(
            (got - expected).abs() <= tol,
            "{name} = {got}, expected {expected}"
        );
    };
    close("F0_p", 68670.0, 1e-6);
    close("F0_q", 13542.49, 0.01);
    close("F0_r", 13542.49, 0.01);
    close("ks0_p1", 314311.1, 0.1);
    close("ks0_q1", 90000.0, 1e-6);
    close("ks0_r2", 90000.0, 1e-6);
}
