//! Model 4 of the paper spec (complete cornering stiffness, the paper's
//! complete slip kinematics), written by hand from MODEL.md sections 2-5 as
//! the baseline the generated code is measured against.
//!
//! - Compressions (section 3): `dS_p1,2 = -(z - z_r) +/- b (theta - theta_r)`,
//!   `dS_q1 = (y - y_r) + Hq (theta - theta_r) = -dS_q2`, `r` likewise with
//!   `Hr`; radial force `F_r = F0 + k dS + c d(dS)/dt` (eq. 1), generalised
//!   force `Q = -F_r d(dS)/dq`, gravity `-M g` on `z`.
//! - Preloads: `F0_p = M g / 2`, `F0_q,r = c2 tan(asin(kappa) / 2)` (eq. 12).
//! - Cornering stiffness of the instantaneous radial force (eq. 10):
//!   `k_s = c1 sin(2 atan(F_r / c2)) = 2 c1 u / (1 + u^2)` with `u = F_r / c2`.
//! - Slip velocities (eq. 5 and its analogues, section 4), slip force
//!   `F_s = -k_s V_s / |Vx|`, generalised slip forces of eq. (11).
//!
//! Parameter-only quantities are computed once in [`Hand::new`]; the
//! right-hand side uses the symmetries of the layout (`F_q2 = 2 F0_q - F_q1`,
//! the two running tyres share one slip velocity).

use generated::paper::Params;
use runtime::TyreOutput;

/// Hand-written model 4 with its parameter-only constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hand {
    inv_m: f64,
    inv_ix: f64,
    weight: f64,
    z0: f64,
    b: f64,
    b2: f64,
    width: f64,
    hq: f64,
    hq2: f64,
    hr: f64,
    hr2: f64,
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

