//! Model 1 of a two-body vehicle, a bogie and a car body joined by two air
//! springs (bushings) and a lateral spring-damper, each body with lateral,
//! vertical and roll motion, against matrices derived BY HAND from
//! docs/spec.md section 9: equal symbolically (after expansion) and
//! numerically at 25 random parameter points.
//!
//! # The hand derivation
//!
//! Vehicle frame: origin on the beam top, z up. Bogie CoM at `(0, 0, hb)`,
//! car-body CoM at `(0, 0, hc)`. Coordinates, in state order,
//! `q = (y_b, z_b, theta_b, y_c, z_c, theta_c)`. With roll only,
//! `R = Rx(theta)`, `omega = thetadot e_x`, and for an arm `d = (0, d_y, d_z)`
//! the displacement of the body point is, to first order,
//! `u + theta e_x x d = (0, y - theta d_z, z + theta d_y)`.
//!
//! ## Mass
//!
//! `M = diag(Mb, Mb, Ibx, Mc, Mc, Icx)`: CoM coordinates, roll about x only.
//!
//! ## Tyres (on the bogie; arms `a = P0 - (0, 0, hb)`)
//!
//! | tyre | a                     | n    | t   |
//! |------|-----------------------|------|-----|
//! | p1   | (0, -b, -hb)          | +z   | y   |
//! | p2   | (0, +b, -hb)          | +z   | y   |
//! | q1   | (0, -B, -(Hq + hb))   | -y   | z   |
//! | q2   | (0, +B, -(Hq + hb))   | +y   | z   |
//!
//! Compression (the linear rule of §3 on the bogie's coordinates), with
//! `H = Hq + hb`, `e_x x a = (0, -a_z, a_y)` and `d. = q - x_r`:
//! p1: `dS = -(dz_b + a_y dtheta_b) = -dz_b + b dtheta_b`, gradient
//! `(0, -1, b)`; p2: `(0, -1, -b)`; q1: `dS = +(dy_b - a_z dtheta_b) =
//! dy_b + H dtheta_b`, gradient `(1, 0, H)`; q2: `(-1, 0, -H)`.
//! `K_t = sum k g g^T` (bogie block):
//!
//! ```text
//! [ 2kq     0     2kq H              ]
//! [ 0       2kp   0                  ]
//! [ 2kq H   0     2kp b^2 + 2kq H^2  ]
//! ```
//!
//! `C_t` the same with `cp`, `cq`; `K_input = K_t` in the bogie's rows and
//! columns (the compressions depend on `q - x_r`), zero elsewhere: no element
//! sees the guideway deviation.
//!
//! Slip (rigid, with the forward speed): with roll only the wheel heading
//! `R e_x = e_x` does not turn, so `t(q) = t` and there is no `Vx` term;
//! `V_s = t . (u_dot + omega x a)`, `omega x a = thetadot (0, -a_z, a_y)`:
//! p: `ydot_b + hb thetadot_b`, partial velocities `(1, 0, hb)`;
//! q1: `zdot_b - B thetadot_b`, `(0, 1, -B)`; q2: `(0, 1, B)`.
//! `C_nc = -sum ks a a^T` (bogie block):
//!
//! ```text
//! [ -2ksp      0       -2ksp hb                  ]
//! [ 0         -2ksq     0                        ]
//! [ -2ksp hb   0       -2ksp hb^2 - 2ksq B^2     ]
//! ```
//!
//! and `Cbar = C - C_nc / |Vx|`.
//!
//! ## Air springs s1, s2 (bushings, body 1 the bogie, body 2 the car body)
//!
//! At `(0, -/+s, hs)`: arms `d_b = (0, -/+s, hs - hb)`,
//! `d_c = (0, -/+s, hs - hc)`. Write `eb = hs - hb`, `ec = hc - hs`.
//! Deflections `delta_a = e_a . (Delta_c - Delta_b)`:
//!
//! - `delta_y = (y_c + ec theta_c) - (y_b - eb theta_b)`, gradient
//!   `(-1, 0, eb, 1, 0, ec)` for both springs;
//! - `delta_z = (z_c + d_y theta_c) - (z_b + d_y theta_b)`, gradient
//!   `(0, -1, -d_y, 0, 1, d_y)`: s1 `(0, -1, s, 0, 1, -s)`, s2
//!   `(0, -1, -s, 0, 1, s)`;
//! - `delta_x = 0` exactly (`Rx` keeps x): `kx` and `cx` drop out.
//!
//! Exact `delta_z`: `(Rx(theta) d - d)_z = d_y sin(theta) + d_z (cos(theta) - 1)`,
//! so `d2(delta_z)/dtheta_c^2 = -d_cz = ec` and
//! `d2(delta_z)/dtheta_b^2 = +d_bz = eb`. The force on the car body is
//! `F_z = P - kz delta_z - cz delta_z_dot`, `Q = F_z grad(delta_z)`, so
//! `K = kz g g^T - P hess(delta_z)`: a geometric stiffness `-P eb` on
//! `theta_b` and `-P ec` on `theta_c` per spring (the car body stands on the
//! springs below its CoM and the springs press on the bogie above its CoM:
//! both destabilise). `P = Mc g / 2` balances the car body's weight.
//!
//! ## Lateral spring-damper d (bogie point `(0, -yd, hd)`, car point `(0, yd, hd)`)
//!
//! `delta = L0 - L`, the unit vector from the bogie point to the car point is
//! `e_y`, so `delta = -(Delta_c,y - Delta_b,y)` to first order; with
//! `fb = hd - hb`, `fc = hc - hd`: gradient `(1, 0, -fb, -1, 0, -fc)`;
//! `K = kd g g^T` (its preload is zero: no geometric stiffness).
//!
//! ## Sum (symmetric; the lower triangle mirrors the upper)
//!
//! ```text
//! K[yb,yb]   = 2kq + 2ky + kd
//! K[yb,thb]  = 2kq H - 2ky eb - kd fb
//! K[yb,yc]   = -2ky - kd
//! K[yb,thc]  = -2ky ec - kd fc
//! K[zb,zb]   = 2kp + 2kz,          K[zb,zc] = -2kz
//! K[thb,thb] = 2kp b^2 + 2kq H^2 + 2ky eb^2 + 2kz s^2 - 2P eb + kd fb^2
//! K[thb,yc]  = 2ky eb + kd fb
//! K[thb,thc] = 2ky eb ec - 2kz s^2 + kd fb fc
//! K[yc,yc]   = 2ky + kd,           K[yc,thc] = 2ky ec + kd fc
//! K[zc,zc]   = 2kz
//! K[thc,thc] = 2ky ec^2 + 2kz s^2 - 2P ec + kd fc^2
//! ```
//!
//! and `C` the same with the dampings and without the `P` terms.

