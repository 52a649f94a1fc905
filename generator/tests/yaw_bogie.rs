//! The slip-angle terms of a bogie that yaws and pitches (issue 11,
//! docs/spec.md section 9): a one-body bogie with lateral, vertical, roll,
//! pitch and yaw motion, four running tyres on two axles at different
//! distances from the CoM and four guide tyres ahead of and behind it, at
//! 15 m/s. Model 1's stiffness matrix, derived BY HAND, including the
//! forward-speed terms `-Vx psi` of the running tyres and `+Vx phi` of the
//! guide tyres, compared symbolically and at random parameter points; the
//! slip-angle part alone is isolated as `(K(Vx) - K(-Vx)) / 2`.
//!
//! # The hand derivation
//!
//! CoM at the origin; `q = (y, z, theta, phi, psi)`. For an arm
//! `a = (a_x, a_y, a_z)`: `e_x x a = (0, -a_z, a_y)`, `e_y x a = (a_z, 0, -a_x)`,
//! `e_z x a = (-a_y, a_x, 0)`.
//!
//! | tyres      | a                          | n    | t (at q = 0) |
//! |------------|----------------------------|------|--------------|
//! | p1, p2     | (xf, -/+b, -h)             | +z   | y            |
//! | p3, p4     | (-xr, -/+b, -h)            | +z   | y            |
//! | q1, q2     | (gf, -/+B, -H)             | -/+y | z            |
//! | q3, q4     | (-gr, -/+B, -H)            | -/+y | z            |
//!
//! ## Radial part (the linear compression rule, §3)
//!
//! `g_i = d(dS)/dq_i = -n . J_i(a)`: running `(0, -1, -a_y, a_x, 0)`; guide
//! on the -y face `(1, 0, -a_z, 0, a_x) = (1, 0, H, 0, a_x)`, on the +y face
//! its negative. `K_r = sum k g g^T`; with `sum a_x = 2(xf - xr)` over the
//! running tyres, `2(gf - gr)` over the guide tyres, and `sum a_y = 0`,
//! `sum a_x a_y = 0`:
//!
//! ```text
//! K_r[y,y] = 4kq        K_r[y,theta] = 4kq H      K_r[y,psi] = 2kq (gf - gr)
//! K_r[z,z] = 4kp        K_r[z,phi] = -2kp (xf - xr)
//! K_r[theta,theta] = 4kp b^2 + 4kq H^2            K_r[theta,psi] = 2kq H (gf - gr)
//! K_r[phi,phi] = 2kp (xf^2 + xr^2)                K_r[psi,psi] = 2kq (gf^2 + gr^2)
//! ```
//!
//! (symmetric, every other entry zero).
//!
//! ## Slip part (rigid kinematics with the forward speed, §9)
//!
//! The heading `h = e_x` turns with the body: `R h = (1, psi, -phi)` to first
//! order. Running tyre, `n = e_z`: `n x R h = (-psi, 1, 0)`, so
//! `t(q) = (-psi, 1, 0)` and `t . (Vx e_x) = -Vx psi`. Guide tyre, `n = -e_y`:
//! `n x R h = (phi, 0, 1)`, `t(q) = (phi, 0, 1)`, `t . (Vx e_x) = +Vx phi`; on
//! the +y face `n x R h = -(phi, 0, 1)`, the sign flips it back: the same
//! `+Vx phi`. With `omega = (thetadot, phidot, psidot)` at `q = 0`:
//!
//! - running: `V_s = ydot + h thetadot + a_x psidot - Vx psi`, partial
//!   velocities `p = (1, 0, h, 0, a_x)`, position gradient `(0, 0, 0, 0, -Vx)`;
//! - guide: `V_s = zdot + a_y thetadot - a_x phidot + Vx phi`,
//!   `p = (0, 1, a_y, -a_x, 0)`, position gradient `(0, 0, 0, Vx, 0)`.
//!
//! `F_s = -ks V_s / |Vx|` along `t`, generalised force `F_s p`, so
//! `K_s[i,j] = (ks / |Vx|) p_i dV_s/dq_j` and, with `sg = Vx / |Vx|`:
//!
//! ```text
//! K_s[y,psi]     = -4 ksp sg
//! K_s[theta,psi] = -4 ksp h sg
//! K_s[psi,psi]   = -2 ksp (xf - xr) sg
//! K_s[z,phi]     =  4 ksq sg
//! K_s[theta,phi] =  ksq sg sum a_y = 0
//! K_s[phi,phi]   = -2 ksq (gf - gr) sg
//! ```
//!
//! (not symmetric: `K_s[psi,y] = 0`). The slip damping
//! `C_nc = -sum ks p p^T`:
//!
//! ```text
//! C_nc[y,y] = -4ksp   C_nc[y,theta] = -4ksp h   C_nc[y,psi] = -2ksp (xf - xr)
//! C_nc[theta,theta] = -4ksp h^2 - 4ksq B^2      C_nc[theta,psi] = -2ksp h (xf - xr)
//! C_nc[psi,psi] = -2ksp (xf^2 + xr^2)
//! C_nc[z,z] = -4ksq   C_nc[z,phi] = 2ksq (gf - gr)   C_nc[phi,phi] = -2ksq (gf^2 + gr^2)
//! ```
//!
//! ## Numbers at the reference values (15 m/s)
//!
//! ksp = 1.8e5, ksq = 9e4, h = 0.35, xf - xr = 0.3, gf - gr = 0.2:
//! `K_s[y,psi] = -7.2e5`, `K_s[theta,psi] = -2.52e5`, `K_s[psi,psi] = -1.08e5`,
//! `K_s[z,phi] = 3.6e5`, `K_s[phi,phi] = -3.6e4`. The issue's 4-DOF bogie
//! (another layout) had `-7.4e5` for `K[y,psi]`: the same order, as a
//! running-tyre pair of the same cornering stiffness gives.
//! Totals: `K[y,psi] = 2(1e6)(0.2) - 7.2e5 = -3.2e5`,
//! `K[theta,psi] = 2(1e6)(0.65)(0.2) - 2.52e5 = 8.0e3`,
//! `K[psi,psi] = 2(1e6)(1.69 + 1.21) - 1.08e5 = 5.692e6`.

