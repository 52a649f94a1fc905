//! Model 1's matrices of the second shipped vehicle, the suspended (hanging,
//! SAFEGE-type) bogie of `model-spec/specs/suspended.toml`, against matrices
//! derived BY HAND from its geometry (docs/new-layout.md section 2): equal
//! symbolically (after expansion) and numerically at random parameter points.
//!
//! # The hand derivation
//!
//! Geometry (guideway-frame origin at the middle of the running surfaces, the
//! CoM at equilibrium `h0` below it; every contact lies above the CoM):
//!
//! | tyre | r = (r_y, r_z) relative to the CoM | n (radial, on the body) | t (slip) |
//! |------|-------------------------------------|-------------------------|----------|
//! | p1   | (-b, h0 - z)                        | +z                      | y        |
//! | p2   | (+b, h0 - z)                        | +z                      | y        |
//! | q1   | (-(Bq + y), Hq)                     | +y                      | z        |
//! | q2   | (Bq - y, Hq)                        | -y                      | z        |
//! | r1   | (-(Br + y), Hr)                     | +y                      | z        |
//! | r2   | (Br - y, Hr)                        | -y                      | z        |
//!
//! Compression `dS = -n . (dy e_y + dz e_z + dtheta e_x x r0) + w` with
//! `d. = q` (the body's motion), `w` the tyre's guideway input, and
//! `e_x x (0, r_y, r_z) = (0, -r_z, r_y)` (below, `+ w_<tyre>` omitted):
//!
//! - p1: r0 = (0, -b, h0), e_x x r0 = (0, -h0, -b), n = e_z:
//!   `dS_p1 = -dz + b dtheta`;  p2: e_x x r0 = (0, -h0, b): `dS_p2 = -dz - b dtheta`.
//! - q1: r0 = (0, -Bq, Hq), e_x x r0 = (0, -Hq, -Bq), n = +e_y:
//!   `dS_q1 = -(dy - Hq dtheta) = -dy + Hq dtheta`;
//!   q2: n = -e_y, e_x x r0 = (0, -Hq, Bq): `dS_q2 = dy - Hq dtheta = -dS_q1`.
//! - r1, r2: the same with Br, Hr: `dS_r1 = -dy + Hr dtheta = -dS_r2`.
//!
//! (Check: the body moving to -y presses on the -y wall, dS_q1 > 0; a roll
//! theta > 0 moves points above the CoM to -y, so q1 is pressed too.)
//!
//! Gradients `g = d(dS)/d(y, z, theta)`: p1 (0, -1, b), p2 (0, -1, -b),
//! q1 (-1, 0, Hq), q2 (1, 0, -Hq), r1 (-1, 0, Hr), r2 (1, 0, -Hr).
//!
//! `Q = -F_r g` with `F_r = F0 + k dS + c d(dS)/dt`: the preloads give
//! `(0, 2 F0_p, 0)` (balancing `-M g`) and nothing else, and
//! `K = sum k g g^T`, `C = sum c g g^T`:
//!
//! ```text
//! K = [ 2(kq + kr)          0     -2(Hq kq + Hr kr)                  ]
//!     [ 0                   2 kp   0                                  ]
//!     [ -2(Hq kq + Hr kr)   0      2(b^2 kp + Hq^2 kq + Hr^2 kr)      ]
//! ```
//!
//! and `C` the same with `c`. The off-diagonal `y`-`theta` terms have the
//! opposite sign to the straddle vehicle's (paper eq. 3): its side contacts
//! lie below the CoM and push outwards, these lie above and push inwards.
//! The guideway reaches the tyres as `w = G x_r` with `G = -g` per tyre
//! (rows p1 (0, 1, -b), p2 (0, 1, b), q1 (1, 0, -Hq), q2 (-1, 0, Hq),
//! r1 (1, 0, -Hr), r2 (-1, 0, Hr)), so `K_input G = sum k g g^T = K` and
//! `C_input G = C` (the radial forces depend on `q - x_r`, their dampers on
//! `qdot - xdot_r`).
//!
//! Slip, rigid kinematics: `V_s = t_y (ydot - thetadot r_z) + t_z (zdot + thetadot r_y)`,
//! linearised about q = 0: p: `ydot - h0 thetadot`; q1: `zdot - Bq thetadot`;
//! q2: `zdot + Bq thetadot`; r1: `zdot - Br thetadot`; r2: `zdot + Br thetadot`.
//! Arms at q = 0 (`Q = F_s t . J`, `J_theta = e_x x r0 = (0, -r_z, r_y)`):
//! p: (1, 0, -h0); q1: (0, 1, -Bq); q2: (0, 1, Bq); r1: (0, 1, -Br); r2: (0, 1, Br),
//! the same vectors `a` as `dV_s/dqdot` (rigid kinematics). With
//! `F_s = -k_s V_s / |Vx|`, `Q = -(sum k_s a a^T) qdot / |Vx|`, so
//!
//! ```text
//! C_nc = [ -2 ksp        0               2 ksp h0                                    ]
//!        [ 0            -2 (ksq + ksr)   0                                           ]
//!        [ 2 ksp h0      0              -(2 ksp h0^2 + 2 ksq Bq^2 + 2 ksr Br^2)      ]
//! ```
//!
//! (the running tyres' coupling term is `+2 ksp h0`, against the straddle
//! vehicle's `-2 ksp z0`, because the running contacts are above the CoM), and
//! `Cbar = C - C_nc / |Vx|`. `ksp`, `ksq`, `ksr` are the pairs' cornering
//! stiffnesses at preload, `c1 sin(2 atan(F0 / c2))`.

