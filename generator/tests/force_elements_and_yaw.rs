//! Hand-derived checks of the multi-body physics of docs/spec.md section 9:
//! force elements (exact deflection, sign of the force, the preload's
//! geometric stiffness in model 1) and the slip kinematics of a yawing body
//! with the forward speed.

// Test helpers outside `#[test]` functions may panic too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::needless_range_loop)]

use generator::derive::{derive, Derivation};
use std::collections::BTreeMap;

fn derived(text: &str) -> Derivation {
    derive(&model_spec::load_str("test.toml", text).unwrap()).unwrap()
}

fn eval(d: &Derivation, e: generator::symbolic::ExprId, state: &[(&str, f64)]) -> f64 {
    let mut values = d.values().unwrap();
    for (k, v) in state {
        values.insert(k.to_string(), *v);
    }
    d.vehicle
        .ctx
        .eval(e, &|n| values.get(n).copied().or(Some(0.0)))
        .unwrap()
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-12 * b.abs().max(1.0),
        "{what}: {a} != {b}"
    );
}

/// A car body with heave and pitch on two air springs (bushings to the
/// guideway at x = +-2 m), each carrying half the weight.
const PITCH: &str = r#"
name = "pitch"
speed = "Vx"
[[parameters]]
name = "Vx"
value = 10
[[parameters]]
name = "m"
value = 1000
[[parameters]]
name = "g"
value = 9.81
[[parameters]]
name = "k"
value = 40000
[[parameters]]
name = "c"
value = 3000
[[derived]]
name = "F0"
value = "m*g/2"
[[bodies]]
name = "car"
mass = "m"
inertia = { y = "800" }
gravity = { z = "-m*g" }
[[coordinates]]
name = "z"
body = "car"
motion = "translation"
axis = "z"
input = "z_r"
[[coordinates]]
name = "ph"
body = "car"
motion = "rotation"
axis = "y"
input = "ph_r"
[[tyres]]
name = "t"
body = "car"
pair = "t"
contact = { z = -1 }
radial_direction = { z = 1 }
slip_direction = { y = 1 }
stiffness = "1"
damping = "0"
preload = "0"
cornering = { kind = "constant", value = "1" }
[[elements]]
name = "front"
kind = "bushing"
body1 = "guideway"
body2 = "car"
at = { x = 2 }
stiffness = { z = "k" }
damping = { z = "c" }
preload = { z = "F0" }
[[elements]]
name = "rear"
kind = "bushing"
body1 = "guideway"
body2 = "car"
at = { x = -2 }
stiffness = { z = "k" }
damping = { z = "c" }
preload = { z = "F0" }
"#;

#[test]
fn bushing_deflection_and_force_follow_the_exact_pitch() {
    let d = derived(PITCH);
    let m4 = d.model(4).unwrap();
    let front = &m4.elements[0];
    assert_eq!(front.name, "front_z");
    // The car point at x = 2: R_y(ph) (2, 0, 0) - (2, 0, 0) = (2 cos ph - 2, 0, -2 sin ph),
    // so delta = z - 2 sin(ph), rate = zdot - 2 cos(ph) phdot, and the force on the
    // car F0 - k delta - c rate.
    let (z, ph, zd, phd): (f64, f64, f64, f64) = (0.01, 0.02, 0.3, -0.4);
    let state = [("z", z), ("ph", ph), ("zdot", zd), ("phdot", phd)];
    let delta = z - 2.0 * ph.sin();
    let rate = zd - 2.0 * ph.cos() * phd;
    let f0 = 1000.0 * 9.81 / 2.0;
    close(eval(&d, front.deflection, &state), delta, "deflection");
    close(eval(&d, front.rate, &state), rate, "rate");
    let force = f0 - 40000.0 * delta - 3000.0 * rate;
    close(eval(&d, front.force, &state), force, "force");
    // Virtual work: Q_z = F, Q_ph = F d(delta)/d(ph) = -2 cos(ph) F.
    close(eval(&d, front.generalised_force[0], &state), force, "Q_z");
    close(
        eval(&d, front.generalised_force[1], &state),
        -2.0 * ph.cos() * force,
        "Q_ph",
    );
    // Model 1: K[ph, ph] = 2 k 2^2 = 8 k (the preloads act along z at arms
    // whose z displacement is -+2 sin(ph): no geometric term at first order).
    let values = d.values().unwrap();
    let env = |n: &str| values.get(n).copied();
    let k_pp = d.vehicle.ctx.eval(d.linear.stiffness[1][1], &env).unwrap();
    close(k_pp, 8.0 * 40000.0, "K[ph, ph]");
    let c_zz = d.vehicle.ctx.eval(d.linear.damping[0][0], &env).unwrap();
    close(c_zz, 2.0 * 3000.0, "C[z, z]");
}

