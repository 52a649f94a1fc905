//! Physical consistency of the shipped 15-DOF straddle-monorail car
//! (`model-spec/specs/full_vehicle.toml`), and every command on it.
//!
//! - Left-right symmetry: the car is symmetric about the x-z plane, so the
//!   motions that keep it symmetric (vertical z, pitch phi) and those that
//!   mirror it (lateral y, roll theta, yaw psi) decouple: every entry of
//!   `M`, `C`, `K`, `C_nc` and `K_input` between the two groups is a
//!   structural zero (zero symbolically, for every parameter value, once
//!   each tyre's cornering stiffness at preload is its law). The
//!   groups are chosen by each coordinate's motion and axis.
//! - Stiff suspension: with the air springs 10^4 times stiffer the car body
//!   and the bogies move as one body, and the five lowest modes approach
//!   those of the same vehicle written as ONE rigid body (below), whose mass
//!   and inertia about the common CoM are derived by hand.
//! - The generated code, the symbolic equations and the tape agree at random
//!   states; model 4's Jacobian at the equilibrium is model 1's `A`.
//! - `equations`, `generate`, `linear`, `locus`, `simulate`, `study` and the
//!   builder all run on it.
//!
//! # The rigid one-body vehicle, by hand
//!
//! Total mass `M = Mc + 2 Mb`. CoM height above the beam top
//! `hcom = (Mc hc + 2 Mb hb) / M`, at `x = 0` (the bogies at `x = +/- lb`
//! balance). Parallel-axis theorem about the common CoM (the offsets of the
//! car body `(0, 0, hc - hcom)`, of the bogies `(+/- lb, 0, hb - hcom)`):
//!
//! - `Ix = Icx + 2 Ibx + Mc (hc - hcom)^2 + 2 Mb (hb - hcom)^2`;
//! - `Iy = Icy + 2 Iby + Mc (hc - hcom)^2 + 2 Mb (lb^2 + (hb - hcom)^2)`;
//! - `Iz = Icz + 2 Ibz + 2 Mb lb^2`;
//! - products: `I_xz = -sum m x z` over the offsets: the car body has
//!   `x = 0`, the two bogies `x = +lb` and `-lb` at the same `z`: they cancel;
//!   `I_xy`, `I_yz` vanish with `y = 0`. So the tensor is diagonal.
//!
//! The tyres are the same tyres at the same points of the vehicle frame,
//! written relative to the common CoM (`z` shifted by `-hcom`). The eight
//! running tyres carry `8 F0_p = (Mc + 2 Mb) g = M g`: the same preloads
//! balance the rigid body's weight.
//!
//! Why "approach", not "equal": with the linear compression rule (§3, no
//! geometric stiffness of the tyre preloads) a bogie's compressions are linear
//! in the BOGIE's coordinates; when the whole car rolls by `theta` about the
//! common CoM, the bogie CoM (`hcom - hb` below it) rises by
//! `(hcom - hb)(1 - cos theta)`, and the running-tyre preloads do the work
//! `-sum F0_p (hcom - hb) theta^2 / 2` on that second-order rise: the
//! coupled model's roll stiffness in the rigid limit exceeds the one-body
//! model's by `(hcom - hb) sum F0_p = 0.897 * 284 kN = 2.5e5 N m/rad`, 0.6 %
//! of the roll stiffness of the tyres about the common CoM (about 4e7 N m/rad).
//! Pitch and yaw see no such term (no tyre force along the bogies' second-order
//! displacement). The lowest modes therefore agree to better than 1 %, and
//! the residual flexibility of the springs (the tyres' lateral stiffness over
//! the stiffened springs', about 1e-3) adds less than that.

// Test helpers unwrap: any failure there is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "common/cli.rs"]
#[allow(dead_code)]
mod cli;
mod common;

use common::Rng;
use generator::derive::Derivation;
use model_spec::{embedded_spec, LoadedSpec};
use runtime::{Model, TyreOutput};
use std::collections::BTreeMap;

const SPEC: &str = "full_vehicle";

fn spec() -> LoadedSpec {
    match embedded_spec(SPEC).expect("embedded") {
        Ok(s) => s,
        Err(e) => panic!("{}", e.render(false)),
    }
}

fn derive(spec: &LoadedSpec) -> Derivation {
    match generator::derive(spec) {
        Ok(d) => d,
        Err(e) => panic!("{}", e.render(false)),
    }
}

