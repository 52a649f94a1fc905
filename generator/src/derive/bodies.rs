//! Rigid-body kinematics and inertia of every body (docs/spec.md section 9):
//! the exact rotation `R = Rz(psi) Ry(phi) Rx(theta)`, the angular velocity,
//! the motion of body points, the kinetic energy and from it, by Lagrange's
//! equations, the mass matrix `M(q)` and the velocity-product terms `h(q, qdot)`.

use super::kinematics::{dot, Vec3};
use crate::symbolic::{Context, ExprId, Func};
use crate::vehicle::{axis_index, Vehicle};
use model_spec::Motion;

/// The motion of one body as expressions of its coordinates and rates.
#[derive(Debug, Clone)]
pub(crate) struct BodyMotion {
    /// `R` (guideway <- body), by rows.
    pub rotation: [Vec3; 3],
    /// Displacement of the CoM from its equilibrium position, `u`.
    pub translation: Vec3,
    /// `du/dt`.
    pub velocity: Vec3,
    /// Angular velocity in the guideway frame.
    pub omega: Vec3,
    /// Angular velocity in the body frame.
    pub omega_body: Vec3,
}

fn rot_x(ctx: &mut Context, a: ExprId) -> [Vec3; 3] {
    let (z, o) = (ctx.zero(), ctx.one());
    let (c, s) = (ctx.func(Func::Cos, a), ctx.func(Func::Sin, a));
    let ms = ctx.neg(s);
    [[o, z, z], [z, c, ms], [z, s, c]]
}

fn rot_y(ctx: &mut Context, a: ExprId) -> [Vec3; 3] {
    let (z, o) = (ctx.zero(), ctx.one());
    let (c, s) = (ctx.func(Func::Cos, a), ctx.func(Func::Sin, a));
    let ms = ctx.neg(s);
    [[c, z, s], [z, o, z], [ms, z, c]]
}

fn rot_z(ctx: &mut Context, a: ExprId) -> [Vec3; 3] {
    let (z, o) = (ctx.zero(), ctx.one());
    let (c, s) = (ctx.func(Func::Cos, a), ctx.func(Func::Sin, a));
    let ms = ctx.neg(s);
    [[c, ms, z], [s, c, z], [z, z, o]]
}

pub(crate) fn mat_mul(ctx: &mut Context, a: &[Vec3; 3], b: &[Vec3; 3]) -> [Vec3; 3] {
    let zero = ctx.zero();
    let mut out = [[zero; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, slot) in row.iter_mut().enumerate() {
            let col = [b[0][j], b[1][j], b[2][j]];
            *slot = dot(ctx, &a[i], &col);
        }
    }
    out
}

pub(crate) fn mat_vec(ctx: &mut Context, a: &[Vec3; 3], v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| dot(ctx, &a[i], v))
}