// Test helpers outside `#[test]` functions panic on failure by design.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use generator::derive::Derivation;
use generator::symbolic::{parse, ExprId};
use std::collections::BTreeMap;

const N: usize = 5;
const Y: usize = 0;
const Z: usize = 1;
const THETA: usize = 2;
const PHI: usize = 3;
const PSI: usize = 4;

fn spec_text() -> String {
    let mut s = String::from(
        r#"
name = "yaw_bogie"
description = "A bogie with lateral, vertical, roll, pitch and yaw motion (slip-angle terms)"
speed = "Vx"

[[coordinates]]
name = "y"
motion = "translation"
axis = "y"
input = "y_r"
[[coordinates]]
name = "z"
motion = "translation"
axis = "z"
input = "z_r"
[[coordinates]]
name = "theta"
motion = "rotation"
axis = "x"
input = "theta_r"
[[coordinates]]
name = "phi"
motion = "rotation"
axis = "y"
input = "phi_r"
[[coordinates]]
name = "psi"
motion = "rotation"
axis = "z"
input = "psi_r"

[[parameters]]
name = "Vx"
value = 15.0
[[parameters]]
name = "M"
value = 5000.0
[[parameters]]
name = "Ix"
value = 2500.0
[[parameters]]
name = "Iy"
value = 4000.0
[[parameters]]
name = "Iz"
value = 4500.0
[[parameters]]
name = "g"
value = 9.81
[[parameters]]
name = "h"
value = 0.35
[[parameters]]
name = "b"
value = 0.25
[[parameters]]
name = "xf"
value = 0.9
[[parameters]]
name = "xr"
value = 0.6
[[parameters]]
name = "B"
value = 0.425
[[parameters]]
name = "H"
value = 0.65
[[parameters]]
name = "gf"
value = 1.3
[[parameters]]
name = "gr"
value = 1.1
[[parameters]]
name = "kp"
value = 1.2e6
[[parameters]]
name = "cp"
value = 5.0e3
[[parameters]]
name = "kq"
value = 1.0e6
[[parameters]]
name = "cq"
value = 3.0e3
[[parameters]]
name = "ksp"
value = 1.8e5
[[parameters]]
name = "ksq"
value = 9.0e4
[[parameters]]
name = "F0_q"
value = 13500.0

# The front axle carries the larger share (moments about the CoM balance).
[[derived]]
name = "F0_f"
value = "M*g*xr/(2*(xf + xr))"
[[derived]]
name = "F0_b"
value = "M*g*xf/(2*(xf + xr))"

[body]
mass = "M"
inertia = { x = "Ix", y = "Iy", z = "Iz" }
gravity = { z = "-M*g" }
"#,
    );
    let running = [
        ("p1", "xf", "-b", "F0_f"),
        ("p2", "xf", "b", "F0_f"),
        ("p3", "-xr", "-b", "F0_b"),
        ("p4", "-xr", "b", "F0_b"),
    ];
    for (name, x, y, f0) in running {
        s.push_str(&format!(
            r#"
[[tyres]]
name = "{name}"
pair = "p"
contact = {{ x = "{x}", y = "{y}", z = "-h" }}
radial_direction = {{ z = 1 }}
slip_direction = {{ y = 1 }}
stiffness = "kp"
damping = "cp"
preload = "{f0}"
cornering = {{ kind = "constant", value = "ksp" }}
"#
        ));
    }
    let guide = [
        ("q1", "gf", "-B", "-1"),
        ("q2", "gf", "B", "1"),
        ("q3", "-gr", "-B", "-1"),
        ("q4", "-gr", "B", "1"),
    ];
    for (name, x, y, ny) in guide {
        s.push_str(&format!(
            r#"
[[tyres]]
name = "{name}"
pair = "q"
contact = {{ x = "{x}", y = "{y}", z = "-H" }}
radial_direction = {{ y = {ny} }}
slip_direction = {{ z = 1 }}
stiffness = "kq"
damping = "cq"
preload = "F0_q"
cornering = {{ kind = "constant", value = "ksq" }}
"#
        ));
    }
    s
}

