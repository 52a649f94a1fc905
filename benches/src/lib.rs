//! Shared pieces of the benchmarks: the hand-written baselines of model 4
//! of the paper spec ([`hand`]) and of the suspended bogie
//! ([`hand_suspended`]), the synthetic many-tyre specs ([`synthetic`]), the states the
//! right-hand sides are compared and timed at, and the agreement check that
//! every right-hand-side benchmark runs before it times anything.

pub mod hand;
pub mod hand_full_vehicle;
pub mod hand_suspended;
pub mod synthetic;
pub mod train;

use generated::paper::{Model4, Params};
use runtime::{Model, TapeModel, TyreOutput};

/// Relative tolerance of the agreement checks (the 1e-12).
pub const TOLERANCE: f64 = 1e-12;

/// The fixed, non-trivial state `X = (ydot, zdot, thetadot, y, z, theta)` and
/// input `u = (w, wdot)` of the six tyres the right-hand sides are timed at:
/// every coordinate, rate and input away from zero, every radial force
/// positive.
pub fn fixed_state() -> ([f64; 6], [f64; 12]) {
    (
        [0.02, -0.01, 0.015, 3e-3, -2e-3, 4e-3],
        [
            1e-3, -2e-3, -1e-2, 1e-2, -9e-3, 8e-3, 0.01, -0.02, 0.03, -0.01, 0.02, -0.03,
        ],
    )
}

/// A splitmix64 stream of numbers in `[-1, 1)` from a fixed seed, so every
/// run checks the same states.
pub fn uniform_stream(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// `n` pseudo-random states and inputs of the size of the paper's transients
/// (displacements up to 10 mm / 10 mrad, rates up to 0.1 m/s / 0.1 rad/s),
/// from a fixed seed ([`uniform_stream`]), so every run checks the same states.
pub fn random_states(n: usize, seed: u64) -> Vec<([f64; 6], [f64; 12])> {
    let mut uniform = uniform_stream(seed);
    (0..n)
        .map(|_| {
            let x = [
                0.1 * uniform(),
                0.1 * uniform(),
                0.1 * uniform(),
                1e-2 * uniform(),
                1e-2 * uniform(),
                1e-2 * uniform(),
            ];
            let u: [f64; 12] = std::array::from_fn(|k| if k < 6 { 1e-2 } else { 0.1 } * uniform());
            (x, u)
        })
        .collect()
}

/// The fixed state followed by `n_random` random ones.
pub fn check_states(n_random: usize) -> Vec<([f64; 6], [f64; 12])> {
    let mut states = vec![fixed_state()];
    states.extend(random_states(n_random, 0x5EED));
    states
}

/// Largest componentwise relative difference `|a - b| / max(|a|, |b|)`
/// (zero where both are zero).
pub fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(&a, &b)| {
            let scale = a.abs().max(b.abs());
            if scale == 0.0 {
                0.0
            } else {
                (a - b).abs() / scale
            }
        })
        .fold(0.0, f64::max)
}

/// Normwise relative difference `max |a - b| / max(max |a|, max |b|)`.
///
/// The derivative is compared normwise: a component that is a near-cancelling
/// sum (the vertical acceleration `(2 F_p - M g + ...) / M` at a state where
/// the terms of about `1.4e5 N` cancel to a few newtons) carries a rounding
/// error of an ulp of its terms, which componentwise can exceed 1e-12 of the
/// small result without either implementation being wrong.
pub fn normwise_difference(a: &[f64], b: &[f64]) -> f64 {
    let norm = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let scale = norm(a).max(norm(b));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    if scale == 0.0 {
        diff
    } else {
        diff / scale
    }
}

/// How far an implementation is from the generated code over a set of states.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Agreement {
    /// Largest normwise relative difference of the derivative.
    pub rhs_normwise: f64,
    /// Largest componentwise relative difference of the derivative
    /// (informative: see [`normwise_difference`]).
    pub rhs_componentwise: f64,
    /// Largest componentwise relative difference of the tyre outputs.
    pub tyres: f64,
}

impl Agreement {
    /// Within [`TOLERANCE`]: the derivative normwise, the tyre outputs
    /// componentwise.
    pub fn within_tolerance(&self) -> bool {
        self.rhs_normwise <= TOLERANCE && self.tyres <= TOLERANCE
    }
}

