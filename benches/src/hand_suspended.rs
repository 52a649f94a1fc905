//! Model 4 of the `suspended` spec (the SAFEGE-type bogie of
//! `model-spec/specs/suspended.toml`: complete cornering stiffness, complete
//! rigid slip kinematics), written by hand as the second vehicle's baseline
//! for the generated code. Derived from the spec's geometry with the
//! conventions of MODEL.md sections 3-5 and docs/spec.md section 3 (the
//! derivation of the layout is docs/new-layout.md section 2):
//!
//! - Compressions `dS = -n . (translation + theta e_x x r0) + w`, with every
//!   contact above the CoM and the side tyres pushing inwards:
//!   `dS_p1,2 = -z +/- b theta`, `dS_q1,2 = -/+(y - Hq theta)`,
//!   `dS_r1,2 = -/+(y - Hr theta)`, each plus the tyre's guideway input `w`
//!   (the input vector is `u = (w_p1..w_r2, wdot_p1..wdot_r2)`); radial
//!   force `F_r = F0 + k dS + c d(dS)/dt` (eq. 1); generalised force
//!   `Q = -F_r d(dS)/dq` with the gradients `p1 (0, -1, b)`, `p2 (0, -1, -b)`,
//!   `q1 (-1, 0, Hq)`, `q2 (1, 0, -Hq)`, `r` likewise with `Hr`; gravity
//!   `-M g` on `z`.
//! - Preloads `F0_p = M g / 2`, `F0_q,r = c2 tan(asin(kappa) / 2)` (eq. 12).
//! - Cornering stiffness of the instantaneous radial force (eq. 10):
//!   `k_s = c1 sin(2 atan(F_r / c2)) = 2 c1 u / (1 + u^2)`, `u = F_r / c2`.
//! - Rigid slip kinematics `V_s = t_y (ydot - thetadot r_z) + t_z (zdot + thetadot r_y)`
//!   at the current contact points `p (+/-b, h0 - z)`, `q1 (-(Bq + y), Hq)`,
//!   `q2 (Bq - y, Hq)`, `r` likewise with `Br`, `Hr`:
//!   `V_sp = ydot - thetadot (h0 - z)` (both running tyres),
//!   `V_sq1,2 = (zdot - thetadot y) -/+ thetadot Bq`, `r` with `Br`.
//! - Slip force `F_s = -k_s V_s / |Vx|` along `t`, generalised by the arms
//!   `(t_y, t_z, -t_y r_z + t_z r_y)`: `p (1, 0, -(h0 - z))`,
//!   `q1 (0, 1, -(Bq + y))`, `q2 (0, 1, Bq - y)`, `r` likewise.
//!
//! The right-hand side uses what a careful hand writer would: parameter-only
//! constants computed once in [`HandSuspended::new`]; the body's part of each
//! pair's radial force shared (`heave +/- roll` for the running tyres,
//! `F0 +/- d` for the side pairs); one slip velocity for both running tyres;
//! the side tyres' slip velocities as a common `zdot - thetadot y` plus or
//! minus `thetadot B`; and the roll moment of the side slip forces as
//! `-y (sum of the side slip forces) + Bq (F_sq2 - F_sq1) + Br (F_sr2 - F_sr1)`.

use generated::suspended::Params;
use runtime::TyreOutput;

/// Hand-written model 4 of the suspended bogie with its parameter-only
/// constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandSuspended {
    inv_m: f64,
    inv_ix: f64,
    weight: f64,
    h0: f64,
    b: f64,
    bq: f64,
    hq: f64,
    br: f64,
    hr: f64,
    kp: f64,
    cp: f64,
    kq: f64,
    cq: f64,
    kr: f64,
    cr: f64,
    f0p: f64,
    f0q: f64,
    f0r: f64,
    /// `1 / c2^2` of each pair.
    icp: f64,
    icq: f64,
    icr: f64,
    /// `2 c1 / c2` of each pair: `k_s = (2 c1 / c2) F / (1 + F^2 / c2^2)`.
    sp: f64,
    sq: f64,
    sr: f64,
    /// `2 c1 / (c2 |Vx|)`: `F_s = -a V_s F / (1 + F^2 / c2^2)`.
    ap: f64,
    aq: f64,
    ar: f64,
    inv_speed: f64,
}