// Test helpers outside `#[test]` functions panic on failure by design.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use generator::derive::Derivation;
use generator::symbolic::{parse, ExprId};
use std::collections::BTreeMap;

const N: usize = 6;

/// The two-body vehicle of the module documentation.
const SPEC: &str = r#"
name = "two_body"
description = "A bogie and a car body joined by air springs and a lateral spring-damper"
speed = "Vx"

[[coordinates]]
name = "y_b"
body = "bogie"
motion = "translation"
axis = "y"
input = "y_b_r"

[[coordinates]]
name = "z_b"
body = "bogie"
motion = "translation"
axis = "z"
input = "z_b_r"

[[coordinates]]
name = "theta_b"
body = "bogie"
motion = "rotation"
axis = "x"
input = "theta_b_r"

[[coordinates]]
name = "y_c"
body = "car"
motion = "translation"
axis = "y"
input = "y_c_r"

[[coordinates]]
name = "z_c"
body = "car"
motion = "translation"
axis = "z"
input = "z_c_r"

[[coordinates]]
name = "theta_c"
body = "car"
motion = "rotation"
axis = "x"
input = "theta_c_r"

[[parameters]]
name = "Vx"
value = 12.0
[[parameters]]
name = "g"
value = 9.81
[[parameters]]
name = "Mb"
value = 4500.0
[[parameters]]
name = "Ibx"
value = 2400.0
[[parameters]]
name = "hb"
value = 0.3
[[parameters]]
name = "Mc"
value = 10000.0
[[parameters]]
name = "Icx"
value = 18000.0
[[parameters]]
name = "hc"
value = 1.6
[[parameters]]
name = "b"
value = 0.25
[[parameters]]
name = "B"
value = 0.425
[[parameters]]
name = "Hq"
value = 0.3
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
value = 2.0e5
[[parameters]]
name = "ksq"
value = 9.0e4
[[parameters]]
name = "dq0"
value = 0.0135
[[parameters]]
name = "s"
value = 0.55
[[parameters]]
name = "hs"
value = 0.8
[[parameters]]
name = "kx"
value = 2.0e5
[[parameters]]
name = "ky"
value = 2.0e5
[[parameters]]
name = "kz"
value = 4.0e5
[[parameters]]
name = "cx"
value = 4.0e3
[[parameters]]
name = "cy"
value = 5.0e3
[[parameters]]
name = "cz"
value = 2.0e4
[[parameters]]
name = "yd"
value = 0.4
[[parameters]]
name = "hd"
value = 0.6
[[parameters]]
name = "kd"
value = 5.0e4
[[parameters]]
name = "cd"
value = 3.0e4