/// The motion of body `b`: rotation, translation, velocities.
pub(crate) fn body_motion(vehicle: &mut Vehicle, b: usize) -> BodyMotion {
    let ctx = &mut vehicle.ctx;
    let zero = ctx.zero();
    let mut translation = [zero; 3];
    let mut velocity = [zero; 3];
    let mut angles = [zero; 3];
    let mut rates = [zero; 3];
    for c in vehicle.coordinates.iter().filter(|c| c.body == b) {
        let k = axis_index(c.axis);
        match c.motion {
            Motion::Translation => {
                translation[k] = c.q;
                velocity[k] = c.qdot;
            }
            Motion::Rotation => {
                angles[k] = c.q;
                rates[k] = c.qdot;
            }
        }
    }
    let [theta, phi, psi] = angles;
    let [theta_dot, phi_dot, psi_dot] = rates;
    // Only the rotations the body has: an absent angle contributes the identity.
    let mut rotation: Option<[Vec3; 3]> = None;
    let mut then = |ctx: &mut Context, m: [Vec3; 3]| {
        rotation = Some(match rotation {
            None => m,
            Some(r) => mat_mul(ctx, &r, &m),
        });
    };
    if psi != zero {
        let m = rot_z(ctx, psi);
        then(ctx, m);
    }
    if phi != zero {
        let m = rot_y(ctx, phi);
        then(ctx, m);
    }
    if theta != zero {
        let m = rot_x(ctx, theta);
        then(ctx, m);
    }
    let one = ctx.one();
    let rotation = rotation.unwrap_or([[one, zero, zero], [zero, one, zero], [zero, zero, one]]);

    // omega = psi' e_z + phi' Rz e_y + theta' Rz Ry e_x (guideway frame).
    let rz = if psi != zero {
        rot_z(ctx, psi)
    } else {
        [[one, zero, zero], [zero, one, zero], [zero, zero, one]]
    };
    let ry = if phi != zero {
        rot_y(ctx, phi)
    } else {
        [[one, zero, zero], [zero, one, zero], [zero, zero, one]]
    };
    let rzy = mat_mul(ctx, &rz, &ry);
    let e_y_axis = [rz[0][1], rz[1][1], rz[2][1]];
    let e_x_axis = [rzy[0][0], rzy[1][0], rzy[2][0]];
    let omega: Vec3 = std::array::from_fn(|k| {
        let terms = [
            ctx.mul(theta_dot, e_x_axis[k]),
            ctx.mul(phi_dot, e_y_axis[k]),
            if k == 2 { psi_dot } else { zero },
        ];
        ctx.sum(&terms)
    });

    // Body frame: (theta' - psi' s_phi, phi' c_theta + psi' c_phi s_theta,
    // -phi' s_theta + psi' c_phi c_theta).
    let (s_th, c_th) = (ctx.func(Func::Sin, theta), ctx.func(Func::Cos, theta));
    let (s_ph, c_ph) = (ctx.func(Func::Sin, phi), ctx.func(Func::Cos, phi));
    let t1 = ctx.mul(psi_dot, s_ph);
    let w1 = ctx.sub(theta_dot, t1);
    let a = ctx.mul(phi_dot, c_th);
    let b2 = ctx.product(&[psi_dot, c_ph, s_th]);
    let w2 = ctx.add(a, b2);
    let a = ctx.mul(phi_dot, s_th);
    let b3 = ctx.product(&[psi_dot, c_ph, c_th]);
    let w3 = ctx.sub(b3, a);
    BodyMotion {
        rotation,
        translation,
        velocity,
        omega,
        omega_body: [w1, w2, w3],
    }
}

impl BodyMotion {
    /// `R a`: a body vector (arm from the CoM) carried by the rotation.
    pub(crate) fn rotated(&self, ctx: &mut Context, a: &Vec3) -> Vec3 {
        mat_vec(ctx, &self.rotation, a)
    }

    /// Displacement of the body point at arm `a` from its equilibrium
    /// position: `u + (R - I) a`.
    pub(crate) fn point_displacement(&self, ctx: &mut Context, a: &Vec3) -> Vec3 {
        let ra = self.rotated(ctx, a);
        std::array::from_fn(|k| {
            let turned = ctx.sub(ra[k], a[k]);
            ctx.add(self.translation[k], turned)
        })
    }
}

/// The kinetic energy `T = sum_b 1/2 m |u'|^2 + 1/2 w_b^T I w_b`.
pub(crate) fn kinetic_energy(vehicle: &mut Vehicle, motions: &[BodyMotion]) -> ExprId {
    let mut terms = Vec::new();
    for (b, m) in motions.iter().enumerate() {
        let body = vehicle.bodies[b].clone();
        let ctx = &mut vehicle.ctx;
        let half = ctx.num(0.5);
        let v2 = dot(ctx, &m.velocity, &m.velocity);
        terms.push(ctx.product(&[half, body.mass, v2]));
        let iw: Vec3 = std::array::from_fn(|i| dot(ctx, &body.inertia[i], &m.omega_body));
        let w_iw = dot(ctx, &m.omega_body, &iw);
        terms.push(ctx.mul(half, w_iw));
    }
    vehicle.ctx.sum(&terms)
}

