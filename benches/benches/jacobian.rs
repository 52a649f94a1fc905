//! The exact state Jacobian of the full vehicle's model 4 (issue 23, the
//! tape of `generator::jacobian`) against its right-hand side in the same
//! run: the checked-in generated right-hand side and the tape's. The issue's
//! target: the Jacobian in at most 5x the right-hand side's time.

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use divan::black_box;
use generator::jacobian::{JacobianScratch, StateJacobian};
use runtime::Model;

fn main() {
    divan::main();
}

struct Setup {
    jacobian: StateJacobian,
    scratch: std::cell::RefCell<JacobianScratch>,
    tape: runtime::TapeModel,
    params: Vec<f64>,
    x: Vec<f64>,
    x_r: Vec<f64>,
}

fn setup() -> Setup {
    let spec = model_spec::embedded_spec("full_vehicle").unwrap().unwrap();
    let d = generator::derive(&spec).unwrap();
    let jacobian = StateJacobian::new(&d, 4).unwrap();
    let scratch = std::cell::RefCell::new(jacobian.scratch());
    let tape = generator::tape::tape_model(&d, 4).unwrap();
    let params = d.vehicle.parameters.iter().map(|p| p.value).collect();
    let n = d.vehicle.coordinates.len();
    let x = (0..2 * n)
        .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 } * if k < n { 0.01 } else { 1e-3 })
        .collect();
    let x_r = (0..2 * d.vehicle.tyres.len())
        .map(|k| 1e-3 * (k % 3) as f64)
        .collect();
    Setup {
        jacobian,
        scratch,
        tape,
        params,
        x,
        x_r,
    }
}

#[divan::bench]
fn model4_jacobian_tape(bencher: divan::Bencher) {
    let s = setup();
    bencher.bench_local(|| {
        let mut scratch = s.scratch.borrow_mut();
        let values =
            s.jacobian
                .eval_into(black_box(&s.params), black_box(&s.x), &s.x_r, &mut scratch);
        black_box(values[0])
    });
}

#[divan::bench]
fn model4_rhs_tape(bencher: divan::Bencher) {
    let s = setup();
    let mut out = vec![0.0; s.x.len()];
    bencher.bench_local(|| {
        s.tape.rhs(0.0, black_box(&s.x), &s.x_r, &mut out);
        black_box(out[0])
    });
}

#[divan::bench]
fn model4_rhs_generated(bencher: divan::Bencher) {
    use generated::full_vehicle::{Model4, Params};
    let s = setup();
    let model = Model4::new(Params::default()).unwrap();
    let x: [f64; 30] = s.x.clone().try_into().unwrap();
    let x_r: [f64; 40] = s.x_r.clone().try_into().unwrap();
    bencher.bench_local(|| {
        let out = model.rhs(0.0, black_box(&x), &x_r);
        black_box(out[0])
    });
}