// Test helpers outside `#[test]` functions panic on failure by design.
#![allow(clippy::expect_used)]

mod common;

use common::{derivation, generated_matrices, pair_stiffness_map, parse_matrix, Rng};
use generator::derive::Derivation;
use generator::symbolic::{parse, ExprId};
use model_spec::embedded_spec;
use std::collections::BTreeMap;

const SPEC: &str = "suspended";

type Hand = [[&'static str; 3]; 3];

const MASS: Hand = [["M", "0", "0"], ["0", "M", "0"], ["0", "0", "Ix"]];
const DAMPING: Hand = [
    ["2*(cq + cr)", "0", "-2*(Hq*cq + Hr*cr)"],
    ["0", "2*cp", "0"],
    ["-2*(Hq*cq + Hr*cr)", "0", "2*(b^2*cp + Hq^2*cq + Hr^2*cr)"],
];
const STIFFNESS: Hand = [
    ["2*(kq + kr)", "0", "-2*(Hq*kq + Hr*kr)"],
    ["0", "2*kp", "0"],
    ["-2*(Hq*kq + Hr*kr)", "0", "2*(b^2*kp + Hq^2*kq + Hr^2*kr)"],
];
const SLIP_DAMPING: Hand = [
    ["-2*ksp", "0", "2*ksp*h0"],
    ["0", "-2*(ksq + ksr)", "0"],
    ["2*ksp*h0", "0", "-(2*ksp*h0^2 + 2*ksq*Bq^2 + 2*ksr*Br^2)"],
];

fn hand_matrices(d: &mut Derivation) -> Vec<(&'static str, Vec<Vec<ExprId>>)> {
    let mass = parse_matrix(d, &MASS);
    let damping = parse_matrix(d, &DAMPING);
    let stiffness = parse_matrix(d, &STIFFNESS);
    let slip = parse_matrix(d, &SLIP_DAMPING);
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

#[test]
fn suspended_matrices_equal_the_hand_derived_ones_symbolically() {
    let mut d = derivation(SPEC);
    let map = pair_stiffness_map(&mut d);
    let generated = generated_matrices(&mut d);
    let expected = hand_matrices(&mut d);
    for ((label, g), (_, h)) in generated.iter().zip(&expected) {
        assert_eq!(g.len(), 3, "{label} rows");
        for i in 0..3 {
            assert_eq!(g[i].len(), 3, "{label} columns");
            for j in 0..3 {
                let ctx = &mut d.vehicle.ctx;
                let gij = ctx.substitute(g[i][j], &map);
                let diff = ctx.sub(gij, h[i][j]);
                let diff = ctx.expand(diff);
                assert_eq!(
                    ctx.as_const(diff),
                    Some(0.0),
                    "{SPEC}: {label}[{i}][{j}]: generated `{}` but by hand `{}`",
                    ctx.display(gij),
                    ctx.display(h[i][j])
                );
            }
        }
    }
}

#[test]
fn suspended_matrices_equal_the_hand_derived_ones_at_random_parameters() {
    let reference = derivation(SPEC);
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    for point in 0..25 {
        // Every parameter scaled by a random factor in [0.5, 1.5]; kappa kept
        // below 1; the speed sometimes negative (only |Vx| enters).
        let mut spec = embedded_spec(SPEC).expect("embedded").expect("loads");
        let mut values = BTreeMap::new();
        for p in &reference.vehicle.parameters {
            let factor = rng.uniform(0.5, 1.5);
            let value = match p.name.as_str() {
                "kappa" => rng.uniform(0.2, 0.95),
                "Vx" if point % 5 == 4 => -p.value * factor,
                _ => p.value * factor,
            };
            spec.set_parameter(&p.name, value).expect("known parameter");
            values.insert(p.name.clone(), value);
        }
        let mut d = generator::derive(&spec).expect("derives");
        // By hand: preloads (M g / 2 for the running tyres, eq. (12) for the
        // others) and eq. (10) at the preload.
        let v = |n: &str| values[n];
        let f0p = v("M") * v("g") / 2.0;
        let f0q = v("c2q") * (v("kappa").asin() / 2.0).tan();
        let f0r = v("c2r") * (v("kappa").asin() / 2.0).tan();
        let law = |c1: f64, c2: f64, f: f64| c1 * (2.0 * (f / c2).atan()).sin();
        let mut env = values.clone();
        env.insert("ksp".into(), law(v("c1p"), v("c2p"), f0p));
        env.insert("ksq".into(), law(v("c1q"), v("c2q"), f0q));
        env.insert("ksr".into(), law(v("c1r"), v("c2r"), f0r));
        let generated_env = d.values().expect("definitions evaluate");
        let generated = generated_matrices(&mut d);
        let expected = hand_matrices(&mut d);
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
                        "{SPEC} point {point}: {label}[{i}][{j}] generated {gv} by hand {hv}"
                    );
                }
            }
        }
    }
}

