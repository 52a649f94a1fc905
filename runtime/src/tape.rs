//! A flat instruction tape: the symbolic DAG of a spec compiled once, so that
//! the command line can run a spec it has never seen without compiling Rust.
//!
//! A tape reads one slot array: the inputs first, then the tape's literal
//! constants, then one slot per instruction. Operands name slots, so reading
//! an input or a constant costs no instruction.

use crate::model::{ElementOutput, Model, ModelDescription, TyreOutput};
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
    /// `((a * b) * c) / d`.
    MulMulDiv(u32, u32, u32, u32),
    /// `a * (x * x) + c`, for `MulSquareAdd(a, x, c)`.
    MulSquareAdd(u32, u32, u32),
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
    /// The instruction's evaluation class: consecutive instructions of one
    /// class are evaluated in one dispatch, so a compiler that may reorder
    /// independent instructions should put those of one class together.
    pub fn class(&self) -> u8 {
        encode(*self).0 as u8
    }

    /// How many result slots the instruction fills.
    fn results(&self) -> usize {
        match *self {
            Op::SumGroup { lanes, .. } => lanes as usize,
            _ => 1,
        }
    }

    /// The slots this instruction reads (a sum's terms are checked apart).
    pub fn operands(&self) -> [Option<u32>; 4] {
        match *self {
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) | Op::Powf(a, b) => {
                [Some(a), Some(b), None, None]
            }
            Op::MulAdd(a, b, c)
            | Op::NegMulAdd(a, b, c)
            | Op::MulSub(a, b, c)
            | Op::MulMul(a, b, c)
            | Op::MulDiv(a, b, c)
            | Op::MulSquareAdd(a, b, c) => [Some(a), Some(b), Some(c), None],
            Op::MulMulDiv(a, b, c, d) => [Some(a), Some(b), Some(c), Some(d)],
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
            | Op::Heaviside(a) => [Some(a), None, None, None],
            Op::Sum { .. } | Op::SumGroup { .. } => [None, None, None, None],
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
    /// already in place, one at a time, every index checked.
    fn run(&self, slots: &mut [f64]) {
        let mut next = self.first_result();
        for op in &self.ops {
            let (kind, operands) = encode(*op);
            next = exec::<Wide, _, _>(kind, &[operands], &self.terms, next, slots);
        }
    }
}

/// `L` sums side by side, term `j` of lane `l` at `terms[j * L + l]`, each
/// added left to right, the results in `L` slots from `next`.
#[inline(always)]
fn sum_lanes<const L: usize, T: TermWords, S: SlotArray + ?Sized>(
    terms: &[T],
    next: usize,
    slots: &mut S,
) {
    // -0.0 is the identity of addition, bit for bit.
    let mut acc = [-0.0f64; L];
    for row in terms.chunks_exact(L) {
        for (a, t) in acc.iter_mut().zip(row) {
            *a += t.sign() * (slots.get(t.a()) * slots.get(t.b()));
        }
    }
    for (l, &a) in acc.iter().enumerate() {
        slots.set(next + l, a);
    }
}

/// An instruction's kind without its operands: [`Program`] dispatches once
/// per run of instructions of one kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Add,
    Sub,
    Mul,
    Div,
    Neg,
    MulAdd,
    NegMulAdd,
    MulSub,
    MulMul,
    MulDiv,
    MulMulDiv,
    MulSquareAdd,
    Sum,
    SumGroup,
    Square,
    Powi,
    Powf,
    Sqrt,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Exp,
    Ln,
    Abs,
    Ramp,
    Heaviside,
}