[[derived]]
name = "P"
value = "Mc*g/2"
[[derived]]
name = "F0_p"
value = "(Mb + Mc)*g/2"
[[derived]]
name = "F0_q"
value = "kq*dq0"

[[bodies]]
name = "bogie"
mass = "Mb"
inertia = { x = "Ibx" }
gravity = { z = "-Mb*g" }
position = { z = "hb" }

[[bodies]]
name = "car"
mass = "Mc"
inertia = { x = "Icx" }
gravity = { z = "-Mc*g" }
position = { z = "hc" }

[[tyres]]
name = "p1"
pair = "p"
body = "bogie"
contact = { y = "-b" }
radial_direction = { z = 1 }
slip_direction = { y = 1 }
stiffness = "kp"
damping = "cp"
preload = "F0_p"
cornering = { kind = "constant", value = "ksp" }

[[tyres]]
name = "p2"
pair = "p"
body = "bogie"
contact = { y = "b" }
radial_direction = { z = 1 }
slip_direction = { y = 1 }
stiffness = "kp"
damping = "cp"
preload = "F0_p"
cornering = { kind = "constant", value = "ksp" }

[[tyres]]
name = "q1"
pair = "q"
body = "bogie"
contact = { y = "-B", z = "-Hq" }
radial_direction = { y = -1 }
slip_direction = { z = 1 }
stiffness = "kq"
damping = "cq"
preload = "F0_q"
cornering = { kind = "constant", value = "ksq" }

[[tyres]]
name = "q2"
pair = "q"
body = "bogie"
contact = { y = "B", z = "-Hq" }
radial_direction = { y = 1 }
slip_direction = { z = 1 }
stiffness = "kq"
damping = "cq"
preload = "F0_q"
cornering = { kind = "constant", value = "ksq" }

[[elements]]
name = "s1"
kind = "bushing"
body1 = "bogie"
body2 = "car"
at = { y = "-s", z = "hs" }
stiffness = { x = "kx", y = "ky", z = "kz" }
damping = { x = "cx", y = "cy", z = "cz" }
preload = { z = "P" }

[[elements]]
name = "s2"
kind = "bushing"
body1 = "bogie"
body2 = "car"
at = { y = "s", z = "hs" }
stiffness = { x = "kx", y = "ky", z = "kz" }
damping = { x = "cx", y = "cy", z = "cz" }
preload = { z = "P" }

[[elements]]
name = "d"
kind = "spring-damper"
body1 = "bogie"
body2 = "car"
at1 = { y = "-yd", z = "hd" }
at2 = { y = "yd", z = "hd" }
stiffness = "kd"
damping = "cd"
preload = "0"
"#;