#[test]
fn suspended_reference_preloads_and_stiffnesses() {
    // By hand from the spec's values (docs/new-layout.md section 3):
    // F0_p = 12000 * 9.81 / 2 = 58860 N;
    // F0_q = 25000 tan(asin(0.75)/2) = 11285.41 N, F0_r = 15000 tan(...) = 6771.24 N;
    // ks0 = c1 sin(2 atan(F0/c2)) = c1 * 2x/(1+x^2), x = F0/c2:
    // ksp = 3e5 * 2(0.5886)/(1 + 0.5886^2) = 262289.7 N/rad,
    // ksq = c1q kappa = 75000 N/rad, ksr = c1r kappa = 45000 N/rad.
    let d = derivation(SPEC);
    let values = d.values().expect("evaluates");
    let close = |name: &str, expected: f64, tol: f64| {
        let got = values[name];
        assert!(
            (got - expected).abs() <= tol,
            "{name} = {got}, expected {expected}"
        );
    };
    close("F0_p", 58860.0, 1e-6);
    close("F0_q", 11285.41, 0.01);
    close("F0_r", 6771.24, 0.01);
    close("ks0_p1", 262289.7, 0.1);
    close("ks0_p2", 262289.7, 0.1);
    close("ks0_q1", 75000.0, 1e-6);
    close("ks0_q2", 75000.0, 1e-6);
    close("ks0_r1", 45000.0, 1e-6);
    close("ks0_r2", 45000.0, 1e-6);
}

