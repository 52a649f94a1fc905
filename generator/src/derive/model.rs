//! The equations of one tyre model: tyre quantities, generalised forces and
//! the first-order right-hand side `Xdot = f(X, x_r)`.

use super::kinematics::{self, Vec3};
use super::{cornering_law, KinematicsMethod, ModelKind, StiffnessMethod};
use crate::symbolic::{ExprId, Func};
use crate::vehicle::{axis_index, Vehicle};
use model_spec::{ContactModel, Motion};
use std::collections::BTreeMap;

/// What the model computes at one tyre, as expressions of the state, the
/// forced inputs and the parameters (definitions appear as their symbols).
#[derive(Debug, Clone)]
pub struct TyreQuantities {
    /// Radial compression `dS` (positive = more load): the compression due
    /// to the body's motion plus the tyre's guideway input `w_<tyre>`.
    pub compression: ExprId,
    /// Its rate `d(dS)/dt = sum_i d(dS)/dq_i qdot_i + wdot_<tyre>`: the
    /// radial damper sees the guideway's rate too.
    pub compression_rate: ExprId,
    /// Radial force, eq. (1) (clamped at zero for a unilateral contact).
    pub radial_force: ExprId,
    /// Lateral slip velocity along the slip direction.
    pub slip_velocity: ExprId,
    /// Cornering stiffness.
    pub cornering_stiffness: ExprId,
    /// Slip force `F_s = -k_s V_s / |Vx|`.
    pub lateral_force: ExprId,
    /// The radial force in the symbols `dS_<tyre>`, `dSdot_<tyre>` (eq. 1).
    pub radial_force_law: ExprId,
    /// The cornering stiffness as a law of the symbol `F_r_<tyre>`, for reading.
    pub cornering_stiffness_law: ExprId,
    /// The slip force in the symbols `k_s_<tyre>`, `V_s_<tyre>`, for reading.
    pub lateral_force_law: ExprId,
    /// Slip-force moment arm per coordinate: `t . dv/dqdot_i` at the arm used.
    pub slip_arms: Vec<ExprId>,
    /// `d(dS)/dq_i` per coordinate.
    pub compression_gradient: Vec<ExprId>,
    /// The symbols that name this tyre's stages in the laws above.
    pub symbols: StageSymbols,
}

/// The symbols naming one tyre's quantities in the readable laws and in the
/// staged code: `dS_<tyre>`, `dSdot_<tyre>`, `F_r_<tyre>`, `V_s_<tyre>`,
/// `k_s_<tyre>`, `F_s_<tyre>` (the prefixes of
/// [`crate::derive::TYRE_SYMBOL_PREFIXES`], which specs may not use).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StageSymbols {
    pub compression: ExprId,
    pub compression_rate: ExprId,
    pub radial_force: ExprId,
    pub slip_velocity: ExprId,
    pub cornering_stiffness: ExprId,
    pub slip_force: ExprId,
}

impl StageSymbols {
    fn new(ctx: &mut crate::symbolic::Context, tyre: &str) -> Self {
        let mut named = |prefix: &str| ctx.symbol(&format!("{prefix}{tyre}"));
        StageSymbols {
            compression: named("dS_"),
            compression_rate: named("dSdot_"),
            radial_force: named("F_r_"),
            slip_velocity: named("V_s_"),
            cornering_stiffness: named("k_s_"),
            slip_force: named("F_s_"),
        }
    }

    /// Each symbol with the tyre quantity it names, in stage order.
    pub fn bindings(&self, q: &TyreQuantities) -> [(ExprId, ExprId); 6] {
        [
            (self.compression, q.compression),
            (self.compression_rate, q.compression_rate),
            (self.radial_force, q.radial_force),
            (self.slip_velocity, q.slip_velocity),
            (self.cornering_stiffness, q.cornering_stiffness),
            (self.slip_force, q.lateral_force),
        ]
    }
}

