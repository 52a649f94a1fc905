//! The tape back end: expressions compiled to the runtime's instruction
//! tape, so a spec can be simulated in-process without compiling Rust.
//!
//! Like the generated code, a model's tapes take the parameters as run-time
//! inputs: a parameter tape computes the definitions and the plan's hoisted
//! constants once per parameter set, and the state tapes read them (see
//! [`crate::compiled::CompiledSpec`]). The state tapes follow the model's
//! [`ModelPlan`]: its stages, hoisted constants and grouped operands.

use crate::derive::Derivation;
use crate::plan::{self, ModelPlan, Split, StageValue};
use crate::symbolic::{Context, ExprId, Func, Node};
use runtime::{CoordinateInfo, ModelDescription, Op, Tape, TapeModel};
use std::collections::{BTreeMap, HashMap};

/// Why a model could not be compiled to a tape or evaluated.
#[derive(Debug, Clone, thiserror::Error)]
pub enum TapeError {
    /// A parameter-only quantity is not finite for these parameters.
    #[error("{0}")]
    Parameters(String),
    #[error("there is no model {0}; models are 1 to 4")]
    NoSuchModel(u8),
    /// A bug of the generator: the compiled tape is malformed.
    #[error("internal error while compiling a tape: {0}")]
    Internal(String),
}

/// Provisional slot numbers while a tape is built: inputs keep their index,
/// constants and results get their own ranges, renumbered by `finish`.
const CONSTANT: u32 = 1 << 30;
const RESULT: u32 = 1 << 31;

/// Builds one tape from expressions of one context.
pub(crate) struct TapeBuilder<'a> {
    ctx: &'a Context,
    /// Sums and products whose parameter-only operands are grouped.
    splits: Option<&'a HashMap<ExprId, Split>>,
    n_inputs: u32,
    constants: Vec<f64>,
    constant_slots: HashMap<u64, u32>,
    ops: Vec<Op>,
    done: HashMap<ExprId, u32>,
}

impl<'a> TapeBuilder<'a> {
    /// A builder whose input slot `k` holds the value of `inputs[k]`.
    pub(crate) fn new(ctx: &'a Context, inputs: &[ExprId]) -> Self {
        let mut done = HashMap::new();
        for (k, &e) in inputs.iter().enumerate() {
            done.entry(e).or_insert(k as u32);
        }
        TapeBuilder {
            ctx,
            splits: None,
            n_inputs: inputs.len() as u32,
            constants: Vec::new(),
            constant_slots: HashMap::new(),
            ops: Vec::new(),
            done,
        }
    }

    fn with_splits(mut self, splits: &'a HashMap<ExprId, Split>) -> Self {
        self.splits = Some(splits);
        self
    }

    /// From now on `e` is the value in `slot` (a stage symbol, a definition).
    pub(crate) fn bind(&mut self, e: ExprId, slot: u32) {
        self.done.insert(e, slot);
    }

    fn push(&mut self, op: Op) -> u32 {
        self.ops.push(op);
        RESULT + (self.ops.len() - 1) as u32
    }

    fn constant(&mut self, c: f64) -> u32 {
        let next = self.constants.len() as u32;
        let slot = *self.constant_slots.entry(c.to_bits()).or_insert(next);
        if slot == next {
            self.constants.push(c);
        }
        CONSTANT + slot
    }

    /// The slot holding the value of `e`, compiling it on first use.
    pub(crate) fn compile(&mut self, e: ExprId) -> Result<u32, TapeError> {
        if let Some(&slot) = self.done.get(&e) {
            return Ok(slot);
        }
        let split = self.splits.and_then(|s| s.get(&e)).cloned();
        let slot = match (self.ctx.node(e), split) {
            (Node::Const(c), _) => self.constant(*c),
            (Node::Symbol(_), _) => {
                return Err(TapeError::Internal(format!(
                    "symbol `{}` has no slot",
                    self.ctx.display(e)
                )))
            }
            (Node::Add(_), Some(s)) => {
                let operands = std::iter::once(s.constant)
                    .chain(s.rest)
                    .collect::<Vec<_>>();
                self.sum(&operands)?
            }
            (Node::Mul(_), Some(s)) => {
                let operands = std::iter::once(s.constant)
                    .chain(s.rest)
                    .collect::<Vec<_>>();
                self.product(s.coefficient, &operands)?
            }
            (Node::Add(terms), None) => {
                let terms = terms.clone();
                self.sum(&terms)?
            }
            (Node::Mul(factors), None) => {
                let factors = factors.clone();
                match factors.split_first() {
                    Some((&first, rest)) if self.ctx.as_const(first).is_some() => {
                        let c = self.ctx.as_const(first).unwrap_or(1.0);
                        self.product(c, rest)?
                    }
                    _ => self.product(1.0, &factors)?,
                }
            }
            (&Node::Pow(base, exponent), _) => self.power(base, exponent)?,
            (&Node::Func(f, a), _) => {
                let x = self.compile(a)?;
                self.push(match f {
                    Func::Sin => Op::Sin(x),
                    Func::Cos => Op::Cos(x),
                    Func::Tan => Op::Tan(x),
                    Func::Asin => Op::Asin(x),
                    Func::Acos => Op::Acos(x),
                    Func::Atan => Op::Atan(x),
                    Func::Sqrt => Op::Sqrt(x),
                    Func::Exp => Op::Exp(x),
                    Func::Ln => Op::Ln(x),
                    Func::Abs => Op::Abs(x),
                    Func::Ramp => Op::Ramp(x),
                    Func::Heaviside => Op::Heaviside(x),
                })
            }
        };
        self.done.insert(e, slot);
        Ok(slot)
    }

