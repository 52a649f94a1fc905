//! The symbolic engine on large input: sums and products of 10^3..10^5
//! terms (built at once, and parsed from text), expansion under its budget,
//! and dense evaluation. Building must be O(n log n) in the number of terms.

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use divan::black_box;
use generator::symbolic::{parse, Context, ExprId};

fn main() {
    divan::main();
}

const SIZES: [usize; 3] = [1_000, 10_000, 100_000];

/// `n` distinct symbols `x0 .. x{n-1}`, each times a small coefficient.
fn terms(c: &mut Context, n: usize) -> Vec<ExprId> {
    (0..n)
        .map(|i| {
            let x = c.symbol(&format!("x{i}"));
            let k = c.num((i % 7) as f64 - 3.0);
            c.mul(k, x)
        })
        .collect()
}

/// `Context::sum` of `n` terms with distinct symbols.
#[divan::bench(args = SIZES)]
fn sum_of_n_terms(b: divan::Bencher, n: usize) {
    b.with_inputs(|| {
        let mut c = Context::new();
        let ts = terms(&mut c, n);
        (c, ts)
    })
    .bench_local_values(|(mut c, ts)| c.sum(black_box(&ts)));
}

/// `Context::product` of `n` distinct symbols.
#[divan::bench(args = SIZES)]
fn product_of_n_factors(b: divan::Bencher, n: usize) {
    b.with_inputs(|| {
        let mut c = Context::new();
        let fs: Vec<ExprId> = (0..n).map(|i| c.symbol(&format!("x{i}"))).collect();
        (c, fs)
    })
    .bench_local_values(|(mut c, fs)| c.product(black_box(&fs)));
}

/// Parsing `x0 + 2*x1 - x2 + ...` (the path of a spec expression).
#[divan::bench(args = SIZES)]
fn parse_sum_of_n_terms(b: divan::Bencher, n: usize) {
    let text: String = (0..n)
        .map(|i| format!("{}*x{i}", i % 5 + 1))
        .collect::<Vec<_>>()
        .join(" - ");
    b.bench_local(|| {
        let mut c = Context::new();
        parse(&mut c, black_box(&text)).unwrap().expr
    });
}

/// Parsing `x0*x1*...` with every tenth factor a division.
#[divan::bench(args = SIZES)]
fn parse_product_of_n_factors(b: divan::Bencher, n: usize) {
    let mut text = String::from("x0");
    for i in 1..n {
        text.push(if i % 10 == 0 { '/' } else { '*' });
        text.push_str(&format!("x{i}"));
    }
    b.bench_local(|| {
        let mut c = Context::new();
        parse(&mut c, black_box(&text)).unwrap().expr
    });
}

/// `expand` of `(b + B + Hq + Hr + z0 + kappa)^n`: expanded up to the
/// budget, kept factored past it (n = 30).
#[divan::bench(args = [4, 8, 30])]
fn expand_power_of_six_terms(b: divan::Bencher, n: usize) {
    let text = format!("(b + B + Hq + Hr + z0 + kappa)^{n}");
    b.with_inputs(|| {
        let mut c = Context::new();
        let e = parse(&mut c, &text).unwrap().expr;
        (c, e)
    })
    .bench_local_values(|(mut c, e)| c.expand(black_box(e)));
}

/// Dense evaluation of a sum of `n` terms (values indexed by symbol id).
#[divan::bench(args = SIZES)]
fn eval_dense_sum(b: divan::Bencher, n: usize) {
    let mut c = Context::new();
    let ts = terms(&mut c, n);
    let s = c.sum(&ts);
    let values: Vec<Option<f64>> = (0..c.symbol_count()).map(|i| Some(i as f64)).collect();
    b.bench_local(|| c.eval_dense(black_box(s), &values).unwrap());
}
