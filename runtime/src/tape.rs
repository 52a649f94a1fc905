//! A flat instruction tape: the symbolic DAG of a spec compiled once, so that
//! the command line can run a spec it has never seen without compiling Rust.
//!
//! A tape reads one slot array: the inputs first, then the tape's literal
//! constants, then one slot per instruction. Operands name slots, so reading
//! an input or a constant costs no instruction.

use crate::model::{Model, ModelDescription, TyreOutput};
use std::cell::RefCell;

/// One instruction; its result is the slot after the previous instruction's.
/// Operands name earlier slots (inputs, constants or earlier results).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Op {
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    /// `a * b + c`, rounded twice (not a fused multiply-add): the same value
    /// as a `Mul` then an `Add`, in one dispatch.
    MulAdd(u32, u32, u32),
    /// `c - a * b`, rounded twice.
    NegMulAdd(u32, u32, u32),
    /// `a * b - c`, rounded twice.
    MulSub(u32, u32, u32),
    /// `(a * b) * c`.
    MulMul(u32, u32, u32),
    /// `(a * b) / c`.
    MulDiv(u32, u32, u32),
    /// The sum of the tape's terms `start .. start + len` (see [`Term`]),
    /// added left to right: one dispatch for a whole n-ary sum.
    Sum {
        start: u32,
        len: u32,
    },
    /// `lanes` independent sums of `len` terms each, computed side by side
    /// (their additions overlap instead of waiting on one another); the
    /// terms are interleaved, term `j` of lane `l` at `start + j * lanes + l`,
    /// and the results fill `lanes` consecutive slots. Each sum is added left
    /// to right, like a `Sum`.
    SumGroup {
        start: u32,
        len: u32,
        lanes: u32,
    },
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
    /// `max(x, 0)`, NaN propagated.
    Ramp(u32),
    /// `1` for `x > 0`, `0` for `x <= 0`, NaN propagated.
    Heaviside(u32),
}

/// One term `sign * a * b` of a [`Op::Sum`]; `sign` is 1 or -1 and `b` the
/// slot of a constant 1 for a term that is not a product, so each term costs
/// no branch (multiplying by 1 or -1 is exact).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    pub a: u32,
    pub b: u32,
    pub sign: f64,
}

/// Most lanes of one [`Op::SumGroup`].
pub const MAX_LANES: u32 = 8;

impl Op {
    /// How many result slots the instruction fills.
    fn results(&self) -> usize {
        match *self {
            Op::SumGroup { lanes, .. } => lanes as usize,
            _ => 1,
        }
    }

    /// The slots this instruction reads (a sum's terms are checked apart).
    pub fn operands(&self) -> [Option<u32>; 3] {
        match *self {
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) | Op::Powf(a, b) => {
                [Some(a), Some(b), None]
            }
            Op::MulAdd(a, b, c)
            | Op::NegMulAdd(a, b, c)
            | Op::MulSub(a, b, c)
            | Op::MulMul(a, b, c)
            | Op::MulDiv(a, b, c) => [Some(a), Some(b), Some(c)],
            Op::Neg(a)
            | Op::Powi(a, _)
            | Op::Sqrt(a)
            | Op::Sin(a)
            | Op::Cos(a)
            | Op::Tan(a)
            | Op::Asin(a)
            | Op::Acos(a)
            | Op::Atan(a)
            | Op::Exp(a)
            | Op::Ln(a)
            | Op::Abs(a)
            | Op::Ramp(a)
            | Op::Heaviside(a) => [Some(a), None, None],
            Op::Sum { .. } | Op::SumGroup { .. } => [None, None, None],
        }
    }
}

/// A compiled list of instructions with named output slots.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Tape {
    /// Length of the input vector; inputs occupy slots `0..n_inputs`.
    pub n_inputs: usize,
    /// Literal constants, in the slots right after the inputs.
    pub constants: Vec<f64>,
    pub ops: Vec<Op>,
    /// Terms of the [`Op::Sum`] instructions.
    pub terms: Vec<Term>,
    /// Slots whose values are the tape's outputs, in order.
    pub outputs: Vec<u32>,
}

/// Why a tape is malformed: an operand or output names a slot not yet computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("malformed tape: {0}")]
pub struct TapeShapeError(String);

impl Tape {
    /// Number of slots [`Tape::eval`] needs in its scratch buffer.
    pub fn scratch_len(&self) -> usize {
        self.first_result() + self.ops.iter().map(Op::results).sum::<usize>()
    }

