//! Sine and cosine for generated right-hand sides: one routine for a scalar
//! and for two lanes ([`F64x2`]), so a paired right-hand side keeps giving
//! the scalar one's values bit for bit.
//!
//! Why not libm: a body's rotation needs the sine and cosine of each of its
//! angles, and in the full vehicle's right-hand side the platform's
//! `sincos` calls (glibc: about 11 ns a value alone) cost far more, since a
//! call spills the live vector registers (BENCHMARKS.md section 13);
//! `wide`'s vector `sin_cos` rounds through scalar code without SSE4.1 and
//! took 15 ns a pair. This one is branch-free arithmetic on both lanes
//! (docs/architecture.md, "Trigonometry"):
//!
//! - range reduction `|x| = n pi/2 + r`, `|r| <= pi/4`, with `pi/2` in the
//!   parts of fdlibm's `__ieee754_rem_pio2` (`pio2_1`, `pio2_2`, `pio2_3`
//!   of 33 bits, so `n p` is exact for `n < 2^20`, and the tail `pio2_3t`),
//!   subtracted in turn (Cody-Waite);
//! - the kernels of fdlibm's `k_sin.c` and `k_cos.c` (Sun Microsystems,
//!   FreeBSD msun: minimax polynomials on `[-pi/4, pi/4]`, error below one
//!   ulp), with a zero tail;
//! - the quadrant `n mod 4` swaps and negates them, and the sign of `x`
//!   goes to the sine.
//!
//! For `|x| <= pi/4` no reduction happens (`n = 0`) and the result is the
//! fdlibm kernel's. Beyond [`REDUCTION_LIMIT`], and for NaN and infinities,
//! the values are the platform's `sin` and `cos`. The tests below bound the
//! difference from libm: 1 ulp for `|x| <= pi/4`, 2 ulp up to the limit.

// fdlibm's constants as it publishes them; each literal rounds to its double.
#![allow(clippy::excessive_precision)]

use crate::lanes::F64x2;
use std::ops::{Add, Mul, Sub};

/// The largest `|x|` reduced here (`2^18`, so `n < 2^18 * 2 / pi < 2^20`
/// keeps `n p1` exact); larger angles use the platform's libm.
pub const REDUCTION_LIMIT: f64 = 262_144.0;

// fdlibm e_rem_pio2.c (pio2_1, pio2_2, pio2_3 and the tail pio2_3t).
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
const PIO2_3T: f64 = 8.478_427_660_368_899_569_97e-32;
// `x + 1.5 * 2^52 - 1.5 * 2^52` rounds `x` to the nearest integer (ties to
// even) for `|x| < 2^51`; the low bits of the sum are that integer mod 4.
const ROUNDING: f64 = 6_755_399_441_055_744.0;
// fdlibm k_sin.c.
const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
// fdlibm k_cos.c.
const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// What the kernel needs of a scalar or a pair: IEEE arithmetic per lane and
/// the quadrant's swap and signs.
trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Mul<f64, Output = Self>
{
    fn splat(v: f64) -> Self;
    fn abs(self) -> Self;
    /// `(sin, cos)` of `x = +-(n pi/2 + r)` from those of `r`, `rounded`
    /// being `n + ROUNDING` (its low bits are `n mod 4`): the quadrant swaps
    /// and negates them, and the sign of `x` goes to the sine.
    fn quadrant(x: Self, rounded: Self, sin: Self, cos: Self) -> (Self, Self);
}

impl Real for f64 {
    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }

    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }

    #[inline(always)]
    fn quadrant(x: f64, rounded: f64, sin: f64, cos: f64) -> (f64, f64) {
        let q = rounded.to_bits();
        let (s, c) = if q & 1 == 1 { (cos, sin) } else { (sin, cos) };
        let sin_sign = ((q & 2) << 62) ^ (x.to_bits() & (1 << 63));
        let cos_sign = (q.wrapping_add(1) & 2) << 62;
        (
            f64::from_bits(s.to_bits() ^ sin_sign),
            f64::from_bits(c.to_bits() ^ cos_sign),
        )
    }
}

impl Real for F64x2 {
    #[inline(always)]
    fn splat(v: f64) -> F64x2 {
        F64x2::splat(v)
    }

    #[inline(always)]
    fn abs(self) -> F64x2 {
        F64x2::abs(self)
    }