    /// A term of a sum as its coefficient and factors, when it is a product
    /// not yet computed (so that it can be fused into the running sum).
    fn term_factors(&self, t: ExprId) -> Option<(f64, Vec<ExprId>)> {
        if self.done.contains_key(&t) {
            return None;
        }
        if let Some(s) = self.splits.and_then(|s| s.get(&t)) {
            if matches!(self.ctx.node(t), Node::Mul(_)) {
                let factors = std::iter::once(s.constant).chain(s.rest.iter().copied());
                return Some((s.coefficient, factors.collect()));
            }
            return None;
        }
        match self.ctx.node(t) {
            Node::Mul(factors) => match factors.split_first() {
                Some((&first, rest)) if self.ctx.as_const(first).is_some() => {
                    Some((self.ctx.as_const(first).unwrap_or(1.0), rest.to_vec()))
                }
                _ => Some((1.0, factors.clone())),
            },
            _ => None,
        }
    }

    /// `t0 + t1 + ...` left to right (the engine's order), a product term
    /// fused into a multiply-add and a negated term into a subtraction.
    fn sum(&mut self, terms: &[ExprId]) -> Result<u32, TapeError> {
        let Some((&first, rest)) = terms.split_first() else {
            return Ok(self.constant(0.0));
        };
        let mut acc = self.compile(first)?;
        for &t in rest {
            acc = match self.term_factors(t) {
                Some((c, factors)) if !factors.is_empty() && (c == 1.0 || c == -1.0) => {
                    let (&last, init) = factors.split_last().unwrap_or((&t, &[]));
                    let b = self.compile(last)?;
                    if init.is_empty() {
                        if c < 0.0 {
                            self.push(Op::Sub(acc, b))
                        } else {
                            self.push(Op::Add(acc, b))
                        }
                    } else {
                        let a = self.product(1.0, init)?;
                        if c < 0.0 {
                            self.push(Op::NegMulAdd(a, b, acc))
                        } else {
                            self.push(Op::MulAdd(a, b, acc))
                        }
                    }
                }
                Some((c, factors)) if !factors.is_empty() => {
                    let (&last, init) = factors.split_last().unwrap_or((&t, &[]));
                    let a = self.product(c, init)?;
                    let b = self.compile(last)?;
                    self.push(Op::MulAdd(a, b, acc))
                }
                _ => {
                    let b = self.compile(t)?;
                    self.push(Op::Add(acc, b))
                }
            };
        }
        Ok(acc)
    }

    /// `coefficient * f0 * f1 * ...` left to right; a reciprocal factor
    /// divides, a coefficient of -1 negates the product.
    fn product(&mut self, coefficient: f64, factors: &[ExprId]) -> Result<u32, TapeError> {
        let mut acc = if coefficient == 1.0 || coefficient == -1.0 {
            None
        } else {
            Some(self.constant(coefficient))
        };
        for &f in factors {
            let reciprocal = match self.ctx.node(f) {
                &Node::Pow(base, exponent) if !self.done.contains_key(&f) => {
                    (self.ctx.as_const(exponent) == Some(-1.0)).then_some(base)
                }
                _ => None,
            };
            acc = Some(match (acc, reciprocal) {
                (Some(a), Some(base)) => {
                    let b = self.compile(base)?;
                    self.push(Op::Div(a, b))
                }
                (Some(a), None) => {
                    let b = self.compile(f)?;
                    self.push(Op::Mul(a, b))
                }
                (None, _) => self.compile(f)?,
            });
        }
        let value = match acc {
            Some(a) => a,
            None => self.constant(coefficient.abs()),
        };
        Ok(if coefficient == -1.0 {
            self.push(Op::Neg(value))
        } else {
            value
        })
    }