/// Lagrange's equations from the kinetic energy: `M(q)` (`M_ij =
/// d2T/dqdot_i dqdot_j`) and `h_i = sum_j d(M qdot)_i/dq_j qdot_j - dT/dq_i`.
pub(crate) fn lagrange(vehicle: &mut Vehicle, energy: ExprId) -> (Vec<Vec<ExprId>>, Vec<ExprId>) {
    let coordinates = vehicle.coordinates.clone();
    let ctx = &mut vehicle.ctx;
    let momenta: Vec<ExprId> = coordinates
        .iter()
        .map(|c| ctx.diff(energy, c.qdot))
        .collect();
    let mass: Vec<Vec<ExprId>> = momenta
        .iter()
        .map(|&p| coordinates.iter().map(|c| ctx.diff(p, c.qdot)).collect())
        .collect();
    let h = momenta
        .iter()
        .zip(&coordinates)
        .map(|(&p, ci)| {
            let mut terms: Vec<ExprId> = coordinates
                .iter()
                .map(|cj| {
                    let d = ctx.diff(p, cj.q);
                    ctx.mul(d, cj.qdot)
                })
                .collect();
            let dt = ctx.diff(energy, ci.q);
            terms.push(ctx.neg(dt));
            ctx.sum(&terms)
        })
        .collect();
    (mass, h)
}

/// The blocks of a symmetric matrix: the connected components of its
/// non-zero pattern, each in increasing index order.
fn blocks(ctx: &Context, m: &[Vec<ExprId>]) -> Vec<Vec<usize>> {
    let n = m.len();
    let mut seen = vec![false; n];
    let mut out = Vec::new();
    for start in 0..n {
        if seen[start] {
            continue;
        }
        let mut block = vec![start];
        seen[start] = true;
        let mut k = 0;
        while k < block.len() {
            let i = block[k];
            for j in 0..n {
                if !seen[j]
                    && (ctx.as_const(m[i][j]) != Some(0.0) || ctx.as_const(m[j][i]) != Some(0.0))
                {
                    seen[j] = true;
                    block.push(j);
                }
            }
            k += 1;
        }
        block.sort_unstable();
        out.push(block);
    }
    out
}

/// The largest block of the mass matrix the right-hand side solves by its
/// adjugate (a body's rotations: at most 3).
pub const MAX_MASS_BLOCK: usize = 3;

/// The solution `x` of `M x = b`, block by block, each block by its adjugate
/// (closed form, so generated code allocates nothing); a block whose rows are
/// all in `elsewhere` is left at zero (its caller solves it another way).
/// `Err` names the size of a block larger than [`MAX_MASS_BLOCK`].
pub(crate) fn solve(
    ctx: &mut Context,
    m: &[Vec<ExprId>],
    rhs: &[Vec<ExprId>],
    elsewhere: &[usize],
) -> Result<Vec<Vec<ExprId>>, usize> {
    let n = m.len();
    let zero = ctx.zero();
    let mut out: Vec<Vec<ExprId>> = rhs.iter().map(|_| vec![zero; n]).collect();
    for block in blocks(ctx, m) {
        if block.iter().all(|i| elsewhere.contains(i)) {
            continue;
        }
        let a: Vec<Vec<ExprId>> = block
            .iter()
            .map(|&i| block.iter().map(|&j| m[i][j]).collect())
            .collect();
        let inverse = match block.len() {
            1 => {
                // x = b / a: kept as a division (what one-body specs always had).
                for (b, x) in rhs.iter().zip(out.iter_mut()) {
                    x[block[0]] = ctx.div(b[block[0]], a[0][0]);
                }
                continue;
            }
            2 => {
                let p = ctx.mul(a[0][0], a[1][1]);
                let q = ctx.mul(a[0][1], a[1][0]);
                let det = ctx.sub(p, q);
                let adj = [[a[1][1], ctx.neg(a[0][1])], [ctx.neg(a[1][0]), a[0][0]]];
                adj.iter()
                    .map(|row| row.iter().map(|&e| ctx.div(e, det)).collect::<Vec<_>>())
                    .collect::<Vec<_>>()
            }
            3 => {
                let a3: [Vec3; 3] = std::array::from_fn(|i| std::array::from_fn(|j| a[i][j]));
                inverse3(ctx, &a3)
                    .iter()
                    .map(|row| row.to_vec())
                    .collect::<Vec<_>>()
            }
            k => return Err(k),
        };
        for (b, x) in rhs.iter().zip(out.iter_mut()) {
            for (r, &i) in block.iter().enumerate() {
                let terms: Vec<ExprId> = block
                    .iter()
                    .enumerate()
                    .map(|(c, &j)| ctx.mul(inverse[r][c], b[j]))
                    .collect();
                x[i] = ctx.sum(&terms);
            }
        }
    }
    Ok(out)
}