/// `sg` stands for `Vx / |Vx|` in the hand matrices.
const RADIAL: [[&str; N]; N] = [
    ["4*kq", "0", "4*kq*H", "0", "2*kq*(gf - gr)"],
    ["0", "4*kp", "0", "-2*kp*(xf - xr)", "0"],
    [
        "4*kq*H",
        "0",
        "4*kp*b^2 + 4*kq*H^2",
        "0",
        "2*kq*H*(gf - gr)",
    ],
    ["0", "-2*kp*(xf - xr)", "0", "2*kp*(xf^2 + xr^2)", "0"],
    [
        "2*kq*(gf - gr)",
        "0",
        "2*kq*H*(gf - gr)",
        "0",
        "2*kq*(gf^2 + gr^2)",
    ],
];

const SLIP_ANGLE: [[&str; N]; N] = [
    ["0", "0", "0", "0", "-4*ksp*sg"],
    ["0", "0", "0", "4*ksq*sg", "0"],
    ["0", "0", "0", "0", "-4*ksp*h*sg"],
    ["0", "0", "0", "-2*ksq*(gf - gr)*sg", "0"],
    ["0", "0", "0", "0", "-2*ksp*(xf - xr)*sg"],
];

const SLIP_DAMPING: [[&str; N]; N] = [
    ["-4*ksp", "0", "-4*ksp*h", "0", "-2*ksp*(xf - xr)"],
    ["0", "-4*ksq", "0", "2*ksq*(gf - gr)", "0"],
    [
        "-4*ksp*h",
        "0",
        "-4*ksp*h^2 - 4*ksq*B^2",
        "0",
        "-2*ksp*h*(xf - xr)",
    ],
    ["0", "2*ksq*(gf - gr)", "0", "-2*ksq*(gf^2 + gr^2)", "0"],
    [
        "-2*ksp*(xf - xr)",
        "0",
        "-2*ksp*h*(xf - xr)",
        "0",
        "-2*ksp*(xf^2 + xr^2)",
    ],
];