    fn power(&mut self, base: ExprId, exponent: ExprId) -> Result<u32, TapeError> {
        let b = self.compile(base)?;
        Ok(match self.ctx.as_const(exponent) {
            Some(n) if n == -1.0 => {
                let one = self.constant(1.0);
                self.push(Op::Div(one, b))
            }
            Some(n) if n.fract() == 0.0 && n.abs() <= f64::from(i32::MAX) => {
                self.push(Op::Powi(b, n as i32))
            }
            Some(n) if n == 0.5 => self.push(Op::Sqrt(b)),
            _ => {
                let x = self.compile(exponent)?;
                self.push(Op::Powf(b, x))
            }
        })
    }

    /// The tape with `outputs` as its output slots.
    pub(crate) fn finish(self, outputs: &[u32]) -> Result<Tape, TapeError> {
        let n_inputs = self.n_inputs;
        let n_constants = self.constants.len() as u32;
        let slot = |k: u32| -> u32 {
            if k >= RESULT {
                k - RESULT + n_inputs + n_constants
            } else if k >= CONSTANT {
                k - CONSTANT + n_inputs
            } else {
                k
            }
        };
        let ops = self
            .ops
            .iter()
            .map(|op| match *op {
                Op::Add(a, b) => Op::Add(slot(a), slot(b)),
                Op::Sub(a, b) => Op::Sub(slot(a), slot(b)),
                Op::Mul(a, b) => Op::Mul(slot(a), slot(b)),
                Op::Div(a, b) => Op::Div(slot(a), slot(b)),
                Op::Neg(a) => Op::Neg(slot(a)),
                Op::MulAdd(a, b, c) => Op::MulAdd(slot(a), slot(b), slot(c)),
                Op::NegMulAdd(a, b, c) => Op::NegMulAdd(slot(a), slot(b), slot(c)),
                Op::Powi(a, n) => Op::Powi(slot(a), n),
                Op::Powf(a, b) => Op::Powf(slot(a), slot(b)),
                Op::Sqrt(a) => Op::Sqrt(slot(a)),
                Op::Sin(a) => Op::Sin(slot(a)),
                Op::Cos(a) => Op::Cos(slot(a)),
                Op::Tan(a) => Op::Tan(slot(a)),
                Op::Asin(a) => Op::Asin(slot(a)),
                Op::Acos(a) => Op::Acos(slot(a)),
                Op::Atan(a) => Op::Atan(slot(a)),
                Op::Exp(a) => Op::Exp(slot(a)),
                Op::Ln(a) => Op::Ln(slot(a)),
                Op::Abs(a) => Op::Abs(slot(a)),
                Op::Ramp(a) => Op::Ramp(slot(a)),
                Op::Heaviside(a) => Op::Heaviside(slot(a)),
            })
            .collect();
        let tape = Tape {
            n_inputs: n_inputs as usize,
            constants: self.constants,
            ops,
            outputs: outputs.iter().map(|&k| slot(k)).collect(),
        };
        tape.validate()
            .map_err(|e| TapeError::Internal(e.to_string()))?;
        Ok(tape)
    }
}

/// Compiles expressions over `inputs` (symbols read from the tape's input
/// slots, in order) into a tape; every other symbol must have a value in
/// `values` and becomes a constant.
pub fn compile_expressions(
    ctx: &Context,
    roots: &[ExprId],
    inputs: &[ExprId],
    values: &BTreeMap<String, f64>,
) -> Result<Tape, TapeError> {
    let mut b = TapeBuilder::new(ctx, inputs);
    for e in ctx.topo_order(roots) {
        if let Some(name) = ctx.as_symbol(e) {
            if !b.done.contains_key(&e) {
                let value = values.get(name).copied().ok_or_else(|| {
                    TapeError::Parameters(format!("symbol `{name}` has no value"))
                })?;
                let slot = b.constant(value);
                b.bind(e, slot);
            }
        }
    }
    let outputs = roots
        .iter()
        .map(|&r| b.compile(r))
        .collect::<Result<Vec<_>, _>>()?;
    b.finish(&outputs)
}

/// The runtime's description of a derived model.
pub fn description(d: &Derivation, model: u8) -> ModelDescription {
    let v = &d.vehicle;
    ModelDescription {
        spec: v.name.clone(),
        model,
        coordinates: v
            .coordinates
            .iter()
            .map(|c| CoordinateInfo {
                name: c.name.clone(),
                motion: c.runtime_motion(),
                input: c.input_name.clone(),
            })
            .collect(),
        tyres: v.tyres.iter().map(|t| t.name.clone()).collect(),
    }
}