    /// Slot of the first instruction's result.
    fn first_result(&self) -> usize {
        self.n_inputs + self.constants.len()
    }

    /// Checks that every operand names an earlier slot and every output an
    /// existing one, so that evaluation never reads an unset slot.
    pub fn validate(&self) -> Result<(), TapeShapeError> {
        let mut next = self.first_result();
        for (i, op) in self.ops.iter().enumerate() {
            let range = match *op {
                Op::Sum { start, len } => start as usize..start as usize + len as usize,
                Op::SumGroup { start, len, lanes } => {
                    if lanes == 0 || lanes > MAX_LANES {
                        return Err(TapeShapeError(format!(
                            "instruction {i} ({op:?}) has {lanes} lanes (1 to {MAX_LANES})"
                        )));
                    }
                    start as usize..start as usize + (len * lanes) as usize
                }
                _ => 0..0,
            };
            let terms = self.terms.get(range).ok_or_else(|| {
                TapeShapeError(format!("instruction {i} ({op:?}) names missing terms"))
            })?;
            let reads = op
                .operands()
                .into_iter()
                .flatten()
                .chain(terms.iter().flat_map(|t| [t.a, t.b]));
            for k in reads {
                if k as usize >= next {
                    return Err(TapeShapeError(format!(
                        "instruction {i} ({op:?}) reads slot {k}, computed later"
                    )));
                }
            }
            next += op.results();
        }
        if let Some(&k) = self
            .outputs
            .iter()
            .find(|&&k| k as usize >= self.scratch_len())
        {
            return Err(TapeShapeError(format!("output slot {k} does not exist")));
        }
        Ok(())
    }

    /// Evaluates the tape. `scratch` must hold at least
    /// [`Tape::scratch_len`] values and `out` at least `outputs.len()`; no
    /// allocation happens here.
    pub fn eval(&self, inputs: &[f64], scratch: &mut [f64], out: &mut [f64]) {
        self.prepare(scratch);
        for (slot, &x) in scratch.iter_mut().zip(inputs.iter().take(self.n_inputs)) {
            *slot = x;
        }
        self.run(scratch);
        self.read_outputs(scratch, out);
    }

    /// Writes the tape's constants into their slots of `scratch`.
    fn prepare(&self, scratch: &mut [f64]) {
        if let Some(dst) = scratch.get_mut(self.n_inputs..self.first_result()) {
            dst.copy_from_slice(&self.constants);
        }
    }

    fn read_outputs(&self, scratch: &[f64], out: &mut [f64]) {
        for (o, &slot) in out.iter_mut().zip(&self.outputs) {
            *o = scratch[slot as usize];
        }
    }

    /// Runs the instructions over a slot array whose inputs and constants are
    /// already in place.
    fn run(&self, slots: &mut [f64]) {
        let mut next = self.first_result();
        for op in &self.ops {
            if let Op::SumGroup { start, len, lanes } = *op {
                let mut acc = [-0.0f64; MAX_LANES as usize];
                let lanes = lanes as usize;
                let terms = &self.terms[start as usize..start as usize + len as usize * lanes];
                for row in terms.chunks_exact(lanes) {
                    for (a, t) in acc.iter_mut().zip(row) {
                        *a += t.sign * (slots[t.a as usize] * slots[t.b as usize]);
                    }
                }
                slots[next..next + lanes].copy_from_slice(&acc[..lanes]);
                next += lanes;
                continue;
            }
            let s = |k: u32| slots[k as usize];
            let v = match *op {
                Op::Add(a, b) => s(a) + s(b),
                Op::Sub(a, b) => s(a) - s(b),
                Op::Mul(a, b) => s(a) * s(b),
                Op::Div(a, b) => s(a) / s(b),
                Op::Neg(a) => -s(a),
                Op::MulAdd(a, b, c) => s(a) * s(b) + s(c),
                Op::NegMulAdd(a, b, c) => s(c) - s(a) * s(b),
                Op::MulSub(a, b, c) => s(a) * s(b) - s(c),
                Op::MulMul(a, b, c) => s(a) * s(b) * s(c),
                Op::MulDiv(a, b, c) => s(a) * s(b) / s(c),
                // Handled before the match: it fills several slots.
                Op::SumGroup { .. } => f64::NAN,
                Op::Sum { start, len } => {
                    let terms = &self.terms[start as usize..(start + len) as usize];
                    // -0.0 is the identity of addition, bit for bit.
                    terms
                        .iter()
                        .fold(-0.0, |acc, t| acc + t.sign * (s(t.a) * s(t.b)))
                }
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
            slots[next] = v;
            next += 1;
        }
    }
}

/// The slot array of one tape of a [`TapeModel`]: parameters and constants
/// written once at construction, the state copied in per call.
#[derive(Debug, Clone)]
struct Slots {
    values: Vec<f64>,
}

impl Slots {
    fn new(tape: &Tape, parameters: &[f64]) -> Self {
        let mut values = vec![0.0; tape.scratch_len().max(parameters.len())];
        values[..parameters.len()].copy_from_slice(parameters);
        tape.prepare(&mut values);
        Slots { values }
    }