fn load(text: &str) -> model_spec::LoadedSpec {
    match model_spec::load_str("yaw_bogie.toml", text) {
        Ok(s) => s,
        Err(e) => panic!("{}", e.render(false)),
    }
}

fn derivation_of(spec: &model_spec::LoadedSpec) -> Derivation {
    match generator::derive(spec) {
        Ok(d) => d,
        Err(e) => panic!("{}", e.render(false)),
    }
}

/// Parses a hand matrix with `sg` replaced by `Vx/abs(Vx)`.
fn parse_matrix(d: &mut Derivation, m: &[[&str; N]; N]) -> Vec<Vec<ExprId>> {
    m.iter()
        .map(|row| {
            row.iter()
                .map(|s| {
                    let s = s.replace("sg", "(Vx/abs(Vx))");
                    parse(&mut d.vehicle.ctx, &s)
                        .expect("hand expression parses")
                        .expr
                })
                .collect()
        })
        .collect()
}

fn pair_stiffness_map(d: &mut Derivation) -> BTreeMap<ExprId, ExprId> {
    let mut map = BTreeMap::new();
    for t in d.vehicle.tyres.clone() {
        let from = d.vehicle.ctx.symbol(&format!("ks0_{}", t.name));
        let to = d.vehicle.ctx.symbol(&format!("ks{}", t.pair));
        map.insert(from, to);
    }
    map
}

/// The hand K = radial + slip-angle part.
fn hand_stiffness(d: &mut Derivation) -> Vec<Vec<ExprId>> {
    let r = parse_matrix(d, &RADIAL);
    let s = parse_matrix(d, &SLIP_ANGLE);
    let ctx = &mut d.vehicle.ctx;
    r.iter()
        .zip(&s)
        .map(|(rr, rs)| rr.iter().zip(rs).map(|(&a, &b)| ctx.add(a, b)).collect())
        .collect()
}

fn assert_symbolically_equal(
    d: &mut Derivation,
    label: &str,
    generated: &[Vec<ExprId>],
    hand: &[Vec<ExprId>],
) {
    let map = pair_stiffness_map(d);
    assert_eq!(generated.len(), N, "{label} rows");
    for i in 0..N {
        assert_eq!(generated[i].len(), N, "{label} columns");
        for j in 0..N {
            let ctx = &mut d.vehicle.ctx;
            let g = ctx.substitute(generated[i][j], &map);
            let diff = ctx.sub(g, hand[i][j]);
            let diff = ctx.expand(diff);
            assert_eq!(
                ctx.as_const(diff),
                Some(0.0),
                "yaw_bogie: {label}[{i}][{j}]: generated `{}` but by hand `{}`",
                ctx.display(g),
                ctx.display(hand[i][j])
            );
        }
    }
}

fn numeric(d: &Derivation, m: &[Vec<ExprId>]) -> Vec<Vec<f64>> {
    let values = d.values().expect("evaluates");
    m.iter()
        .map(|row| {
            row.iter()
                .map(|&e| {
                    d.vehicle
                        .ctx
                        .eval(e, &|n| values.get(n).copied())
                        .expect("evaluates")
                })
                .collect()
        })
        .collect()
}

struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