/// An instruction as its kind and four operand words (unused words 0; a
/// `Powi` exponent as its bits).
fn encode(op: Op) -> (Kind, [u32; 4]) {
    match op {
        Op::Add(a, b) => (Kind::Add, [a, b, 0, 0]),
        Op::Sub(a, b) => (Kind::Sub, [a, b, 0, 0]),
        Op::Mul(a, b) => (Kind::Mul, [a, b, 0, 0]),
        Op::Div(a, b) => (Kind::Div, [a, b, 0, 0]),
        Op::Neg(a) => (Kind::Neg, [a, 0, 0, 0]),
        Op::MulAdd(a, b, c) => (Kind::MulAdd, [a, b, c, 0]),
        Op::NegMulAdd(a, b, c) => (Kind::NegMulAdd, [a, b, c, 0]),
        Op::MulSub(a, b, c) => (Kind::MulSub, [a, b, c, 0]),
        Op::MulMul(a, b, c) => (Kind::MulMul, [a, b, c, 0]),
        Op::MulDiv(a, b, c) => (Kind::MulDiv, [a, b, c, 0]),
        Op::MulMulDiv(a, b, c, d) => (Kind::MulMulDiv, [a, b, c, d]),
        Op::MulSquareAdd(a, x, c) => (Kind::MulSquareAdd, [a, x, c, 0]),
        Op::Sum { start, len } => (Kind::Sum, [start, len, 0, 0]),
        Op::SumGroup { start, len, lanes } => (Kind::SumGroup, [start, len, lanes, 0]),
        // Squares dominate; `powi` with a run-time exponent is a library call.
        Op::Powi(a, 2) => (Kind::Square, [a, 0, 0, 0]),
        Op::Powi(a, n) => (Kind::Powi, [a, n as u32, 0, 0]),
        Op::Powf(a, b) => (Kind::Powf, [a, b, 0, 0]),
        Op::Sqrt(a) => (Kind::Sqrt, [a, 0, 0, 0]),
        Op::Sin(a) => (Kind::Sin, [a, 0, 0, 0]),
        Op::Cos(a) => (Kind::Cos, [a, 0, 0, 0]),
        Op::Tan(a) => (Kind::Tan, [a, 0, 0, 0]),
        Op::Asin(a) => (Kind::Asin, [a, 0, 0, 0]),
        Op::Acos(a) => (Kind::Acos, [a, 0, 0, 0]),
        Op::Atan(a) => (Kind::Atan, [a, 0, 0, 0]),
        Op::Exp(a) => (Kind::Exp, [a, 0, 0, 0]),
        Op::Ln(a) => (Kind::Ln, [a, 0, 0, 0]),
        Op::Abs(a) => (Kind::Abs, [a, 0, 0, 0]),
        Op::Ramp(a) => (Kind::Ramp, [a, 0, 0, 0]),
        Op::Heaviside(a) => (Kind::Heaviside, [a, 0, 0, 0]),
    }
}

