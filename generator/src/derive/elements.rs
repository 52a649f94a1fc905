//! Force elements (docs/spec.md section 9): the exact deflection of each
//! element from its bodies' motion, its force, and its generalised force by
//! virtual work, `Q_i = -F d(delta)/dq_i` with `F` the force resisting the
//! deflection.

use super::bodies::BodyMotion;
use super::kinematics::{dot, Vec3};
use crate::symbolic::{ExprId, Func};
use crate::vehicle::{axis_index, ElementComponent, ElementSymbols, Vehicle};
use model_spec::{Axis, ElementKind, Motion};
use std::collections::BTreeMap;

/// One force-carrying direction of an element, as expressions of the state.
#[derive(Debug, Clone)]
pub struct ElementQuantities {
    /// Output name: the element's, with `_<axis>` for a bushing.
    pub name: String,
    /// Deflection `delta` (shortening for a spring-damper, body 2 relative to
    /// body 1 for a bushing or torsion element).
    pub deflection: ExprId,
    /// `d(delta)/dt`.
    pub rate: ExprId,
    /// The force (moment) as the spec defines it for the kind: pushing the
    /// points apart for a spring-damper, on body 2 along the axis otherwise.
    pub force: ExprId,
    /// The generalised force per coordinate.
    pub generalised_force: Vec<ExprId>,
    /// For each moment-form body it acts on (docs/spec.md section 9): the
    /// body and the moment `r x f` about its CoM of the force `f` on it. A
    /// rotation's generalised force is `dw/dqdot_i` dotted with the sum of
    /// these over the elements (the model sums them once per body).
    pub moments: Vec<(usize, Vec3)>,
}

fn unit(vehicle: &mut Vehicle, axis: Axis) -> Vec3 {
    let ctx = &mut vehicle.ctx;
    let mut e = [ctx.zero(); 3];
    e[axis_index(axis)] = ctx.one();
    e
}

/// Displacement of the point `at` (vehicle frame) of body `b` (`None`: the
/// guideway, which does not move).
fn displacement(
    vehicle: &mut Vehicle,
    motions: &[BodyMotion],
    b: Option<usize>,
    at: &Vec3,
) -> Vec3 {
    match b {
        None => [vehicle.ctx.zero(); 3],
        Some(b) => {
            let arm = body_arm(vehicle, b, at);
            motions[b].point_displacement(&mut vehicle.ctx, &arm)
        }
    }
}

/// The arm of the point `at` (vehicle frame) from body `b`'s CoM, in the
/// body frame.
fn body_arm(vehicle: &mut Vehicle, b: usize, at: &Vec3) -> Vec3 {
    let p = vehicle.bodies[b].position;
    let ctx = &mut vehicle.ctx;
    std::array::from_fn(|k| ctx.sub(at[k], p[k]))
}

/// The vector from attachment 1 to attachment 2 now, `p2 - p1`.
fn span(vehicle: &mut Vehicle, motions: &[BodyMotion], e: &ElementSymbols) -> Vec3 {
    let d1 = displacement(vehicle, motions, e.body1, &e.at1);
    let d2 = displacement(vehicle, motions, e.body2, &e.at2);
    let ctx = &mut vehicle.ctx;
    std::array::from_fn(|k| {
        let rest = ctx.sub(e.at2[k], e.at1[k]);
        let moved = ctx.sub(d2[k], d1[k]);
        ctx.add(rest, moved)
    })
}

/// The exact deflections of one element, one per component.
fn deflections(vehicle: &mut Vehicle, motions: &[BodyMotion], e: &ElementSymbols) -> Vec<ExprId> {
    match e.kind {
        ElementKind::SpringDamper => {
            let now = span(vehicle, motions, e);
            let ctx = &mut vehicle.ctx;
            let rest: Vec3 = std::array::from_fn(|k| ctx.sub(e.at2[k], e.at1[k]));
            let l0 = dot(ctx, &rest, &rest);
            let l0 = ctx.func(Func::Sqrt, l0);
            let l = dot(ctx, &now, &now);
            let l = ctx.func(Func::Sqrt, l);
            vec![ctx.sub(l0, l)]
        }
        ElementKind::Bushing => {
            let d1 = displacement(vehicle, motions, e.body1, &e.at1);
            let d2 = displacement(vehicle, motions, e.body2, &e.at2);
            e.components
                .iter()
                .map(|c| {
                    let axis = c.axis.unwrap_or(Axis::X);
                    let a = unit(vehicle, axis);
                    let ctx = &mut vehicle.ctx;
                    let rel: Vec3 = std::array::from_fn(|k| ctx.sub(d2[k], d1[k]));
                    dot(ctx, &a, &rel)
                })
                .collect()
        }
        ElementKind::Torsion => {
            let axis = e.axis.unwrap_or(Axis::X);
            let angle = |vehicle: &Vehicle, b: Option<usize>| {
                b.and_then(|b| {
                    vehicle
                        .coordinates
                        .iter()
                        .find(|c| c.body == b && c.motion == Motion::Rotation && c.axis == axis)
                        .map(|c| c.q)
                })
            };
            let zero = vehicle.ctx.zero();
            let a1 = angle(vehicle, e.body1).unwrap_or(zero);
            let a2 = angle(vehicle, e.body2).unwrap_or(zero);
            vec![vehicle.ctx.sub(a2, a1)]
        }
    }
}