/// The full vehicle's text, for the rigid variant's tyres and parameters.
fn full_text() -> &'static str {
    model_spec::EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == SPEC)
        .map(|(_, t)| *t)
        .expect("embedded")
}

#[test]
fn full_vehicle_has_fifteen_coordinates_on_three_bodies_and_twenty_tyres() {
    let d = derive(&spec());
    assert_eq!(d.vehicle.coordinates.len(), 15);
    assert_eq!(d.vehicle.tyres.len(), 20);
    let l = &d.linear;
    assert_eq!(l.mass.len(), 15);
}

/// Whether a coordinate keeps the car symmetric about the x-z plane
/// (translation along x or z, rotation about y).
fn symmetric_motion(d: &Derivation, i: usize) -> bool {
    use model_spec::{Axis, Motion};
    let c = &d.vehicle.coordinates[i];
    matches!(
        (c.motion, c.axis),
        (Motion::Translation, Axis::X | Axis::Z) | (Motion::Rotation, Axis::Y)
    )
}

#[test]
fn left_right_symmetry_decouples_vertical_and_pitch_from_lateral_roll_and_yaw() {
    let mut d = derive(&spec());
    let n = d.vehicle.coordinates.len();
    let symmetric: Vec<bool> = (0..n).map(|i| symmetric_motion(&d, i)).collect();
    assert_eq!(
        symmetric.iter().filter(|s| **s).count(),
        6,
        "z and phi of 3 bodies"
    );
    let matrices: Vec<(&str, Vec<Vec<_>>)> = d
        .linear
        .in_order()
        .iter()
        // The coordinate-by-coordinate matrices (M, C, K, C_nc, C_bar); the
        // input matrices have a tyre side, not a coordinate one.
        .filter(|(_, m)| m.len() == n && m.iter().all(|row| row.len() == n))
        .map(|(name, m)| (*name, (*m).clone()))
        .collect();
    assert_eq!(matrices.len(), 5);
    // Each tyre's cornering stiffness at preload is a symbol of its own
    // (`ks0_qf1`); mirror tyres have the same law and preload, so the
    // symbols are replaced by their definitions before the zeros are seen.
    let definitions: BTreeMap<_, _> = d
        .definitions
        .iter()
        .filter(|def| def.tyre.is_some())
        .map(|def| (def.symbol, def.expr))
        .collect();
    let mut coupled_somewhere = 0;
    for (name, m) in &matrices {
        for i in 0..n {
            for j in 0..n {
                let e = d.vehicle.ctx.substitute(m[i][j], &definitions);
                let e = d.vehicle.ctx.expand(e);
                let zero = d.vehicle.ctx.as_const(e) == Some(0.0);
                if symmetric[i] != symmetric[j] {
                    assert!(
                        zero,
                        "{name}[{i}][{j}] couples a symmetric and a mirrored motion: `{}`",
                        d.vehicle.ctx.display(m[i][j])
                    );
                } else if !zero && i != j {
                    coupled_somewhere += 1;
                }
            }
        }
    }
    // The check can fail: within each group the bodies do couple.
    assert!(coupled_somewhere > 0);
}

