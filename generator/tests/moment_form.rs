//! The slip forces of a body that turns about two or more axes enter its
//! generalised forces through one moment sum, `Q_i = dw/dqdot_i . sum_t F_s
//! (r x t)`, and its slip velocity is written `t . u' + w . (r x t) + Vx t_x`
//! (docs/spec.md section 9). Both must equal the partial-velocity forms they
//! replace, `Q_i = sum_t F_s t . (dw/dqdot_i x r)` and `V_s = sum_i
//! arm_i qdot_i + Vx t_x`, at any state: checked on the full vehicle's
//! complete-kinematics models at random states far from equilibrium and
//! random slip forces. The force elements' rates and generalised forces,
//! written through the attachment points' velocities and the forces'
//! moments, must equal the derivatives of their deflections,
//! `ddelta/dt = sum_i ddelta/dq_i qdot_i` and `Q_i = -F_resisting ddelta/dq_i`,
//! in every exact model.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use generator::derive::Derivation;
use model_spec::ElementKind;
use std::collections::BTreeMap;

fn full_vehicle() -> Derivation {
    let text = model_spec::EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == "full_vehicle")
        .map(|(_, t)| *t)
        .expect("the full vehicle is embedded");
    let spec = model_spec::load_str("full_vehicle.toml", text).expect("the spec loads");
    generator::derive(&spec).expect("the full vehicle derives")
}

/// A deterministic pseudo-random number in [-1, 1).
fn next(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn moment_sums_equal_the_partial_velocity_forms_at_random_states() {
    let d = full_vehicle();
    let ctx = &d.vehicle.ctx;
    let base = d.values().unwrap();
    let mut seed = 7;
    for number in [2u8, 4] {
        let m = d.model(number).unwrap();
        for _ in 0..20 {
            let mut values: BTreeMap<String, f64> = base.clone();
            for c in &d.vehicle.coordinates {
                // Angles up to 0.3 rad, displacements up to 0.3 m, rates up to 2.
                values.insert(c.name.clone(), 0.3 * next(&mut seed));
                values.insert(format!("{}dot", c.name), 2.0 * next(&mut seed));
            }
            for t in &d.vehicle.tyres {
                values.insert(format!("w_{}", t.name), 0.0);
                values.insert(format!("wdot_{}", t.name), 0.0);
            }
            for &f in &m.lateral_force_symbols {
                values.insert(ctx.display(f), 1e4 * next(&mut seed));
            }
            let env = |n: &str| values.get(n).copied();
            let eval = |e| ctx.eval(e, &env).unwrap();
            for (i, c) in d.vehicle.coordinates.iter().enumerate() {
                let got = eval(m.slip_generalised_force[i]);
                let want: f64 = m
                    .tyres
                    .iter()
                    .zip(&m.lateral_force_symbols)
                    .map(|(q, &f)| eval(f) * eval(q.slip_arms[i]))
                    .sum();
                assert!(
                    (got - want).abs() <= 1e-11 * (1.0 + want.abs()),
                    "model {number}, Q_{}: moment form {got}, partial velocities {want}",
                    c.name
                );
            }
            // V_s(q, qdot) - V_s(q, 0) = sum_i arm_i qdot_i.
            let at_rest_rates: BTreeMap<String, f64> = values
                .iter()
                .map(|(k, &v)| {
                    let is_rate = d
                        .vehicle
                        .coordinates
                        .iter()
                        .any(|c| *k == format!("{}dot", c.name));
                    (k.clone(), if is_rate { 0.0 } else { v })
                })
                .collect();
            let env0 = |n: &str| at_rest_rates.get(n).copied();
            for (t, q) in d.vehicle.tyres.iter().zip(&m.tyres) {
                let moving = eval(q.slip_velocity) - ctx.eval(q.slip_velocity, &env0).unwrap();
                let want: f64 = d
                    .vehicle
                    .coordinates
                    .iter()
                    .zip(&q.slip_arms)
                    .map(|(c, &arm)| eval(arm) * values[&format!("{}dot", c.name)])
                    .sum();
                assert!(
                    (moving - want).abs() <= 1e-12 * (1.0 + want.abs()),
                    "model {number}, tyre {}: slip velocity {moving}, partial velocities {want}",
                    t.name
                );
            }
        }
    }
}

#[test]
fn element_rates_and_moments_equal_the_derivatives_of_the_deflections() {
    let mut d = full_vehicle();
    let base = d.values().unwrap();
    let coordinates = d.vehicle.coordinates.clone();
    // Per element component, in the order of the models' element lists:
    // +1 when the force is the resisting force (spring-damper), -1 otherwise.
    let signs: Vec<f64> = d
        .vehicle
        .elements
        .iter()
        .flat_map(|e| {
            let s = if e.kind == ElementKind::SpringDamper {
                1.0
            } else {
                -1.0
            };
            std::iter::repeat_n(s, e.components.len())
        })
        .collect();
    let mut seed = 11;
    for number in [2u8, 3, 4] {
        let index = d
            .models
            .iter()
            .position(|m| m.kind.number == number)
            .unwrap();
        let elements = d.models[index].elements.clone();
        let element_q = d.models[index].element_q.clone();
        assert_eq!(elements.len(), signs.len());
        // ddelta/dq_i of every component, symbolically.
        let gradients: Vec<Vec<_>> = elements
            .iter()
            .map(|e| {
                coordinates
                    .iter()
                    .map(|c| d.vehicle.ctx.diff(e.deflection, c.q))
                    .collect()
            })
            .collect();
        let ctx = &d.vehicle.ctx;
        for _ in 0..20 {
            let mut values: BTreeMap<String, f64> = base.clone();
            for c in &coordinates {
                values.insert(c.name.clone(), 0.3 * next(&mut seed));
                values.insert(format!("{}dot", c.name), 2.0 * next(&mut seed));
            }
            for t in &d.vehicle.tyres {
                values.insert(format!("w_{}", t.name), 0.0);
                values.insert(format!("wdot_{}", t.name), 0.0);
            }
            let env = |n: &str| values.get(n).copied();
            let eval = |e| ctx.eval(e, &env).unwrap();
            for (e, g) in elements.iter().zip(&gradients) {
                let want: f64 = coordinates
                    .iter()
                    .zip(g)
                    .map(|(c, &gi)| eval(gi) * values[&format!("{}dot", c.name)])
                    .sum();
                let got = eval(e.rate);
                assert!(
                    (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                    "model {number}, {}: rate {got}, from the deflection {want}",
                    e.name
                );
            }
            for (i, c) in coordinates.iter().enumerate() {
                let want: f64 = elements
                    .iter()
                    .zip(&gradients)
                    .zip(&signs)
                    .map(|((e, g), s)| -(s * eval(e.force)) * eval(g[i]))
                    .sum();
                let got = eval(element_q[i]);
                assert!(
                    (got - want).abs() <= 1e-10 * (1.0 + want.abs()),
                    "model {number}, Q_{}_elements: {got}, from the deflections {want}",
                    c.name
                );
            }
        }
    }
}
