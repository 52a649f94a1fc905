//! Small dense LU factorisations with partial pivoting (real and complex),
//! for the Newton iterations of the implicit integrator. Written here rather
//! than taken from nalgebra so that the integrator works without the
//! `analysis` feature (the generator's `build.rs` path compiles the runtime
//! without nalgebra); the systems are the size of a vehicle's state (tens).

/// `P A = L U` of a real `n x n` row-major matrix, in place (Golub and Van
/// Loan, *Matrix Computations*, 4th ed., algorithm 3.4.1).
#[derive(Debug, Clone, Default)]
pub(crate) struct RealLu {
    n: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
}

impl RealLu {
    pub(crate) fn new(n: usize) -> Self {
        RealLu {
            n,
            a: vec![0.0; n * n],
            piv: vec![0; n],
        }
    }

    /// The matrix to factor (row-major), to be filled before [`Self::factor`].
    pub(crate) fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.a
    }

    /// Factors the matrix in place; `false` if a pivot is exactly zero or
    /// not finite (singular to working precision).
    pub(crate) fn factor(&mut self) -> bool {
        let n = self.n;
        let a = &mut self.a;
        for k in 0..n {
            let mut p = k;
            let mut best = 0.0;
            for i in k..n {
                let v = a[i * n + k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            self.piv[k] = p;
            if best == 0.0 || !best.is_finite() {
                return false;
            }
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
            }
            let pivot = a[k * n + k];
            for i in k + 1..n {
                let l = a[i * n + k] / pivot;
                a[i * n + k] = l;
                if l != 0.0 {
                    for j in k + 1..n {
                        a[i * n + j] -= l * a[k * n + j];
                    }
                }
            }
        }
        true
    }

    /// Solves `A x = b` in place with the factors.
    pub(crate) fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        for k in 0..n {
            b.swap(k, self.piv[k]);
        }
        for i in 0..n {
            let mut s = b[i];
            for j in 0..i {
                s -= a[i * n + j] * b[j];
            }
            b[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for j in i + 1..n {
                s -= a[i * n + j] * b[j];
            }
            b[i] = s / a[i * n + i];
        }
    }
}

/// `P A = L U` of a complex `n x n` row-major matrix held as its real and
/// imaginary parts, in place; pivots chosen by `|re| + |im|`.
#[derive(Debug, Clone, Default)]
pub(crate) struct ComplexLu {
    n: usize,
    re: Vec<f64>,
    im: Vec<f64>,
    piv: Vec<usize>,
}

/// `(a + ib) / (c + id)`.
fn cdiv(a: f64, b: f64, c: f64, d: f64) -> (f64, f64) {
    // Smith's algorithm, which avoids overflow in `c^2 + d^2`.
    if c.abs() >= d.abs() {
        let r = d / c;
        let den = c + d * r;
        ((a + b * r) / den, (b - a * r) / den)
    } else {
        let r = c / d;
        let den = c * r + d;
        ((a * r + b) / den, (b * r - a) / den)
    }
}

impl ComplexLu {
    pub(crate) fn new(n: usize) -> Self {
        ComplexLu {
            n,
            re: vec![0.0; n * n],
            im: vec![0.0; n * n],
            piv: vec![0; n],
        }
    }

    /// The real and imaginary parts to factor (row-major).
    pub(crate) fn matrix_mut(&mut self) -> (&mut [f64], &mut [f64]) {
        (&mut self.re, &mut self.im)
    }

    /// Factors in place; `false` if singular to working precision.
    pub(crate) fn factor(&mut self) -> bool {
        let n = self.n;
        let (re, im) = (&mut self.re, &mut self.im);
        for k in 0..n {
            let mut p = k;
            let mut best = 0.0;
            for i in k..n {
                let v = re[i * n + k].abs() + im[i * n + k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            self.piv[k] = p;
            if best == 0.0 || !best.is_finite() {
                return false;
            }
            if p != k {
                for j in 0..n {
                    re.swap(k * n + j, p * n + j);
                    im.swap(k * n + j, p * n + j);
                }
            }
            let (pr, pi) = (re[k * n + k], im[k * n + k]);
            for i in k + 1..n {
                let (lr, li) = cdiv(re[i * n + k], im[i * n + k], pr, pi);
                re[i * n + k] = lr;
                im[i * n + k] = li;
                if lr != 0.0 || li != 0.0 {
                    for j in k + 1..n {
                        let (ur, ui) = (re[k * n + j], im[k * n + j]);
                        re[i * n + j] -= lr * ur - li * ui;
                        im[i * n + j] -= lr * ui + li * ur;
                    }
                }
            }
        }
        true
    }

    /// Solves `A x = b` in place, `b = br + i bi`.
    pub(crate) fn solve(&self, br: &mut [f64], bi: &mut [f64]) {
        let n = self.n;
        let (re, im) = (&self.re, &self.im);
        for k in 0..n {
            br.swap(k, self.piv[k]);
            bi.swap(k, self.piv[k]);
        }
        for i in 0..n {
            let (mut sr, mut si) = (br[i], bi[i]);
            for j in 0..i {
                let (lr, li) = (re[i * n + j], im[i * n + j]);
                sr -= lr * br[j] - li * bi[j];
                si -= lr * bi[j] + li * br[j];
            }
            br[i] = sr;
            bi[i] = si;
        }
        for i in (0..n).rev() {
            let (mut sr, mut si) = (br[i], bi[i]);
            for j in i + 1..n {
                let (ur, ui) = (re[i * n + j], im[i * n + j]);
                sr -= ur * br[j] - ui * bi[j];
                si -= ur * bi[j] + ui * br[j];
            }
            let (xr, xi) = cdiv(sr, si, re[i * n + i], im[i * n + i]);
            br[i] = xr;
            bi[i] = xi;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn real_lu_solves_a_system_that_needs_pivoting() {
        let mut lu = RealLu::new(3);
        lu.matrix_mut()
            .copy_from_slice(&[0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0]);
        assert!(lu.factor());
        // x = (1, 2, 3): b = A x.
        let mut b = [7.0, 3.0, 6.0];
        lu.solve(&mut b);
        for (v, e) in b.iter().zip([1.0, 2.0, 3.0]) {
            assert!((v - e).abs() < 1e-14, "{b:?}");
        }
        let mut singular = RealLu::new(2);
        singular.matrix_mut().copy_from_slice(&[1.0, 2.0, 2.0, 4.0]);
        assert!(!singular.factor());
    }

    #[test]
    fn complex_lu_solves_a_complex_system() {
        // A = [[i, 1], [2, 1 + i]], x = (1 - i, 2i): b = A x.
        let mut lu = ComplexLu::new(2);
        {
            let (re, im) = lu.matrix_mut();
            re.copy_from_slice(&[0.0, 1.0, 2.0, 1.0]);
            im.copy_from_slice(&[1.0, 0.0, 0.0, 1.0]);
        }
        assert!(lu.factor());
        // b0 = i (1 - i) + 2i = 1 + 3i; b1 = 2 (1 - i) + (1 + i) 2i = 2 - 2i + 2i - 2 = 0.
        let (mut br, mut bi) = ([1.0, 0.0], [3.0, 0.0]);
        lu.solve(&mut br, &mut bi);
        let expected = [(1.0, -1.0), (0.0, 2.0)];
        for k in 0..2 {
            assert!((br[k] - expected[k].0).abs() < 1e-14, "{br:?} {bi:?}");
            assert!((bi[k] - expected[k].1).abs() < 1e-14, "{br:?} {bi:?}");
        }
    }
}
