//! Two-lane `f64` vectors for generated right-hand sides (docs/architecture.md,
//! "Lanes"): where a vehicle has two bodies of the same make (the two bogies
//! of a car), the generator computes each pair of isomorphic statements once
//! on a [`F64x2`], the first body in lane 0 and the second in lane 1.
//!
//! Every operation here rounds each lane exactly as the scalar operation does
//! (IEEE 754 addition, subtraction, multiplication, division and square root
//! per lane; the other functions are the scalar `f64` methods applied to each
//! lane), so a paired right-hand side gives bit for bit the values of the
//! scalar one.

/// Two `f64` lanes: SSE2 registers on x86-64 (NEON on AArch64, a plain pair
/// elsewhere), from the `wide` crate.
pub use wide::f64x2 as F64x2;

/// `[a, b]`.
#[inline(always)]
pub fn pair(a: f64, b: f64) -> F64x2 {
    F64x2::from_array([a, b])
}

/// Both lanes, `[lane 0, lane 1]`.
#[inline(always)]
pub fn split(v: F64x2) -> [f64; 2] {
    v.to_array()
}

/// `f` applied to each lane: for the functions without a vector instruction
/// (`sin`, `cos`, ...), the same value as the scalar call.
#[inline(always)]
pub fn map(v: F64x2, f: fn(f64) -> f64) -> F64x2 {
    let [a, b] = v.to_array();
    F64x2::from_array([f(a), f(b)])
}

/// `v * v`: what `x.powi(2)` computes for each lane.
#[inline(always)]
pub fn square(v: F64x2) -> F64x2 {
    v * v
}

/// `x.powi(n)` for each lane.
#[inline(always)]
pub fn powi(v: F64x2, n: i32) -> F64x2 {
    let [a, b] = v.to_array();
    F64x2::from_array([a.powi(n), b.powi(n)])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane rounds as the scalar operation: awkward operands (a
    /// subnormal, values whose products and quotients round, a negative
    /// zero) give identical bits.
    #[test]
    fn lanes_round_as_scalars() {
        let xs = [0.1, -3.7e-310, 1.0 / 3.0, 2.5e300, -0.0, 7.0, 0.0];
        let ys = [0.2, 5.0e-1, -1.0e-7, 3.0, 1.5, -0.0, 0.0];
        for (&a, &b) in xs.iter().zip(&ys) {
            for (&c, &d) in ys.iter().zip(xs.iter().rev()) {
                let (u, v) = (pair(a, c), pair(b, d));
                let lanes = [
                    (split(u + v), [a + b, c + d]),
                    (split(u - v), [a - b, c - d]),
                    (split(u * v), [a * b, c * d]),
                    (split(u / v), [a / b, c / d]),
                    (split(-u), [-a, -c]),
                    (split(u.abs().sqrt()), [a.abs().sqrt(), c.abs().sqrt()]),
                    (split(u * 2.5), [a * 2.5, c * 2.5]),
                    (split(2.5 - u), [2.5 - a, 2.5 - c]),
                    (split(square(u)), [a.powi(2), c.powi(2)]),
                    (split(powi(u, 3)), [a.powi(3), c.powi(3)]),
                    (split(map(u, f64::sin)), [a.sin(), c.sin()]),
                ];
                for (got, want) in lanes {
                    assert_eq!(
                        got.map(f64::to_bits),
                        want.map(f64::to_bits),
                        "{a} {b} {c} {d}"
                    );
                }
            }
        }
    }
}