/// Executes consecutive instructions of one kind, the first writing slot
/// `next`; returns the slot after the last result.
#[inline(always)]
fn exec<E: Encoding, T: TermWords, S: SlotArray + ?Sized>(
    kind: Kind,
    operands: &[E::Operands],
    terms: &[T],
    mut next: usize,
    slots: &mut S,
) -> usize {
    // One loop per kind, so a run costs one dispatch.
    macro_rules! each {
        (|$a:ident, $b:ident, $c:ident, $d:ident| $value:expr) => {{
            for &o in operands {
                let [$a, $b, $c, $d] = E::unpack(o);
                let v = $value;
                slots.set(next, v);
                next += 1;
            }
        }};
    }
    macro_rules! s {
        ($k:expr) => {
            slots.get($k)
        };
    }
    match kind {
        Kind::Add => each!(|a, b, _c, _d| s!(a) + s!(b)),
        Kind::Sub => each!(|a, b, _c, _d| s!(a) - s!(b)),
        Kind::Mul => each!(|a, b, _c, _d| s!(a) * s!(b)),
        Kind::Div => each!(|a, b, _c, _d| s!(a) / s!(b)),
        Kind::Neg => each!(|a, _b, _c, _d| -s!(a)),
        Kind::MulAdd => each!(|a, b, c, _d| s!(a) * s!(b) + s!(c)),
        Kind::NegMulAdd => each!(|a, b, c, _d| s!(c) - s!(a) * s!(b)),
        Kind::MulSub => each!(|a, b, c, _d| s!(a) * s!(b) - s!(c)),
        Kind::MulMul => each!(|a, b, c, _d| s!(a) * s!(b) * s!(c)),
        Kind::MulDiv => each!(|a, b, c, _d| s!(a) * s!(b) / s!(c)),
        Kind::MulMulDiv => each!(|a, b, c, d| s!(a) * s!(b) * s!(c) / s!(d)),
        Kind::MulSquareAdd => each!(|a, x, c, _d| s!(a) * (s!(x) * s!(x)) + s!(c)),
        Kind::Sum => each!(|start, len, _c, _d| {
            let terms = &terms[start..start + len];
            // -0.0 is the identity of addition, bit for bit.
            terms
                .iter()
                .fold(-0.0, |acc, t| acc + t.sign() * (s!(t.a()) * s!(t.b())))
        }),
        Kind::SumGroup => {
            for &o in operands {
                let [start, len, lanes, _d] = E::unpack(o);
                let terms = &terms[start..start + len * lanes];
                // The lane count as a constant, so the lanes unroll.
                macro_rules! lanes {
                    ($($l:literal),*) => {
                        match lanes {
                            $($l => sum_lanes::<$l, _, _>(terms, next, slots),)*
                            _ => sum_lanes::<{ MAX_LANES as usize }, _, _>(terms, next, slots),
                        }
                    };
                }
                lanes!(1, 2, 3, 4, 5, 6, 7);
                next += lanes;
            }
        }
        Kind::Square => each!(|a, _b, _c, _d| s!(a) * s!(a)),
        Kind::Powi => each!(|a, n, _c, _d| s!(a).powi(n as u32 as i32)),
        Kind::Powf => each!(|a, b, _c, _d| s!(a).powf(s!(b))),
        Kind::Sqrt => each!(|a, _b, _c, _d| s!(a).sqrt()),
        Kind::Sin => each!(|a, _b, _c, _d| s!(a).sin()),
        Kind::Cos => each!(|a, _b, _c, _d| s!(a).cos()),
        Kind::Tan => each!(|a, _b, _c, _d| s!(a).tan()),
        Kind::Asin => each!(|a, _b, _c, _d| s!(a).asin()),
        Kind::Acos => each!(|a, _b, _c, _d| s!(a).acos()),
        Kind::Atan => each!(|a, _b, _c, _d| s!(a).atan()),
        Kind::Exp => each!(|a, _b, _c, _d| s!(a).exp()),
        Kind::Ln => each!(|a, _b, _c, _d| s!(a).ln()),
        Kind::Abs => each!(|a, _b, _c, _d| s!(a).abs()),
        // Both propagate NaN, like the symbolic engine.
        Kind::Ramp => each!(|a, _b, _c, _d| {
            let x = s!(a);
            if x <= 0.0 {
                0.0
            } else {
                x
            }
        }),
        Kind::Heaviside => each!(|a, _b, _c, _d| {
            let x = s!(a);
            if x > 0.0 {
                1.0
            } else if x <= 0.0 {
                0.0
            } else {
                x
            }
        }),
    }
    next
}

/// How a [`Program`] stores its instructions' operands and its terms.
trait Encoding: Clone + std::fmt::Debug {
    /// An instruction's four operand words.
    type Operands: Copy + std::fmt::Debug;
    type Term: TermWords + Copy + std::fmt::Debug;
    /// `None` when a word does not fit the encoding.
    fn operands(words: [u32; 4]) -> Option<Self::Operands>;
    fn term(t: &Term) -> Option<Self::Term>;
    fn unpack(o: Self::Operands) -> [usize; 4];
}

/// Operands as `u32` words, terms as [`Term`]s: any validated tape.
#[derive(Debug, Clone)]
struct Wide;

impl Encoding for Wide {
    type Operands = [u32; 4];
    type Term = Term;

    fn operands(words: [u32; 4]) -> Option<Self::Operands> {
        Some(words)
    }

    fn term(t: &Term) -> Option<Term> {
        Some(*t)
    }

    #[inline(always)]
    fn unpack(o: [u32; 4]) -> [usize; 4] {
        o.map(|w| w as usize)
    }
}

/// An instruction's operands as the four bytes of one `u32` (one load) and
/// a term's slots as bytes, for a tape of at most 256 slots whose words all
/// fit a byte: no index can leave a 256-slot array.
#[derive(Debug, Clone)]
struct Bytes;

impl Encoding for Bytes {
    type Operands = u32;
    type Term = ByteTerm;

    fn operands(words: [u32; 4]) -> Option<u32> {
        let mut bytes = [0u8; 4];
        for (b, w) in bytes.iter_mut().zip(words) {
            *b = u8::try_from(w).ok()?;
        }
        Some(u32::from_le_bytes(bytes))
    }