/// The arm `R a` (guideway frame) of the attachment `at` of body `b` from
/// its CoM.
fn turned_arm(vehicle: &mut Vehicle, motions: &[BodyMotion], b: usize, at: &Vec3) -> Vec3 {
    let arm = body_arm(vehicle, b, at);
    motions[b].rotated(&mut vehicle.ctx, &arm)
}

/// The gradient of a spring-damper's or bushing component's deflection with
/// respect to the positions of its two attachment points, `(d delta/d p1,
/// d delta/d p2)`: `-+ e_axis` for a bushing axis, `+- (p2 - p1)/|p2 - p1|` for
/// a spring-damper (its deflection is the shortening). `None` for a torsion
/// element, whose deflection is an angle.
fn point_gradients(
    vehicle: &mut Vehicle,
    motions: &[BodyMotion],
    e: &ElementSymbols,
    c: &ElementComponent,
) -> Option<(Vec3, Vec3)> {
    match e.kind {
        ElementKind::Torsion => None,
        ElementKind::Bushing => {
            let a = unit(vehicle, c.axis.unwrap_or(Axis::X));
            let ctx = &mut vehicle.ctx;
            Some((a.map(|x| ctx.neg(x)), a))
        }
        ElementKind::SpringDamper => {
            let now = span(vehicle, motions, e);
            let ctx = &mut vehicle.ctx;
            let l = dot(ctx, &now, &now);
            let l = ctx.func(Func::Sqrt, l);
            let along = now.map(|x| ctx.div(x, l));
            Some((along, along.map(|x| ctx.neg(x))))
        }
    }
}

