//! A flat instruction tape: the symbolic DAG of a spec compiled once, so that
//! the command line can run a spec it has never seen without compiling Rust.

use crate::model::{Model, ModelDescription, TyreOutput};
use std::cell::RefCell;

/// One instruction. Operands name earlier slots: slot `i` holds the value of
/// instruction `i`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Op {
    Const(f64),
    /// Input slot `k` of the tape's input vector.
    Load(u32),
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    Powi(u32, i32),
    Powf(u32, u32),
    Sqrt(u32),
    Sin(u32),
    Cos(u32),
    Tan(u32),
    Asin(u32),
    Acos(u32),
    Atan(u32),
    Exp(u32),
    Ln(u32),
    Abs(u32),
    /// `max(x, 0)`.
    Ramp(u32),
    /// `1` for `x > 0`, else `0`.
    Heaviside(u32),
}

/// A compiled list of instructions with named output slots.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Tape {
    /// Length of the input vector that `Load` indexes.
    pub n_inputs: usize,
    pub ops: Vec<Op>,
    /// Slots whose values are the tape's outputs, in order.
    pub outputs: Vec<u32>,
}

impl Tape {
    /// Evaluates the tape. `scratch` must hold at least `ops.len()` values and
    /// `out` at least `outputs.len()`; no allocation happens here.
    pub fn eval(&self, inputs: &[f64], scratch: &mut [f64], out: &mut [f64]) {
        for (i, op) in self.ops.iter().enumerate() {
            let s = |k: u32| scratch[k as usize];
            let v = match *op {
                Op::Const(c) => c,
                Op::Load(k) => inputs[k as usize],
                Op::Add(a, b) => s(a) + s(b),
                Op::Sub(a, b) => s(a) - s(b),
                Op::Mul(a, b) => s(a) * s(b),
                Op::Div(a, b) => s(a) / s(b),
                Op::Neg(a) => -s(a),
                // Squares dominate; `powi` with a run-time exponent is a library call.
                Op::Powi(a, 2) => s(a) * s(a),
                Op::Powi(a, n) => s(a).powi(n),
                Op::Powf(a, b) => s(a).powf(s(b)),
                Op::Sqrt(a) => s(a).sqrt(),
                Op::Sin(a) => s(a).sin(),
                Op::Cos(a) => s(a).cos(),
                Op::Tan(a) => s(a).tan(),
                Op::Asin(a) => s(a).asin(),
                Op::Acos(a) => s(a).acos(),
                Op::Atan(a) => s(a).atan(),
                Op::Exp(a) => s(a).exp(),
                Op::Ln(a) => s(a).ln(),
                Op::Abs(a) => s(a).abs(),
                // Both propagate NaN, like the symbolic engine.
                Op::Ramp(a) => {
                    let x = s(a);
                    if x <= 0.0 {
                        0.0
                    } else {
                        x
                    }
                }
                Op::Heaviside(a) => {
                    let x = s(a);
                    if x > 0.0 {
                        1.0
                    } else if x <= 0.0 {
                        0.0
                    } else {
                        x
                    }
                }
            };
            scratch[i] = v;
        }
        for (o, &slot) in out.iter_mut().zip(&self.outputs) {
            *o = scratch[slot as usize];
        }
    }
}

/// Work buffers of a [`TapeModel`], allocated once at construction so that
/// neither the right-hand side nor the tyre outputs allocate per call.
#[derive(Debug, Clone)]
struct Scratch {
    /// The tapes' input vector `[parameters..., state..., x_r...]`.
    inputs: Vec<f64>,
    /// One slot per instruction of the longer tape.
    slots: Vec<f64>,
    /// Flat `(F_r, F_s, k_s)` triples of every tyre.
    tyres: Vec<f64>,
}

/// A model evaluated from tapes. Both tapes read the input vector
/// `[parameters..., state..., x_r...]`; the right-hand-side tape writes
/// `Xdot`, the output tape writes `(F_r, F_s, k_s)` for every tyre in turn.
#[derive(Debug, Clone)]
pub struct TapeModel {
    description: ModelDescription,
    parameters: Vec<f64>,
    rhs: Tape,
    outputs: Tape,
    scratch: RefCell<Scratch>,
}