    fn term(t: &Term) -> Option<ByteTerm> {
        Some(ByteTerm {
            sign: t.sign,
            a: u8::try_from(t.a).ok()?,
            b: u8::try_from(t.b).ok()?,
        })
    }

    #[inline(always)]
    fn unpack(o: u32) -> [usize; 4] {
        o.to_le_bytes().map(usize::from)
    }
}

/// A sum's term as the evaluator reads it.
trait TermWords {
    fn a(&self) -> usize;
    fn b(&self) -> usize;
    fn sign(&self) -> f64;
}

impl TermWords for Term {
    #[inline(always)]
    fn a(&self) -> usize {
        self.a as usize
    }

    #[inline(always)]
    fn b(&self) -> usize {
        self.b as usize
    }

    #[inline(always)]
    fn sign(&self) -> f64 {
        self.sign
    }
}

/// A term of the [`Bytes`] encoding.
#[derive(Debug, Clone, Copy)]
struct ByteTerm {
    sign: f64,
    a: u8,
    b: u8,
}

impl TermWords for ByteTerm {
    #[inline(always)]
    fn a(&self) -> usize {
        usize::from(self.a)
    }

    #[inline(always)]
    fn b(&self) -> usize {
        usize::from(self.b)
    }

    #[inline(always)]
    fn sign(&self) -> f64 {
        self.sign
    }
}

/// A validated tape re-encoded for evaluation: consecutive instructions of
/// one kind one run (one dispatch). Same instructions in the same order, so
/// the same values bit for bit.
#[derive(Debug, Clone)]
struct Program<E: Encoding> {
    first_result: usize,
    /// Each run with its instructions' operands (a slice of its own, so that
    /// dispatching a run checks no bounds).
    runs: Vec<(Kind, Box<[E::Operands]>)>,
    terms: Vec<E::Term>,
}

impl<E: Encoding> Program<E> {
    /// `None` when an operand word (a slot, a term index or count, an
    /// exponent) or a term does not fit the encoding.
    fn new(tape: &Tape) -> Option<Self> {
        let mut runs: Vec<(Kind, Vec<E::Operands>)> = Vec::new();
        for &op in &tape.ops {
            let (kind, words) = encode(op);
            let words = E::operands(words)?;
            match runs.last_mut() {
                Some((k, run)) if *k == kind => run.push(words),
                _ => runs.push((kind, vec![words])),
            }
        }
        let runs = runs
            .into_iter()
            .map(|(kind, run)| (kind, run.into_boxed_slice()))
            .collect();
        let terms = tape.terms.iter().map(E::term).collect::<Option<Vec<_>>>()?;
        Some(Program {
            first_result: tape.first_result(),
            runs,
            terms,
        })
    }

    /// Runs the program over an array of a power-of-two length. Only for a
    /// validated tape whose [`Tape::scratch_len`] is at most `N`: every
    /// index is then below `N` and masking it (which lets the compiler drop
    /// the bounds checks) changes nothing.
    fn run_masked<const N: usize>(&self, slots: &mut [f64; N]) {
        self.run_on(&mut Masked(slots));
    }

    fn run_on<S: SlotArray + ?Sized>(&self, slots: &mut S) {
        let mut next = self.first_result;
        for (kind, run) in &self.runs {
            next = exec::<E, _, _>(*kind, run, &self.terms, next, slots);
        }
    }
}

/// How the evaluator reads and writes slots: checked on a slice, masked on
/// a power-of-two array.
trait SlotArray {
    fn get(&self, k: usize) -> f64;
    fn set(&mut self, k: usize, v: f64);
}

impl SlotArray for [f64] {
    #[inline(always)]
    fn get(&self, k: usize) -> f64 {
        self[k]
    }

    #[inline(always)]
    fn set(&mut self, k: usize, v: f64) {
        self[k] = v;
    }
}

/// A power-of-two slot array indexed modulo its length: no index can be out
/// of bounds, so no bounds check is compiled.
struct Masked<'a, const N: usize>(&'a mut [f64; N]);

