//! Model 4 of the full vehicle (`model-spec/specs/full_vehicle.toml`: car
//! body and two bogies, 15 DOF, 20 tyres, four air springs, two lateral
//! dampers; complete cornering stiffness and complete kinematics), written by
//! hand in the Newton-Euler form as the measured floor under the generated
//! code's right-hand side. Derived from docs/spec.md section 9 and the spec's
//! geometry, not from the generator:
//!
//! - Each body's rotation `R = Rz(psi) Ry(phi) Rx(theta)`, its angular
//!   velocity in the guideway frame
//!   `w = thetadot R e_x + phidot Rz e_y + psidot e_z` and in the body frame
//!   `w_b = E q_rot_dot`, `E = [[1, 0, -s_phi], [0, c_theta, c_phi s_theta], [0, -s_theta, c_phi c_theta]]`.
//! - Tyres: compression `dS = w_in - n . (u + Theta x a)` (the linear rule,
//!   `Theta = (theta, phi, psi)`, `a` the contact's arm at equilibrium), radial
//!   force `F_r = F0 + k dS + c dSdot` with generalised forces `F_r n` on the
//!   translations and `F_r (a x n)` on the angles; the complete contact arm
//!   `r = R a - n (n . (u + R a - a))`, slip direction
//!   `t = (n x R e_x) / |n x R e_x|` signed to `t(0)` (running tyres
//!   `(-R10, R00, 0) / |.|`, guide and stabilising tyres on either side
//!   `(-R20, 0, R00) / |.|`), slip velocity `V_s = t . udot + Vx t_x + w . (r x t)`,
//!   slip force `F_s = -(2 c1 / c2) u / (1 + u^2) V_s / |Vx|`, `u = F_r / c2`,
//!   acting along `t` at the contact: force `F_s t`, moment `F_s (r x t)`.
//! - Bushings (air springs) from bogie to car body: per guideway axis the
//!   deflection `e_a . (Delta_car - Delta_bogie)`, `Delta = u + R a - a`, rate
//!   through `udot + w x R a`, force on the car body
//!   `preload - k delta - c deltadot` (minus that on the bogie), moments
//!   `R a x f` about each CoM.
//! - Lateral dampers (spring-dampers of stiffness 0, no preload): `d = p_car - p_bogie`,
//!   shortening rate `-(d / |d|) . (v_car - v_bogie)`, force `c` times it pushing the
//!   points apart.
//! - Every body: `m uddot = Q_u` (gravity `-m g` on `z`); the rotations by
//!   Euler's equations in the body frame, `I w_b_dot = tau - w_b x I w_b`,
//!   `tau = E^-T Q_rot`, `Q_rot = (dw/dq_rot_dot)^T M + Q_lin` (`M` the moment
//!   about the CoM in the guideway frame, `Q_lin` the radial forces' linear
//!   generalised forces), and `q_rot_ddot = E^-1 (w_b_dot - Edot q_rot_dot)`:
//!   Lagrange's equations of docs/spec.md section 9 for `T = 1/2 w_b^T I w_b`
//!   written with the body's angular velocity.
//!
//! The state is `X = (qdot, q)` in the spec's coordinate order (car body,
//! front bogie, rear bogie; `y, z, theta, phi, psi` each), the input
//! `(w, wdot)` in its tyre order.

use generated::full_vehicle::{Derived, Params};
use runtime::lanes::F64x2;
use std::ops::{Add, Div, Mul, Neg, Sub};

type V3 = [f64; 3];

/// A tyre's parameter-only data: its arm at equilibrium and its pair's law.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tyre {
    /// Contact arm `a` about the bogie's CoM at equilibrium.
    arm: V3,
    /// Sign of the side tyres' normal `n = side e_y` (`0` for running tyres).
    side: f64,
    f0: f64,
    k: f64,
    c: f64,
    /// `1 / c2^2`.
    inv_c2_sq: f64,
    /// `-2 c1 / (c2 |Vx|)`.
    slip_gain: f64,
}

/// A body's parameter-only constants.
#[derive(Debug, Clone, Copy, PartialEq)]
struct BodyConstants {
    inv_mass: f64,
    weight: f64,
    /// Principal moments of inertia (the spec's products are zero).
    inertia: V3,
    inv_inertia: V3,
}

impl BodyConstants {
    fn new(mass: f64, g: f64, inertia: V3) -> Self {
        BodyConstants {
            inv_mass: 1.0 / mass,
            weight: mass * g,
            inertia,
            inv_inertia: [1.0 / inertia[0], 1.0 / inertia[1], 1.0 / inertia[2]],
        }
    }
}

/// Model 4 of the full vehicle written tyre by tyre and element by element
/// in the Newton-Euler form (no pair algebra), with its parameter-only
/// constants.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectFullVehicle {
    vx: f64,
    tyres: [Tyre; 10],
    car: BodyConstants,
    bogie: BodyConstants,
    /// Air springs: arms on the bogie and the car body (front bogie; the rear
    /// one's car-body arm has `-lb`), stiffness, damping, vertical preload.
    spring_arm_bogie: [V3; 2],
    spring_arm_car: [V3; 2],
    ks: V3,
    cs: V3,
    f0s: f64,
    /// Lateral damper: arms on the bogie and the car body, the car body's CoM
    /// from the front bogie's at equilibrium (`x` flips for the rear one),
    /// damping.
    damper_arm_bogie: V3,
    damper_arm_car: V3,
    damper_offset: V3,
    cd: f64,
}