/// The tapes of one model, compiled once; the parameters are inputs.
#[derive(Debug, Clone)]
pub struct ModelTapes {
    description: ModelDescription,
    /// Parameters -> the state tapes' parameter inputs (hoisted constants,
    /// then the parameters and definitions they read by name).
    parameters: Tape,
    rhs: Tape,
    outputs: Tape,
}

impl ModelTapes {
    /// Compiles model `number` of `d` through its plan.
    pub fn new(d: &Derivation, number: u8) -> Result<ModelTapes, TapeError> {
        let m = d.model(number).ok_or(TapeError::NoSuchModel(number))?;
        let plan = ModelPlan::new(d, m);
        let v = &d.vehicle;
        let ctx = &plan.ctx;

        // What the state tapes read besides the state: every hoisted
        // constant, then every parameter and definition symbol.
        let mut read: Vec<ExprId> = plan.constants.clone();
        read.extend(v.parameters.iter().map(|p| p.symbol));
        read.extend(d.definitions.iter().map(|def| def.symbol));
        let mut parameter_tape = parameter_builder(d, ctx)?;
        let slots = read
            .iter()
            .map(|&e| parameter_tape.compile(e))
            .collect::<Result<Vec<_>, _>>()?;
        let parameters = parameter_tape.finish(&slots)?;

        let mut inputs = read;
        inputs.extend(v.coordinates.iter().map(|c| c.qdot));
        inputs.extend(v.coordinates.iter().map(|c| c.q));
        inputs.extend(v.coordinates.iter().map(|c| c.input));
        let rhs = state_tape(&plan, &plan.rhs, &inputs)?;
        let outputs = state_tape(&plan, &plan.outputs, &inputs)?;
        Ok(ModelTapes {
            description: description(d, number),
            parameters,
            rhs,
            outputs,
        })
    }

    /// Which model (1-4).
    pub fn number(&self) -> u8 {
        self.description.model
    }

    /// The runtime's description of the model.
    pub fn description(&self) -> &ModelDescription {
        &self.description
    }

    /// The model at a parameter vector (in the order of
    /// [`crate::compiled::CompiledSpec::parameter_names`]). The parameters
    /// are not checked here: a non-finite constant is an error, with the
    /// index of the constant.
    pub fn model(&self, params: &[f64]) -> Result<TapeModel, TapeError> {
        let mut scratch = vec![0.0; self.parameters.scratch_len()];
        let mut values = vec![0.0; self.parameters.outputs.len()];
        self.parameters.eval(params, &mut scratch, &mut values);
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(TapeError::Parameters(format!(
                "constant {k} of model {} is not finite for these parameters",
                self.description.model
            )));
        }
        TapeModel::new(
            self.description.clone(),
            values,
            self.rhs.clone(),
            self.outputs.clone(),
        )
        .map_err(|e| TapeError::Internal(e.to_string()))
    }
}

/// A builder over the parameter vector with every definition compiled and
/// bound to its symbol, in dependency order.
pub(crate) fn parameter_builder<'a>(
    d: &Derivation,
    ctx: &'a Context,
) -> Result<TapeBuilder<'a>, TapeError> {
    let parameters: Vec<ExprId> = d.vehicle.parameters.iter().map(|p| p.symbol).collect();
    let mut b = TapeBuilder::new(ctx, &parameters);
    for def in &d.definitions {
        let slot = b.compile(def.expr)?;
        b.bind(def.symbol, slot);
    }
    Ok(b)
}

/// A function of the plan over `inputs`: its stages, then its results.
fn state_tape(
    plan: &ModelPlan,
    function: &plan::FunctionPlan,
    inputs: &[ExprId],
) -> Result<Tape, TapeError> {
    let mut b = TapeBuilder::new(&plan.ctx, inputs).with_splits(&plan.splits);
    for group in &function.stages {
        for &(symbol, value) in group {
            let slot = match value {
                StageValue::Fresh(e) => b.compile(e)?,
                StageValue::Same(other) => b.compile(other)?,
                StageValue::Negated(other) => {
                    let x = b.compile(other)?;
                    b.push(Op::Neg(x))
                }
            };
            b.bind(symbol, slot);
        }
    }
    let outputs = function
        .results
        .iter()
        .map(|&r| b.compile(r))
        .collect::<Result<Vec<_>, _>>()?;
    b.finish(&outputs)
}

/// A tape-evaluated model of the derivation at the spec's parameter values.
pub fn tape_model(d: &Derivation, number: u8) -> Result<TapeModel, TapeError> {
    let tapes = ModelTapes::new(d, number)?;
    let params: Vec<f64> = d.vehicle.parameters.iter().map(|p| p.value).collect();
    tapes.model(&params)
}