impl HandSuspended {
    /// Precomputes every parameter-only quantity.
    pub fn new(p: &Params) -> Self {
        let inv_speed = 1.0 / p.Vx.abs();
        let half_angle = (0.5 * p.kappa.asin()).tan();
        let sp = 2.0 * p.c1p / p.c2p;
        let sq = 2.0 * p.c1q / p.c2q;
        let sr = 2.0 * p.c1r / p.c2r;
        HandSuspended {
            inv_m: 1.0 / p.M,
            inv_ix: 1.0 / p.Ix,
            weight: p.M * p.g,
            h0: p.h0,
            b: p.b,
            bq: p.Bq,
            hq: p.Hq,
            br: p.Br,
            hr: p.Hr,
            kp: p.kp,
            cp: p.cp,
            kq: p.kq,
            cq: p.cq,
            kr: p.kr,
            cr: p.cr,
            f0p: 0.5 * p.M * p.g,
            f0q: p.c2q * half_angle,
            f0r: p.c2r * half_angle,
            icp: 1.0 / (p.c2p * p.c2p),
            icq: 1.0 / (p.c2q * p.c2q),
            icr: 1.0 / (p.c2r * p.c2r),
            sp,
            sq,
            sr,
            ap: sp * inv_speed,
            aq: sq * inv_speed,
            ar: sr * inv_speed,
            inv_speed,
        }
    }

    /// Radial forces of `p1, p2, q1, q2, r1, r2` (eq. 1): the body's part of
    /// each pair shared, plus each tyre's input through its spring and
    /// damper.
    #[inline(always)]
    fn radial(&self, x: &[f64; 6], u: &[f64; 12]) -> [f64; 6] {
        let [ydot, zdot, thetadot, y, z, theta] = *x;
        let heave = self.f0p - self.kp * z - self.cp * zdot;
        let roll = self.b * (self.kp * theta + self.cp * thetadot);
        // `dS_q1 = -(y - Hq theta)`: the `-y` wall is pressed by the body
        // moving to `-y` and by a roll that moves the points above the CoM
        // to `-y`.
        let dq = self.kq * (self.hq * theta - y) + self.cq * (self.hq * thetadot - ydot);
        let dr = self.kr * (self.hr * theta - y) + self.cr * (self.hr * thetadot - ydot);
        [
            heave + roll + self.kp * u[0] + self.cp * u[6],
            heave - roll + self.kp * u[1] + self.cp * u[7],
            self.f0q + dq + self.kq * u[2] + self.cq * u[8],
            self.f0q - dq + self.kq * u[3] + self.cq * u[9],
            self.f0r + dr + self.kr * u[4] + self.cr * u[10],
            self.f0r - dr + self.kr * u[5] + self.cr * u[11],
        ]
    }

    /// Slip velocities of `p` (both tyres), `q1, q2, r1, r2` and the
    /// running tyres' height above the CoM, `h0 - z`.
    #[inline(always)]
    fn slip(&self, x: &[f64; 6]) -> ([f64; 5], f64) {
        let [ydot, zdot, thetadot, y, z, _] = *x;
        let hz = self.h0 - z;
        let side = zdot - thetadot * y;
        let wq = thetadot * self.bq;
        let wr = thetadot * self.br;
        (
            [
                ydot - thetadot * hz,
                side - wq,
                side + wq,
                side - wr,
                side + wr,
            ],
            hz,
        )
    }