impl DirectFullVehicle {
    /// Precomputes every parameter-only quantity.
    pub fn new(p: &Params, d: &Derived) -> Self {
        let inv_speed = 1.0 / p.Vx.abs();
        let law = |c1: f64, c2: f64| (1.0 / (c2 * c2), -2.0 * c1 / c2 * inv_speed);
        let (icp, sp) = law(p.c1p, p.c2p);
        let (icq, sq) = law(p.c1q, p.c2q);
        let (icr, sr) = law(p.c1r, p.c2r);
        let running = |x: f64, y: f64| Tyre {
            arm: [x, y, -p.hb],
            side: 0.0,
            f0: d.F0_p,
            k: p.kp,
            c: p.cp,
            inv_c2_sq: icp,
            slip_gain: sp,
        };
        let guide = |x: f64, side: f64| Tyre {
            arm: [x, side * p.B, -p.Hq - p.hb],
            side,
            f0: d.F0_q,
            k: p.kq,
            c: p.cq,
            inv_c2_sq: icq,
            slip_gain: sq,
        };
        let stabilising = |side: f64| Tyre {
            arm: [0.0, side * p.B, -p.Hr - p.hb],
            side,
            f0: d.F0_r,
            k: p.kr,
            c: p.cr,
            inv_c2_sq: icr,
            slip_gain: sr,
        };
        // The spec's tyre order on each bogie: p1..p4, q1..q4, r1, r2.
        let tyres = [
            running(p.a, -p.b),
            running(p.a, p.b),
            running(-p.a, -p.b),
            running(-p.a, p.b),
            guide(p.ag, -1.0),
            guide(p.ag, 1.0),
            guide(-p.ag, -1.0),
            guide(-p.ag, 1.0),
            stabilising(-1.0),
            stabilising(1.0),
        ];
        DirectFullVehicle {
            vx: p.Vx,
            tyres,
            car: BodyConstants::new(p.Mc, p.g, [p.Icx, p.Icy, p.Icz]),
            bogie: BodyConstants::new(p.Mb, p.g, [p.Ibx, p.Iby, p.Ibz]),
            spring_arm_bogie: [[0.0, -p.ys, p.zs - p.hb], [0.0, p.ys, p.zs - p.hb]],
            spring_arm_car: [[p.lb, -p.ys, p.zs - p.hc], [p.lb, p.ys, p.zs - p.hc]],
            ks: [p.ksx, p.ksy, p.ksz],
            cs: [p.csx, p.csy, p.csz],
            f0s: d.F0_s,
            damper_arm_bogie: [0.0, -p.yd, p.zd - p.hb],
            damper_arm_car: [p.lb, p.yd, p.zd - p.hc],
            damper_offset: [-p.lb, 0.0, p.hc - p.hb],
            cd: p.cd,
        }
    }

    /// The tyres of one bogie: their forces and moments onto `load`.
    #[inline(always)]
    fn bogie_tyres(&self, b: &Motion<f64>, w: &[f64], wdot: &[f64], load: &mut Loads<f64>) {
        let r = &b.rot;
        // Slip directions: in the guideway surface, across the wheel heading.
        let run_norm = 1.0 / (r[0][0] * r[0][0] + r[1][0] * r[1][0]).sqrt();
        let t_run = [-r[1][0] * run_norm, r[0][0] * run_norm, 0.0];
        let side_norm = 1.0 / (r[0][0] * r[0][0] + r[2][0] * r[2][0]).sqrt();
        let t_side = [-r[2][0] * side_norm, 0.0, r[0][0] * side_norm];
        let v_run = t_run[1] * b.ydot + self.vx * t_run[0];
        let v_side = t_side[2] * b.zdot + self.vx * t_side[0];
        let [th, ph, ps] = b.angles;
        let [thd, phd, psd] = b.rates;
        let mut f_run = 0.0;
        let mut f_side = 0.0;
        for (i, tyre) in self.tyres.iter().enumerate() {
            let a = tyre.arm;
            let ra = b.turn(a);
            let (ds, dsdot, t, r_arm, v0, n) = if tyre.side == 0.0 {
                let ds = w[i] - (b.z + th * a[1] - ph * a[0]);
                let dsdot = wdot[i] - (b.zdot + thd * a[1] - phd * a[0]);
                (
                    ds,
                    dsdot,
                    t_run,
                    [ra[0], ra[1], a[2] - b.z],
                    v_run,
                    [0.0, 0.0, 1.0],
                )
            } else {
                let s = tyre.side;
                let ds = w[i] - s * (b.y + ps * a[0] - th * a[2]);
                let dsdot = wdot[i] - s * (b.ydot + psd * a[0] - thd * a[2]);
                (
                    ds,
                    dsdot,
                    t_side,
                    [ra[0], a[1] - b.y, ra[2]],
                    v_side,
                    [0.0, s, 0.0],
                )
            };
            let f_r = tyre.f0 + tyre.k * ds + tyre.c * dsdot;
            let arm_t = cross_l(r_arm, t);
            let v_s = v0 + dot_l(b.omega, arm_t);
            let f_s = tyre.slip_gain * f_r * v_s / (1.0 + f_r * f_r * tyre.inv_c2_sq);
            if tyre.side == 0.0 {
                f_run += f_s;
            } else {
                f_side += f_s;
            }
            // Radial force: the linear rule on the translations and angles.
            let lin = cross_l(a, n);
            for k in 0..3 {
                load.force[k] += f_r * n[k];
                load.angle_forces[k] += f_r * lin[k];
                load.moment[k] += f_s * arm_t[k];
            }
        }
        for k in 0..3 {
            load.force[k] += f_run * t_run[k] + f_side * t_side[k];
        }
    }