type Hand = [[&'static str; N]; N];

const MASS: Hand = [
    ["Mb", "0", "0", "0", "0", "0"],
    ["0", "Mb", "0", "0", "0", "0"],
    ["0", "0", "Ibx", "0", "0", "0"],
    ["0", "0", "0", "Mc", "0", "0"],
    ["0", "0", "0", "0", "Mc", "0"],
    ["0", "0", "0", "0", "0", "Icx"],
];

// Entries of the module documentation's sum, H = Hq + hb, eb = hs - hb,
// ec = hc - hs, fb = hd - hb, fc = hc - hd written out.
const STIFFNESS: Hand = [
    [
        "2*kq + 2*ky + kd",
        "0",
        "2*kq*(Hq + hb) - 2*ky*(hs - hb) - kd*(hd - hb)",
        "-2*ky - kd",
        "0",
        "-2*ky*(hc - hs) - kd*(hc - hd)",
    ],
    ["0", "2*kp + 2*kz", "0", "0", "-2*kz", "0"],
    [
        "2*kq*(Hq + hb) - 2*ky*(hs - hb) - kd*(hd - hb)",
        "0",
        "2*kp*b^2 + 2*kq*(Hq + hb)^2 + 2*ky*(hs - hb)^2 + 2*kz*s^2 - 2*P*(hs - hb) + kd*(hd - hb)^2",
        "2*ky*(hs - hb) + kd*(hd - hb)",
        "0",
        "2*ky*(hs - hb)*(hc - hs) - 2*kz*s^2 + kd*(hd - hb)*(hc - hd)",
    ],
    [
        "-2*ky - kd",
        "0",
        "2*ky*(hs - hb) + kd*(hd - hb)",
        "2*ky + kd",
        "0",
        "2*ky*(hc - hs) + kd*(hc - hd)",
    ],
    ["0", "-2*kz", "0", "0", "2*kz", "0"],
    [
        "-2*ky*(hc - hs) - kd*(hc - hd)",
        "0",
        "2*ky*(hs - hb)*(hc - hs) - 2*kz*s^2 + kd*(hd - hb)*(hc - hd)",
        "2*ky*(hc - hs) + kd*(hc - hd)",
        "0",
        "2*ky*(hc - hs)^2 + 2*kz*s^2 - 2*P*(hc - hs) + kd*(hc - hd)^2",
    ],
];

const DAMPING: Hand = [
    [
        "2*cq + 2*cy + cd",
        "0",
        "2*cq*(Hq + hb) - 2*cy*(hs - hb) - cd*(hd - hb)",
        "-2*cy - cd",
        "0",
        "-2*cy*(hc - hs) - cd*(hc - hd)",
    ],
    ["0", "2*cp + 2*cz", "0", "0", "-2*cz", "0"],
    [
        "2*cq*(Hq + hb) - 2*cy*(hs - hb) - cd*(hd - hb)",
        "0",
        "2*cp*b^2 + 2*cq*(Hq + hb)^2 + 2*cy*(hs - hb)^2 + 2*cz*s^2 + cd*(hd - hb)^2",
        "2*cy*(hs - hb) + cd*(hd - hb)",
        "0",
        "2*cy*(hs - hb)*(hc - hs) - 2*cz*s^2 + cd*(hd - hb)*(hc - hd)",
    ],
    [
        "-2*cy - cd",
        "0",
        "2*cy*(hs - hb) + cd*(hd - hb)",
        "2*cy + cd",
        "0",
        "2*cy*(hc - hs) + cd*(hc - hd)",
    ],
    ["0", "-2*cz", "0", "0", "2*cz", "0"],
    [
        "-2*cy*(hc - hs) - cd*(hc - hd)",
        "0",
        "2*cy*(hs - hb)*(hc - hs) - 2*cz*s^2 + cd*(hd - hb)*(hc - hd)",
        "2*cy*(hc - hs) + cd*(hc - hd)",
        "0",
        "2*cy*(hc - hs)^2 + 2*cz*s^2 + cd*(hc - hd)^2",
    ],
];

const SLIP_DAMPING: Hand = [
    ["-2*ksp", "0", "-2*ksp*hb", "0", "0", "0"],
    ["0", "-2*ksq", "0", "0", "0", "0"],
    ["-2*ksp*hb", "0", "-2*ksp*hb^2 - 2*ksq*B^2", "0", "0", "0"],
    ["0", "0", "0", "0", "0", "0"],
    ["0", "0", "0", "0", "0", "0"],
    ["0", "0", "0", "0", "0", "0"],
];

const INPUT_STIFFNESS: Hand = [
    ["2*kq", "0", "2*kq*(Hq + hb)", "0", "0", "0"],
    ["0", "2*kp", "0", "0", "0", "0"],
    [
        "2*kq*(Hq + hb)",
        "0",
        "2*kp*b^2 + 2*kq*(Hq + hb)^2",
        "0",
        "0",
        "0",
    ],
    ["0", "0", "0", "0", "0", "0"],
    ["0", "0", "0", "0", "0", "0"],
    ["0", "0", "0", "0", "0", "0"],
];

fn load(text: &str) -> model_spec::LoadedSpec {
    match model_spec::load_str("two_body.toml", text) {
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

fn parse_matrix(d: &mut Derivation, m: &Hand) -> Vec<Vec<ExprId>> {
    m.iter()
        .map(|row| {
            row.iter()
                .map(|s| {
                    parse(&mut d.vehicle.ctx, s)
                        .expect("hand expression parses")
                        .expr
                })
                .collect()
        })
        .collect()
}

/// The generator's name of each tyre's stiffness at preload, `ks0_<tyre>`,
/// mapped to the hand derivation's pair name `ks<pair>` (here the constant
/// law's own parameter).
fn pair_stiffness_map(d: &mut Derivation) -> BTreeMap<ExprId, ExprId> {
    let mut map = BTreeMap::new();
    for t in d.vehicle.tyres.clone() {
        let from = d.vehicle.ctx.symbol(&format!("ks0_{}", t.name));
        let to = d.vehicle.ctx.symbol(&format!("ks{}", t.pair));
        map.insert(from, to);
    }
    map
}

fn hand_matrices(d: &mut Derivation) -> Vec<(&'static str, Vec<Vec<ExprId>>)> {
    let mass = parse_matrix(d, &MASS);
    let damping = parse_matrix(d, &DAMPING);
    let stiffness = parse_matrix(d, &STIFFNESS);
    let slip = parse_matrix(d, &SLIP_DAMPING);
    let input = parse_matrix(d, &INPUT_STIFFNESS);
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
        ("C", damping),
        ("K", stiffness),
        ("C_nc", slip),
        ("Cbar", total),
        ("K_input", input),
    ]
}

/// The generated model-1 matrices; `K_input` as the stiffness to the
/// cross-section deviations, `dQ/dx_r = (dQ/dw) (dw/dx_r) = K_input G`, which
/// is what the hand derivation writes (the model's inputs are the tyres').
fn generated_matrices(d: &mut Derivation) -> Vec<(&'static str, Vec<Vec<ExprId>>)> {
    let per_tyre = d.linear.input_stiffness.clone();
    let gain = d.linear.section_gain.clone();
    let ctx = &mut d.vehicle.ctx;
    let section_stiffness: Vec<Vec<ExprId>> = per_tyre
        .iter()
        .map(|row| {
            (0..N)
                .map(|j| {
                    let terms: Vec<ExprId> = row
                        .iter()
                        .zip(&gain)
                        .map(|(&k, g)| ctx.mul(k, g[j]))
                        .collect();
                    ctx.sum(&terms)
                })
                .collect()
        })
        .collect();
    let l = &d.linear;
    vec![
        ("M", l.mass.clone()),
        ("C", l.damping.clone()),
        ("K", l.stiffness.clone()),
        ("C_nc", l.slip_damping.clone()),
        ("Cbar", l.total_damping.clone()),
        ("K_input G", section_stiffness),
    ]
}

/// A small deterministic generator (xorshift), so random points reproduce.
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
fn two_body_coordinates_belong_to_their_bodies() {
    let d = derivation_of(&load(SPEC));
    let names: Vec<&str> = d.vehicle.tyres.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["p1", "p2", "q1", "q2"]);
    let l = &d.linear;
    assert_eq!(l.mass.len(), N);
    assert!(l.mass.iter().all(|r| r.len() == N));
}

#[test]
fn two_body_matrices_equal_the_hand_derived_ones_symbolically() {
    let mut d = derivation_of(&load(SPEC));
    let map = pair_stiffness_map(&mut d);
    let generated = generated_matrices(&mut d);
    let expected = hand_matrices(&mut d);
    for ((label, g), (_, h)) in generated.iter().zip(&expected) {
        assert_eq!(g.len(), N, "{label} rows");
        for i in 0..N {
            assert_eq!(g[i].len(), N, "{label} columns");
            for j in 0..N {
                let ctx = &mut d.vehicle.ctx;
                let gij = ctx.substitute(g[i][j], &map);
                let diff = ctx.sub(gij, h[i][j]);
                let diff = ctx.expand(diff);
                assert_eq!(
                    ctx.as_const(diff),
                    Some(0.0),
                    "two_body: {label}[{i}][{j}]: generated `{}` but by hand `{}`",
                    ctx.display(gij),
                    ctx.display(h[i][j])
                );
            }
        }
    }
}

#[test]
fn two_body_matrices_equal_the_hand_derived_ones_at_random_parameters() {
    let reference = derivation_of(&load(SPEC));
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for point in 0..25 {
        // Every parameter scaled by a random factor in [0.5, 1.5]; the speed
        // sometimes negative (only |Vx| enters); the derived preloads follow.
        let mut spec = load(SPEC);
        let mut values = BTreeMap::new();
        for p in &reference.vehicle.parameters {
            let factor = rng.uniform(0.5, 1.5);
            let value = match p.name.as_str() {
                "Vx" if point % 5 == 4 => -p.value * factor,
                _ => p.value * factor,
            };
            spec.set_parameter(&p.name, value).expect("known parameter");
            values.insert(p.name.clone(), value);
        }
        let mut d = derivation_of(&spec);
        // By hand: the air-spring preload P = Mc g / 2; constant cornering
        // stiffness, ksp and ksq themselves.
        let mut env = values.clone();
        env.insert("P".into(), values["Mc"] * values["g"] / 2.0);
        let generated_env = d.values().expect("definitions evaluate");
        let generated = generated_matrices(&mut d);
        let expected = hand_matrices(&mut d);
        let ctx = &d.vehicle.ctx;
        for ((label, g), (_, h)) in generated.iter().zip(&expected) {
            for i in 0..N {
                for j in 0..N {
                    let gv = ctx
                        .eval(g[i][j], &|n| generated_env.get(n).copied())
                        .expect("generated evaluates");
                    let hv = ctx
                        .eval(h[i][j], &|n| env.get(n).copied())
                        .expect("hand evaluates");
                    // Entries that cancel (zero by hand) are compared with
                    // the scale of their row and column.
                    let scale = gv.abs().max(hv.abs()).max(1e-300);
                    assert!(
                        (gv - hv).abs() <= 1e-12 * scale,
                        "point {point}: {label}[{i}][{j}] generated {gv} by hand {hv}"
                    );
                }
            }
        }
    }
}

/// At the reference values, the car body's roll stiffness on its springs
/// (by hand, the module's `K[thc,thc]`): 2 ky ec^2 + 2 kz s^2 - 2 P ec +
/// kd fc^2 with ec = 0.8, fc = 1.0, P = 49050 N:
/// 2(2e5)(0.64) + 2(4e5)(0.3025) - 2(49050)(0.8) + 5e4 = 256000 + 242000
/// - 78480 + 50000 = 469520 N m/rad.
#[test]
fn two_body_car_roll_stiffness_at_the_reference_values() {
    let d = derivation_of(&load(SPEC));
    let values = d.values().expect("evaluates");
    let k = d
        .vehicle
        .ctx
        .eval(d.linear.stiffness[5][5], &|n| values.get(n).copied());
    let k = k.expect("evaluates");
    assert!((k - 469_520.0).abs() <= 1e-6, "{k}");
}