#[test]
fn yaw_bogie_stiffness_with_slip_angle_terms_equals_the_hand_derived_one() {
    let mut d = derivation_of(&load(&spec_text()));
    let generated = d.linear.stiffness.clone();
    let hand = hand_stiffness(&mut d);
    assert_symbolically_equal(&mut d, "K", &generated, &hand);
}

#[test]
fn yaw_bogie_slip_damping_equals_the_hand_derived_one() {
    let mut d = derivation_of(&load(&spec_text()));
    let generated = d.linear.slip_damping.clone();
    let hand = parse_matrix(&mut d, &SLIP_DAMPING);
    assert_symbolically_equal(&mut d, "C_nc", &generated, &hand);
}

/// The numbers of the module documentation, by hand, at 15 m/s; the
/// slip-angle part alone is half the change of K when the speed reverses.
#[test]
fn yaw_bogie_slip_angle_terms_at_the_reference_speed() {
    let text = spec_text();
    let forward = derivation_of(&load(&text));
    let k = numeric(&forward, &forward.linear.stiffness);
    let mut spec = load(&text);
    spec.set_parameter("Vx", -15.0).expect("Vx is a parameter");
    let backward = derivation_of(&spec);
    let kb = numeric(&backward, &backward.linear.stiffness);
    let slip = |i: usize, j: usize| (k[i][j] - kb[i][j]) / 2.0;
    let close = |what: &str, got: f64, want: f64| {
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1.0),
            "{what} = {got}, by hand {want}"
        );
    };
    close("K_s[y,psi]", slip(Y, PSI), -7.2e5);
    close("K_s[theta,psi]", slip(THETA, PSI), -2.52e5);
    close("K_s[psi,psi]", slip(PSI, PSI), -1.08e5);
    close("K_s[z,phi]", slip(Z, PHI), 3.6e5);
    close("K_s[phi,phi]", slip(PHI, PHI), -3.6e4);
    close("K_s[psi,y]", slip(PSI, Y), 0.0);
    close("K_s[theta,phi]", slip(THETA, PHI), 0.0);
    close("K[y,psi]", k[Y][PSI], -3.2e5);
    close("K[theta,psi]", k[THETA][PSI], 8.0e3);
    close("K[psi,psi]", k[PSI][PSI], 5.692e6);
    // The radial part is symmetric; the slip-angle part is not.
    close("K[psi,y]", k[PSI][Y], 4.0e5);
}

#[test]
fn yaw_bogie_stiffness_at_random_parameters() {
    let text = spec_text();
    let reference = derivation_of(&load(&text));
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    for point in 0..25 {
        let mut spec = load(&text);
        let mut env = BTreeMap::new();
        let mut inertia_factor = None;
        for p in &reference.vehicle.parameters {
            let factor = rng.uniform(0.5, 1.5);
            let value = match p.name.as_str() {
                "Vx" if point % 5 == 4 => -p.value * factor,
                // One factor for the three moments, so that every draw is a
                // rigid body's (the triangle inequality, issue 24).
                "Ix" | "Iy" | "Iz" => p.value * *inertia_factor.get_or_insert(factor),
                _ => p.value * factor,
            };
            spec.set_parameter(&p.name, value).expect("known parameter");
            env.insert(p.name.clone(), value);
        }
        let mut d = derivation_of(&spec);
        let generated = numeric(&d, &d.linear.stiffness.clone());
        let hand = hand_stiffness(&mut d);
        let ctx = &d.vehicle.ctx;
        for i in 0..N {
            for j in 0..N {
                let hv = ctx
                    .eval(hand[i][j], &|n| env.get(n).copied())
                    .expect("hand evaluates");
                let gv = generated[i][j];
                let scale = gv.abs().max(hv.abs()).max(1e-300);
                assert!(
                    (gv - hv).abs() <= 1e-12 * scale,
                    "point {point}: K[{i}][{j}] generated {gv} by hand {hv}"
                );
            }
        }
    }
}
