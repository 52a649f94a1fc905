//! The hand-written model 4 of the full vehicle
//! (`benchmarks::hand_full_vehicle`, the Newton-Euler form written from
//! docs/spec.md section 9 without the generator) against the generated
//! `full_vehicle::Model4` (Lagrange's equations with the adjugate of `M(q)`):
//! the derivatives agree to 1e-12 normwise at random states far from
//! equilibrium and at several parameter sets, and both give the
//! accelerations worked out by hand for a bogie moving sideways.

// A test's set-up failing should stop it loudly.
#![allow(clippy::unwrap_used)]

use benchmarks::hand_full_vehicle::{
    full_vehicle_states, DirectFullVehicle, HandFullVehicle, PairedHandFullVehicle,
};
use benchmarks::{normwise_difference, uniform_stream, TOLERANCE};
use generated::full_vehicle::{Model4, Params};

/// Worst normwise difference of the hand-written forms (specialised,
/// direct, specialised with the bogies in two lanes) from the generated code
/// over the states.
fn worst(params: Params, states: &[([f64; 30], [f64; 40])]) -> (f64, f64, f64) {
    let generated = Model4::new(params).unwrap();
    let hand = HandFullVehicle::new(generated.params(), generated.derived());
    let direct = DirectFullVehicle::new(generated.params(), generated.derived());
    let paired = PairedHandFullVehicle::new(generated.params(), generated.derived());
    let mut worst = (0.0_f64, 0.0_f64, 0.0_f64);
    for (x, u) in states {
        let g = generated.rhs(0.0, x, u);
        worst.0 = worst.0.max(normwise_difference(&hand.rhs(x, u), &g));
        worst.1 = worst.1.max(normwise_difference(&direct.rhs(x, u), &g));
        worst.2 = worst.2.max(normwise_difference(&paired.rhs(x, u), &g));
    }
    worst
}

#[test]
fn agrees_with_generated_code_near_and_far_from_equilibrium() {
    for scale in [1.0, 5.0, 20.0] {
        let states = full_vehicle_states(500, 0xF00D, scale);
        let (hand, direct, paired) = worst(Params::default(), &states);
        println!("scale {scale}: hand {hand:.1e}, direct {direct:.1e}, paired {paired:.1e}");
        assert!(
            hand <= TOLERANCE,
            "hand-written form, scale {scale}: {hand:e}"
        );
        assert!(
            direct <= TOLERANCE,
            "direct form, scale {scale}: {direct:e}"
        );
        assert!(
            paired <= TOLERANCE,
            "paired form, scale {scale}: {paired:e}"
        );
    }
}

#[test]
fn agrees_with_generated_code_at_other_parameters() {
    // In [0, 1).
    let mut uniform = uniform_stream(0xB0615);
    let mut unit = move || 0.5 * (uniform() + 1.0);
    let states = full_vehicle_states(200, 0xCAFE, 5.0);
    for k in 0..6 {
        let mut p = Params::default();
        for field in [
            &mut p.Vx, &mut p.g, &mut p.Mc, &mut p.Icx, &mut p.Icy, &mut p.Icz, &mut p.hc,
            &mut p.Mb, &mut p.Ibx, &mut p.Iby, &mut p.Ibz, &mut p.hb, &mut p.lb, &mut p.a,
            &mut p.b, &mut p.B, &mut p.ag, &mut p.Hq, &mut p.Hr, &mut p.kp, &mut p.cp, &mut p.kq,
            &mut p.cq, &mut p.kr, &mut p.cr, &mut p.c1p, &mut p.c2p, &mut p.c1q, &mut p.c2q,
            &mut p.c1r, &mut p.c2r, &mut p.dq0, &mut p.dr0, &mut p.ys, &mut p.zs, &mut p.ksx,
            &mut p.ksy, &mut p.ksz, &mut p.csx, &mut p.csy, &mut p.csz, &mut p.yd, &mut p.zd,
            &mut p.cd,
        ] {
            *field *= 0.5 + unit();
        }
        if k % 2 == 1 {
            // The slip forces divide by |Vx|.
            p.Vx = -p.Vx;
        }
        let (hand, direct, paired) = worst(p, &states);
        println!("parameter set {k}: hand {hand:.1e}, direct {direct:.1e}, paired {paired:.1e}");
        assert!(
            hand <= TOLERANCE && direct <= TOLERANCE && paired <= TOLERANCE,
            "set {k}: {hand:e} {direct:e} {paired:e}"
        );
    }
}