    /// Air springs and damper between a bogie and the car body.
    #[inline(always)]
    fn suspension(
        &self,
        bogie: &Motion<f64>,
        car: &Motion<f64>,
        front: bool,
        lb: &mut Loads<f64>,
        lc: &mut Loads<f64>,
    ) {
        let sign = if front { 1.0 } else { -1.0 };
        let (cu, bu) = (car.u(), bogie.u());
        for k in 0..2 {
            let a1 = self.spring_arm_bogie[k];
            let mut a2 = self.spring_arm_car[k];
            a2[0] *= sign;
            let r1 = bogie.turn(a1);
            let r2 = car.turn(a2);
            let v1 = bogie.velocity(r1);
            let v2 = car.velocity(r2);
            let mut f = [0.0; 3];
            for i in 0..3 {
                let delta = (cu[i] + r2[i] - a2[i]) - (bu[i] + r1[i] - a1[i]);
                let rate = v2[i] - v1[i];
                f[i] = -self.ks[i] * delta - self.cs[i] * rate;
            }
            f[2] += self.f0s;
            lc.add(f, r2);
            lb.add([-f[0], -f[1], -f[2]], r1);
        }
        let a1 = self.damper_arm_bogie;
        let mut a2 = self.damper_arm_car;
        a2[0] *= sign;
        let r1 = bogie.turn(a1);
        let r2 = car.turn(a2);
        let mut off = self.damper_offset;
        off[0] *= sign;
        let d = [
            off[0] + cu[0] - bu[0] + r2[0] - r1[0],
            off[1] + cu[1] - bu[1] + r2[1] - r1[1],
            off[2] + cu[2] - bu[2] + r2[2] - r1[2],
        ];
        let inv_len = 1.0 / dot_l(d, d).sqrt();
        let e = [d[0] * inv_len, d[1] * inv_len, d[2] * inv_len];
        let v1 = bogie.velocity(r1);
        let v2 = car.velocity(r2);
        let shortening_rate =
            -(e[0] * (v2[0] - v1[0]) + e[1] * (v2[1] - v1[1]) + e[2] * (v2[2] - v1[2]));
        let push = self.cd * shortening_rate;
        let f = [push * e[0], push * e[1], push * e[2]];
        lc.add(f, r2);
        lb.add([-f[0], -f[1], -f[2]], r1);
    }

    /// Right-hand side `Xdot = f(t, X, u)`.
    pub fn rhs(&self, x: &[f64; 30], input: &[f64; 40]) -> [f64; 30] {
        let (qdot, q) = x.split_at(15);
        let body = |first: usize| Motion::<f64>::new(|_, k| q[first + k], |_, k| qdot[first + k]);
        let (car, front, rear) = (body(0), body(5), body(10));
        let (mut lc, mut lf, mut lr) = (Loads::zero(), Loads::zero(), Loads::zero());
        self.bogie_tyres(&front, &input[0..10], &input[20..30], &mut lf);
        self.bogie_tyres(&rear, &input[10..20], &input[30..40], &mut lr);
        self.suspension(&front, &car, true, &mut lf, &mut lc);
        self.suspension(&rear, &car, false, &mut lr, &mut lc);
        let mut out = [0.0; 30];
        out[0..5].copy_from_slice(&Specialised::accelerations(&car, &lc, &self.car));
        out[5..10].copy_from_slice(&Specialised::accelerations(&front, &lf, &self.bogie));
        out[10..15].copy_from_slice(&Specialised::accelerations(&rear, &lr, &self.bogie));
        out[15..30].copy_from_slice(qdot);
        out
    }
}

/// A value per body: `f64` for one bogie at a time, [`F64x2`] for both
/// bogies side by side (front in lane 0, rear in lane 1).
pub trait Lanes:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// How many bodies one value holds.
    const WIDTH: usize;
    /// The same value in every lane.
    fn splat(v: f64) -> Self;
    /// Lane `l` from `f(l)`.
    fn gather(f: impl Fn(usize) -> f64) -> Self;
    /// Lane `l`.
    fn lane(self, l: usize) -> f64;
    fn sqrt(self) -> Self;
}