impl std::fmt::Display for Agreement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "rhs {:.1e} normwise ({:.1e} componentwise), tyre outputs {:.1e}",
            self.rhs_normwise, self.rhs_componentwise, self.tyres
        )
    }
}

/// The tyre outputs flattened as `(F_r, F_s, k_s)` per tyre.
pub fn flatten(outputs: &[TyreOutput]) -> Vec<f64> {
    outputs
        .iter()
        .flat_map(|o| [o.radial_force, o.lateral_force, o.cornering_stiffness])
        .collect()
}

/// The three implementations of model 4 of the paper spec at the reference
/// parameters.
#[derive(Debug, Clone)]
pub struct Implementations {
    /// The checked-in generated code.
    pub generated: Model4,
    /// The hand-written baseline.
    pub hand: hand::Hand,
    /// The runtime's tape of the same derivation.
    pub tape: TapeModel,
}

impl Implementations {
    /// Builds all three from the reference parameters and the embedded spec.
    pub fn new() -> Result<Self, String> {
        let params = Params::default();
        let generated = Model4::new(params).map_err(|e| e.to_string())?;
        let hand = hand::Hand::new(&params);
        let derivation = paper_derivation()?;
        let tape = generator::tape::tape_model(&derivation, 4).map_err(|e| e.to_string())?;
        Ok(Implementations {
            generated,
            hand,
            tape,
        })
    }

    /// How far the hand-written model and the tape are from the generated
    /// code over `states`: `[hand-written, tape]`.
    pub fn differences(&self, states: &[([f64; 6], [f64; 12])]) -> [Agreement; 2] {
        let mut worst = [Agreement::default(); 2];
        for (x, x_r) in states {
            let g_rhs = self.generated.rhs(0.0, x, x_r);
            let g_tyres = flatten(&self.generated.tyre_outputs(0.0, x, x_r));
            let h_rhs = self.hand.rhs(0.0, x, x_r);
            let h_tyres = flatten(&self.hand.tyre_outputs(0.0, x, x_r));
            let mut t_rhs = [0.0; 6];
            Model::rhs(&self.tape, 0.0, x, x_r, &mut t_rhs);
            let mut t_out = [TyreOutput::default(); 6];
            Model::tyre_outputs(&self.tape, 0.0, x, x_r, &mut t_out);
            let t_tyres = flatten(&t_out);
            let pairs = [(h_rhs, h_tyres), (t_rhs, t_tyres)];
            for (w, (rhs, tyres)) in worst.iter_mut().zip(pairs) {
                w.rhs_normwise = w.rhs_normwise.max(normwise_difference(&g_rhs, &rhs));
                w.rhs_componentwise = w.rhs_componentwise.max(relative_difference(&g_rhs, &rhs));
                w.tyres = w.tyres.max(relative_difference(&g_tyres, &tyres));
            }
        }
        worst
    }

    /// Checks that the three agree to [`TOLERANCE`] at the fixed state
    /// (componentwise, derivative and tyre outputs) and at `n_random` random
    /// states (see [`Agreement::within_tolerance`]); the error names the
    /// disagreement.
    pub fn check(&self, n_random: usize) -> Result<[Agreement; 2], String> {
        let names = ["hand-written", "tape"];
        let fixed = self.differences(&[fixed_state()]);
        for (name, a) in names.iter().zip(fixed) {
            if !(a.rhs_componentwise <= TOLERANCE && a.tyres <= TOLERANCE) {
                return Err(format!(
                    "{name} model 4 disagrees with the generated code at the fixed state: {a}"
                ));
            }
        }
        let worst = self.differences(&check_states(n_random));
        for (name, a) in names.iter().zip(worst) {
            if !a.within_tolerance() {
                return Err(format!(
                    "{name} model 4 disagrees with the generated code: {a}"
                ));
            }
        }
        Ok(worst)
    }
}

/// Model 4 of the second vehicle, the `suspended` spec: the checked-in
/// generated code and the hand-written baseline at one parameter set.
#[derive(Debug, Clone)]
pub struct Suspended {
    /// The checked-in generated code.
    pub generated: generated::suspended::Model4,
    /// The hand-written baseline.
    pub hand: hand_suspended::HandSuspended,
}

