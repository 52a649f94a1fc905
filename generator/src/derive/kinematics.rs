//! Rigid-body kinematics of a contact point: how a point of the body at arm
//! `r` from the CoM moves with each generalised coordinate.

use crate::symbolic::{Context, ExprId};
use crate::vehicle::{axis_index, CoordinateSymbols};
use model_spec::Motion;
use std::collections::BTreeMap;

pub(crate) type Vec3 = [ExprId; 3];

pub(crate) fn dot(ctx: &mut Context, a: &Vec3, b: &Vec3) -> ExprId {
    let terms: Vec<ExprId> = (0..3).map(|i| ctx.mul(a[i], b[i])).collect();
    ctx.sum(&terms)
}

pub(crate) fn cross(ctx: &mut Context, a: &Vec3, b: &Vec3) -> Vec3 {
    let mut out = [ctx.zero(); 3];
    for (i, slot) in out.iter_mut().enumerate() {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let p = ctx.mul(a[j], b[k]);
        let m = ctx.mul(a[k], b[j]);
        *slot = ctx.sub(p, m);
    }
    out
}

fn unit(ctx: &mut Context, axis: usize) -> Vec3 {
    let mut out = [ctx.zero(); 3];
    out[axis] = ctx.one();
    out
}

/// Velocity of a body point per unit rate of coordinate `c`: the unit vector of
/// a translation, or `e x r` for a rotation about `e` (small-angle rotation
/// about the CoM, exact for the planar roll of the paper).
pub(crate) fn jacobian_column(ctx: &mut Context, c: &CoordinateSymbols, r: &Vec3) -> Vec3 {
    let e = unit(ctx, axis_index(c.axis));
    match c.motion {
        Motion::Translation => e,
        Motion::Rotation => cross(ctx, &e, r),
    }
}

/// The axis `d omega / d qdot_c` of rotation coordinate `c` (guideway frame):
/// the angular velocity per unit rate of that angle.
pub(crate) fn rotation_axis(ctx: &mut Context, c: &CoordinateSymbols, omega: &Vec3) -> Vec3 {
    omega.map(|w| ctx.diff(w, c.qdot))
}

/// Velocity of the body point at `r` per unit rate of coordinate `c` of its
/// body, with the body's exact angular velocity `omega`: the unit vector of a
/// translation, `(d omega / d qdot_c) x r` for a rotation.
pub(crate) fn partial_velocity(
    ctx: &mut Context,
    c: &CoordinateSymbols,
    omega: &Vec3,
    r: &Vec3,
) -> Vec3 {
    match c.motion {
        Motion::Translation => unit(ctx, axis_index(c.axis)),
        Motion::Rotation => {
            let axis = rotation_axis(ctx, c, omega);
            cross(ctx, &axis, r)
        }
    }
}

/// The geometric radial compression due to the body's motion: minus the
/// displacement of the body point at the equilibrium arm `r0` along the
/// radial direction `n`. Linear by construction. (The guideway's own motion
/// is added by the caller, as the tyre's input `w_<tyre>`.)
pub(crate) fn geometric_compression(
    ctx: &mut Context,
    coordinates: &[CoordinateSymbols],
    r0: &Vec3,
    n: &Vec3,
) -> ExprId {
    let mut terms = Vec::new();
    for c in coordinates {
        let column = jacobian_column(ctx, c, r0);
        let along = dot(ctx, n, &column);
        let term = ctx.mul(along, c.q);
        terms.push(ctx.neg(term));
    }
    ctx.sum(&terms)
}

/// The substitution that puts the body at rest at equilibrium (`q = qdot = 0`)
/// and the guideway `inputs` (the tyres' `w` and `wdot`) undeviated too.
pub(crate) fn equilibrium_map(
    ctx: &mut Context,
    coordinates: &[CoordinateSymbols],
    inputs: &[ExprId],
) -> BTreeMap<ExprId, ExprId> {
    let zero = ctx.zero();
    let mut map = BTreeMap::new();
    for c in coordinates {
        map.insert(c.q, zero);
        map.insert(c.qdot, zero);
    }
    for &w in inputs {
        map.insert(w, zero);
    }
    map
}