    #[inline(always)]
    fn quadrant(x: F64x2, rounded: F64x2, sin: F64x2, cos: F64x2) -> (F64x2, F64x2) {
        use wide::u64x2;
        let q = rounded.to_bits();
        let odd = F64x2::from_bits((q & u64x2::splat(1)).simd_eq(u64x2::splat(1)));
        let s = odd.select(cos, sin);
        let c = odd.select(sin, cos);
        let sign = x.to_bits() & u64x2::splat(1 << 63);
        let sin_sign = F64x2::from_bits(((q & u64x2::splat(2)) << 62) ^ sign);
        let cos_sign = F64x2::from_bits(((q + u64x2::splat(1)) & u64x2::splat(2)) << 62);
        (s ^ sin_sign, c ^ cos_sign)
    }
}

/// fdlibm's kernels at the reduced argument `|r| <= pi/4`.
#[inline(always)]
fn polynomials<T: Real>(r: T) -> (T, T) {
    let z = r * r;
    let w = z * z;
    // k_sin.c with a zero tail: r + r^3 (S1 + z P(z)).
    let p = T::splat(S2) + z * (T::splat(S3) + z * S4) + z * w * (T::splat(S5) + z * S6);
    let sin = r + z * r * (T::splat(S1) + z * p);
    // k_cos.c with a zero tail: 1 - z/2 + z Q(z), the `1 - z/2` split so
    // that its rounding error is added back.
    let q = z * (T::splat(C1) + z * (T::splat(C2) + z * C3))
        + w * w * (T::splat(C4) + z * (T::splat(C5) + z * C6));
    let half_z = z * 0.5;
    let one_minus = T::splat(1.0) - half_z;
    let cos = one_minus + (((T::splat(1.0) - one_minus) - half_z) + z * q);
    (sin, cos)
}

/// `x = +-(n pi/2 + r)` reduced for `|x|`, which makes the sine exactly
/// odd (and `sin(-0) = -0`): `(n + ROUNDING, r)`, `|r| <= pi/4`.
#[inline(always)]
fn reduce<T: Real>(x: T) -> (T, T) {
    let x = x.abs();
    let rounded = x * TWO_OVER_PI + T::splat(ROUNDING);
    let n = rounded - T::splat(ROUNDING);
    // `x - n p1` and each `n p` are exact; the later parts are far below the
    // first difference, so each subtraction rounds once.
    (
        rounded,
        x - n * PIO2_1 - n * PIO2_2 - n * PIO2_3 - n * PIO2_3T,
    )
}

/// `(sin x, cos x)` for `|x| <= REDUCTION_LIMIT`, lane by lane.
#[inline(always)]
fn kernel<T: Real>(x: T) -> (T, T) {
    let (rounded, r) = reduce(x);
    let (sin, cos) = polynomials(r);
    T::quadrant(x, rounded, sin, cos)
}

/// `(sin x, cos x)` of one angle: what each lane of [`sin_cos_batch`] gives.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // NaN fails the comparison: libm's path too.
    if x.abs() <= REDUCTION_LIMIT {
        kernel(x)
    } else {
        platform(x)
    }
}

/// libm's `(sin x, cos x)`, out of the right-hand side's way.
#[cold]
#[inline(never)]
fn platform(x: f64) -> (f64, f64) {
    (x.sin(), x.cos())
}

/// `(sin, cos)` of every lane of `N` pairs at once: lane by lane the values
/// of [`sin_cos`]. One kernel is a chain of about sixty dependent operations;
/// written step by step over all pairs, the chains of the `N` pairs
/// interleave and the processor overlaps them, where `N` separate calls
/// would wait on each chain in turn.
#[inline(always)]
pub fn sin_cos_batch<const N: usize>(v: [F64x2; N]) -> ([F64x2; N], [F64x2; N]) {
    let limit = F64x2::splat(REDUCTION_LIMIT);
    if !v.iter().all(|x| x.abs().simd_le(limit).all()) {
        return platform_batch(v);
    }
    // The same steps as `kernel`, each over all vectors before the next.
    let reduced = v.map(reduce);
    let values = reduced.map(|(_, r)| polynomials(r));
    let both: [(F64x2, F64x2); N] = std::array::from_fn(|k| {
        <F64x2 as Real>::quadrant(v[k], reduced[k].0, values[k].0, values[k].1)
    });
    (both.map(|b| b.0), both.map(|b| b.1))
}

