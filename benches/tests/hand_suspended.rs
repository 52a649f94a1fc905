//! The hand-written model 4 of the suspended bogie
//! (`benchmarks::hand_suspended`) against the generated `suspended::Model4`:
//! the derivative and every tyre output agree to 1e-12 relative at many
//! random states and inputs and at several parameter sets, and both agree
//! with values worked out by hand from docs/new-layout.md sections 2-3.

use benchmarks::hand_suspended::{DirectSuspended, HandSuspended};
use benchmarks::normwise_difference;
use benchmarks::{check_states, random_states, Suspended, TOLERANCE};
use generated::suspended::Params;

/// A splitmix64 stream of numbers in `[0, 1)`, so every run checks the same
/// parameter sets.
fn unit_stream(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` parameter sets: every parameter of the reference set scaled by a
/// factor in `[0.5, 1.5]`, `kappa` in `[0.2, 0.95]`, the speed negative in
/// every other set (the slip forces divide by `|Vx|`).
fn parameter_sets(n: usize) -> Vec<Params> {
    let mut unit = unit_stream(0xA11CE);
    let reference = Params::default();
    (0..n)
        .map(|k| {
            let mut p = reference;
            for field in [
                &mut p.Vx, &mut p.M, &mut p.Ix, &mut p.g, &mut p.h0, &mut p.b, &mut p.Bq,
                &mut p.Hq, &mut p.Br, &mut p.Hr, &mut p.kp, &mut p.cp, &mut p.kq, &mut p.cq,
                &mut p.kr, &mut p.cr, &mut p.c1p, &mut p.c2p, &mut p.c1q, &mut p.c2q, &mut p.c1r,
                &mut p.c2r,
            ] {
                *field *= 0.5 + unit();
            }
            p.kappa = 0.2 + 0.75 * unit();
            if k % 2 == 1 {
                p.Vx = -p.Vx;
            }
            p
        })
        .collect()
}

#[test]
fn agrees_with_generated_code_at_the_reference_parameters() {
    let pair = Suspended::new(Params::default()).unwrap();
    let worst = pair.check(2000).unwrap();
    println!("reference parameters: {worst}");
    assert!(worst.within_tolerance(), "{worst}");
}

#[test]
fn agrees_with_generated_code_at_other_parameter_sets() {
    for (k, params) in parameter_sets(6).into_iter().enumerate() {
        let pair = Suspended::new(params).unwrap();
        let worst = pair.difference(&random_states(500, 0xBEEF + k as u64));
        println!("parameter set {k}: {worst}");
        assert!(worst.within_tolerance(), "parameter set {k}: {worst}");
        // The tyre outputs componentwise, the derivative normwise (see
        // `benchmarks::normwise_difference`).
        assert!(worst.tyres <= TOLERANCE, "parameter set {k}: {worst}");
    }
}

#[test]
fn agreement_is_not_vacuous() {
    // The states move every tyre: all radial and slip forces away from zero
    // at the fixed state, and the derivative differs between states.
    let pair = Suspended::new(Params::default()).unwrap();
    let states = check_states(2);
    let (x, u) = states[0];
    for o in pair.hand.tyre_outputs(0.0, &x, &u) {
        assert!(o.radial_force > 0.0, "{o:?}");
        assert!(o.lateral_force.abs() > 1.0, "{o:?}");
    }
    let a = pair.hand.rhs(0.0, &states[1].0, &states[1].1);
    let b = pair.hand.rhs(0.0, &states[2].0, &states[2].1);
    assert!(a.iter().zip(&b).all(|(a, b)| a != b), "{a:?} {b:?}");
}

#[test]
fn reference_preloads_and_stiffnesses() {
    // docs/new-layout.md section 3, by hand: F0_p = 58860 N,
    // F0_q = 11285.41 N, F0_r = 6771.24 N, ksp = 262289.7 N/rad,
    // ksq = c1q kappa = 75000 N/rad, ksr = c1r kappa = 45000 N/rad.
    let hand = HandSuspended::new(&Params::default());
    let out = hand.tyre_outputs(0.0, &[0.0; 6], &[0.0; 12]);
    let expected = [
        (58860.0, 262289.7),
        (58860.0, 262289.7),
        (11285.41, 75000.0),
        (11285.41, 75000.0),
        (6771.24, 45000.0),
        (6771.24, 45000.0),
    ];
    for (o, (f, ks)) in out.iter().zip(expected) {
        assert!((o.radial_force - f).abs() < 0.01, "{o:?}");
        assert!((o.cornering_stiffness - ks).abs() < 0.1, "{o:?}");
        assert_eq!(o.lateral_force, 0.0, "{o:?}");
    }
}

#[test]
fn equilibrium_is_at_rest() {
    let hand = HandSuspended::new(&Params::default());
    let xdot = hand.rhs(0.0, &[0.0; 6], &[0.0; 12]);
    assert!(xdot.iter().all(|v| v.abs() < 1e-12), "{xdot:?}");
}

#[test]
fn lateral_displacement_by_hand() {
    // y = 1 mm, everything else zero. dS_q1 = -(y - Hq theta) = -1e-3: the
    // body moves away from the -y wall, so F_q1 = F0_q - kq y and
    // F_q2 = F0_q + kq y, r likewise; no slip velocity, no slip force.
    // Q_y = (F_q1 - F_q2) + (F_r1 - F_r2) = -2 (kq + kr) y = -2600 N,
    // Q_theta = -Hq (F_q1 - F_q2) - Hr (F_r1 - F_r2) = 2 (Hq kq + Hr kr) y
    //         = 2 (2.6 * 8e5 + 2.1 * 5e5) 1e-3 = 6260 N m;
    // yddot = -2600 / 12000, thetaddot = 6260 / 20000.
    let pair = Suspended::new(Params::default()).unwrap();
    let x = [0.0, 0.0, 0.0, 1e-3, 0.0, 0.0];
    let expected = [-2600.0 / 12000.0, 0.0, 6260.0 / 20000.0, 0.0, 0.0, 0.0];
    for xdot in [
        pair.hand.rhs(0.0, &x, &[0.0; 12]),
        pair.generated.rhs(0.0, &x, &[0.0; 12]),
    ] {
        for (a, e) in xdot.iter().zip(expected) {
            assert!((a - e).abs() < 1e-12, "{xdot:?}");
        }
    }
}

#[test]
fn lateral_rate_by_hand() {
    // ydot = 0.1 m/s at q = 0. Running tyres: V_sp = ydot, so each carries
    // F_sp = -ksp ydot / Vx at arm -h0 (above the CoM). Side tyres: no slip
    // velocity (zdot = thetadot = 0); their dampers see
    // d(dS_q1)/dt = -ydot, so F_q1 - F_q2 = -2 cq ydot, r likewise.
    // Q_y = 2 F_sp - 2 (cq + cr) ydot,
    // Q_theta = -2 h0 F_sp + 2 (Hq cq + Hr cr) ydot.
    let pair = Suspended::new(Params::default()).unwrap();
    let ydot = 0.1;
    let u = 58860.0 / 1.0e5;
    let ksp = 2.0 * 3.0e5 * u / (1.0 + u * u);
    let f_sp = -ksp * ydot / 18.0;
    let q_y = 2.0 * f_sp - 2.0 * (2.5e3 + 1.5e3) * ydot;
    let q_theta = -2.0 * 2.2 * f_sp + 2.0 * (2.6 * 2.5e3 + 2.1 * 1.5e3) * ydot;
    let expected = [q_y / 12000.0, 0.0, q_theta / 20000.0, ydot, 0.0, 0.0];
    let x = [ydot, 0.0, 0.0, 0.0, 0.0, 0.0];
    for xdot in [
        pair.hand.rhs(0.0, &x, &[0.0; 12]),
        pair.generated.rhs(0.0, &x, &[0.0; 12]),
    ] {
        for (a, e) in xdot.iter().zip(expected) {
            assert!(
                (a - e).abs() <= 1e-12 * e.abs().max(1.0),
                "{xdot:?} {expected:?}"
            );
        }
    }
}

#[test]
fn tyre_by_tyre_variant_agrees() {
    for params in std::iter::once(Params::default()).chain(parameter_sets(3)) {
        let pair = Suspended::new(params).unwrap();
        let direct = DirectSuspended(pair.hand);
        for (x, u) in check_states(500) {
            let g = pair.generated.rhs(0.0, &x, &u);
            let d = direct.rhs(0.0, &x, &u);
            assert!(normwise_difference(&g, &d) <= TOLERANCE, "{g:?} {d:?}");
        }
    }
}