/// A body moving laterally, held by a lateral bushing and a vertical,
/// compressed spring-damper standing on the guideway.
const COLUMN: &str = r#"
name = "column"
speed = "Vx"
[[parameters]]
name = "Vx"
value = 10
[[parameters]]
name = "ky"
value = 50000
[[parameters]]
name = "F0"
value = 2000
[[parameters]]
name = "ks"
value = 1e5
[[bodies]]
name = "b"
mass = "100"
[[coordinates]]
name = "y"
body = "b"
motion = "translation"
axis = "y"
input = "y_r"
[[tyres]]
name = "t"
body = "b"
pair = "t"
contact = { z = -1 }
radial_direction = { z = 1 }
slip_direction = { y = 1 }
stiffness = "1"
damping = "0"
preload = "0"
cornering = { kind = "constant", value = "1" }
[[elements]]
name = "side"
kind = "bushing"
body1 = "guideway"
body2 = "b"
at = { y = 0.5 }
stiffness = { y = "ky" }
[[elements]]
name = "column"
kind = "spring-damper"
body1 = "guideway"
body2 = "b"
at1 = { z = -1 }
at2 = { z = 0 }
stiffness = "ks"
preload = "F0"
"#;

#[test]
fn a_compressed_spring_damper_gives_the_negative_geometric_stiffness_of_its_preload() {
    let d = derived(COLUMN);
    // L = sqrt(1 + y^2), delta = 1 - L, F = F0 + ks delta pushes apart,
    // Q_y = -F d(delta)/dy = F y / L; at first order Q_y = F0 y, so
    // K[y, y] = ky - F0.
    let values = d.values().unwrap();
    let env = |n: &str| values.get(n).copied();
    let k = d.vehicle.ctx.eval(d.linear.stiffness[0][0], &env).unwrap();
    close(k, 50000.0 - 2000.0, "K[y, y]");
    let m4 = d.model(4).unwrap();
    let column = &m4.elements[1];
    let y: f64 = 0.1;
    let l = (1.0 + y * y).sqrt();
    let f = 2000.0 + 1e5 * (1.0 - l);
    close(
        eval(&d, column.deflection, &[("y", y)]),
        1.0 - l,
        "deflection",
    );
    close(eval(&d, column.force, &[("y", y)]), f, "force");
    close(
        eval(&d, column.generalised_force[0], &[("y", y)]),
        f * y / l,
        "Q_y",
    );
}

/// A body with lateral motion and yaw, one running tyre 1.5 m ahead of the CoM.
const YAW: &str = r#"
name = "yaw"
speed = "Vx"
[[parameters]]
name = "Vx"
value = 15
[[parameters]]
name = "ks"
value = 2e5
[[bodies]]
name = "bogie"
mass = "4000"
inertia = { z = "3000" }
[[coordinates]]
name = "y"
body = "bogie"
motion = "translation"
axis = "y"
input = "y_r"
[[coordinates]]
name = "psi"
body = "bogie"
motion = "rotation"
axis = "z"
input = "psi_r"
[[tyres]]
name = "p"
body = "bogie"
pair = "p"
contact = { x = 1.5, z = -0.5 }
radial_direction = { z = 1 }
slip_direction = { y = 1 }
stiffness = "1e6"
damping = "0"
preload = "0"
cornering = { kind = "constant", value = "ks" }
"#;

