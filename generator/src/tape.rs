//! Compilation of a derived model to the runtime's instruction tape, so a spec
//! can be simulated in-process without compiling Rust.
//!
//! Parameter values are fixed when the tape is built: every parameter-only
//! subexpression is evaluated once here and becomes a constant.

use crate::derive::{Derivation, ModelEquations};
use crate::symbolic::{Context, EvalError, ExprId, Func, Node};
use runtime::{CoordinateInfo, ModelDescription, Op, Tape, TapeModel};
use std::collections::{BTreeMap, HashMap};

/// Why a model could not be compiled to a tape.
#[derive(Debug, Clone, thiserror::Error)]
pub enum TapeError {
    /// A parameter-only quantity cannot be evaluated (e.g. `asin(1.2)`).
    #[error("`{what}` cannot be evaluated for these parameters: {source}")]
    Parameters { what: String, source: EvalError },
    #[error("there is no model {0}; models are 1 to 4")]
    NoSuchModel(u8),
}

struct Compiler<'a> {
    ctx: &'a Context,
    /// Input slot of each state and input symbol.
    slots: HashMap<ExprId, u32>,
    values: &'a BTreeMap<String, f64>,
    ops: Vec<Op>,
    done: HashMap<ExprId, u32>,
    dependent: HashMap<ExprId, bool>,
}

impl Compiler<'_> {
    fn push(&mut self, op: Op) -> u32 {
        self.ops.push(op);
        (self.ops.len() - 1) as u32
    }

    fn compile(&mut self, e: ExprId) -> Result<u32, TapeError> {
        if let Some(&slot) = self.done.get(&e) {
            return Ok(slot);
        }
        let slot = if !self.dependent.get(&e).copied().unwrap_or(false) {
            let values = self.values;
            let v = self
                .ctx
                .eval(e, &|n| values.get(n).copied())
                .map_err(|source| TapeError::Parameters {
                    what: self.ctx.display(e),
                    source,
                })?;
            self.push(Op::Const(v))
        } else {
            match self.ctx.node(e) {
                Node::Symbol(_) => {
                    let input = self.slots.get(&e).copied().unwrap_or(0);
                    self.push(Op::Load(input))
                }
                Node::Const(c) => self.push(Op::Const(*c)),
                // engine: an undefined value has no slot (minimal call-site edit).
                Node::Undefined(why) => {
                    return Err(TapeError::Parameters {
                        what: self.ctx.display(e),
                        source: (*why).into(),
                    })
                }
                Node::Add(terms) => {
                    let terms = terms.clone();
                    let mut acc = self.compile(terms[0])?;
                    for &t in &terms[1..] {
                        let b = self.compile(t)?;
                        acc = self.push(Op::Add(acc, b));
                    }
                    acc
                }
                Node::Mul(factors) => {
                    let factors = factors.clone();
                    let mut acc = self.compile(factors[0])?;
                    for &f in &factors[1..] {
                        let b = self.compile(f)?;
                        acc = self.push(Op::Mul(acc, b));
                    }
                    acc
                }
                Node::Pow(base, exponent) => {
                    let (base, exponent) = (*base, *exponent);
                    let b = self.compile(base)?;
                    match self.ctx.as_const(exponent) {
                        Some(n) if n.fract() == 0.0 && n.abs() <= f64::from(i32::MAX) => {
                            self.push(Op::Powi(b, n as i32))
                        }
                        Some(0.5) => self.push(Op::Sqrt(b)),
                        _ => {
                            let x = self.compile(exponent)?;
                            self.push(Op::Powf(b, x))
                        }
                    }
                }
                Node::Func(f, a) => {
                    let (f, a) = (*f, *a);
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
            }
        };
        self.done.insert(e, slot);
        Ok(slot)
    }
}

fn compile_tape(
    d: &Derivation,
    roots: &[ExprId],
    values: &BTreeMap<String, f64>,
) -> Result<Tape, TapeError> {
    // Input layout of a TapeModel: (qdot..., q..., x_r...).
    let v = &d.vehicle;
    let inputs: Vec<ExprId> = v
        .coordinates
        .iter()
        .map(|c| c.qdot)
        .chain(v.coordinates.iter().map(|c| c.q))
        .chain(v.coordinates.iter().map(|c| c.input))
        .collect();
    compile_expressions(&v.ctx, roots, &inputs, values)
}

/// Compiles expressions over `inputs` (symbols read from the tape's input
/// slots, in order) into a tape; every other symbol must have a value in
/// `values` and is folded into a constant.
pub fn compile_expressions(
    ctx: &Context,
    roots: &[ExprId],
    inputs: &[ExprId],
    values: &BTreeMap<String, f64>,
) -> Result<Tape, TapeError> {
    let slots: HashMap<ExprId, u32> = inputs
        .iter()
        .enumerate()
        .map(|(i, &s)| (s, i as u32))
        .collect();
    let state_symbols = slots.keys().copied().collect();
    let dependent = crate::emit::state_dependence(ctx, roots, &state_symbols);
    let mut compiler = Compiler {
        ctx,
        slots,
        values,
        ops: Vec::new(),
        done: HashMap::new(),
        dependent,
    };
    let outputs = roots
        .iter()
        .map(|&r| compiler.compile(r))
        .collect::<Result<_, _>>()?;
    Ok(Tape {
        n_inputs: inputs.len(),
        ops: compiler.ops,
        outputs,
    })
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

/// A tape-evaluated model of the derivation at its parameter values.
pub fn tape_model(d: &Derivation, number: u8) -> Result<TapeModel, TapeError> {
    let m: &ModelEquations = d.model(number).ok_or(TapeError::NoSuchModel(number))?;
    let values = d.values().map_err(|source| TapeError::Parameters {
        what: "the spec's definitions".into(),
        source,
    })?;
    let rhs = compile_tape(d, &m.rhs, &values)?;
    let output_roots: Vec<ExprId> = m
        .tyres
        .iter()
        .flat_map(|t| [t.radial_force, t.lateral_force, t.cornering_stiffness])
        .collect();
    let outputs = compile_tape(d, &output_roots, &values)?;
    Ok(TapeModel::new(
        description(d, number),
        Vec::new(),
        rhs,
        outputs,
    ))
}