/// The inverse of a 3x3 matrix by its adjugate, `adj(A) / det(A)`.
fn inverse3(ctx: &mut Context, a: &[Vec3; 3]) -> [Vec3; 3] {
    let zero = ctx.zero();
    let minor = |ctx: &mut Context, r: [usize; 2], c: [usize; 2]| {
        let p = ctx.mul(a[r[0]][c[0]], a[r[1]][c[1]]);
        let q = ctx.mul(a[r[0]][c[1]], a[r[1]][c[0]]);
        ctx.sub(p, q)
    };
    // Cofactor C_ij = (-1)^(i+j) det(minor without row i, column j); with
    // cyclic indices the sign is built in.
    let mut cof = [[zero; 3]; 3];
    for (i, row) in cof.iter_mut().enumerate() {
        for (j, slot) in row.iter_mut().enumerate() {
            let r = [(i + 1) % 3, (i + 2) % 3];
            let c = [(j + 1) % 3, (j + 2) % 3];
            *slot = minor(ctx, r, c);
        }
    }
    let det_terms: Vec<ExprId> = (0..3).map(|j| ctx.mul(a[0][j], cof[0][j])).collect();
    let det = ctx.sum(&det_terms);
    // inverse = adjugate / det, adjugate = cofactor transposed.
    std::array::from_fn(|i| std::array::from_fn(|j| ctx.div(cof[j][i], det)))
}

/// The rotational accelerations of a body with all three rotations, in the
/// Newton-Euler form of Lagrange's equations: with `w = E(q) qdot` the
/// angular velocity in the body frame, Lagrange's equations of the rotations
/// are `E^T (I w' + w x I w) = Q` (Euler's equations carried to the angles by
/// the quasi-velocity transformation; Greenwood, "Advanced Dynamics",
/// section 3.2, and Shabana, "Dynamics of Multibody Systems", section 3.8),
/// so `qddot = E^-1 (I^-1 (E^-T Q - w x I w) - Edot qdot)` with
/// `Edot qdot = sum_j dw/dq_j qdot_j`. The same accelerations as solving
/// `M qddot = Q - h` with `M = E^T I E`, in fewer operations: no mass matrix
/// to invert at each call, `I^-1` is a constant. (The step from Lagrange to
/// Euler: `dT/dqdot = E^T I w`, and `Edot^T I w - (dw/dq)^T I w = E^T (w x I w)`
/// for the body-frame angular velocity; this is Euler's equations in the
/// Boltzmann-Hamel form, with `w` as quasi-velocities.) `angles` are the roll, pitch
/// and yaw coordinates (`q`, `qdot`), `q` their generalised forces.
pub(crate) fn euler_accelerations(
    ctx: &mut Context,
    motion: &BodyMotion,
    inertia: &[Vec3; 3],
    angles: [(ExprId, ExprId); 3],
    q: [ExprId; 3],
) -> Vec3 {
    let w = motion.omega_body;
    let e: [Vec3; 3] =
        std::array::from_fn(|i| std::array::from_fn(|j| ctx.diff(w[i], angles[j].1)));
    let e_dot_rates: Vec3 = std::array::from_fn(|i| {
        let terms: Vec<ExprId> = angles
            .iter()
            .map(|&(angle, rate)| {
                let d = ctx.diff(w[i], angle);
                ctx.mul(d, rate)
            })
            .collect();
        ctx.sum(&terms)
    });
    let e_inv = inverse3(ctx, &e);
    // tau = E^-T Q: the moment about the CoM in the body frame.
    let tau: Vec3 = std::array::from_fn(|i| {
        let terms: Vec<ExprId> = (0..3).map(|j| ctx.mul(e_inv[j][i], q[j])).collect();
        ctx.sum(&terms)
    });
    let iw = mat_vec(ctx, inertia, &w);
    let gyroscopic = super::kinematics::cross(ctx, &w, &iw);
    let net: Vec3 = std::array::from_fn(|i| ctx.sub(tau[i], gyroscopic[i]));
    let i_inv = inverse3(ctx, inertia);
    let w_dot = mat_vec(ctx, &i_inv, &net);
    let c: Vec3 = std::array::from_fn(|i| ctx.sub(w_dot[i], e_dot_rates[i]));
    mat_vec(ctx, &e_inv, &c)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::needless_range_loop)]
    use super::*;
    use crate::vehicle::resolve;
    use std::collections::BTreeMap;

    /// A free body with roll, pitch and yaw (and heave), inertia with products.
    const SPEC: &str = r#"