#[test]
fn a_yawing_running_tyre_slips_with_the_forward_speed() {
    let d = derived(YAW);
    // t(psi) = e_z x (cos psi, sin psi, 0) = (-sin psi, cos psi, 0); the arm
    // r = R_z a = (1.5 cos psi, 1.5 sin psi, -0.5) (already on the surface);
    // v = (Vx, ydot, 0) + psidot e_z x r = (Vx - 1.5 psidot sin psi, ydot + 1.5 psidot cos psi, 0);
    // V_s = t . v = -Vx sin psi + ydot cos psi + 1.5 psidot.
    let (y, psi, yd, psid): (f64, f64, f64, f64) = (0.02, 0.05, 0.3, -0.2);
    let state = [("y", y), ("psi", psi), ("ydot", yd), ("psidot", psid)];
    let vx = 15.0;
    let complete = -vx * psi.sin() + yd * psi.cos() + 1.5 * psid;
    close(
        eval(&d, d.model(4).unwrap().tyres[0].slip_velocity, &state),
        complete,
        "complete V_s",
    );
    // Linear: -Vx psi + ydot + 1.5 psidot.
    let linear = -vx * psi + yd + 1.5 * psid;
    close(
        eval(&d, d.model(1).unwrap().tyres[0].slip_velocity, &state),
        linear,
        "linear V_s",
    );
    // F_s = -ks V_s / |Vx| along t: Q_y = F_s t_y, Q_psi = F_s t . (e_z x r) = 1.5 F_s,
    // so K[y, psi] = -ks Vx/|Vx| = -ks, K[psi, psi] = -1.5 ks; C[y, y] = ks/|Vx|.
    let values = d.values().unwrap();
    let env = |n: &str| values.get(n).copied();
    let ctx = &d.vehicle.ctx;
    close(
        ctx.eval(d.linear.stiffness[0][1], &env).unwrap(),
        -2e5,
        "K[y, psi]",
    );
    close(
        ctx.eval(d.linear.stiffness[1][1], &env).unwrap(),
        -1.5 * 2e5,
        "K[psi, psi]",
    );
    close(
        ctx.eval(d.linear.stiffness[1][0], &env).unwrap(),
        0.0,
        "K[psi, y]",
    );
    close(
        ctx.eval(d.linear.total_damping[0][0], &env).unwrap(),
        2e5 / 15.0,
        "Cbar[y, y]",
    );
    close(
        ctx.eval(d.linear.total_damping[1][1], &env).unwrap(),
        1.5 * 1.5 * 2e5 / 15.0,
        "Cbar[psi, psi]",
    );
    // Complete arms at psi: Q_y = F_s cos(psi).
    let fs = -2e5 * complete / vx;
    close(
        eval(&d, d.model(4).unwrap().slip_q[0], &state),
        fs * psi.cos(),
        "Q_y",
    );
    close(
        eval(&d, d.model(4).unwrap().slip_q[1], &state),
        1.5 * fs,
        "Q_psi",
    );
}

#[test]
fn a_slip_direction_along_the_radial_one_is_refused() {
    let text = YAW.replace("slip_direction = { y = 1 }", "slip_direction = { z = 1 }");
    let err = derive(&model_spec::load_str("test.toml", &text).unwrap()).unwrap_err();
    assert!(
        err.to_string()
            .contains("is not perpendicular to its radial direction"),
        "{err}"
    );
    let loc = err.location().unwrap();
    assert_eq!(
        loc.line,
        text.lines()
            .position(|l| l.starts_with("slip_direction"))
            .unwrap()
            + 1
    );
}

#[test]
fn a_contact_moving_across_the_surface_is_refused() {
    // The running tyre's contact written to move laterally with y: it would
    // slide across the beam top, not along its normal.
    let text = YAW.replace(
        "contact = { x = 1.5, z = -0.5 }",
        "contact = { x = 1.5, y = \"-y\", z = -0.5 }",
    );
    let err = derive(&model_spec::load_str("test.toml", &text).unwrap()).unwrap_err();
    assert!(
        err.to_string()
            .contains("moves across the guideway surface with `y`"),
        "{err}"
    );
}

#[test]
fn element_and_body_mistakes_are_clear_errors() {
    let cases: BTreeMap<&str, (String, &str)> = [
        (
            "unknown body",
            (
                PITCH.replace(
                    "body2 = \"car\"\nat = { x = 2 }",
                    "body2 = \"cra\"\nat = { x = 2 }",
                ),
                "names the body `cra`, which is not declared",
            ),
        ),
        (
            "no body on a coordinate",
            (
                COLUMN
                    .replace(
                        "mass = \"100\"\n",
                        "mass = \"100\"\n[[bodies]]\nname = \"other\"\nmass = \"1\"\n",
                    )
                    .replace("name = \"y\"\nbody = \"b\"\n", "name = \"y\"\n"),
                "does not say which body it belongs to",
            ),
        ),
        (
            "table for a spring-damper",
            (
                COLUMN.replace("stiffness = \"ks\"", "stiffness = { z = \"ks\" }"),
                "is one expression, not a table",
            ),
        ),
        (
            "scalar for a bushing",
            (
                COLUMN.replace("stiffness = { y = \"ky\" }", "stiffness = \"ky\""),
                "is a table by axis",
            ),
        ),
        (
            "spring-damper without ends",
            (COLUMN.replace("at1 = { z = -1 }\n", ""), "needs both ends"),
        ),
    ]
    .into();
    for (what, (text, expected)) in cases {
        match model_spec::load_str("test.toml", &text).and_then(|s| derive(&s)) {
            Ok(_) => panic!("{what}: accepted"),
            Err(e) => {
                assert!(e.to_string().contains(expected), "{what}: {e}");
                assert!(e.location().is_some(), "{what}: no location: {e}");
            }
        }
    }
}