    /// Right-hand side `Xdot = f(t, X, u)`, `X = (ydot, zdot, thetadot, y, z, theta)`,
    /// `u = (w, wdot)` of `p1, p2, q1, q2, r1, r2`.
    #[inline]
    pub fn rhs(&self, _t: f64, x: &[f64; 6], u: &[f64; 12]) -> [f64; 6] {
        let [ydot, zdot, thetadot, y, _, _] = *x;
        let [fp1, fp2, fq1, fq2, fr1, fr2] = self.radial(x, u);
        let ([vp, vq1, vq2, vr1, vr2], hz) = self.slip(x);
        // Slip forces `F_s = -a V_s F / (1 + F^2 / c2^2)`; the running pair
        // shares its slip velocity.
        let fsp = -self.ap
            * vp
            * (fp1 / (1.0 + fp1 * fp1 * self.icp) + fp2 / (1.0 + fp2 * fp2 * self.icp));
        let fsq1 = -self.aq * vq1 * fq1 / (1.0 + fq1 * fq1 * self.icq);
        let fsq2 = -self.aq * vq2 * fq2 / (1.0 + fq2 * fq2 * self.icq);
        let fsr1 = -self.ar * vr1 * fr1 / (1.0 + fr1 * fr1 * self.icr);
        let fsr2 = -self.ar * vr2 * fr2 / (1.0 + fr2 * fr2 * self.icr);
        // Generalised forces: radial (virtual work), gravity, slip (arms).
        let (dq, dr) = (fq1 - fq2, fr1 - fr2);
        let side = fsq1 + fsq2 + fsr1 + fsr2;
        let q_y = dq + dr + fsp;
        let q_z = fp1 + fp2 - self.weight + side;
        let q_theta = -(self.b * (fp1 - fp2) + self.hq * dq + self.hr * dr) - hz * fsp - y * side
            + self.bq * (fsq2 - fsq1)
            + self.br * (fsr2 - fsr1);
        [
            q_y * self.inv_m,
            q_z * self.inv_m,
            q_theta * self.inv_ix,
            ydot,
            zdot,
            thetadot,
        ]
    }

    /// Radial force, slip force and cornering stiffness of
    /// `p1, p2, q1, q2, r1, r2`.
    #[inline]
    pub fn tyre_outputs(&self, _t: f64, x: &[f64; 6], u: &[f64; 12]) -> [TyreOutput; 6] {
        let f = self.radial(x, u);
        let (v, _) = self.slip(x);
        let velocity = [v[0], v[0], v[1], v[2], v[3], v[4]];
        let pair = [
            (self.sp, self.icp),
            (self.sp, self.icp),
            (self.sq, self.icq),
            (self.sq, self.icq),
            (self.sr, self.icr),
            (self.sr, self.icr),
        ];
        let mut out = [TyreOutput::default(); 6];
        for (((o, &fr), &vs), &(s, ic)) in out.iter_mut().zip(&f).zip(&velocity).zip(&pair) {
            let ks = s * fr / (1.0 + fr * fr * ic);
            *o = TyreOutput {
                radial_force: fr,
                lateral_force: -ks * vs * self.inv_speed,
                cornering_stiffness: ks,
            };
        }
        out
    }
}

/// The same model 4 written tyre by tyre, the way a generator with complete
/// common-subexpression elimination but no pair algebra would emit it: each
/// tyre's compression, radial force, slip velocity at its own contact point
/// and slip force computed once, and the generalised forces summed over the
/// tyres by their gradients and arms, without the shared `zdot - thetadot y`,
/// the common `-y` of the side arms or the running pair's shared slip
/// velocity factored out. It separates the cost of those symmetries from the
/// rest (`benches/benches/rhs.rs`, `suspended_rhs_batch`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectSuspended(pub HandSuspended);