name = "free"
speed = "Vx"
[[parameters]]
name = "Vx"
value = 10
[[parameters]]
name = "k"
value = 1000
[[bodies]]
name = "b"
mass = "2"
inertia = { x = "3", y = "5", z = "7", xz = "0.5", xy = "0.25" }
[[coordinates]]
name = "z"
body = "b"
motion = "translation"
axis = "z"
input = "z_r"
[[coordinates]]
name = "th"
body = "b"
motion = "rotation"
axis = "x"
input = "th_r"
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
name = "t"
body = "b"
pair = "t"
contact = { z = -1 }
radial_direction = { z = 1 }
slip_direction = { y = 1 }
stiffness = "k"
damping = "0"
preload = "0"
cornering = { kind = "constant", value = "1" }
"#;

    fn vehicle() -> Vehicle {
        resolve(&model_spec::load_str("free.toml", SPEC).unwrap()).unwrap()
    }

    type M3 = [[f64; 3]; 3];

    fn mul(a: &M3, b: &M3) -> M3 {
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
    }

    /// `Rz(psi) Ry(phi) Rx(theta)`, written out by hand.
    fn rotation(th: f64, ph: f64, ps: f64) -> M3 {
        let rx = [
            [1.0, 0.0, 0.0],
            [0.0, th.cos(), -th.sin()],
            [0.0, th.sin(), th.cos()],
        ];
        let ry = [
            [ph.cos(), 0.0, ph.sin()],
            [0.0, 1.0, 0.0],
            [-ph.sin(), 0.0, ph.cos()],
        ];
        let rz = [
            [ps.cos(), -ps.sin(), 0.0],
            [ps.sin(), ps.cos(), 0.0],
            [0.0, 0.0, 1.0],
        ];
        mul(&rz, &mul(&ry, &rx))
    }

    fn env<'a>(values: &'a BTreeMap<&'static str, f64>) -> impl Fn(&str) -> Option<f64> + 'a {
        move |n| values.get(n).copied()
    }

    #[test]
    fn rotation_and_angular_velocity_match_the_convention() {
        let mut v = vehicle();
        let m = body_motion(&mut v, 0);
        let (th, ph, ps) = (0.3, -0.2, 0.5);
        let (thd, phd, psd) = (0.7, -1.1, 0.4);
        let values: BTreeMap<&str, f64> = [
            ("th", th),
            ("ph", ph),
            ("ps", ps),
            ("thdot", thd),
            ("phdot", phd),
            ("psdot", psd),
            ("z", 0.0),
            ("zdot", 0.0),
        ]
        .into();
        let e = env(&values);
        let r = rotation(th, ph, ps);
        for i in 0..3 {
            for j in 0..3 {
                let got = v.ctx.eval(m.rotation[i][j], &e).unwrap();
                assert!(
                    (got - r[i][j]).abs() < 1e-14,
                    "R[{i}][{j}] = {got}, want {}",
                    r[i][j]
                );
            }
        }
        // [omega]x = R' R^T, R' by a central difference along the rates.
        let h = 1e-6;
        let rp = rotation(th + h * thd, ph + h * phd, ps + h * psd);
        let rm = rotation(th - h * thd, ph - h * phd, ps - h * psd);
        let rdot: M3 =
            std::array::from_fn(|i| std::array::from_fn(|j| (rp[i][j] - rm[i][j]) / (2.0 * h)));
        let rt: M3 = std::array::from_fn(|i| std::array::from_fn(|j| r[j][i]));
        let w = mul(&rdot, &rt);
        let expected = [w[2][1], w[0][2], w[1][0]];
        let omega: Vec<f64> = m
            .omega
            .iter()
            .map(|&c| v.ctx.eval(c, &e).unwrap())
            .collect();
        for k in 0..3 {
            assert!(
                (omega[k] - expected[k]).abs() < 1e-8,
                "omega = {omega:?}, want {expected:?}"
            );
        }
        // The body-frame angular velocity is R^T omega.
        let body: Vec<f64> = m
            .omega_body
            .iter()
            .map(|&c| v.ctx.eval(c, &e).unwrap())
            .collect();
        for i in 0..3 {
            let want: f64 = (0..3).map(|k| r[k][i] * omega[k]).sum();
            assert!((body[i] - want).abs() < 1e-12, "omega_b = {body:?}");
        }
    }

    #[test]
    fn mass_matrix_is_the_inertia_tensor_at_equilibrium_and_h_vanishes_at_rest() {
        let mut v = vehicle();
        let motions = vec![body_motion(&mut v, 0)];
        let t = kinetic_energy(&mut v, &motions);
        let (mass, h) = lagrange(&mut v, t);
        let zero = |_: &str| Some(0.0);
        // Coordinates (z, th, ph, ps): mass 2, then the tensor [[3, .25, .5], [.25, 5, 0], [.5, 0, 7]].
        let want = [
            [2.0, 0.0, 0.0, 0.0],
            [0.0, 3.0, 0.25, 0.5],
            [0.0, 0.25, 5.0, 0.0],
            [0.0, 0.5, 0.0, 7.0],
        ];
        for i in 0..4 {
            for j in 0..4 {
                assert_eq!(
                    v.ctx.eval(mass[i][j], &zero).unwrap(),
                    want[i][j],
                    "M[{i}][{j}]"
                );
            }
            assert_eq!(v.ctx.eval(h[i], &zero).unwrap(), 0.0);
        }
        // A spinning body at zero angles, roll rate p = 1 and yaw rate r = 2:
        // from Euler's equations, with w_b = E(q) qdot,
        // h = E^T (I E' qdot + w_b x I w_b). At q = 0, E = 1 and
        // E' qdot = (-phidot psidot, thetadot psidot, -thetadot phidot) = (0, 2, 0),
        // so I E' qdot = (0.5, 10, 0); I w_b = (3 + 1, 0.25, 0.5 + 14) =
        // (4, 0.25, 14.5) and w_b x I w_b = (-0.5, 8 - 14.5, 0.25):
        // h = (0, 3.5, 0.25) for (roll, pitch, yaw).
        let values: BTreeMap<&str, f64> = [("thdot", 1.0), ("psdot", 2.0)].into();
        let e = |n: &str| values.get(n).copied().or(Some(0.0));
        let got: Vec<f64> = h[1..].iter().map(|&k| v.ctx.eval(k, &e).unwrap()).collect();
        let want = [0.0, 3.5, 0.25];
        for k in 0..3 {
            assert!(
                (got[k] - want[k]).abs() < 1e-12,
                "h = {got:?}, want {want:?}"
            );
        }
    }

    #[test]
    fn block_solve_inverts_a_coupled_three_by_three_block() {
        let mut ctx = Context::new();
        let [a, b, c, d] = ["a", "b", "c", "d"].map(|n| ctx.symbol(n));
        let zero = ctx.zero();
        let two = ctx.num(2.0);
        // [[a, b, 0, 0], [b, c, d, 0], [0, d, 2, 0], [0, 0, 0, a]]: one 3 x 3 block and a 1 x 1.
        let m = vec![
            vec![a, b, zero, zero],
            vec![b, c, d, zero],
            vec![zero, d, two, zero],
            vec![zero, zero, zero, a],
        ];
        let rhs: Vec<ExprId> = [1.0, -2.0, 0.5, 3.0].iter().map(|&x| ctx.num(x)).collect();
        let x = solve(&mut ctx, &m, &[rhs], &[]).unwrap();
        let values: BTreeMap<&str, f64> = [("a", 4.0), ("b", 1.0), ("c", 3.0), ("d", -0.5)].into();
        let e = env(&values);
        let xs: Vec<f64> = x[0].iter().map(|&k| ctx.eval(k, &e).unwrap()).collect();
        let mv = [
            [4.0, 1.0, 0.0, 0.0],
            [1.0, 3.0, -0.5, 0.0],
            [0.0, -0.5, 2.0, 0.0],
            [0.0, 0.0, 0.0, 4.0],
        ];
        let b_want = [1.0, -2.0, 0.5, 3.0];
        for i in 0..4 {
            let got: f64 = (0..4).map(|j| mv[i][j] * xs[j]).sum();
            assert!((got - b_want[i]).abs() < 1e-12, "row {i}: {got}");
        }
        let four = vec![vec![a; 4]; 4];
        let b0 = vec![vec![a; 4]];
        assert_eq!(solve(&mut ctx, &four, &b0, &[]), Err(4));
    }

    /// The Newton-Euler form gives the accelerations of solving Lagrange's
    /// `M qddot = Q - h` (a body with products of inertia, at states far
    /// from equilibrium, with generalised forces of every sign): both forms
    /// evaluated at the same numbers agree to rounding.
    #[test]
    fn euler_form_equals_the_lagrange_solve() {
        let mut v = vehicle();
        let motions = vec![body_motion(&mut v, 0)];
        let t = kinetic_energy(&mut v, &motions);
        let (mass, h) = lagrange(&mut v, t);
        let coordinates = v.coordinates.clone();
        let forces: Vec<ExprId> = ["Qz", "Qth", "Qph", "Qps"]
            .iter()
            .map(|n| v.ctx.symbol(n))
            .collect();
        let rhs: Vec<ExprId> = (0..4).map(|i| v.ctx.sub(forces[i], h[i])).collect();
        let solved = solve(&mut v.ctx, &mass, &[rhs], &[]).unwrap();
        let angles = [1, 2, 3].map(|i| (coordinates[i].q, coordinates[i].qdot));
        let inertia = v.bodies[0].inertia;
        let euler = euler_accelerations(
            &mut v.ctx,
            &motions[0],
            &inertia,
            angles,
            [forces[1], forces[2], forces[3]],
        );
        for (k, state) in [
            [0.3, -0.2, 0.5, 0.7, -1.1, 0.4, 2.0, -3.0, 5.0],
            [-1.2, 1.1, 2.9, -2.5, 0.3, 1.7, -40.0, 7.5, 0.0],
            [0.0, 0.0, 0.0, 3.0, 2.0, -1.0, 1.0, 1.0, 1.0],
        ]
        .iter()
        .enumerate()
        {
            let values: BTreeMap<&str, f64> = [
                ("th", state[0]),
                ("ph", state[1]),
                ("ps", state[2]),
                ("thdot", state[3]),
                ("phdot", state[4]),
                ("psdot", state[5]),
                ("Qth", state[6]),
                ("Qph", state[7]),
                ("Qps", state[8]),
                ("z", 0.0),
                ("zdot", 0.0),
                ("Qz", 0.0),
            ]
            .into();
            let e = env(&values);
            for r in 0..3 {
                let lagrange = v.ctx.eval(solved[0][r + 1], &e).unwrap();
                let newton_euler = v.ctx.eval(euler[r], &e).unwrap();
                assert!(
                    (lagrange - newton_euler).abs() <= 1e-12 * lagrange.abs().max(1.0),
                    "state {k}, angle {r}: Lagrange {lagrange}, Newton-Euler {newton_euler}"
                );
            }
        }
    }
}