/// A body with lateral motion, pitch and yaw (two rotations: the moment form),
/// one running tyre and one vertical bushing to the guideway: the moment
/// form of docs/spec.md section 9 on two rotations, derived by hand.
const PITCH_YAW: &str = r#"
name = "pitch_yaw"
speed = "Vx"
[[parameters]]
name = "Vx"
value = 15
[[parameters]]
name = "k"
value = 4e4
[[parameters]]
name = "c"
value = 3e3
[[bodies]]
name = "b"
mass = "1000"
inertia = { x = "500", y = "800", z = "900" }
[[coordinates]]
name = "y"
body = "b"
motion = "translation"
axis = "y"
input = "y_r"
[[coordinates]]
name = "ph"
body = "b"
motion = "rotation"
axis = "y"
input = "ph_r"
[[coordinates]]
name = "ps"
body = "b"
motion = "rotation"
axis = "z"
input = "ps_r"
[[tyres]]
name = "p"
body = "b"
pair = "p"
contact = { x = 1.5, z = -0.5 }
radial_direction = { z = 1 }
slip_direction = { y = 1 }
stiffness = "1e6"
damping = "0"
preload = "0"
cornering = { kind = "constant", value = "2e5" }
[[elements]]
name = "front"
kind = "bushing"
body1 = "guideway"
body2 = "b"
at = { x = 2 }
stiffness = { z = "k" }
damping = { z = "c" }
preload = { z = "0" }
"#;

#[test]
fn a_pitching_and_yawing_body_by_hand() {
    let d = derived(PITCH_YAW);
    let m = d.model(4).unwrap();
    // R = Rz(ps) Ry(ph); R e_x = (cps cph, sps cph, -sph), so t = e_z x R e_x
    // normalised = (-sps, cps, 0). The arm projected on the surface:
    // r = (cps A, sps A, -0.5) with A = 1.5 cph - 0.5 sph. w = (-phdot sps,
    // phdot cps, psdot), and t . (w x r) = psdot A, so
    // V_s = -Vx sps + ydot cps + psdot A; by Kane, Q = F_s (cps, 0, A).
    let (y, ph, ps, yd, phd, psd): (f64, f64, f64, f64, f64, f64) =
        (0.02, 0.3, -0.4, 0.5, -0.7, 1.1);
    let fs = 1234.5;
    let slip_force = d.vehicle.ctx.display(m.lateral_force_symbols[0]);
    let state = [
        ("y", y),
        ("ph", ph),
        ("ps", ps),
        ("ydot", yd),
        ("phdot", phd),
        ("psdot", psd),
        (slip_force.as_str(), fs),
    ];
    let a = 1.5 * ph.cos() - 0.5 * ph.sin();
    close(
        eval(&d, m.tyres[0].slip_velocity, &state),
        -15.0 * ps.sin() + yd * ps.cos() + psd * a,
        "V_s",
    );
    let q_hand = [fs * ps.cos(), 0.0, fs * a];
    for (i, want) in q_hand.iter().enumerate() {
        close(
            eval(&d, m.slip_generalised_force[i], &state),
            *want,
            "Q slip",
        );
    }
    // The bushing at x = 2: R (2, 0, 0) - (2, 0, 0) has z component -2 sph, so
    // delta = -2 sph, rate = -2 cph phdot, the force on the body
    // F = -k delta - c rate, and Q = F d(delta)/dq = (0, -2 cph F, 0).
    let e = &m.elements[0];
    let delta = -2.0 * ph.sin();
    let rate = -2.0 * ph.cos() * phd;
    let f = -4e4 * delta - 3e3 * rate;
    close(eval(&d, e.deflection, &state), delta, "deflection");
    close(eval(&d, e.rate, &state), rate, "rate");
    close(eval(&d, e.force, &state), f, "force");
    let q_hand = [0.0, -2.0 * ph.cos() * f, 0.0];
    for (i, want) in q_hand.iter().enumerate() {
        close(eval(&d, m.element_q[i], &state), *want, "Q element");
    }
}