/// The equations of motion of one model.
#[derive(Debug, Clone)]
pub struct ModelEquations {
    pub kind: ModelKind,
    pub tyres: Vec<TyreQuantities>,
    /// Placeholder symbols `F_r_<tyre>` and `F_s_<tyre>` used by the
    /// readable forms of the generalised forces.
    pub radial_force_symbols: Vec<ExprId>,
    pub lateral_force_symbols: Vec<ExprId>,
    /// Generalised radial forces per coordinate, in terms of `F_r_<tyre>`.
    pub radial_generalised_force: Vec<ExprId>,
    /// Generalised slip forces per coordinate, in terms of `F_s_<tyre>`.
    pub slip_generalised_force: Vec<ExprId>,
    /// Generalised gravity force per coordinate.
    pub gravity_generalised_force: Vec<ExprId>,
    /// The same three, with the tyre forces substituted: functions of the state.
    pub radial_q: Vec<ExprId>,
    pub slip_q: Vec<ExprId>,
    /// Total generalised force per coordinate.
    pub generalised_force: Vec<ExprId>,
    /// `Xdot = (qddot, qdot)`.
    pub rhs: Vec<ExprId>,
    /// The same right-hand side in the tyre stage symbols (`F_r_<tyre>`,
    /// `F_s_<tyre>`): what staged code computes after the tyre stages.
    pub rhs_law: Vec<ExprId>,
}