/// The rigid one-body vehicle of the module documentation, from the full
/// vehicle's text: the same parameters, derived parameters and tyres (the
/// `body` lines dropped, each contact's `z` taken relative to the common
/// CoM), five coordinates of one body, and the mass and inertia by hand.
fn rigid_text() -> String {
    let mut out = String::from(
        "name = \"full_vehicle_rigid\"\ndescription = \"The full vehicle as one rigid body\"\nspeed = \"Vx\"\n",
    );
    for (name, motion, axis) in [
        ("y", "translation", "y"),
        ("z", "translation", "z"),
        ("theta", "rotation", "x"),
        ("phi", "rotation", "y"),
        ("psi", "rotation", "z"),
    ] {
        out.push_str(&format!(
            "\n[[coordinates]]\nname = \"{name}\"\nmotion = \"{motion}\"\naxis = \"{axis}\"\ninput = \"{name}_r\"\n"
        ));
    }
    for (name, value) in [
        ("M", "Mc + 2*Mb"),
        ("hcom", "(Mc*hc + 2*Mb*hb)/M"),
        ("Ix", "Icx + 2*Ibx + Mc*(hc - hcom)^2 + 2*Mb*(hb - hcom)^2"),
        (
            "Iy",
            "Icy + 2*Iby + Mc*(hc - hcom)^2 + 2*Mb*(lb^2 + (hb - hcom)^2)",
        ),
        ("Iz", "Icz + 2*Ibz + 2*Mb*lb^2"),
    ] {
        out.push_str(&format!(
            "\n[[derived]]\nname = \"{name}\"\nvalue = \"{value}\"\n"
        ));
    }
    out.push_str(
        "\n[body]\nmass = \"M\"\ninertia = { x = \"Ix\", y = \"Iy\", z = \"Iz\" }\ngravity = { z = \"-M*g\" }\n",
    );
    // The full text's tables, each from its `[[...]]` header.
    let text = full_text();
    let mut tables: Vec<&str> = Vec::new();
    let mut start = None;
    for (i, _) in text.match_indices("\n[") {
        if let Some(s) = start {
            tables.push(&text[s..i]);
        }
        start = Some(i + 1);
    }
    if let Some(s) = start {
        tables.push(&text[s..]);
    }
    let mut tyres = 0;
    for table in tables {
        let header = table.lines().next().unwrap_or("");
        match header {
            "[[parameters]]" | "[[derived]]" => {
                out.push('\n');
                out.push_str(table);
                out.push('\n');
            }
            "[[tyres]]" => {
                tyres += 1;
                out.push('\n');
                for line in table.lines() {
                    if line.starts_with("body = ") || line.starts_with('#') {
                        continue;
                    }
                    if let Some(rest) = line.strip_prefix("contact = ") {
                        // `{ x = "...", y = "...", z = <z> }` -> z relative to the CoM.
                        let (before, z) = rest.split_once("z = ").expect("a contact z");
                        let z = z.trim_end_matches('}').trim().trim_matches('"');
                        out.push_str(&format!("contact = {before}z = \"({z}) - hcom\" }}\n"));
                    } else {
                        out.push_str(line);
                        out.push('\n');
                    }
                }
            }
            _ => {}
        }
    }
    assert_eq!(tyres, 20);
    out
}

/// Model 1's numeric matrices of a spec at its reference parameters, with
/// `overrides` applied.
fn matrices(spec: &LoadedSpec, overrides: &[(&str, f64)]) -> generator::derive::NumericMatrices {
    let mut spec = spec.clone();
    for &(name, value) in overrides {
        spec.set_parameter(name, value).expect("known parameter");
    }
    derive(&spec).linear_matrices_at(None).expect("evaluates")
}