impl Lanes for f64 {
    const WIDTH: usize = 1;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn gather(f: impl Fn(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

impl Lanes for F64x2 {
    const WIDTH: usize = 2;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F64x2::splat(v)
    }
    #[inline(always)]
    fn gather(f: impl Fn(usize) -> f64) -> Self {
        F64x2::from_array([f(0), f(1)])
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.to_array()[l]
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F64x2::sqrt(self)
    }
}

type L3<L> = [L; 3];

#[inline(always)]
fn cross_l<L: Lanes>(a: L3<L>, b: L3<L>) -> L3<L> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
fn dot_l<L: Lanes>(a: L3<L>, b: L3<L>) -> L {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn add_l<L: Lanes>(a: L3<L>, b: L3<L>) -> L3<L> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// The rotation-dependent quantities of one body per lane at the current
/// state.
#[derive(Debug, Clone, Copy)]
struct Motion<L> {
    rot: [L3<L>; 3],
    omega: L3<L>,
    y: L,
    z: L,
    ydot: L,
    zdot: L,
    s_roll: L,
    c_roll: L,
    s_pitch: L,
    c_pitch: L,
    s_yaw: L,
    c_yaw: L,
    /// `(theta, phi, psi)` and their rates.
    angles: L3<L>,
    rates: L3<L>,
}

impl<L: Lanes> Motion<L> {
    /// From `q(lane, k)` and `qdot(lane, k)`, `k` indexing `(y, z, theta, phi, psi)`.
    #[inline(always)]
    fn new(q: impl Fn(usize, usize) -> f64, qdot: impl Fn(usize, usize) -> f64) -> Self {
        let at = |k: usize| L::gather(|l| q(l, k));
        let rate = |k: usize| L::gather(|l| qdot(l, k));
        let (st, ct) = (L::gather(|l| q(l, 2).sin()), L::gather(|l| q(l, 2).cos()));
        let (sp, cp) = (L::gather(|l| q(l, 3).sin()), L::gather(|l| q(l, 3).cos()));
        let (ss, cs) = (L::gather(|l| q(l, 4).sin()), L::gather(|l| q(l, 4).cos()));
        let rot = [
            [cs * cp, cs * sp * st - ss * ct, cs * sp * ct + ss * st],
            [ss * cp, ss * sp * st + cs * ct, ss * sp * ct - cs * st],
            [-sp, cp * st, cp * ct],
        ];
        let (td, pd, sd) = (rate(2), rate(3), rate(4));
        Motion {
            rot,
            omega: [
                td * rot[0][0] - pd * ss,
                td * rot[1][0] + pd * cs,
                sd - td * sp,
            ],
            y: at(0),
            z: at(1),
            ydot: rate(0),
            zdot: rate(1),
            s_roll: st,
            c_roll: ct,
            s_pitch: sp,
            c_pitch: cp,
            s_yaw: ss,
            c_yaw: cs,
            angles: [at(2), at(3), at(4)],
            rates: [td, pd, sd],
        }
    }

    /// Column `j` of `R` times `s`.
    #[inline(always)]
    fn column(&self, j: usize, s: L) -> L3<L> {
        [self.rot[0][j] * s, self.rot[1][j] * s, self.rot[2][j] * s]
    }
}

impl Motion<f64> {
    /// The CoM's displacement `u = (0, y, z)`.
    fn u(&self) -> V3 {
        [0.0, self.y, self.z]
    }

    /// `R a`.
    #[inline(always)]
    fn turn(&self, a: V3) -> V3 {
        [
            dot_l(self.rot[0], a),
            dot_l(self.rot[1], a),
            dot_l(self.rot[2], a),
        ]
    }

    /// Velocity of the body point at arm `r` (guideway frame) about the CoM.
    #[inline(always)]
    fn velocity(&self, r: V3) -> V3 {
        let w = cross_l(self.omega, r);
        [w[0], self.ydot + w[1], self.zdot + w[2]]
    }
}

/// Forces gathered on one body per lane: on `y` and `z`, the moment about
/// the CoM in the guideway frame, and the linear-rule generalised forces on
/// the angles.
#[derive(Debug, Clone, Copy)]
struct Loads<L> {
    force: L3<L>,
    moment: L3<L>,
    angle_forces: L3<L>,
}

impl<L: Lanes> Loads<L> {
    fn zero() -> Self {
        let z = L::splat(0.0);
        Loads {
            force: [z; 3],
            moment: [z; 3],
            angle_forces: [z; 3],
        }
    }

    #[inline(always)]
    fn add(&mut self, f: L3<L>, r: L3<L>) {
        let m = cross_l(r, f);
        for i in 0..3 {
            self.force[i] = self.force[i] + f[i];
            self.moment[i] = self.moment[i] + m[i];
        }
    }

    /// Lane `l` as a scalar load.
    fn lane(&self, l: usize) -> Loads<f64> {
        Loads {
            force: self.force.map(|v| v.lane(l)),
            moment: self.moment.map(|v| v.lane(l)),
            angle_forces: self.angle_forces.map(|v| v.lane(l)),
        }
    }
}

/// One tyre pair's constants: preload, stiffness, damping, `1 / c2^2` and
/// the slip gain `-2 c1 / (c2 |Vx|)`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PairLaw {
    f0: f64,
    k: f64,
    c: f64,
    inv_c2_sq: f64,
    slip_gain: f64,
}

impl PairLaw {
    /// Radial force from the compression and its rate.
    #[inline(always)]
    fn radial<L: Lanes>(&self, ds: L, dsdot: L) -> L {
        ds * self.k + dsdot * self.c + self.f0
    }

    /// Slip force of the radial force `f_r` at slip velocity `v_s`.
    #[inline(always)]
    fn slip<L: Lanes>(&self, f_r: L, v_s: L) -> L {
        f_r * v_s * self.slip_gain / (f_r * f_r * self.inv_c2_sq + 1.0)
    }
}

/// The geometry and constants of the specialised Newton-Euler form, shared
/// by [`HandFullVehicle`] (one bogie at a time) and
/// [`PairedHandFullVehicle`] (both bogies side by side).
#[derive(Debug, Clone, PartialEq)]
struct Specialised {
    vx: f64,
    a: f64,
    b: f64,
    hb: f64,
    big_b: f64,
    ag: f64,
    /// `Hq + hb`, `Hr + hb`: the side tyres' depth below the bogie's CoM.
    hq: f64,
    hr: f64,
    running: PairLaw,
    guide: PairLaw,
    stabilising: PairLaw,
    car: BodyConstants,
    bogie: BodyConstants,
    lb: f64,
    ys: f64,
    /// `zs - hb`, `zs - hc`: the air spring's height above each CoM.
    zs_bogie: f64,
    zs_car: f64,
    ks: V3,
    cs: V3,
    f0s: f64,
    yd: f64,
    zd_bogie: f64,
    zd_car: f64,
    /// `hc - hb`.
    rise: f64,
    cd: f64,
}

impl Specialised {
    fn new(p: &Params, d: &Derived) -> Self {
        let inv_speed = 1.0 / p.Vx.abs();
        let law = |f0: f64, k: f64, c: f64, c1: f64, c2: f64| PairLaw {
            f0,
            k,
            c,
            inv_c2_sq: 1.0 / (c2 * c2),
            slip_gain: -2.0 * c1 / c2 * inv_speed,
        };
        Specialised {
            vx: p.Vx,
            a: p.a,
            b: p.b,
            hb: p.hb,
            big_b: p.B,
            ag: p.ag,
            hq: p.Hq + p.hb,
            hr: p.Hr + p.hb,
            running: law(d.F0_p, p.kp, p.cp, p.c1p, p.c2p),
            guide: law(d.F0_q, p.kq, p.cq, p.c1q, p.c2q),
            stabilising: law(d.F0_r, p.kr, p.cr, p.c1r, p.c2r),
            car: BodyConstants::new(p.Mc, p.g, [p.Icx, p.Icy, p.Icz]),
            bogie: BodyConstants::new(p.Mb, p.g, [p.Ibx, p.Iby, p.Ibz]),
            lb: p.lb,
            ys: p.ys,
            zs_bogie: p.zs - p.hb,
            zs_car: p.zs - p.hc,
            ks: [p.ksx, p.ksy, p.ksz],
            cs: [p.csx, p.csy, p.csz],
            f0s: d.F0_s,
            yd: p.yd,
            zd_bogie: p.zd - p.hb,
            zd_car: p.zd - p.hc,
            rise: p.hc - p.hb,
            cd: p.cd,
        }
    }

    /// The ten tyres of a bogie (inputs `w(lane, i)` in the spec's order
    /// p1..p4, q1..q4, r1, r2): their forces and moments.
    #[inline(always)]
    fn bogie_tyres<L: Lanes>(
        &self,
        bd: &Motion<L>,
        w: impl Fn(usize) -> L,
        wdot: impl Fn(usize) -> L,
    ) -> Loads<L> {
        let r = &bd.rot;
        let om = bd.omega;
        let (y, z, yd, zd) = (bd.y, bd.z, bd.ydot, bd.zdot);
        let [th, ph, ps] = bd.angles;
        let [thd, phd, psd] = bd.rates;
        let (a, b) = (self.a, self.b);

        // Running tyres: n = e_z, arms (+-a, -+b, -hb), contact height -hb - z.
        let nr = L::splat(1.0) / (r[0][0] * r[0][0] + r[1][0] * r[1][0]).sqrt();
        let (tx, ty) = (-r[1][0] * nr, r[0][0] * nr);
        let rz = -z - self.hb;
        let v0 = ty * yd + tx * self.vx + rz * (om[1] * tx - om[0] * ty);
        // r_x t_y - r_y t_x of the arm R a, split by the arm's components.
        let m_a = (r[0][0] * ty - r[1][0] * tx) * a;
        let m_b = (r[0][1] * ty - r[1][1] * tx) * b;
        let m_h = (r[0][2] * ty - r[1][2] * tx) * -self.hb;
        let heave = z - ph * a;
        let heave_rate = zd - phd * a;
        let (pitch2, pitch2_rate) = (ph * (2.0 * a), phd * (2.0 * a));
        let (roll, roll_rate) = (th * b, thd * b);
        let law = &self.running;
        // Tyre 1 (+a, -b): dS = w - z + b theta + a phi.
        let f1 = law.radial(w(0) - heave + roll, wdot(0) - heave_rate + roll_rate);
        let f2 = law.radial(w(1) - heave - roll, wdot(1) - heave_rate - roll_rate);
        let f3 = law.radial(
            w(2) - heave + roll - pitch2,
            wdot(2) - heave_rate + roll_rate - pitch2_rate,
        );
        let f4 = law.radial(
            w(3) - heave - roll - pitch2,
            wdot(3) - heave_rate - roll_rate - pitch2_rate,
        );
        let (m1, m2) = (m_h + m_a - m_b, m_h + m_a + m_b);
        let (m3, m4) = (m_h - m_a - m_b, m_h - m_a + m_b);
        let s1 = law.slip(f1, v0 + om[2] * m1);
        let s2 = law.slip(f2, v0 + om[2] * m2);
        let s3 = law.slip(f3, v0 + om[2] * m3);
        let s4 = law.slip(f4, v0 + om[2] * m4);
        let run_slip = s1 + s2 + s3 + s4;
        let mut force = [tx * run_slip, ty * run_slip, f1 + f2 + f3 + f4];
        let mut moment = [
            -rz * ty * run_slip,
            rz * tx * run_slip,
            s1 * m1 + s2 * m2 + s3 * m3 + s4 * m4,
        ];
        // a x n = (a_y, -a_x, 0).
        let mut lin = [
            (f2 + f4 - f1 - f3) * b,
            (f3 + f4 - f1 - f2) * a,
            L::splat(0.0),
        ];

        // Side tyres: n = side e_y, arm (x, side B, -depth), slip direction
        // (t_x, 0, t_z) for both sides.
        let ns = L::splat(1.0) / (r[0][0] * r[0][0] + r[2][0] * r[2][0]).sqrt();
        let (sx, sz) = (-r[2][0] * ns, r[0][0] * ns);
        let kappa = om[0] * sz - om[2] * sx;
        let u0 = sz * zd + sx * self.vx - y * kappa;
        // g = R^T (-t_z, 0, t_x): the per-tyre part of the moment arm is a . g.
        let g = [
            sx * r[2][0] - sz * r[0][0],
            sx * r[2][1] - sz * r[0][1],
            sx * r[2][2] - sz * r[0][2],
        ];
        let bg = g[1] * self.big_b;
        let bk = kappa * self.big_b;
        // Guide tyres: arms (+-ag, -+B, -hq).
        let gx = g[0] * self.ag;
        let gz = g[2] * -self.hq;
        let (yaw, yaw_rate) = (ps * self.ag, psd * self.ag);
        let (qroll, qroll_rate) = (th * self.hq, thd * self.hq);
        let law = &self.guide;
        // Side -1: dS = w + (y + psi a_x - theta a_z) = w + y + psi a_x + theta hq.
        let q1 = law.radial(w(4) + y + yaw + qroll, wdot(4) + yd + yaw_rate + qroll_rate);
        let q2 = law.radial(w(5) - y - yaw - qroll, wdot(5) - yd - yaw_rate - qroll_rate);
        let q3 = law.radial(w(6) + y - yaw + qroll, wdot(6) + yd - yaw_rate + qroll_rate);
        let q4 = law.radial(w(7) - y + yaw - qroll, wdot(7) - yd + yaw_rate - qroll_rate);
        let (mq1, mq2) = (gz + gx - bg, gz + gx + bg);
        let (mq3, mq4) = (gz - gx - bg, gz - gx + bg);
        let sq1 = law.slip(q1, u0 - bk + om[1] * mq1);
        let sq2 = law.slip(q2, u0 + bk + om[1] * mq2);
        let sq3 = law.slip(q3, u0 - bk + om[1] * mq3);
        let sq4 = law.slip(q4, u0 + bk + om[1] * mq4);
        // Stabilising tyres: arms (0, -+B, -hr).
        let hz = g[2] * -self.hr;
        let (rroll, rroll_rate) = (th * self.hr, thd * self.hr);
        let law = &self.stabilising;
        let q5 = law.radial(w(8) + y + rroll, wdot(8) + yd + rroll_rate);
        let q6 = law.radial(w(9) - y - rroll, wdot(9) - yd - rroll_rate);
        let (mr1, mr2) = (hz - bg, hz + bg);
        let sr1 = law.slip(q5, u0 - bk + om[1] * mr1);
        let sr2 = law.slip(q6, u0 + bk + om[1] * mr2);
        let left = sq1 + sq3 + sr1;
        let right = sq2 + sq4 + sr2;
        let side_slip = left + right;
        // sum F_s r_y with r_y = side B - y.
        let ry_sum = (right - left) * self.big_b - y * side_slip;
        force[0] = force[0] + sx * side_slip;
        force[2] = force[2] + sz * side_slip;
        force[1] = force[1] + q2 + q4 + q6 - q1 - q3 - q5;
        moment[0] = moment[0] + sz * ry_sum;
        moment[1] =
            moment[1] + sq1 * mq1 + sq2 * mq2 + sq3 * mq3 + sq4 * mq4 + sr1 * mr1 + sr2 * mr2;
        moment[2] = moment[2] - sx * ry_sum;
        // a x n = side (-a_z, 0, a_x) = side (depth, 0, a_x).
        lin[0] = lin[0] + (q2 + q4 - q1 - q3) * self.hq + (q6 - q5) * self.hr;
        lin[2] = lin[2] + (q2 - q4 - q1 + q3) * self.ag;
        Loads {
            force,
            moment,
            angle_forces: lin,
        }
    }

    /// The two air springs and the lateral damper between a bogie and the
    /// car body (the car body's motion in every lane); `sign` is `+1` in a
    /// front bogie's lane, `-1` in a rear one's.
    #[inline(always)]
    fn suspension<L: Lanes>(
        &self,
        bogie: &Motion<L>,
        car: &Motion<L>,
        sign: L,
        lb: &mut Loads<L>,
        lc: &mut Loads<L>,
    ) {
        // Arms R a: bogie (0, -+ys, zs - hb), car body (+-lb, -+ys, zs - hc).
        let bog_y = bogie.column(1, L::splat(self.ys));
        let bog_z = bogie.column(2, L::splat(self.zs_bogie));
        let car_x = add_l(
            car.column(0, sign * self.lb),
            car.column(2, L::splat(self.zs_car)),
        );
        let car_y = car.column(1, L::splat(self.ys));
        let zero = L::splat(0.0);
        let du = [zero, car.y - bogie.y, car.z - bogie.z];
        let dv = [zero, car.ydot - bogie.ydot, car.zdot - bogie.zdot];
        for side in [-1.0, 1.0] {
            let r1 = add_l(bog_y.map(|v| v * side), bog_z);
            let r2 = add_l(car_y.map(|v| v * side), car_x);
            // Delta = u + R a - a on each body.
            let a1 = [zero, L::splat(side * self.ys), L::splat(self.zs_bogie)];
            let a2 = [
                sign * self.lb,
                L::splat(side * self.ys),
                L::splat(self.zs_car),
            ];
            let w1 = cross_l(bogie.omega, r1);
            let w2 = cross_l(car.omega, r2);
            let mut f = [zero; 3];
            for i in 0..3 {
                let delta = du[i] + (r2[i] - a2[i]) - (r1[i] - a1[i]);
                let rate = dv[i] + w2[i] - w1[i];
                f[i] = -(delta * self.ks[i]) - rate * self.cs[i];
            }
            f[2] = f[2] + self.f0s;
            lc.add(f, r2);
            lb.add([-f[0], -f[1], -f[2]], r1);
        }
        // Damper: bogie arm (0, -yd, zd - hb), car-body arm (+-lb, yd, zd - hc).
        let r1 = add_l(
            bogie.column(1, L::splat(-self.yd)),
            bogie.column(2, L::splat(self.zd_bogie)),
        );
        let r2 = add_l(
            add_l(
                car.column(0, sign * self.lb),
                car.column(1, L::splat(self.yd)),
            ),
            car.column(2, L::splat(self.zd_car)),
        );
        let d = [
            -(sign * self.lb) + du[0] + r2[0] - r1[0],
            du[1] + r2[1] - r1[1],
            du[2] + r2[2] - r1[2] + self.rise,
        ];
        let inv_len = L::splat(1.0) / dot_l(d, d).sqrt();
        let w1 = cross_l(bogie.omega, r1);
        let w2 = cross_l(car.omega, r2);
        let rel = [
            dv[0] + w2[0] - w1[0],
            dv[1] + w2[1] - w1[1],
            dv[2] + w2[2] - w1[2],
        ];
        // Force along d pushing the points apart: cd times the shortening rate,
        // F e = -cd (e . rel) e = -cd (d . rel) d / |d|^2.
        let push = dot_l(d, rel) * inv_len * inv_len * -self.cd;
        let f = [push * d[0], push * d[1], push * d[2]];
        lc.add(f, r2);
        lb.add([-f[0], -f[1], -f[2]], r1);
    }

    /// `(ydd, zdd, thetadd, phidd, psidd)` of the body in each lane from its
    /// load: `Q_rot = (dw/dq_rot_dot)^T M + Q_lin` (the columns of
    /// `dw/dq_rot_dot` are `R e_x`, `Rz e_y`, `e_z`), `tau = E^-T Q_rot`,
    /// `w_b_dot = I^-1 (tau - w_b x I w_b)` and `q_rot_ddot = E^-1 (w_b_dot -
    /// Edot q_rot_dot)`.
    #[inline(always)]
    fn accelerations<L: Lanes>(b: &Motion<L>, load: &Loads<L>, body: &BodyConstants) -> [L; 5] {
        let r = &b.rot;
        let m = load.moment;
        let (st, ct, sp, cp) = (b.s_roll, b.c_roll, b.s_pitch, b.c_pitch);
        let inv_cp = L::splat(1.0) / cp;
        let q_th = r[0][0] * m[0] + r[1][0] * m[1] + r[2][0] * m[2] + load.angle_forces[0];
        let q_ph = -b.s_yaw * m[0] + b.c_yaw * m[1] + load.angle_forces[1];
        let q_ps = m[2] + load.angle_forces[2];
        let pq = (q_ps + sp * q_th) * inv_cp;
        let tau = [q_th, ct * q_ph + st * pq, -st * q_ph + ct * pq];
        let [td, pd, sd] = b.rates;
        let wb = [
            td - sd * sp,
            pd * ct + sd * cp * st,
            -pd * st + sd * cp * ct,
        ];
        let i = body.inertia;
        let iw = [wb[0] * i[0], wb[1] * i[1], wb[2] * i[2]];
        let gyro = cross_l(wb, iw);
        let ii = body.inv_inertia;
        let a = [
            (tau[0] - gyro[0]) * ii[0] + sd * cp * pd,
            (tau[1] - gyro[1]) * ii[1] + pd * st * td - sd * (cp * ct * td - sp * pd * st),
            (tau[2] - gyro[2]) * ii[2] + pd * ct * td + sd * (sp * pd * ct + cp * st * td),
        ];
        let psidd = (st * a[1] + ct * a[2]) * inv_cp;
        [
            load.force[1] * body.inv_mass,
            (load.force[2] - body.weight) * body.inv_mass,
            a[0] + sp * psidd,
            ct * a[1] - st * a[2],
            psidd,
        ]
    }
}

/// Model 4 of the full vehicle as a careful hand writer would write it for
/// speed: the Newton-Euler form of [`DirectFullVehicle`] with each tyre
/// group's geometry specialised (a running tyre's arm about the CoM shares
/// its height, so the first two components of its slip moment arm are
/// common to the four, and the per-tyre part of its slip velocity is
/// `w_z (r_x t_y - r_y t_x)`, a sum of three shared products; a side tyre's
/// the same with `w_y` and `a . R^T (-t_z, 0, t_x)`), the radial forces'
/// generalised forces as signed sums, and parameter-only constants computed
/// once in [`HandFullVehicle::new`]. One bogie at a time, in scalar code.
#[derive(Debug, Clone, PartialEq)]
pub struct HandFullVehicle(Specialised);

impl HandFullVehicle {
    /// Precomputes every parameter-only quantity.
    pub fn new(p: &Params, d: &Derived) -> Self {
        HandFullVehicle(Specialised::new(p, d))
    }

    /// Right-hand side `Xdot = f(t, X, u)`.
    pub fn rhs(&self, x: &[f64; 30], input: &[f64; 40]) -> [f64; 30] {
        let s = &self.0;
        let (qdot, q) = x.split_at(15);
        let body = |first: usize| Motion::<f64>::new(|_, k| q[first + k], |_, k| qdot[first + k]);
        let (car, front, rear) = (body(0), body(5), body(10));
        let mut lf = s.bogie_tyres(&front, |i| input[i], |i| input[20 + i]);
        let mut lr = s.bogie_tyres(&rear, |i| input[10 + i], |i| input[30 + i]);
        let mut lc = Loads::zero();
        s.suspension(&front, &car, 1.0, &mut lf, &mut lc);
        s.suspension(&rear, &car, -1.0, &mut lr, &mut lc);
        let mut out = [0.0; 30];
        out[0..5].copy_from_slice(&Specialised::accelerations(&car, &lc, &s.car));
        out[5..10].copy_from_slice(&Specialised::accelerations(&front, &lf, &s.bogie));
        out[10..15].copy_from_slice(&Specialised::accelerations(&rear, &lr, &s.bogie));
        out[15..30].copy_from_slice(qdot);
        out
    }
}

/// [`HandFullVehicle`] with both bogies side by side on the runtime's
/// two-lane vectors (front bogie in lane 0, rear in lane 1; the car body
/// computed once and read in both lanes): the same text, instantiated with
/// [`F64x2`], as the floor under the generated code's lanes.
#[derive(Debug, Clone, PartialEq)]
pub struct PairedHandFullVehicle(Specialised);

impl PairedHandFullVehicle {
    /// Precomputes every parameter-only quantity.
    pub fn new(p: &Params, d: &Derived) -> Self {
        PairedHandFullVehicle(Specialised::new(p, d))
    }

    /// Right-hand side `Xdot = f(t, X, u)`.
    pub fn rhs(&self, x: &[f64; 30], input: &[f64; 40]) -> [f64; 30] {
        let s = &self.0;
        let (qdot, q) = x.split_at(15);
        let car1 = Motion::<f64>::new(|_, k| q[k], |_, k| qdot[k]);
        let bogies = Motion::<F64x2>::new(|l, k| q[5 + 5 * l + k], |l, k| qdot[5 + 5 * l + k]);
        // The car body's motion in both lanes.
        let car = Motion::<F64x2> {
            rot: car1.rot.map(|row| row.map(F64x2::splat)),
            omega: car1.omega.map(F64x2::splat),
            y: F64x2::splat(car1.y),
            z: F64x2::splat(car1.z),
            ydot: F64x2::splat(car1.ydot),
            zdot: F64x2::splat(car1.zdot),
            s_roll: F64x2::splat(car1.s_roll),
            c_roll: F64x2::splat(car1.c_roll),
            s_pitch: F64x2::splat(car1.s_pitch),
            c_pitch: F64x2::splat(car1.c_pitch),
            s_yaw: F64x2::splat(car1.s_yaw),
            c_yaw: F64x2::splat(car1.c_yaw),
            angles: car1.angles.map(F64x2::splat),
            rates: car1.rates.map(F64x2::splat),
        };
        let w = |i: usize| F64x2::from_array([input[i], input[10 + i]]);
        let wdot = |i: usize| F64x2::from_array([input[20 + i], input[30 + i]]);
        let mut lb = s.bogie_tyres(&bogies, w, wdot);
        let mut lc = Loads::zero();
        let sign = F64x2::from_array([1.0, -1.0]);
        s.suspension(&bogies, &car, sign, &mut lb, &mut lc);
        // The car body's load: both bogies' shares.
        let (front, rear) = (lc.lane(0), lc.lane(1));
        let sum = |a: V3, b: V3| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
        let lc = Loads {
            force: sum(front.force, rear.force),
            moment: sum(front.moment, rear.moment),
            angle_forces: sum(front.angle_forces, rear.angle_forces),
        };
        let mut out = [0.0; 30];
        out[0..5].copy_from_slice(&Specialised::accelerations(&car1, &lc, &s.car));
        let ab = Specialised::accelerations(&bogies, &lb, &s.bogie);
        for k in 0..5 {
            out[5 + k] = ab[k].lane(0);
            out[10 + k] = ab[k].lane(1);
        }
        out[15..30].copy_from_slice(qdot);
        out
    }
}

/// `n` pseudo-random states and inputs of the full vehicle from a fixed seed
/// ([`crate::uniform_stream`]): rates up to `0.1 * scale` (m/s, rad/s), displacements up to
/// `0.01 * scale` (m, rad), guideway inputs up to 5 mm and 50 mm/s. At
/// `scale = 20` the angles reach 0.2 rad, far from where the small-angle
/// forms would agree with the exact rotations.
pub fn full_vehicle_states(n: usize, seed: u64, scale: f64) -> Vec<([f64; 30], [f64; 40])> {
    let mut uniform = crate::uniform_stream(seed);
    (0..n)
        .map(|_| {
            let x: [f64; 30] =
                std::array::from_fn(|k| if k < 15 { 0.1 } else { 0.01 } * scale * uniform());
            let u: [f64; 40] =
                std::array::from_fn(|k| if k < 20 { 5e-3 } else { 5e-2 } * uniform());
            (x, u)
        })
        .collect()
}