impl<const N: usize> SlotArray for Masked<'_, N> {
    #[inline(always)]
    fn get(&self, k: usize) -> f64 {
        self.0[k & (N - 1)]
    }

    #[inline(always)]
    fn set(&mut self, k: usize, v: f64) {
        self.0[k & (N - 1)] = v;
    }
}

/// Slot-array lengths evaluated with masked indices (see [`Program::run_masked`]);
/// a tape with more slots than the largest is evaluated with checked indices.
const MASKED_LENGTHS: [usize; 7] = [64, 128, 256, 512, 1024, 2048, 4096];

/// The slot array of one validated tape of a [`TapeModel`]: parameters and
/// constants written once at construction, the state copied in per call.
/// Its length is a power of two from [`MASKED_LENGTHS`] where one is large
/// enough.
#[derive(Debug, Clone)]
struct Slots {
    values: Vec<f64>,
    program: Programs,
}

/// A tape's [`Program`] in the narrowest words it fits.
#[derive(Debug, Clone)]
enum Programs {
    /// At most 256 slots, every word below 256: run on exactly 256 slots.
    Bytes(Program<Bytes>),
    Wide(Program<Wide>),
}

impl Slots {
    fn new(tape: &Tape, parameters: &[f64]) -> Result<Self, TapeShapeError> {
        let needed = tape.scratch_len().max(parameters.len());
        let bytes = if needed <= 256 {
            Program::new(tape)
        } else {
            None
        };
        let (len, program) = match bytes {
            Some(p) => (256, Programs::Bytes(p)),
            None => {
                let len = MASKED_LENGTHS
                    .into_iter()
                    .find(|&n| n >= needed)
                    .unwrap_or(needed);
                let program = Program::new(tape)
                    .ok_or_else(|| TapeShapeError("an operand does not fit 32 bits".to_string()))?;
                (len, Programs::Wide(program))
            }
        };
        let mut values = vec![0.0; len];
        values[..parameters.len()].copy_from_slice(parameters);
        tape.prepare(&mut values);
        Ok(Slots { values, program })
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

    /// Runs the tape these slots were made for (validated, and at most as
    /// long as the slots).
    fn run(&mut self) {
        let values = self.values.as_mut_slice();
        let program = match &self.program {
            Programs::Bytes(p) => {
                if let Ok(a) = <&mut [f64; 256]>::try_from(&mut *values) {
                    return p.run_masked(a);
                }
                return p.run_on(values);
            }
            Programs::Wide(p) => p,
        };
        macro_rules! masked {
            ($($n:literal),*) => {
                match values.len() {
                    $($n => {
                        if let Ok(a) = <&mut [f64; $n]>::try_from(&mut *values) {
                            return program.run_masked(a);
                        }
                    })*
                    _ => {}
                }
            };
        }
        // The lengths of `MASKED_LENGTHS`.
        masked!(64, 128, 256, 512, 1024, 2048, 4096);
        program.run_on(values);
    }
}

/// Work buffers of a [`TapeModel`], allocated once at construction so that
/// neither the right-hand side nor the tyre outputs allocate per call.
#[derive(Debug, Clone)]
struct Scratch {
    rhs: Slots,
    outputs: Slots,
    /// Flat `(F_r, F_s, k_s)` triples of every tyre, then flat
    /// `(deflection, rate, force)` triples of every element.
    flat: Vec<f64>,
}

/// A model evaluated from tapes. Both tapes read the input vector
/// `[parameters..., state..., x_r...]`, where the parameters are whatever
/// the tapes were compiled to read (the generator passes the hoisted
/// parameter-only constants of the model, computed once per parameter set).
/// The right-hand-side tape writes `Xdot`, the output tape writes
/// `(F_r, F_s, k_s)` for every tyre in turn, then `(deflection, rate, force)`
/// for every element output.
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
        let flat = vec![0.0; 3 * (description.tyres.len() + description.elements.len())];
        if outputs.outputs.len() != flat.len() {
            return Err(TapeShapeError(format!(
                "the output tape has {} outputs for {} tyres and {} element outputs",
                outputs.outputs.len(),
                description.tyres.len(),
                description.elements.len()
            )));
        }
        let scratch = Scratch {
            rhs: Slots::new(&rhs, &parameters)?,
            outputs: Slots::new(&outputs, &parameters)?,
            flat,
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
        slots.run();
        self.rhs.read_outputs(&slots.values, dstate);
    }