fn dmatrix(rows: &[Vec<f64>]) -> nalgebra::DMatrix<f64> {
    nalgebra::DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// The eigenvalues of model 1 (`A` with `Cbar`), one per mode.
fn eigenvalues(
    m: &generator::derive::NumericMatrices,
    stiffness: &nalgebra::DMatrix<f64>,
) -> Vec<(nalgebra::Complex<f64>, Vec<f64>)> {
    let a = runtime::modal::state_matrix(&dmatrix(&m.mass), &dmatrix(&m.total_damping), stiffness)
        .expect("state matrix");
    let masses: Vec<f64> = (0..m.mass.len()).map(|i| m.mass[i][i]).collect();
    runtime::modal::modes(&a, &masses)
        .expect("modes")
        .into_iter()
        .map(|m| (m.eigenvalue, m.kinetic_energy_fractions))
        .collect()
}

/// The map `T` from the rigid coordinates `(y, z, theta, phi, psi)` about
/// the common CoM to the full vehicle's coordinates, to first order: body
/// `b` at offset `d` from the common CoM moves by `u + omega x d`, and
/// rotates by `omega`. The x components of `omega x d` have no coordinate
/// (the bodies have no longitudinal motion) and are dropped.
fn rigid_map(d: &Derivation) -> (nalgebra::DMatrix<f64>, [f64; 3]) {
    use model_spec::{Axis, Motion};
    let values = d.values().expect("evaluates");
    let ctx = &d.vehicle.ctx;
    let eval = |e| ctx.eval(e, &|n| values.get(n).copied()).expect("evaluates");
    let masses: Vec<f64> = d.vehicle.bodies.iter().map(|b| eval(b.mass)).collect();
    let total: f64 = masses.iter().sum();
    let mut com = [0.0; 3];
    for (b, m) in d.vehicle.bodies.iter().zip(&masses) {
        for (c, &p) in com.iter_mut().zip(&b.position) {
            *c += m * eval(p) / total;
        }
    }
    let n = d.vehicle.coordinates.len();
    let mut t = nalgebra::DMatrix::zeros(n, 5);
    for (i, c) in d.vehicle.coordinates.iter().enumerate() {
        let b = &d.vehicle.bodies[c.body];
        let off: Vec<f64> = (0..3).map(|k| eval(b.position[k]) - com[k]).collect();
        match (c.motion, c.axis) {
            // (omega x d)_y = wz dx - wx dz
            (Motion::Translation, Axis::Y) => {
                t[(i, 0)] = 1.0;
                t[(i, 2)] = -off[2];
                t[(i, 4)] = off[0];
            }
            // (omega x d)_z = wx dy - wy dx
            (Motion::Translation, Axis::Z) => {
                t[(i, 1)] = 1.0;
                t[(i, 2)] = off[1];
                t[(i, 3)] = -off[0];
            }
            (Motion::Rotation, Axis::X) => t[(i, 2)] = 1.0,
            (Motion::Rotation, Axis::Y) => t[(i, 3)] = 1.0,
            (Motion::Rotation, Axis::Z) => t[(i, 4)] = 1.0,
            other => panic!("no rigid map for {other:?}"),
        }
    }
    (t, com)
}

/// The full vehicle's model 1 restricted to rigid motions, `T^T X T`, is the
/// rigid one-body vehicle's, up to three hand-derived terms (module
/// documentation): (1) pitch about the common CoM moves the bodies along x,
/// which they cannot: `T^T M T` lacks `sum m_b dz_b^2` in pitch, and the air
/// springs' longitudinal stiffness and damping resist the relative x motion
/// of car body and bogie at the spring, `(hs - hc) - (hs - hb) = hb - hc`
/// per radian: `+4 ksx (hc - hb)^2`, `+4 csx (hc - hb)^2`; (2) the tyre
/// preloads on the bogies' second-order rise: `-(hcom - hb) sum F0_p` in roll
/// and in pitch. Everything else (C_nc, the other entries) is equal.
#[test]
fn restricted_to_rigid_motions_the_full_vehicle_is_the_rigid_one_body_vehicle() {
    let full = spec();
    let d = derive(&full);
    let (t, com) = rigid_map(&d);
    let m = matrices(&full, &[]);
    let rigid_spec =
        model_spec::load_str("full_vehicle_rigid.toml", &rigid_text()).expect("rigid loads");
    let r = matrices(&rigid_spec, &[]);
    let v = |n: &str| {
        d.vehicle
            .parameters
            .iter()
            .find(|p| p.name == n)
            .map(|p| p.value)
            .expect("parameter")
    };
    let (hc, hb, lb) = (v("hc"), v("hb"), v("lb"));
    let (mc, mb, g) = (v("Mc"), v("Mb"), v("g"));
    // By hand: hcom = (Mc hc + 2 Mb hb) / (Mc + 2 Mb), the bogies balance in x.
    let hcom = (mc * hc + 2.0 * mb * hb) / (mc + 2.0 * mb);
    assert!((com[2] - hcom).abs() < 1e-12 && com[0].abs() < 1e-12 && com[1].abs() < 1e-12);
    let _ = lb;
    let pitch_x_inertia = mc * (hc - hcom).powi(2) + 2.0 * mb * (hb - hcom).powi(2);
    let x_spring = (hc - hb).powi(2);
    let preload_rise = (hcom - hb) * (mc + 2.0 * mb) * g;
    let (theta, phi) = (2, 3);
    let project = |x: &[Vec<f64>]| t.transpose() * dmatrix(x) * &t;
    let check = |label: &str,
                 got: nalgebra::DMatrix<f64>,
                 mut want: nalgebra::DMatrix<f64>,
                 fix: &[(usize, f64)]| {
        for &(k, value) in fix {
            want[(k, k)] += value;
        }
        let scale = want.abs().max();
        let diff = (&got - &want).abs().max();
        assert!(
            diff <= 1e-9 * scale,
            "{label}: T^T X T differs from the rigid body's by {diff} (scale {scale}):\n{got}\n{want}"
        );
    };
    check(
        "M",
        project(&m.mass),
        dmatrix(&r.mass),
        &[(phi, -pitch_x_inertia)],
    );
    check(
        "C",
        project(&m.damping),
        dmatrix(&r.damping),
        &[(phi, 4.0 * v("csx") * x_spring)],
    );
    check(
        "C_nc",
        project(&m.slip_damping),
        dmatrix(&r.slip_damping),
        &[],
    );
    check(
        "K",
        project(&m.stiffness),
        dmatrix(&r.stiffness),
        &[
            (theta, -preload_rise),
            (phi, -preload_rise + 4.0 * v("ksx") * x_spring),
        ],
    );
}

#[test]
fn with_a_stiff_suspension_the_lowest_modes_approach_those_of_one_rigid_body() {
    // The rigid body with the roll term of the previous test (the tyre
    // preloads on the bogies' rise, by hand); its pitch mode is left out:
    // without longitudinal coordinates the coupled car cannot pitch rigidly.
    let rigid_spec =
        model_spec::load_str("full_vehicle_rigid.toml", &rigid_text()).expect("rigid loads");
    let r = matrices(&rigid_spec, &[]);
    let d = derive(&spec());
    let v = |n: &str| {
        d.vehicle
            .parameters
            .iter()
            .find(|p| p.name == n)
            .map(|p| p.value)
            .expect("parameter")
    };
    let (hc, hb, mc, mb, g) = (v("hc"), v("hb"), v("Mc"), v("Mb"), v("g"));
    let hcom = (mc * hc + 2.0 * mb * hb) / (mc + 2.0 * mb);
    let mut k = dmatrix(&r.stiffness);
    k[(2, 2)] -= (hcom - hb) * (mc + 2.0 * mb) * g;
    let rigid: Vec<nalgebra::Complex<f64>> = eigenvalues(&r, &k)
        .into_iter()
        .filter(|(_, shares)| shares[3] < 0.5)
        .map(|(e, _)| e)
        .collect();
    assert_eq!(rigid.len(), 4, "y, z, roll and yaw modes: {rigid:?}");
    let error = |factor: f64| -> f64 {
        let overrides: Vec<(&str, f64)> = ["ksx", "ksy", "ksz"]
            .iter()
            .map(|&n| (n, v(n) * factor))
            .collect();
        let m = matrices(&spec(), &overrides);
        let modes = eigenvalues(&m, &dmatrix(&m.stiffness));
        rigid
            .iter()
            .map(|r| {
                modes
                    .iter()
                    .map(|(e, _)| (e - r).norm() / r.norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    };
    let soft = error(1.0);
    let stiff = error(1e2);
    let very_stiff = error(1e4);
    assert!(soft > 0.05, "the real suspension is far from rigid: {soft}");
    assert!(
        stiff < soft && very_stiff < stiff,
        "{soft} {stiff} {very_stiff}"
    );
    assert!(
        very_stiff < 5e-3,
        "stiffened 1e4: each rigid-body eigenvalue within {very_stiff} of one of the car's"
    );
}

/// A state within a few cm and hundredths of a radian of equilibrium.
/// A random state `(qdot, q)` and input `u = (w, wdot)` of `tyres` tyres.
fn random_state(rng: &mut Rng, n: usize, tyres: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = Vec::with_capacity(2 * n);
    for _ in 0..n {
        x.push(rng.uniform(-0.1, 0.1));
    }
    for _ in 0..n {
        x.push(rng.uniform(-0.02, 0.02));
    }
    let mut u: Vec<f64> = (0..tyres).map(|_| rng.uniform(-0.005, 0.005)).collect();
    u.extend((0..tyres).map(|_| rng.uniform(-0.05, 0.05)));
    (x, u)
}

fn env(d: &Derivation, x: &[f64], u: &[f64]) -> BTreeMap<String, f64> {
    let n = d.vehicle.coordinates.len();
    let mut values = d.values().expect("definitions evaluate");
    for (i, c) in d.vehicle.coordinates.iter().enumerate() {
        values.insert(format!("{}dot", c.name), x[i]);
        values.insert(c.name.clone(), x[n + i]);
    }
    for (name, &v) in d.vehicle.guideway_input_names().into_iter().zip(u) {
        values.insert(name, v);
    }
    values
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-10 * a.abs().max(b.abs()).max(scale)
}

#[test]
fn generated_code_symbolic_equations_and_tape_agree_at_random_states() {
    use generated::full_vehicle::{Model1, Model2, Model3, Model4, Params};
    let p = Params::default();
    let m1 = Model1::new(p).expect("finite");
    let m2 = Model2::new(p).expect("finite");
    let m3 = Model3::new(p).expect("finite");
    let m4 = Model4::new(p).expect("finite");
    let models: [&dyn Model; 4] = [&m1, &m2, &m3, &m4];
    let d = derive(&spec());
    let n = d.vehicle.coordinates.len();
    let tyres = d.vehicle.tyres.len();
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    for (k, model) in models.iter().enumerate() {
        let number = (k + 1) as u8;
        let m = d.model(number).expect("model exists");
        let tape = generator::tape::tape_model(&d, number).expect("tape compiles");
        for _ in 0..20 {
            let (x, x_r) = random_state(&mut rng, n, tyres);
            let values = env(&d, &x, &x_r);
            let expected = d
                .vehicle
                .ctx
                .eval_many(&m.rhs, &|name| values.get(name).copied())
                .expect("evaluates");
            let mut generated = vec![0.0; 2 * n];
            model.rhs(0.0, &x, &x_r, &mut generated);
            let mut taped = vec![0.0; 2 * n];
            tape.rhs(0.0, &x, &x_r, &mut taped);
            for i in 0..2 * n {
                assert!(
                    close(generated[i], expected[i], 1.0),
                    "model {number} rhs[{i}]: generated {} symbolic {}",
                    generated[i],
                    expected[i]
                );
                assert!(
                    close(taped[i], expected[i], 1.0),
                    "model {number} rhs[{i}]: tape {} symbolic {}",
                    taped[i],
                    expected[i]
                );
            }
            let mut outputs = vec![TyreOutput::default(); tyres];
            model.tyre_outputs(0.0, &x, &x_r, &mut outputs);
            let mut tape_outputs = vec![TyreOutput::default(); tyres];
            tape.tyre_outputs(0.0, &x, &x_r, &mut tape_outputs);
            for (t, q) in m.tyres.iter().enumerate() {
                let roots = [q.radial_force, q.lateral_force, q.cornering_stiffness];
                let e = d
                    .vehicle
                    .ctx
                    .eval_many(&roots, &|name| values.get(name).copied())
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
                        "model {number} tyre {t}: generated {got} symbolic {want}"
                    );
                    assert!(
                        close(tape_got, want, 1e-6),
                        "model {number} tyre {t}: tape {tape_got} symbolic {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn model_4_jacobian_at_equilibrium_is_model_1_state_matrix() {
    for speed in [8.0, 20.0] {
        let mut s = spec();
        s.set_parameter("Vx", speed).expect("Vx is a parameter");
        let mut d = derive(&s);
        let m = d.linear_matrices_at(None).expect("evaluates");
        let n = d.vehicle.coordinates.len();
        let to = |rows: &[Vec<f64>]| {
            nalgebra::DMatrix::from_fn(rows.len(), rows.len(), |i, j| rows[i][j])
        };
        let a =
            runtime::modal::state_matrix(&to(&m.mass), &to(&m.total_damping), &to(&m.stiffness))
                .expect("state matrix");
        let values = d.values().expect("evaluates");
        let rhs = d.model(4).expect("model 4").rhs.clone();
        let state: Vec<_> = d
            .vehicle
            .coordinates
            .iter()
            .map(|c| c.qdot)
            .chain(d.vehicle.coordinates.iter().map(|c| c.q))
            .collect();
        let ctx = &mut d.vehicle.ctx;
        for i in 0..2 * n {
            for j in 0..2 * n {
                let derivative = ctx.diff(rhs[i], state[j]);
                // At equilibrium every state and input symbol is zero.
                let got = ctx
                    .eval(derivative, &|name| values.get(name).copied().or(Some(0.0)))
                    .expect("evaluates at equilibrium");
                let want = a[(i, j)];
                assert!(
                    (got - want).abs() <= 1e-9 * want.abs().max(1.0),
                    "{speed} m/s: dXdot[{i}]/dX[{j}] of model 4 is {got}, A has {want}"
                );
            }
        }
    }
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("monorail-full-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn succeeds(args: &[&str]) -> String {
    let out = cli::monorail(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn every_command_runs_on_the_full_vehicle() {
    let equations = succeeds(&["equations", SPEC, "--model", "4"]);
    assert!(equations.contains("F_r_pf1"), "the listing names the tyres");
    let linear: serde_json::Value =
        serde_json::from_str(&succeeds(&["linear", SPEC, "--speed", "20", "--json"])).unwrap();
    assert_eq!(linear["matrices"]["M"].as_array().map(Vec::len), Some(15));
    let locus: serde_json::Value = serde_json::from_str(&succeeds(&[
        "locus", SPEC, "--from", "4", "--to", "30", "--step", "2", "--json",
    ]))
    .unwrap();
    assert!(locus["tracks"].as_array().is_some_and(|t| t.len() >= 15));
    let sim: serde_json::Value = serde_json::from_str(&succeeds(&[
        "simulate",
        SPEC,
        "--model",
        "4",
        "--input",
        "lateral-step",
        "--speed",
        "20",
        "--t-end",
        "0.5",
        "--json",
    ]))
    .unwrap();
    assert!(sim.is_object());
    // Element outputs: every air spring's three axes and both dampers. At
    // rest (t = 0) each of the four air springs carries a quarter of the car
    // body's weight, 2.0e4 kg * 9.81 m/s^2 / 4 = 49050 N upwards on the car
    // body (body 2), undeflected; the dampers carry nothing.
    let elements = sim["elements"]
        .as_object()
        .expect("the run reports its elements");
    let first = |e: &str, what: &str| -> f64 {
        elements[e][what][0]
            .as_f64()
            .unwrap_or_else(|| panic!("{e}.{what}"))
    };
    for spring in ["sf1", "sf2", "sb1", "sb2"] {
        for axis in ["x", "y", "z"] {
            assert!(
                elements.contains_key(&format!("{spring}_{axis}")),
                "{spring}_{axis}"
            );
        }
        let z = format!("{spring}_z");
        assert!(
            (first(&z, "force") - 49050.0).abs() < 1e-6,
            "{z}: {}",
            first(&z, "force")
        );
        assert!(first(&z, "deflection").abs() < 1e-12);
        assert!(first(&format!("{spring}_y"), "force").abs() < 1e-9);
    }
    for damper in ["df", "db"] {
        assert_eq!(first(damper, "force"), 0.0, "{damper}");
    }
    // The lateral step moves the bogies under the car body: the dampers work.
    let peak = |e: &str| {
        elements[e]["force"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(serde_json::Value::as_f64)
            .fold(0.0, |m: f64, f| m.max(f.abs()))
    };
    assert!(peak("df") > 1.0 && peak("db") > 1.0);
    let dir = temp_dir("generate");
    let dir_text = dir.to_string_lossy().into_owned();
    succeeds(&["generate", SPEC, "--out", &dir_text]);
    assert!(dir.join("full_vehicle.rs").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_study_runs_on_the_full_vehicle() {
    let dir = temp_dir("study");
    let outcome = monorail::commands::study::run(Some(SPEC), &[], &dir).expect("study");
    let report = std::fs::read_to_string(&outcome.report).unwrap();
    assert!(report.contains("car-body"), "modes are named by body");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_builder_generates_the_full_vehicle() {
    let modules = generator::builder::Builder::new()
        .loaded_spec(spec())
        .models(&[1, 4])
        .generate()
        .expect("generates");
    assert_eq!(modules.len(), 1);
    let source = &modules[0].code;
    assert!(source.contains("pub struct Model4"));
}

/// The modes of the full vehicle at its reference speed are named by the body
/// and the motion that carry most of their kinetic energy.
#[test]
fn full_vehicle_modes_are_named_by_body_and_motion() {
    let s = monorail::session::Session::new(spec(), &[]).expect("session");
    let m = monorail::analysis::modal_analysis(&s, s.speed()).expect("modes");
    let names: Vec<String> = m.modes.iter().map(|n| n.name.to_string()).collect();
    for expected in [
        "car-body lower sway",
        "car-body bounce",
        "car-body pitch",
        "car-body yaw",
        // Each bogie mode comes twice, sharing its energy between the
        // bogies: both name it, with how they move (docs/output.md).
        "bogies, lower sway, in phase",
        "bogies, lower sway, anti-phase",
        "bogies, bounce, in phase",
        "bogies, bounce, anti-phase",
        "bogies, upper sway, in phase",
        "bogies, upper sway, anti-phase",
        "bogies, yaw, in phase",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "no mode `{expected}` among {names:?}"
        );
    }
    // Every mode has a name unique among the modes of one speed.
    let mut sorted = names.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), names.len(), "{names:?}");
    assert!(
        m.modes.iter().all(|n| n.mode.eigenvalue.re < 0.0),
        "the car is stable at its reference speed"
    );
}