#[test]
fn suspended_linear_model_is_statically_stable_at_the_reference_point() {
    // K positive definite (leading minors by hand, at the reference values):
    // K_yy = 2(8e5 + 5e5) = 2.6e6; K_tt = 2(0.35^2 1e6 + 2.6^2 8e5 + 2.1^2 5e5)
    // = 1.5471e7; K_yt = -2(2.6 8e5 + 2.1 5e5) = -6.26e6;
    // K_yy K_tt - K_yt^2 = 4.02246e13 - 3.91876e13 = 1.037e12 > 0; K_zz = 2e6.
    let d = derivation(SPEC);
    let values = d.values().expect("evaluates");
    let ctx = &d.vehicle.ctx;
    let k: Vec<Vec<f64>> = d
        .linear
        .stiffness
        .iter()
        .map(|row| {
            row.iter()
                .map(|&e| ctx.eval(e, &|n| values.get(n).copied()).expect("evaluates"))
                .collect()
        })
        .collect();
    let rel = |got: f64, want: f64| (got - want).abs() <= 1e-9 * want.abs();
    assert!(rel(k[0][0], 2.6e6), "{}", k[0][0]);
    assert!(rel(k[2][2], 1.5471e7), "{}", k[2][2]);
    assert!(rel(k[0][2], -6.26e6), "{}", k[0][2]);
    assert!(rel(k[1][1], 2.0e6), "{}", k[1][1]);
    assert!(k[0][0] * k[2][2] - k[0][2] * k[2][0] > 1.0e12);
}

/// The per-tyre quantities the matrices cannot see: flipping the radial
/// direction of BOTH tyres of a pair leaves `K` and `C` unchanged (they are
/// quadratic in the compression gradient) and the preloads still balance, so
/// only the compressions show whether the side tyres push inwards. By hand
/// (module docs): compressions, complete rigid slip velocities
/// `t_y (ydot - thetadot r_z) + t_z (zdot + thetadot r_y)` at `r(q)`, and the
/// complete arms `(t_y, t_z, -t_y r_z + t_z r_y)`.
#[test]
fn suspended_compressions_slip_velocities_and_arms_by_hand() {
    let mut d = derivation(SPEC);
    // (tyre, dS, complete V_s, complete arms (y, z, theta))
    let hand: [(&str, &str, &str, [&str; 3]); 6] = [
        (
            "p1",
            "-z + b*theta + w_p1",
            "ydot - thetadot*(h0 - z)",
            ["1", "0", "-(h0 - z)"],
        ),
        (
            "p2",
            "-z - b*theta + w_p2",
            "ydot - thetadot*(h0 - z)",
            ["1", "0", "-(h0 - z)"],
        ),
        (
            "q1",
            "-y + Hq*theta + w_q1",
            "zdot - thetadot*(Bq + y)",
            ["0", "1", "-(Bq + y)"],
        ),
        (
            "q2",
            "y - Hq*theta + w_q2",
            "zdot + thetadot*(Bq - y)",
            ["0", "1", "Bq - y"],
        ),
        (
            "r1",
            "-y + Hr*theta + w_r1",
            "zdot - thetadot*(Br + y)",
            ["0", "1", "-(Br + y)"],
        ),
        (
            "r2",
            "y - Hr*theta + w_r2",
            "zdot + thetadot*(Br - y)",
            ["0", "1", "Br - y"],
        ),
    ];
    let names: Vec<String> = d.vehicle.tyres.iter().map(|t| t.name.clone()).collect();
    assert_eq!(names, ["p1", "p2", "q1", "q2", "r1", "r2"]);
    let model4 = d.model(4).expect("model 4").clone();
    let model1 = d.model(1).expect("model 1").clone();
    let ctx = &mut d.vehicle.ctx;
    let mut check = |what: String, generated: ExprId, by_hand: &str| {
        let h = parse(ctx, by_hand).expect("hand expression parses").expr;
        let diff = ctx.sub(generated, h);
        let diff = ctx.expand(diff);
        assert_eq!(
            ctx.as_const(diff),
            Some(0.0),
            "{what}: generated `{}` but by hand `{by_hand}`",
            ctx.display(generated)
        );
    };
    for (i, (tyre, ds, vs, arms)) in hand.iter().enumerate() {
        for m in [&model1, &model4] {
            // The compression is the same in all four models.
            check(format!("dS_{tyre}"), m.tyres[i].compression, ds);
        }
        let t4 = &model4.tyres[i];
        check(format!("model 4 V_s_{tyre}"), t4.slip_velocity, vs);
        for (k, arm) in arms.iter().enumerate() {
            check(format!("model 4 arm {k} of {tyre}"), t4.slip_arms[k], arm);
        }
    }
}