#[test]
fn the_equilibrium_is_at_rest() {
    let generated = Model4::new(Params::default()).unwrap();
    let hand = HandFullVehicle::new(generated.params(), generated.derived());
    let direct = DirectFullVehicle::new(generated.params(), generated.derived());
    let paired = PairedHandFullVehicle::new(generated.params(), generated.derived());
    let (x, u) = ([0.0; 30], [0.0; 40]);
    for (name, xdot) in [
        ("generated", generated.rhs(0.0, &x, &u)),
        ("hand", hand.rhs(&x, &u)),
        ("direct", direct.rhs(&x, &u)),
        ("paired", paired.rhs(&x, &u)),
    ] {
        // Gravity is balanced by preloads of about 5e4 N: an ulp of those
        // over the lightest mass is about 1e-15 m/s^2.
        let largest = xdot.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(largest < 1e-10, "{name}: {xdot:?}");
    }
}

/// Only the front bogie's lateral rate `v`, everything else at equilibrium.
/// By hand (docs/spec.md sections 3 and 9): the four running tyres slip at
/// `V_s = v` (slip direction `e_y`, no rotation), each with
/// `F_s = -2 c1p u / (1 + u^2) v / |Vx|`, `u = F0_p / c2p` (the cornering
/// stiffness `c1 sin(2 atan u)` of MODEL.md eq. 10); the four
/// guide and two stabilising tyres' compressions change at `+-v` against the
/// bogie (`-(4 cq + 2 cr) v` on it); each air spring's lateral rate is
/// `-v`, `-csy v` on the bogie and `+csy v` on the car body; the damper
/// between `(lb, -yd, zd)` and `(lb, yd, zd)` lies along `y`, shortening at
/// `v`, and pushes the points apart with `cd v`: `-cd v` on the bogie, `+cd
/// v` on the car body. So `ydd_fb = (4 F_s - (4 cq + 2 cr + 2 csy + cd) v) / Mb`
/// and `ydd_cb = (2 csy + cd) v / Mc`.
#[test]
fn a_bogie_moving_sideways_gives_the_accelerations_derived_by_hand() {
    let p = Params::default();
    let generated = Model4::new(p).unwrap();
    let d = *generated.derived();
    let hand = HandFullVehicle::new(&p, &d);
    let direct = DirectFullVehicle::new(&p, &d);
    let paired = PairedHandFullVehicle::new(&p, &d);
    let v = 0.05;
    let mut x = [0.0; 30];
    x[5] = v;
    let u_p = d.F0_p / p.c2p;
    let f_s = -2.0 * p.c1p * u_p / (1.0 + u_p * u_p) * v / p.Vx.abs();
    let ydd_fb = (4.0 * f_s - (4.0 * p.cq + 2.0 * p.cr + 2.0 * p.csy + p.cd) * v) / p.Mb;
    let ydd_cb = (2.0 * p.csy + p.cd) * v / p.Mc;
    for (name, xdot) in [
        ("generated", generated.rhs(0.0, &x, &[0.0; 40])),
        ("hand", hand.rhs(&x, &[0.0; 40])),
        ("direct", direct.rhs(&x, &[0.0; 40])),
        ("paired", paired.rhs(&x, &[0.0; 40])),
    ] {
        assert!(
            (xdot[5] - ydd_fb).abs() <= 1e-12 * ydd_fb.abs(),
            "{name}: {} vs {ydd_fb}",
            xdot[5]
        );
        assert!(
            (xdot[0] - ydd_cb).abs() <= 1e-12 * ydd_cb.abs(),
            "{name}: {} vs {ydd_cb}",
            xdot[0]
        );
        // The rear bogie and the vertical motions stay at rest.
        for k in [1, 6, 10, 11] {
            assert!(
                xdot[k].abs() < 1e-10,
                "{name}: component {k} is {}",
                xdot[k]
            );
        }
        assert_eq!(xdot[20], v, "{name}: qdot is passed through");
    }
}