impl TapeModel {
    /// Builds a model from its tapes and parameter values (in tape order).
    pub fn new(
        description: ModelDescription,
        parameters: Vec<f64>,
        rhs: Tape,
        outputs: Tape,
    ) -> Self {
        let n_inputs = parameters.len() + description.state_len() + description.input_len();
        let longest = rhs.ops.len().max(outputs.ops.len());
        let mut inputs = vec![0.0; n_inputs.max(rhs.n_inputs).max(outputs.n_inputs)];
        for (slot, &p) in inputs.iter_mut().zip(&parameters) {
            *slot = p;
        }
        let tyres = vec![
            0.0;
            3 * description
                .tyres
                .len()
                .max(outputs.outputs.len().div_ceil(3))
        ];
        TapeModel {
            description,
            parameters,
            rhs,
            outputs,
            scratch: RefCell::new(Scratch {
                inputs,
                slots: vec![0.0; longest],
                tyres,
            }),
        }
    }

    /// Parameter values in tape order.
    pub fn parameters(&self) -> &[f64] {
        &self.parameters
    }

    /// Copies `state` and `input` behind the parameters in the tape inputs.
    fn load(&self, inputs: &mut [f64], state: &[f64], input: &[f64]) {
        let p = self.parameters.len();
        let n = self.description.state_len();
        let m = self.description.input_len();
        if let Some(dst) = inputs.get_mut(p..p + n) {
            for (d, &s) in dst.iter_mut().zip(state) {
                *d = s;
            }
        }
        if let Some(dst) = inputs.get_mut(p + n..p + n + m) {
            for (d, &s) in dst.iter_mut().zip(input) {
                *d = s;
            }
        }
    }
}

impl Model for TapeModel {
    fn description(&self) -> ModelDescription {
        self.description.clone()
    }

    fn rhs(&self, _t: f64, state: &[f64], input: &[f64], dstate: &mut [f64]) {
        let mut guard = self.scratch.borrow_mut();
        let Scratch { inputs, slots, .. } = &mut *guard;
        self.load(inputs, state, input);
        self.rhs.eval(inputs, slots, dstate);
    }

    fn tyre_outputs(&self, _t: f64, state: &[f64], input: &[f64], out: &mut [TyreOutput]) {
        let mut guard = self.scratch.borrow_mut();
        let Scratch {
            inputs,
            slots,
            tyres,
        } = &mut *guard;
        self.load(inputs, state, input);
        self.outputs.eval(inputs, slots, tyres);
        for (o, flat) in out.iter_mut().zip(tyres.chunks_exact(3)) {
            *o = TyreOutput {
                radial_force: flat[0],
                lateral_force: flat[1],
                cornering_stiffness: flat[2],
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{CoordinateInfo, CoordinateMotion};

    /// One coordinate `z`, parameter `k`; inputs `[k, zdot, z, z_r]`.
    fn model() -> TapeModel {
        let description = ModelDescription {
            spec: "tape-test".into(),
            model: 1,
            coordinates: vec![CoordinateInfo {
                name: "z".into(),
                motion: CoordinateMotion::Translation('z'),
                input: "z_r".into(),
            }],
            tyres: vec!["p".into()],
        };
        let ops = vec![
            Op::Load(0),   // 0: k
            Op::Load(1),   // 1: zdot
            Op::Load(2),   // 2: z
            Op::Load(3),   // 3: z_r
            Op::Sub(3, 2), // 4: z_r - z
            Op::Mul(0, 4), // 5: k (z_r - z)
            Op::Const(7.0),
        ];
        let rhs = Tape {
            n_inputs: 4,
            ops: ops.clone(),
            outputs: vec![5, 1],
        };
        let outputs = Tape {
            n_inputs: 4,
            ops,
            outputs: vec![5, 1, 6],
        };
        TapeModel::new(description, vec![3.0], rhs, outputs)
    }

    #[test]
    fn rhs_and_tyre_outputs_read_parameters_state_and_input() {
        let m = model();
        assert_eq!(m.parameters(), &[3.0]);
        let mut d = [0.0; 2];
        m.rhs(0.0, &[0.5, 1.0], &[2.0], &mut d);
        assert_eq!(d, [3.0, 0.5]);
        let mut out = [TyreOutput::default(); 1];
        for _ in 0..3 {
            m.tyre_outputs(0.0, &[0.5, 1.0], &[4.0], &mut out);
            assert_eq!(
                out[0],
                TyreOutput {
                    radial_force: 9.0,
                    lateral_force: 0.5,
                    cornering_stiffness: 7.0
                }
            );
        }
    }
}