impl Hand {
    /// Precomputes every parameter-only quantity.
    pub fn new(p: &Params) -> Self {
        let inv_speed = 1.0 / p.Vx.abs();
        let half_angle = (0.5 * p.kappa.asin()).tan();
        let sp = 2.0 * p.c1p / p.c2p;
        let sq = 2.0 * p.c1q / p.c2q;
        let sr = 2.0 * p.c1r / p.c2r;
        Hand {
            inv_m: 1.0 / p.M,
            inv_ix: 1.0 / p.Ix,
            weight: p.M * p.g,
            z0: p.z0,
            b: p.b,
            b2: p.b * p.b,
            width: p.B,
            hq: p.Hq,
            hq2: p.Hq * p.Hq,
            hr: p.Hr,
            hr2: p.Hr * p.Hr,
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

    /// Radial forces of `p1, p2, q1, q2, r1, r2` (eq. 1, section 3).
    #[inline(always)]
    fn radial(&self, x: &[f64; 6], x_r: &[f64; 3]) -> [f64; 6] {
        let [ydot, zdot, thetadot, y, z, theta] = *x;
        let [y_r, z_r, theta_r] = *x_r;
        let ey = y - y_r;
        let ez = z - z_r;
        let et = theta - theta_r;
        let heave = self.f0p - self.kp * ez - self.cp * zdot;
        let roll = self.b * (self.kp * et + self.cp * thetadot);
        let dq = self.kq * (ey + self.hq * et) + self.cq * (ydot + self.hq * thetadot);
        let dr = self.kr * (ey + self.hr * et) + self.cr * (ydot + self.hr * thetadot);
        [
            heave + roll,
            heave - roll,
            self.f0q + dq,
            self.f0q - dq,
            self.f0r + dr,
            self.f0r - dr,
        ]
    }

    /// Slip velocities of `p` (both), `q1, q2, r1, r2` (eq. 5 and analogues).
    #[inline(always)]
    fn slip(&self, x: &[f64; 6]) -> [f64; 5] {
        let [ydot, zdot, thetadot, y, z, _] = *x;
        let h = self.z0 + z;
        let wp = self.width + y;
        let wm = self.width - y;
        let iwp = 1.0 / wp;
        let iwm = 1.0 / wm;
        [
            ydot - thetadot * (h + self.b2 / h),
            zdot - thetadot * (wp + self.hq2 * iwp),
            zdot + thetadot * (wm + self.hq2 * iwm),
            zdot - thetadot * (wp + self.hr2 * iwp),
            zdot + thetadot * (wm + self.hr2 * iwm),
        ]
    }

    /// Right-hand side `Xdot = f(t, X, x_r)`, `X = (ydot, zdot, thetadot, y, z, theta)`.
    #[inline]
    pub fn rhs(&self, _t: f64, x: &[f64; 6], x_r: &[f64; 3]) -> [f64; 6] {
        let [ydot, zdot, thetadot, y, z, theta] = *x;
        let [y_r, z_r, theta_r] = *x_r;
        let ey = y - y_r;
        let ez = z - z_r;
        let et = theta - theta_r;
        // Radial forces: running pair `heave +/- roll`, guide and stabilising
        // pairs `F0 +/- d`.
        let heave = self.f0p - self.kp * ez - self.cp * zdot;
        let roll = self.b * (self.kp * et + self.cp * thetadot);
        let fp1 = heave + roll;
        let fp2 = heave - roll;
        let dq = self.kq * (ey + self.hq * et) + self.cq * (ydot + self.hq * thetadot);
        let dr = self.kr * (ey + self.hr * et) + self.cr * (ydot + self.hr * thetadot);
        let fq1 = self.f0q + dq;
        let fq2 = self.f0q - dq;
        let fr1 = self.f0r + dr;
        let fr2 = self.f0r - dr;
        // Slip velocities.
        let h = self.z0 + z;
        let wp = self.width + y;
        let wm = self.width - y;
        let iwp = 1.0 / wp;
        let iwm = 1.0 / wm;
        let vp = ydot - thetadot * (h + self.b2 / h);
        let vq1 = zdot - thetadot * (wp + self.hq2 * iwp);
        let vq2 = zdot + thetadot * (wm + self.hq2 * iwm);
        let vr1 = zdot - thetadot * (wp + self.hr2 * iwp);
        let vr2 = zdot + thetadot * (wm + self.hr2 * iwm);
        // Slip forces `F_s = -a V_s F / (1 + F^2 / c2^2)`.
        let fsp = -self.ap
            * vp
            * (fp1 / (1.0 + fp1 * fp1 * self.icp) + fp2 / (1.0 + fp2 * fp2 * self.icp));
        let fsq1 = -self.aq * vq1 * fq1 / (1.0 + fq1 * fq1 * self.icq);
        let fsq2 = -self.aq * vq2 * fq2 / (1.0 + fq2 * fq2 * self.icq);
        let fsr1 = -self.ar * vr1 * fr1 / (1.0 + fr1 * fr1 * self.icr);
        let fsr2 = -self.ar * vr2 * fr2 / (1.0 + fr2 * fr2 * self.icr);
        // Generalised forces: radial (virtual work), gravity, slip (eq. 11).
        let q_y = fsp - 2.0 * (dq + dr);
        let q_z = 2.0 * heave - self.weight + fsq1 + fsq2 + fsr1 + fsr2;
        let q_theta = -2.0 * (self.b * roll + self.hq * dq + self.hr * dr) + h * fsp
            - wp * (fsq1 + fsr1)
            + wm * (fsq2 + fsr2);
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
    pub fn tyre_outputs(&self, _t: f64, x: &[f64; 6], x_r: &[f64; 3]) -> [TyreOutput; 6] {
        let f = self.radial(x, x_r);
        let v = self.slip(x);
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
/// common-subexpression elimination would emit it: each tyre's radial force,
/// cornering stiffness and slip force computed once, then the generalised
/// forces summed over the tyres by virtual work (eq. 11), without the pair
/// symmetries [`Hand`] uses. It separates the cost of the generated code's
/// repeated products from the cost of the symmetries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Direct(pub Hand);

impl Direct {
    /// Right-hand side `Xdot = f(t, X, x_r)`.
    #[inline]
    pub fn rhs(&self, _t: f64, x: &[f64; 6], x_r: &[f64; 3]) -> [f64; 6] {
        let h = &self.0;
        let [ydot, zdot, thetadot, y, z, theta] = *x;
        let [y_r, z_r, theta_r] = *x_r;
        let ey = y - y_r;
        let ez = z - z_r;
        let et = theta - theta_r;
        // Radial forces, each from its own compression.
        let fp1 = h.f0p + h.kp * (-ez + h.b * et) + h.cp * (-zdot + h.b * thetadot);
        let fp2 = h.f0p + h.kp * (-ez - h.b * et) + h.cp * (-zdot - h.b * thetadot);
        let fq1 = h.f0q + h.kq * (ey + h.hq * et) + h.cq * (ydot + h.hq * thetadot);
        let fq2 = h.f0q - h.kq * (ey + h.hq * et) - h.cq * (ydot + h.hq * thetadot);
        let fr1 = h.f0r + h.kr * (ey + h.hr * et) + h.cr * (ydot + h.hr * thetadot);
        let fr2 = h.f0r - h.kr * (ey + h.hr * et) - h.cr * (ydot + h.hr * thetadot);
        // Slip velocities and arms.
        let zh = h.z0 + z;
        let wp = h.width + y;
        let wm = h.width - y;
        let iwp = 1.0 / wp;
        let iwm = 1.0 / wm;
        let vp = ydot - thetadot * (zh + h.b2 / zh);
        let vq1 = zdot - thetadot * (wp + h.hq2 * iwp);
        let vq2 = zdot + thetadot * (wm + h.hq2 * iwm);
        let vr1 = zdot - thetadot * (wp + h.hr2 * iwp);
        let vr2 = zdot + thetadot * (wm + h.hr2 * iwm);
        // Slip forces, once per tyre.
        let fsp1 = -h.ap * vp * fp1 / (1.0 + fp1 * fp1 * h.icp);
        let fsp2 = -h.ap * vp * fp2 / (1.0 + fp2 * fp2 * h.icp);
        let fsq1 = -h.aq * vq1 * fq1 / (1.0 + fq1 * fq1 * h.icq);
        let fsq2 = -h.aq * vq2 * fq2 / (1.0 + fq2 * fq2 * h.icq);
        let fsr1 = -h.ar * vr1 * fr1 / (1.0 + fr1 * fr1 * h.icr);
        let fsr2 = -h.ar * vr2 * fr2 / (1.0 + fr2 * fr2 * h.icr);
        // Q = -F_r d(dS)/dq per tyre, gravity, slip forces at their arms.
        let q_y = -fq1 + fq2 - fr1 + fr2 + fsp1 + fsp2;
        let q_z = fp1 + fp2 - h.weight + fsq1 + fsq2 + fsr1 + fsr2;
        let q_theta = -h.b * fp1 + h.b * fp2 - h.hq * fq1 + h.hq * fq2 - h.hr * fr1
            + h.hr * fr2
            + zh * (fsp1 + fsp2)
            - wp * (fsq1 + fsr1)
            + wm * (fsq2 + fsr2);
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

impl runtime::Model for Hand {
    fn description(&self) -> runtime::ModelDescription {
        use runtime::{CoordinateInfo, CoordinateMotion};
        let coordinate = |name: &str, motion, input: &str| CoordinateInfo {
            name: name.to_string(),
            motion,
            input: input.to_string(),
            body: "body".to_string(),
        };
        runtime::ModelDescription {
            spec: "paper (hand-written)".to_string(),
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
        match (<&[f64; 6]>::try_from(state), <&[f64; 3]>::try_from(input)) {
            (Ok(x), Ok(x_r)) => {
                for (slot, value) in dstate.iter_mut().zip(Hand::rhs(self, t, x, x_r)) {
                    *slot = value;
                }
            }
            _ => dstate.fill(f64::NAN),
        }
    }

    fn tyre_outputs(&self, t: f64, state: &[f64], input: &[f64], out: &mut [TyreOutput]) {
        match (<&[f64; 6]>::try_from(state), <&[f64; 3]>::try_from(input)) {
            (Ok(x), Ok(x_r)) => {
                for (slot, value) in out.iter_mut().zip(Hand::tyre_outputs(self, t, x, x_r)) {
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