impl Suspended {
    /// Both at `params`; the error is the generated model's (a non-finite
    /// parameter-only constant).
    pub fn new(params: generated::suspended::Params) -> Result<Self, String> {
        let generated = generated::suspended::Model4::new(params).map_err(|e| e.to_string())?;
        Ok(Suspended {
            generated,
            hand: hand_suspended::HandSuspended::new(&params),
        })
    }

    /// How far the hand-written model is from the generated code over
    /// `states`.
    pub fn difference(&self, states: &[([f64; 6], [f64; 12])]) -> Agreement {
        let mut worst = Agreement::default();
        for (x, u) in states {
            let g_rhs = self.generated.rhs(0.0, x, u);
            let h_rhs = self.hand.rhs(0.0, x, u);
            let g_tyres = flatten(&self.generated.tyre_outputs(0.0, x, u));
            let h_tyres = flatten(&self.hand.tyre_outputs(0.0, x, u));
            worst.rhs_normwise = worst.rhs_normwise.max(normwise_difference(&g_rhs, &h_rhs));
            worst.rhs_componentwise = worst
                .rhs_componentwise
                .max(relative_difference(&g_rhs, &h_rhs));
            worst.tyres = worst.tyres.max(relative_difference(&g_tyres, &h_tyres));
        }
        worst
    }

    /// Checks agreement to [`TOLERANCE`] at the fixed state (componentwise)
    /// and at `n_random` random states (see [`Agreement::within_tolerance`]);
    /// the error names the disagreement.
    pub fn check(&self, n_random: usize) -> Result<Agreement, String> {
        let fixed = self.difference(&[fixed_state()]);
        if !(fixed.rhs_componentwise <= TOLERANCE && fixed.tyres <= TOLERANCE) {
            return Err(format!(
                "hand-written suspended model 4 disagrees with the generated code at the fixed state: {fixed}"
            ));
        }
        let worst = self.difference(&check_states(n_random));
        if !worst.within_tolerance() {
            return Err(format!(
                "hand-written suspended model 4 disagrees with the generated code: {worst}"
            ));
        }
        Ok(worst)
    }
}

/// The embedded paper spec, loaded and derived.
pub fn paper_derivation() -> Result<generator::Derivation, String> {
    let spec = model_spec::embedded_spec("paper")
        .ok_or("the paper spec is not embedded")?
        .map_err(|e| e.render(false))?;
    generator::derive(&spec).map_err(|e| e.render(false))
}

/// Parse, derive, emit and format all four models of a spec from its TOML
/// text ("generation"); returns the emitted Rust source.
pub fn generate(name: &str, text: &str) -> Result<String, String> {
    let spec = model_spec::load_str(name, text).map_err(|e| e.render(false))?;
    let derivation = generator::derive(&spec).map_err(|e| e.render(false))?;
    generator::emit_spec(&derivation, &generator::EmitOptions::default()).map_err(|e| e.to_string())
}

/// Size of emitted code: lines and `let` bindings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CodeSize {
    /// Lines of the emitted source.
    pub lines: usize,
    /// Statements starting with `let ` (the formatted code has one per line).
    pub lets: usize,
}

/// Counts lines and `let` bindings of emitted source.
pub fn code_size(source: &str) -> CodeSize {
    CodeSize {
        lines: source.lines().count(),
        lets: source
            .lines()
            .filter(|l| l.trim_start().starts_with("let "))
            .count(),
    }
}

