//! Linearisation consistency: the Jacobian of model 4 at equilibrium equals
//! model 1's state matrix `A(Vx)` (MODEL.md section 6, paper eq. 9).

// Test helpers outside #[test] functions may unwrap: a failure is a test failure.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use model_spec::embedded_spec;

fn state_matrix(m: &generator::derive::NumericMatrices) -> [[f64; 6]; 6] {
    // A = [[-M^-1 Cbar, -M^-1 K], [I, 0]]; M is diagonal for these specs.
    let mut a = [[0.0; 6]; 6];
    for i in 0..3 {
        let inv = 1.0 / m.mass[i][i];
        for j in 0..3 {
            a[i][j] = -inv * m.total_damping[i][j];
            a[i][3 + j] = -inv * m.stiffness[i][j];
        }
        a[3 + i][i] = 1.0;
    }
    a
}

fn check(name: &str) {
    for speed in [4.0, 12.0, 30.0] {
        let mut spec = embedded_spec(name).expect("embedded").expect("loads");
        spec.set_parameter("Vx", speed).expect("Vx is a parameter");
        let mut d = generator::derive(&spec).expect("derives");
        let expected = state_matrix(&d.linear_matrices_at(None).expect("evaluates"));
        let values = d.values().expect("evaluates");
        let model4_rhs = d.model(4).expect("model 4").rhs.clone();
        let state: Vec<_> = d
            .vehicle
            .coordinates
            .iter()
            .map(|c| c.qdot)
            .chain(d.vehicle.coordinates.iter().map(|c| c.q))
            .collect();
        let ctx = &mut d.vehicle.ctx;
        for i in 0..6 {
            for j in 0..6 {
                let derivative = ctx.diff(model4_rhs[i], state[j]);
                // At equilibrium every state and input symbol is zero.
                let got = ctx
                    .eval(derivative, &|n| values.get(n).copied().or(Some(0.0)))
                    .expect("evaluates at equilibrium");
                let want = expected[i][j];
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "{name} at {speed} m/s: dXdot[{i}]/dX[{j}] of model 4 is {got}, A has {want}"
                );
            }
        }
    }
}

#[test]
fn model_4_linearises_to_model_1_paper_kinematics() {
    check("paper");
}

#[test]
fn model_4_linearises_to_model_1_rigid_kinematics() {
    check("paper_rigid");
}