/// [`sin_cos_batch`]'s path for an angle beyond the reduction limit or NaN.
#[cold]
#[inline(never)]
fn platform_batch<const N: usize>(v: [F64x2; N]) -> ([F64x2; N], [F64x2; N]) {
    let both = v.map(|x| {
        let [a, b] = x.to_array();
        let ((sa, ca), (sb, cb)) = (sin_cos(a), sin_cos(b));
        (F64x2::from_array([sa, sb]), F64x2::from_array([ca, cb]))
    });
    (both.map(|p| p.0), both.map(|p| p.1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place of the larger magnitude.
    fn ulps(a: f64, b: f64) -> f64 {
        let scale = a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
        let ulp = f64::from_bits(scale.to_bits() + 1) - scale;
        (a - b).abs() / ulp
    }

    /// A deterministic, evenly spread stream in [0, 1): the additive
    /// recurrence of an irrational step (Weyl), offset by `start`.
    fn stream(start: f64) -> impl FnMut() -> f64 {
        let step = std::f64::consts::SQRT_2 - 1.0;
        let mut u = start;
        move || {
            u = (u + step).fract();
            u
        }
    }

    /// Within one ulp of libm at the angles a vehicle takes (|x| <= pi/4, no
    /// reduction) and within two where the argument is reduced, on a dense
    /// grid and log-spaced random angles up to the reduction limit.
    #[test]
    fn agrees_with_libm() {
        let mut worst_small = 0.0_f64;
        let mut worst = 0.0_f64;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let e = ulps(s, x.sin()).max(ulps(c, x.cos()));
            if x.abs() <= std::f64::consts::FRAC_PI_4 {
                worst_small = worst_small.max(e);
            } else {
                worst = worst.max(e);
            }
        };
        let mut x = -10.0;
        while x <= 10.0 {
            check(x);
            x += 1.0e-4;
        }
        let mut u = stream(0.7);
        for k in 0..400_000 {
            let magnitude = (u() * (REDUCTION_LIMIT.ln() + 20.0) - 20.0).exp();
            check(if k % 2 == 0 { -magnitude } else { magnitude });
        }
        assert!(worst_small <= 1.0, "{worst_small} ulp for |x| <= pi/4");
        assert!(worst <= 2.0, "{worst} ulp for reduced arguments");
    }

    /// The exact cases: zero keeps its sign, multiples of pi/2 land in the
    /// right quadrant, and what libm handles (large, infinite, NaN) is libm's.
    #[test]
    fn quadrants_signs_and_the_fallback() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0_f64).to_bits());
        let h = std::f64::consts::FRAC_PI_2;
        for (k, (s, c)) in [
            (1.0, (1.0, 0.0)),
            (2.0, (0.0, -1.0)),
            (3.0, (-1.0, 0.0)),
            (-1.0, (-1.0, 0.0)),
        ] {
            let (gs, gc) = sin_cos(k * h);
            assert!(
                (gs - s).abs() < 1e-15 && (gc - c).abs() < 1e-15,
                "{k} pi/2: {gs} {gc}"
            );
        }
        for x in [1.0e6, -3.0e9, 1.0e300, f64::INFINITY] {
            let (s, c) = sin_cos(x);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (x.sin().to_bits(), x.cos().to_bits())
            );
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::NAN).1.is_nan());
    }

    /// Each lane of a batch gives the scalar routine's bits, also when one
    /// lane takes libm's path.
    #[test]
    fn lanes_give_the_scalar_bits() {
        let mut u = stream(0.11);
        let mut xs: Vec<f64> = (0..20_000).map(|_| (u() - 0.5) * 40.0).collect();
        xs.extend([0.0, -0.0, 1.0e7, f64::NAN, 0.3, -0.2]);
        for w in xs.windows(2) {
            let v = F64x2::from_array([w[0], w[1]]);
            let (s, c) = sin_cos_batch([v, F64x2::splat(0.25)]);
            let (s, c) = (s[0], c[0]);
            for (lane, &x) in w.iter().enumerate() {
                let (ws, wc) = sin_cos(x);
                assert_eq!(s.to_array()[lane].to_bits(), ws.to_bits(), "sin {x}");
                assert_eq!(c.to_array()[lane].to_bits(), wc.to_bits(), "cos {x}");
            }
        }
    }
}