/// The paper spec's TOML text (embedded in `model-spec`).
pub fn paper_text() -> Result<&'static str, String> {
    model_spec::EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == "paper")
        .map(|(_, t)| *t)
        .ok_or_else(|| "the paper spec is not embedded".to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_hand_written_and_tape_agree() {
        let imps = Implementations::new().unwrap();
        let worst = imps.check(200).unwrap();
        assert!(worst.iter().all(Agreement::within_tolerance), "{worst:?}");
    }

    #[test]
    fn tyre_by_tyre_variant_agrees() {
        let imps = Implementations::new().unwrap();
        let direct = hand::Direct(imps.hand);
        for (x, x_r) in check_states(200) {
            let g = imps.generated.rhs(0.0, &x, &x_r);
            let d = direct.rhs(0.0, &x, &x_r);
            assert!(normwise_difference(&g, &d) <= TOLERANCE);
        }
    }

    #[test]
    fn fixed_state_is_non_trivial() {
        let imps = Implementations::new().unwrap();
        let (x, x_r) = fixed_state();
        let xdot = imps.generated.rhs(0.0, &x, &x_r);
        assert!(xdot.iter().all(|v| v.abs() > 1e-6), "{xdot:?}");
        for o in imps.generated.tyre_outputs(0.0, &x, &x_r) {
            assert!(o.radial_force > 0.0);
            assert!(o.lateral_force.abs() > 1.0);
        }
    }

    #[test]
    fn equilibrium_is_at_rest() {
        let imps = Implementations::new().unwrap();
        let xdot = imps.hand.rhs(0.0, &[0.0; 6], &[0.0; 12]);
        assert!(xdot.iter().all(|v| v.abs() < 1e-12), "{xdot:?}");
    }

    #[test]
    fn reference_preloads_and_stiffnesses() {
        // MODEL.md section 8: F0_q = 13542.49 N, ksp = 314311.1 N/rad,
        // ksq = 90000 N/rad.
        let imps = Implementations::new().unwrap();
        let out = imps.hand.tyre_outputs(0.0, &[0.0; 6], &[0.0; 12]);
        assert!((out[0].radial_force - 68670.0).abs() < 1e-9);
        assert!((out[2].radial_force - 13542.49).abs() < 0.01);
        assert!((out[0].cornering_stiffness - 314311.1).abs() < 0.1);
        assert!((out[2].cornering_stiffness - 90000.0).abs() < 1e-6);
    }

    #[test]
    fn code_size_counts_lets() {
        let s = code_size("fn f() {\n    let a = 1;\n    let b = a;\n    b\n}\n");
        assert_eq!(s, CodeSize { lines: 5, lets: 2 });
    }

    #[test]
    fn paper_generation_runs() {
        let source = generate("paper.toml", paper_text().unwrap()).unwrap();
        let size = code_size(&source);
        assert!(size.lines > 500 && size.lets > 100, "{size:?}");
    }
}

/// Out-of-line copies of the two compiled right-hand sides, so their machine
/// code can be read and counted (`cargo rustc --profile bench -p benchmarks
/// --lib -- --emit asm`); see BENCHMARKS.md.
pub mod probes {
    use generated::paper::Model4;

    /// The generated model 4 right-hand side, not inlined.
    #[inline(never)]
    pub fn generated_rhs(m: &Model4, x: &[f64; 6], x_r: &[f64; 12]) -> [f64; 6] {
        m.rhs(0.0, x, x_r)
    }

    /// The tyre-by-tyre hand-written right-hand side, not inlined.
    #[inline(never)]
    pub fn direct_rhs(m: &crate::hand::Direct, x: &[f64; 6], x_r: &[f64; 12]) -> [f64; 6] {
        m.rhs(0.0, x, x_r)
    }

    /// The hand-written model 4 right-hand side, not inlined.
    #[inline(never)]
    pub fn hand_rhs(m: &crate::hand::Hand, x: &[f64; 6], x_r: &[f64; 12]) -> [f64; 6] {
        m.rhs(0.0, x, x_r)
    }

    /// The suspended bogie's generated model 4 right-hand side, not inlined.
    #[inline(never)]
    pub fn suspended_generated_rhs(
        m: &generated::suspended::Model4,
        x: &[f64; 6],
        x_r: &[f64; 12],
    ) -> [f64; 6] {
        m.rhs(0.0, x, x_r)
    }

    /// The suspended bogie's tyre-by-tyre hand-written right-hand side, not
    /// inlined.
    #[inline(never)]
    pub fn suspended_direct_rhs(
        m: &crate::hand_suspended::DirectSuspended,
        x: &[f64; 6],
        x_r: &[f64; 12],
    ) -> [f64; 6] {
        m.rhs(0.0, x, x_r)
    }

    /// The suspended bogie's hand-written model 4 right-hand side, not
    /// inlined.
    #[inline(never)]
    pub fn suspended_hand_rhs(
        m: &crate::hand_suspended::HandSuspended,
        x: &[f64; 6],
        x_r: &[f64; 12],
    ) -> [f64; 6] {
        m.rhs(0.0, x, x_r)
    }
}