/// The checked-in generated code (`generated/src/suspended.rs`) computes the
/// same matrices as the hand derivation, at the reference parameters and at
/// a changed parameter set (through `Params::set`).
#[test]
fn generated_suspended_matrices_equal_the_hand_derived_ones() {
    use generated::suspended::{Matrices, Params};
    let mut d = derivation(SPEC);
    let expected = hand_matrices(&mut d);
    for changes in [
        &[][..],
        &[("Vx", -7.5), ("h0", 2.9), ("Bq", 0.61), ("kr", 7.0e5)],
    ] {
        let mut params = Params::default();
        let mut values: BTreeMap<String, f64> = d
            .vehicle
            .parameters
            .iter()
            .map(|p| (p.name.clone(), p.value))
            .collect();
        for &(name, value) in changes {
            assert!(params.set(name, value), "{name} is a parameter");
            values.insert(name.to_string(), value);
        }
        let v = |n: &str| values[n];
        let law = |c1: f64, c2: f64, f: f64| c1 * (2.0 * (f / c2).atan()).sin();
        let t = (v("kappa").asin() / 2.0).tan();
        let mut env = values.clone();
        env.insert("ksp".into(), law(v("c1p"), v("c2p"), v("M") * v("g") / 2.0));
        env.insert("ksq".into(), law(v("c1q"), v("c2q"), v("c2q") * t));
        env.insert("ksr".into(), law(v("c1r"), v("c2r"), v("c2r") * t));
        let m = Matrices::new(&params).expect("finite");
        // `K_input G` and `C_input G`: the inputs through the cross-section.
        let through = |k: &[[f64; 6]; 3]| -> [[f64; 3]; 3] {
            std::array::from_fn(|i| {
                std::array::from_fn(|j| (0..6).map(|t| k[i][t] * m.section_gain[t][j]).sum())
            })
        };
        let generated = [
            m.mass,
            m.damping,
            m.stiffness,
            m.slip_damping,
            m.total_damping,
            through(&m.input_stiffness),
            through(&m.input_damping),
        ];
        // G by hand (the module documentation), at these parameters.
        let gain = [
            [0.0, 1.0, -v("b")],
            [0.0, 1.0, v("b")],
            [1.0, 0.0, -v("Hq")],
            [-1.0, 0.0, v("Hq")],
            [1.0, 0.0, -v("Hr")],
            [-1.0, 0.0, v("Hr")],
        ];
        for (t, (g, h)) in m.section_gain.iter().zip(&gain).enumerate() {
            for (a, b) in g.iter().zip(h) {
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "G[{t}]: {g:?} by hand {h:?}"
                );
            }
        }
        let ctx = &d.vehicle.ctx;
        for (g, (label, h)) in generated.iter().zip(&expected) {
            for i in 0..3 {
                for j in 0..3 {
                    let hv = ctx
                        .eval(h[i][j], &|n| env.get(n).copied())
                        .expect("hand evaluates");
                    let gv = g[i][j];
                    let scale = gv.abs().max(hv.abs()).max(1e-300);
                    assert!(
                        (gv - hv).abs() <= 1e-12 * scale,
                        "{changes:?}: {label}[{i}][{j}] generated code {gv} by hand {hv}"
                    );
                }
            }
        }
    }
}