    /// Copies `state` then `input` behind the `p` parameter slots.
    fn load(&mut self, p: usize, state: &[f64], input: &[f64]) {
        let n = state.len();
        if let Some(dst) = self.values.get_mut(p..p + n) {
            dst.copy_from_slice(state);
        }
        if let Some(dst) = self.values.get_mut(p + n..p + n + input.len()) {
            dst.copy_from_slice(input);
        }
    }
}

/// Work buffers of a [`TapeModel`], allocated once at construction so that
/// neither the right-hand side nor the tyre outputs allocate per call.
#[derive(Debug, Clone)]
struct Scratch {
    rhs: Slots,
    outputs: Slots,
    /// Flat `(F_r, F_s, k_s)` triples of every tyre.
    tyres: Vec<f64>,
}

/// A model evaluated from tapes. Both tapes read the input vector
/// `[parameters..., state..., x_r...]`, where the parameters are whatever
/// the tapes were compiled to read (the generator passes the hoisted
/// parameter-only constants of the model, computed once per parameter set).
/// The right-hand-side tape writes `Xdot`, the output tape writes
/// `(F_r, F_s, k_s)` for every tyre in turn.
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
    ///
    /// Errors when a tape is malformed or does not read exactly
    /// `[parameters..., state..., x_r...]`.
    pub fn new(
        description: ModelDescription,
        parameters: Vec<f64>,
        rhs: Tape,
        outputs: Tape,
    ) -> Result<Self, TapeShapeError> {
        let n_inputs = parameters.len() + description.state_len() + description.input_len();
        for (what, tape) in [("right-hand-side", &rhs), ("tyre-output", &outputs)] {
            tape.validate()?;
            if tape.n_inputs != n_inputs {
                return Err(TapeShapeError(format!(
                    "the {what} tape reads {} inputs, the model has {n_inputs}",
                    tape.n_inputs
                )));
            }
        }
        if rhs.outputs.len() != description.state_len() {
            return Err(TapeShapeError(format!(
                "the right-hand-side tape has {} outputs for a state of {}",
                rhs.outputs.len(),
                description.state_len()
            )));
        }
        let tyres = vec![0.0; 3 * description.tyres.len()];
        if outputs.outputs.len() != tyres.len() {
            return Err(TapeShapeError(format!(
                "the tyre-output tape has {} outputs for {} tyres",
                outputs.outputs.len(),
                description.tyres.len()
            )));
        }
        let scratch = Scratch {
            rhs: Slots::new(&rhs, &parameters),
            outputs: Slots::new(&outputs, &parameters),
            tyres,
        };
        Ok(TapeModel {
            description,
            parameters,
            rhs,
            outputs,
            scratch: RefCell::new(scratch),
        })
    }

    /// Parameter values in tape order.
    pub fn parameters(&self) -> &[f64] {
        &self.parameters
    }

    /// The right-hand-side tape.
    pub fn rhs_tape(&self) -> &Tape {
        &self.rhs
    }
}

impl Model for TapeModel {
    fn description(&self) -> ModelDescription {
        self.description.clone()
    }

    fn rhs(&self, _t: f64, state: &[f64], input: &[f64], dstate: &mut [f64]) {
        let mut guard = self.scratch.borrow_mut();
        let slots = &mut guard.rhs;
        slots.load(self.parameters.len(), state, input);
        self.rhs.run(&mut slots.values);
        self.rhs.read_outputs(&slots.values, dstate);
    }