/// Every element's quantities, exact (`linear = false`) or expanded to first
/// order about the equilibrium (model 1). On a moment-form body
/// (`moment_bodies`, exact models only) a spring-damper's or bushing's rate is
/// `sum_b d delta/d p_b . (u_b' + w_b x r_b)` and its generalised forces come
/// from the force `f_b = -F d delta/d p_b` at the arm `r_b`: `f_b . e_k` for a
/// translation, `dw/dqdot_i . (r_b x f_b)` for a rotation; the same
/// quantities as the derivatives of the deflection.
pub(crate) fn derive_elements(
    vehicle: &mut Vehicle,
    motions: &[BodyMotion],
    linear: bool,
    moment_bodies: &[bool],
) -> Vec<ElementQuantities> {
    let coordinates = vehicle.coordinates.clone();
    let elements = vehicle.elements.clone();
    let mut out = Vec::new();
    for e in &elements {
        let deltas = deflections(vehicle, motions, e);
        let moment_form = !linear
            && [e.body1, e.body2]
                .iter()
                .any(|b| b.is_some_and(|b| moment_bodies.get(b).copied().unwrap_or(false)));
        for (c, &delta) in e.components.iter().zip(&deltas) {
            // The attached bodies with the gradient of the deflection at their
            // attachment point and the point's arm, for the moment form.
            let attached: Vec<(usize, Vec3, Vec3)> = match moment_form
                .then(|| point_gradients(vehicle, motions, e, c))
                .flatten()
            {
                Some((g1, g2)) => [(e.body1, e.at1, g1), (e.body2, e.at2, g2)]
                    .into_iter()
                    .filter_map(|(b, at, g)| {
                        b.map(|b| (b, turned_arm(vehicle, motions, b, &at), g))
                    })
                    .collect(),
                None => Vec::new(),
            };
            let ctx = &mut vehicle.ctx;
            let zero = ctx.zero();
            // Differentiated by the coordinates it reads only (an element
            // of a train reads two bodies' coordinates); the others give
            // the derivative's zero without a traversal each.
            let reads = ctx.leaves_unless_undefined(delta);
            let gradient: Vec<ExprId> = coordinates
                .iter()
                .map(|q| match &reads {
                    Some(r) if !r.contains(&q.q) => zero,
                    _ => ctx.diff(delta, q.q),
                })
                .collect();
            let rate = if attached.is_empty() {
                // Zero terms drop out of the canonical sum: leave them out.
                let rate_terms: Vec<ExprId> = coordinates
                    .iter()
                    .zip(&gradient)
                    .filter(|&(_, &g)| g != zero)
                    .map(|(q, &g)| ctx.mul(g, q.qdot))
                    .collect();
                ctx.sum(&rate_terms)
            } else {
                let terms: Vec<ExprId> = attached
                    .iter()
                    .map(|(b, r, g)| {
                        let m = &motions[*b];
                        let turning = super::kinematics::cross(ctx, &m.omega, r);
                        let v: Vec3 = std::array::from_fn(|k| ctx.add(m.velocity[k], turning[k]));
                        dot(ctx, g, &v)
                    })
                    .collect();
                ctx.sum(&terms)
            };
            let elastic = match c.force {
                Some(f) => {
                    let map: BTreeMap<ExprId, ExprId> = [(vehicle.deflection, delta)].into();
                    ctx.substitute(f, &map)
                }
                None => ctx.mul(c.stiffness, delta),
            };
            // The force resisting the deflection; a bushing's or torsion
            // element's preload is the force on body 2, which resists with
            // the opposite sign.
            let preload = match e.kind {
                ElementKind::SpringDamper => c.preload,
                _ => ctx.neg(c.preload),
            };
            let damper = ctx.mul(c.damping, rate);
            let resisting = ctx.sum(&[preload, elastic, damper]);
            let w = ctx.mul(resisting, zero);
            let unmoved = ctx.neg(w);
            let mut generalised_force: Vec<ExprId> = gradient
                .iter()
                .map(|&g| {
                    if g == zero {
                        return unmoved;
                    }
                    let w = ctx.mul(resisting, g);
                    ctx.neg(w)
                })
                .collect();
            let mut moments = Vec::new();
            for (b, r, g) in &attached {
                let minus = ctx.neg(resisting);
                let f: Vec3 = g.map(|x| ctx.mul(minus, x));
                let moment = super::kinematics::cross(ctx, r, &f);
                for (i, q) in coordinates.iter().enumerate().filter(|(_, q)| q.body == *b) {
                    generalised_force[i] = match q.motion {
                        Motion::Translation => f[axis_index(q.axis)],
                        Motion::Rotation => {
                            let axis = super::kinematics::rotation_axis(ctx, q, &motions[*b].omega);
                            dot(ctx, &axis, &moment)
                        }
                    };
                }
                moments.push((*b, moment));
            }
            let (mut deflection, mut rate, mut resisting) = (delta, rate, resisting);
            if linear {
                let point: Vec<(ExprId, ExprId)> = coordinates
                    .iter()
                    .flat_map(|q| [(q.q, zero), (q.qdot, zero)])
                    .collect();
                // One expansion of all of them: they share the element's force.
                // Each distinct expression once (the coordinates the element
                // does not move all hold the same zero): an expansion is
                // a function of its expression alone.
                let mut all = generalised_force.clone();
                all.extend([deflection, rate, resisting]);
                let mut distinct: Vec<ExprId> = Vec::new();
                let mut slot: BTreeMap<ExprId, usize> = BTreeMap::new();
                for &e in &all {
                    slot.entry(e).or_insert_with(|| {
                        distinct.push(e);
                        distinct.len() - 1
                    });
                }
                let expanded = ctx.taylor1_many(&distinct, &point);
                let mut linear: Vec<ExprId> = all
                    .iter()
                    .map(|e| {
                        slot.get(e)
                            .and_then(|&k| expanded.get(k))
                            .copied()
                            .unwrap_or(*e)
                    })
                    .collect();
                resisting = linear.pop().unwrap_or(resisting);
                rate = linear.pop().unwrap_or(rate);
                deflection = linear.pop().unwrap_or(deflection);
                generalised_force = linear;
            }
            let force = match e.kind {
                ElementKind::SpringDamper => resisting,
                _ => ctx.neg(resisting),
            };
            let name = match c.axis {
                Some(a) => format!(
                    "{}_{}",
                    e.name,
                    match a {
                        Axis::X => "x",
                        Axis::Y => "y",
                        Axis::Z => "z",
                    }
                ),
                None => e.name.clone(),
            };
            out.push(ElementQuantities {
                name,
                deflection,
                rate,
                force,
                generalised_force,
                moments,
            });
        }
    }
    out
}