    fn tyre_outputs(&self, _t: f64, state: &[f64], input: &[f64], out: &mut [TyreOutput]) {
        let mut guard = self.scratch.borrow_mut();
        let Scratch {
            outputs: slots,
            flat,
            ..
        } = &mut *guard;
        slots.load(self.parameters.len(), state, input);
        slots.run();
        self.outputs.read_outputs(&slots.values, flat);
        for (o, flat) in out.iter_mut().zip(flat.chunks_exact(3)) {
            *o = TyreOutput {
                radial_force: flat[0],
                lateral_force: flat[1],
                cornering_stiffness: flat[2],
            };
        }
    }

    fn element_outputs(&self, _t: f64, state: &[f64], input: &[f64], out: &mut [ElementOutput]) {
        let mut guard = self.scratch.borrow_mut();
        let Scratch {
            outputs: slots,
            flat,
            ..
        } = &mut *guard;
        slots.load(self.parameters.len(), state, input);
        slots.run();
        self.outputs.read_outputs(&slots.values, flat);
        let skip = 3 * self.description.tyres.len();
        for (o, flat) in out
            .iter_mut()
            .zip(flat.get(skip..).unwrap_or(&[]).chunks_exact(3))
        {
            *o = ElementOutput {
                deflection: flat[0],
                rate: flat[1],
                force: flat[2],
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
                body: "body".into(),
            }],
            tyres: vec!["p".into()],
            elements: vec![],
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
                Op::MulMulDiv(0, 1, 0, 1),    // 12: a b a / b
                Op::MulSquareAdd(0, 1, 2),    // 13: a b^2 + c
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
            outputs: vec![4, 5, 6, 7, 8, 9, 10, 11, 12, 13],
        };
        tape.validate().unwrap();
        let mut scratch = vec![0.0; tape.scratch_len()];
        let mut out = [0.0; 10];
        tape.eval(&[2.0, 3.0, 1.0], &mut scratch, &mut out);
        assert_eq!(
            out,
            [
                7.0,
                -5.0,
                -7.0 / 5.0,
                7.0 / 5.0,
                5.0,
                6.0,
                6.0,
                6.0,
                4.0,
                19.0
            ]
        );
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

    /// A model whose right-hand side is `k + k + ... + k` (`n` additions,
    /// one run of one class) and `zdot`; inputs `[k, zdot, z, z_r]`.
    fn chain(n: usize) -> TapeModel {
        let description = model().description;
        let mut ops = vec![Op::Add(0, 0)];
        ops.extend((1..n).map(|i| Op::Add(4 + i as u32 - 1, 0)));
        let tape = Tape {
            n_inputs: 4,
            constants: vec![],
            ops,
            terms: vec![],
            outputs: vec![4 + n as u32 - 1, 1],
        };
        let outputs = Tape {
            outputs: vec![4, 4, 4],
            ..tape.clone()
        };
        TapeModel::new(description, vec![3.0], tape, outputs).unwrap()
    }

    #[test]
    fn short_and_long_runs_with_masked_and_checked_slots_agree_with_eval() {
        // 100 ops run byte-encoded on 256 slots, 300 ops with u32 words on
        // a masked array of 512 slots; 5000 ops exceed the largest masked
        // length and run with checked indices.
        for (n, len, bytes) in [(100, 256, true), (300, 512, false), (5000, 5004, false)] {
            let m = chain(n);
            {
                let scratch = m.scratch.borrow();
                assert_eq!(scratch.rhs.values.len(), len, "{n} additions");
                assert_eq!(
                    matches!(scratch.rhs.program, Programs::Bytes(_)),
                    bytes,
                    "{n} additions"
                );
            }
            let mut d = [0.0; 2];
            m.rhs(0.0, &[0.5, 1.0], &[2.0], &mut d);
            assert_eq!(d, [3.0 * (n + 1) as f64, 0.5], "{n} additions");
            let tape = m.rhs_tape();
            let mut scratch = vec![0.0; tape.scratch_len()];
            let mut out = [0.0; 2];
            tape.eval(&[3.0, 0.5, 1.0, 2.0], &mut scratch, &mut out);
            assert_eq!(out, d);
        }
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