impl DirectSuspended {
    /// Right-hand side `Xdot = f(t, X, u)`, `u = (w, wdot)`.
    #[inline]
    pub fn rhs(&self, _t: f64, x: &[f64; 6], u: &[f64; 12]) -> [f64; 6] {
        let h = &self.0;
        let [ydot, zdot, thetadot, y, z, theta] = *x;
        // Radial forces, each from its own compression and rate.
        let fp1 = h.f0p + h.kp * (-z + h.b * theta + u[0]) + h.cp * (-zdot + h.b * thetadot + u[6]);
        let fp2 = h.f0p + h.kp * (-z - h.b * theta + u[1]) + h.cp * (-zdot - h.b * thetadot + u[7]);
        let fq1 =
            h.f0q + h.kq * (-y + h.hq * theta + u[2]) + h.cq * (-ydot + h.hq * thetadot + u[8]);
        let fq2 = h.f0q + h.kq * (y - h.hq * theta + u[3]) + h.cq * (ydot - h.hq * thetadot + u[9]);
        let fr1 =
            h.f0r + h.kr * (-y + h.hr * theta + u[4]) + h.cr * (-ydot + h.hr * thetadot + u[10]);
        let fr2 =
            h.f0r + h.kr * (y - h.hr * theta + u[5]) + h.cr * (ydot - h.hr * thetadot + u[11]);
        // Contact points `r_y` of the side tyres and `r_z` of the running
        // tyres, and each tyre's slip velocity there.
        let hz = h.h0 - z;
        let (rq1, rq2, rr1, rr2) = (-(h.bq + y), h.bq - y, -(h.br + y), h.br - y);
        let vp1 = ydot - thetadot * hz;
        let vp2 = ydot - thetadot * hz;
        let vq1 = zdot + thetadot * rq1;
        let vq2 = zdot + thetadot * rq2;
        let vr1 = zdot + thetadot * rr1;
        let vr2 = zdot + thetadot * rr2;
        // Slip forces, once per tyre.
        let fsp1 = -h.ap * vp1 * fp1 / (1.0 + fp1 * fp1 * h.icp);
        let fsp2 = -h.ap * vp2 * fp2 / (1.0 + fp2 * fp2 * h.icp);
        let fsq1 = -h.aq * vq1 * fq1 / (1.0 + fq1 * fq1 * h.icq);
        let fsq2 = -h.aq * vq2 * fq2 / (1.0 + fq2 * fq2 * h.icq);
        let fsr1 = -h.ar * vr1 * fr1 / (1.0 + fr1 * fr1 * h.icr);
        let fsr2 = -h.ar * vr2 * fr2 / (1.0 + fr2 * fr2 * h.icr);
        // Q = -F_r d(dS)/dq per tyre, gravity, slip forces at their arms.
        let q_y = fq1 - fq2 + fr1 - fr2 + fsp1 + fsp2;
        let q_z = fp1 + fp2 - h.weight + fsq1 + fsq2 + fsr1 + fsr2;
        let q_theta = -h.b * fp1 + h.b * fp2 - h.hq * fq1 + h.hq * fq2 - h.hr * fr1 + h.hr * fr2
            - hz * (fsp1 + fsp2)
            + rq1 * fsq1
            + rq2 * fsq2
            + rr1 * fsr1
            + rr2 * fsr2;
        [
            q_y * h.inv_m,
            q_z * h.inv_m,
            q_theta * h.inv_ix,
            ydot,
            zdot,
            thetadot,
        ]
    }
}

impl runtime::Model for HandSuspended {
    fn description(&self) -> runtime::ModelDescription {
        use runtime::{CoordinateInfo, CoordinateMotion};
        let coordinate = |name: &str, motion, input: &str| CoordinateInfo {
            name: name.to_string(),
            motion,
            input: input.to_string(),
            body: "body".to_string(),
        };
        runtime::ModelDescription {
            spec: "suspended (hand-written)".to_string(),
            model: 4,
            coordinates: vec![
                coordinate("y", CoordinateMotion::Translation('y'), "y_r"),
                coordinate("z", CoordinateMotion::Translation('z'), "z_r"),
                coordinate("theta", CoordinateMotion::Rotation('x'), "theta_r"),
            ],
            tyres: ["p1", "p2", "q1", "q2", "r1", "r2"]
                .iter()
                .map(|t| t.to_string())
                .collect(),
            elements: Vec::new(),
        }
    }

    fn rhs(&self, t: f64, state: &[f64], input: &[f64], dstate: &mut [f64]) {
        match (<&[f64; 6]>::try_from(state), <&[f64; 12]>::try_from(input)) {
            (Ok(x), Ok(u)) => {
                for (slot, value) in dstate.iter_mut().zip(HandSuspended::rhs(self, t, x, u)) {
                    *slot = value;
                }
            }
            _ => dstate.fill(f64::NAN),
        }
    }

    fn tyre_outputs(&self, t: f64, state: &[f64], input: &[f64], out: &mut [TyreOutput]) {
        match (<&[f64; 6]>::try_from(state), <&[f64; 12]>::try_from(input)) {
            (Ok(x), Ok(u)) => {
                for (slot, value) in out
                    .iter_mut()
                    .zip(HandSuspended::tyre_outputs(self, t, x, u))
                {
                    *slot = value;
                }
            }
            _ => out.fill(TyreOutput {
                radial_force: f64::NAN,
                lateral_force: f64::NAN,
                cornering_stiffness: f64::NAN,
            }),
        }
    }
}