pub(crate) fn derive_model(
    vehicle: &mut Vehicle,
    kind: ModelKind,
    preload_stiffness: &[ExprId],
) -> ModelEquations {
    let coordinates = vehicle.coordinates.clone();
    let tyres_in = vehicle.tyres.clone();
    let at_rest = kinematics::equilibrium_map(&mut vehicle.ctx, &coordinates, &[]);
    let speed = vehicle.speed;
    let zero = vehicle.ctx.zero();

    let mut tyres = Vec::new();
    let mut radial_force_symbols = Vec::new();
    let mut lateral_force_symbols = Vec::new();
    for (index, t) in tyres_in.iter().enumerate() {
        let ctx = &mut vehicle.ctx;
        let r: Vec3 = t.contact;
        let r0: Vec3 = r.map(|c| ctx.substitute(c, &at_rest));
        let body_compression = match t.compression {
            Some(c) => c,
            None => kinematics::geometric_compression(ctx, &coordinates, &r0, &t.radial_direction),
        };
        // The guideway surface under the tyre moves by `w` along the radial
        // direction into the body: it compresses the tyre by `w`.
        let compression = ctx.add(body_compression, t.guideway);
        let compression_gradient: Vec<ExprId> = coordinates
            .iter()
            .map(|c| ctx.diff(compression, c.q))
            .collect();
        let rate_terms: Vec<ExprId> = coordinates
            .iter()
            .zip(&compression_gradient)
            .map(|(c, &g)| ctx.mul(g, c.qdot))
            .chain(std::iter::once(t.guideway_rate))
            .collect();
        let compression_rate = ctx.sum(&rate_terms);

        // Each tyre law is written once, in the stage symbols of the tyre
        // (`dS_<tyre>`, `F_r_<tyre>`, ...); its state form substitutes the
        // earlier stages into it.
        let symbols = StageSymbols::new(ctx, &t.name);
        let spring_law = ctx.mul(t.stiffness, symbols.compression);
        let damper_law = ctx.mul(t.damping, symbols.compression_rate);
        let elastic_law = ctx.sum(&[t.preload, spring_law, damper_law]);
        let radial_force_law = match t.contact_model {
            ContactModel::Bilateral => elastic_law,
            ContactModel::Unilateral => ctx.func(Func::Ramp, elastic_law),
        };
        let compression_stage: BTreeMap<ExprId, ExprId> = [
            (symbols.compression, compression),
            (symbols.compression_rate, compression_rate),
        ]
        .into();
        let radial_force = ctx.substitute(radial_force_law, &compression_stage);

        let complete_slip = match t.given_slip_velocity {
            Some(v) => v,
            None => kinematics::rigid_slip_velocity(ctx, &coordinates, &r, &t.slip_direction),
        };
        let (slip_velocity, arm) = match kind.kinematics {
            KinematicsMethod::Complete => (complete_slip, r),
            KinematicsMethod::Linear => {
                let point: Vec<(ExprId, ExprId)> = coordinates
                    .iter()
                    .flat_map(|c| [(c.q, zero), (c.qdot, zero)])
                    .collect();
                (ctx.taylor1(complete_slip, &point), r0)
            }
        };
        let slip_arms: Vec<ExprId> = coordinates
            .iter()
            .map(|c| {
                let column = kinematics::jacobian_column(ctx, c, &arm);
                kinematics::dot(ctx, &t.slip_direction, &column)
            })
            .collect();

        let mut cornering_stiffness_law = match kind.stiffness {
            StiffnessMethod::Linear => preload_stiffness[index],
            StiffnessMethod::Complete => cornering_law(vehicle, t.law, symbols.radial_force),
        };
        let ctx = &mut vehicle.ctx;
        if t.contact_model == ContactModel::Unilateral {
            // Airborne tyres carry no slip force: k_s = 0 while F_r <= 0.
            let contact = ctx.func(Func::Heaviside, symbols.radial_force);
            cornering_stiffness_law = ctx.mul(cornering_stiffness_law, contact);
        }
        let radial_stage: BTreeMap<ExprId, ExprId> = [(symbols.radial_force, radial_force)].into();
        let cornering_stiffness = ctx.substitute(cornering_stiffness_law, &radial_stage);

        let speed_abs = ctx.func(Func::Abs, speed);
        let minus_one = ctx.num(-1.0);
        let law_numerator = ctx.product(&[
            minus_one,
            symbols.cornering_stiffness,
            symbols.slip_velocity,
        ]);
        let lateral_force_law = ctx.div(law_numerator, speed_abs);
        let slip_stage: BTreeMap<ExprId, ExprId> = [
            (symbols.cornering_stiffness, cornering_stiffness),
            (symbols.slip_velocity, slip_velocity),
        ]
        .into();
        let lateral_force = ctx.substitute(lateral_force_law, &slip_stage);
        let radial_symbol = symbols.radial_force;
        radial_force_symbols.push(radial_symbol);
        lateral_force_symbols.push(symbols.slip_force);
        tyres.push(TyreQuantities {
            symbols,
            compression,
            compression_rate,
            radial_force,
            slip_velocity,
            cornering_stiffness,
            lateral_force,
            radial_force_law,
            cornering_stiffness_law,
            lateral_force_law,
            slip_arms,
            compression_gradient,
        });
    }

    let ctx = &mut vehicle.ctx;
    let n = coordinates.len();
    let mut radial_generalised_force = Vec::with_capacity(n);
    let mut slip_generalised_force = Vec::with_capacity(n);
    let mut gravity_generalised_force = Vec::with_capacity(n);
    for (i, c) in coordinates.iter().enumerate() {
        // Virtual work of the radial forces: Q_i = -F_r d(dS)/dq_i.
        let radial: Vec<ExprId> = tyres
            .iter()
            .zip(&radial_force_symbols)
            .map(|(q, &f)| {
                let w = ctx.mul(f, q.compression_gradient[i]);
                ctx.neg(w)
            })
            .collect();
        radial_generalised_force.push(ctx.sum(&radial));
        let slip: Vec<ExprId> = tyres
            .iter()
            .zip(&lateral_force_symbols)
            .map(|(q, &f)| ctx.mul(f, q.slip_arms[i]))
            .collect();
        slip_generalised_force.push(ctx.sum(&slip));
        gravity_generalised_force.push(match c.motion {
            Motion::Translation => vehicle.gravity[axis_index(c.axis)],
            // Gravity acts at the CoM: no moment about it.
            Motion::Rotation => ctx.zero(),
        });
    }

    let mut forces: BTreeMap<ExprId, ExprId> = BTreeMap::new();
    for (k, q) in tyres.iter().enumerate() {
        forces.insert(radial_force_symbols[k], q.radial_force);
        forces.insert(lateral_force_symbols[k], q.lateral_force);
    }
    let radial_q: Vec<ExprId> = radial_generalised_force
        .iter()
        .map(|&e| ctx.substitute(e, &forces))
        .collect();
    let slip_q: Vec<ExprId> = slip_generalised_force
        .iter()
        .map(|&e| ctx.substitute(e, &forces))
        .collect();
    let generalised_force: Vec<ExprId> = (0..n)
        .map(|i| ctx.sum(&[radial_q[i], slip_q[i], gravity_generalised_force[i]]))
        .collect();
    let mut rhs: Vec<ExprId> = coordinates
        .iter()
        .zip(&generalised_force)
        .map(|(c, &q)| ctx.div(q, c.inertia))
        .collect();
    rhs.extend(coordinates.iter().map(|c| c.qdot));
    let mut rhs_law: Vec<ExprId> = coordinates
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let q = ctx.sum(&[
                radial_generalised_force[i],
                slip_generalised_force[i],
                gravity_generalised_force[i],
            ]);
            ctx.div(q, c.inertia)
        })
        .collect();
    rhs_law.extend(coordinates.iter().map(|c| c.qdot));

    ModelEquations {
        kind,
        tyres,
        radial_force_symbols,
        lateral_force_symbols,
        radial_generalised_force,
        slip_generalised_force,
        gravity_generalised_force,
        radial_q,
        slip_q,
        generalised_force,
        rhs,
        rhs_law,
    }
}
