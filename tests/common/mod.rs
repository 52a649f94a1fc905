//! Helpers shared by the hand-derived matrix tests.

// Each test crate uses a different subset of these helpers.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use generator::derive::Derivation;
use generator::symbolic::{parse, ExprId};
use model_spec::embedded_spec;
use std::collections::BTreeMap;

/// A hand-written 3x3 matrix, as expression strings of the spec language.
pub type HandMatrix = [[&'static str; 3]; 3];

/// The derivation of an embedded spec.
pub fn derivation(name: &str) -> Derivation {
    let spec = embedded_spec(name).expect("embedded").expect("loads");
    generator::derive(&spec).expect("derives")
}

/// Parses a hand-written matrix into the derivation's context.
pub fn parse_matrix(d: &mut Derivation, m: &HandMatrix) -> Vec<Vec<ExprId>> {
    m.iter()
        .map(|row| {
            row.iter()
                .map(|s| {
                    parse(&mut d.vehicle.ctx, s)
                        .expect("hand expression parses")
                        .expr
                })
                .collect()
        })
        .collect()
}

/// The generator names each tyre's stiffness at preload `ks0_<tyre>`; the
/// hand derivations name one per pair, `ks<pair>`.
pub fn pair_stiffness_map(d: &mut Derivation) -> BTreeMap<ExprId, ExprId> {
    let mut map = BTreeMap::new();
    for t in d.vehicle.tyres.clone() {
        let from = d.vehicle.ctx.symbol(&format!("ks0_{}", t.name));
        let to = d.vehicle.ctx.symbol(&format!("ks{}", t.pair));
        map.insert(from, to);
    }
    map
}

/// The generator's model-1 matrices, labelled like the hand ones. The
/// input matrices (coordinates x tyres) enter through a rigid motion of the
/// cross-section, `w = G x_r`: `K_input G` and `C_input G` are square.
pub fn generated_matrices(d: &mut Derivation) -> Vec<(&'static str, Vec<Vec<ExprId>>)> {
    let l = d.linear.clone();
    let ctx = &mut d.vehicle.ctx;
    let mut times_gain = |m: &[Vec<ExprId>]| -> Vec<Vec<ExprId>> {
        m.iter()
            .map(|row| {
                (0..l.section_gain.first().map_or(0, Vec::len))
                    .map(|j| {
                        let terms: Vec<ExprId> = row
                            .iter()
                            .zip(&l.section_gain)
                            .map(|(&k, g)| ctx.mul(k, g[j]))
                            .collect();
                        let sum = ctx.sum(&terms);
                        ctx.expand(sum)
                    })
                    .collect()
            })
            .collect()
    };
    let k_section = times_gain(&l.input_stiffness);
    let c_section = times_gain(&l.input_damping);
    vec![
        ("M", l.mass.clone()),
        ("C", l.damping.clone()),
        ("K", l.stiffness.clone()),
        ("C_nc", l.slip_damping.clone()),
        ("Cbar", l.total_damping.clone()),
        ("K_input G", k_section),
        ("C_input G", c_section),
    ]
}

/// A small deterministic generator (xorshift), so random points reproduce.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}