    fn tyre_outputs(&self, _t: f64, state: &[f64], input: &[f64], out: &mut [TyreOutput]) {
        let mut guard = self.scratch.borrow_mut();
        let Scratch {
            outputs: slots,
            tyres,
            ..
        } = &mut *guard;
        slots.load(self.parameters.len(), state, input);
        self.outputs.run(&mut slots.values);
        self.outputs.read_outputs(&slots.values, tyres);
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

    /// One coordinate `z`, parameter `k`; inputs `[k, zdot, z, z_r]`,
    /// constant 7 in slot 4.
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
            Op::Sub(3, 2), // 5: z_r - z
            Op::Mul(0, 5), // 6: k (z_r - z)
        ];
        let rhs = Tape {
            n_inputs: 4,
            constants: vec![7.0],
            ops: ops.clone(),
            terms: vec![],
            outputs: vec![6, 1],
        };
        let outputs = Tape {
            n_inputs: 4,
            constants: vec![7.0],
            ops,
            terms: vec![],
            outputs: vec![6, 1, 4],
        };
        TapeModel::new(description, vec![3.0], rhs, outputs).unwrap()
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

    #[test]
    fn fused_and_two_operand_ops_evaluate_like_their_parts() {
        // Inputs a, b, c in slots 0-2, the constant 1 in slot 3.
        let tape = Tape {
            n_inputs: 3,
            constants: vec![1.0],
            ops: vec![
                Op::MulAdd(0, 1, 2),          // 4: a b + c
                Op::NegMulAdd(0, 1, 2),       // 5: c - a b
                Op::Div(4, 5),                // 6
                Op::Neg(6),                   // 7
                Op::MulSub(0, 1, 2),          // 8: a b - c
                Op::MulMul(0, 1, 2),          // 9: a b c
                Op::MulDiv(0, 1, 2),          // 10: a b / c
                Op::Sum { start: 0, len: 3 }, // 11: a - b c + (a b + c)
            ],
            terms: vec![
                Term {
                    a: 0,
                    b: 3,
                    sign: 1.0,
                },
                Term {
                    a: 1,
                    b: 2,
                    sign: -1.0,
                },
                Term {
                    a: 4,
                    b: 3,
                    sign: 1.0,
                },
            ],
            outputs: vec![4, 5, 6, 7, 8, 9, 10, 11],
        };
        tape.validate().unwrap();
        let mut scratch = vec![0.0; tape.scratch_len()];
        let mut out = [0.0; 8];
        tape.eval(&[2.0, 3.0, 1.0], &mut scratch, &mut out);
        assert_eq!(out, [7.0, -5.0, -7.0 / 5.0, 7.0 / 5.0, 5.0, 6.0, 6.0, 6.0]);
    }

    #[test]
    fn a_sum_group_adds_each_lane_in_order() {
        // Inputs a, b in slots 0-1, constant 1 in slot 2; lanes a + b - a b
        // and b - a, then their sum.
        let tape = Tape {
            n_inputs: 2,
            constants: vec![1.0],
            ops: vec![
                Op::SumGroup {
                    start: 0,
                    len: 3,
                    lanes: 2,
                }, // 3, 4
                Op::Add(3, 4), // 5
            ],
            terms: vec![
                Term {
                    a: 0,
                    b: 2,
                    sign: 1.0,
                },
                Term {
                    a: 1,
                    b: 2,
                    sign: 1.0,
                },
                Term {
                    a: 1,
                    b: 2,
                    sign: 1.0,
                },
                Term {
                    a: 0,
                    b: 2,
                    sign: -1.0,
                },
                Term {
                    a: 0,
                    b: 1,
                    sign: -1.0,
                },
                Term {
                    a: 2,
                    b: 2,
                    sign: 0.0,
                },
            ],
            outputs: vec![3, 4, 5],
        };
        tape.validate().unwrap();
        assert_eq!(tape.scratch_len(), 6);
        let mut scratch = vec![0.0; tape.scratch_len()];
        let mut out = [0.0; 3];
        tape.eval(&[2.0, 5.0], &mut scratch, &mut out);
        assert_eq!(out, [-3.0, 3.0, 0.0]);
    }

    #[test]
    fn a_tape_reading_a_later_slot_is_refused() {
        let tape = Tape {
            n_inputs: 1,
            constants: vec![],
            ops: vec![Op::Add(0, 1)],
            terms: vec![],
            outputs: vec![1],
        };
        assert!(tape.validate().is_err());
        let bad_output = Tape {
            n_inputs: 1,
            constants: vec![],
            ops: vec![],
            terms: vec![],
            outputs: vec![3],
        };
        assert!(bad_output.validate().is_err());
    }
}
