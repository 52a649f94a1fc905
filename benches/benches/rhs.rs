//! Right-hand side of model 4 of the paper spec at the reference parameters
//! and a fixed non-trivial state: the checked-in generated code, the
//! hand-written baseline (`benchmarks::hand`) and the runtime's tape; the
//! tyre outputs of the three likewise. Before timing anything, `main` checks
//! that the three agree to 1e-12 relative at the fixed state and at random
//! states, and refuses to run otherwise.
//!
//! The second vehicle, the suspended bogie (`suspended_rhs`,
//! `suspended_tyre_outputs`): its generated model 4 against its hand-written
//! baseline (`benchmarks::hand_suspended`), checked the same way first.
//!
//! `*_batch`: the same right-hand sides over a batch of independent states
//! (`BATCH` random states per iteration), each through its out-of-line copy
//! in `benchmarks::probes`, so every implementation is timed as the same
//! compiled function with the same call. The single-call benchmarks inline
//! the right-hand side into divan's loop at one fixed state, where the
//! compiler is free to schedule, spill and vectorise each implementation
//! differently around the loop; left to itself it even inlined the paper's
//! right-hand sides into a batch loop and called the suspended ones.

// A benchmark is a test harness: a failed set-up should stop it loudly.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use benchmarks::{fixed_state, Implementations, Suspended};
use divan::black_box;
use runtime::{Model, TyreOutput};

/// Built per benchmark, outside the timed loop (the tape model holds a
/// `RefCell` and cannot live in a `static`), and warmed up: divan sizes its
/// samples from the first calls, and a cold first call of the tape (its slot
/// arrays untouched) made it time the tape with 100 calls per sample instead
/// of thousands, which measured the cold start rather than the steady cost.
fn imps() -> Implementations {
    let imps = Implementations::new().expect("model 4 builds");
    let (x, x_r) = fixed_state();
    let models: [&dyn Model; 3] = [&imps.generated, &imps.hand, &imps.tape];
    for m in models {
        let mut d = [0.0; 6];
        let mut o = [TyreOutput::default(); 6];
        for _ in 0..1000 {
            m.rhs(0.0, black_box(&x), black_box(&x_r), &mut d);
            m.tyre_outputs(0.0, black_box(&x), black_box(&x_r), &mut o);
        }
    }
    imps
}

fn main() {
    let worst = imps()
        .check(100)
        .expect("the implementations must agree before they are timed");
    println!(
        "agreement with the generated code over the fixed state and 100 random states: \
         hand-written: {}; tape: {}",
        worst[0], worst[1]
    );
    let worst = suspended()
        .check(100)
        .expect("the suspended implementations must agree before they are timed");
    println!(
        "suspended: agreement with the generated code over the fixed state and 100 random \
         states: hand-written: {worst}"
    );
    divan::main();
}

/// The suspended bogie's generated and hand-written model 4 at the spec's
/// reference parameters, warmed up like [`imps`].
fn suspended() -> Suspended {
    let pair = Suspended::new(Default::default()).expect("suspended model 4 builds");
    let (x, x_r) = fixed_state();
    for _ in 0..1000 {
        black_box(pair.generated.rhs(0.0, black_box(&x), black_box(&x_r)));
        black_box(pair.hand.rhs(0.0, black_box(&x), black_box(&x_r)));
        black_box(
            pair.generated
                .tyre_outputs(0.0, black_box(&x), black_box(&x_r)),
        );
        black_box(pair.hand.tyre_outputs(0.0, black_box(&x), black_box(&x_r)));
    }
    pair
}

mod rhs {
    use super::*;

    #[divan::bench]
    fn generated(b: divan::Bencher) {
        let imps = imps();
        let m = &imps.generated;
        let (x, x_r) = fixed_state();
        b.bench(|| m.rhs(black_box(0.0), black_box(&x), black_box(&x_r)));
    }

    #[divan::bench]
    fn hand_written(b: divan::Bencher) {
        let imps = imps();
        let m = &imps.hand;
        let (x, x_r) = fixed_state();
        b.bench(|| m.rhs(black_box(0.0), black_box(&x), black_box(&x_r)));
    }

    /// Hand-written tyre by tyre, without the pair symmetries
    /// (`benchmarks::hand::Direct`).
    #[divan::bench]
    fn hand_tyre_by_tyre(b: divan::Bencher) {
        let imps = imps();
        let m = benchmarks::hand::Direct(imps.hand);
        let (x, x_r) = fixed_state();
        b.bench(|| m.rhs(black_box(0.0), black_box(&x), black_box(&x_r)));
    }

    /// Through the `runtime::Model` trait object, as the integrator calls it.
    #[divan::bench]
    fn generated_dyn(b: divan::Bencher) {
        let imps = imps();
        let m: &dyn Model = &imps.generated;
        let (x, x_r) = fixed_state();
        let mut out = [0.0; 6];
        b.bench_local(|| {
            m.rhs(black_box(0.0), black_box(&x), black_box(&x_r), &mut out);
            black_box(out)
        });
    }

    /// The hand-written model through the trait object, beside
    /// `generated_dyn`.
    #[divan::bench]
    fn hand_written_dyn(b: divan::Bencher) {
        let imps = imps();
        let m: &dyn Model = &imps.hand;
        let (x, x_r) = fixed_state();
        let mut out = [0.0; 6];
        b.bench_local(|| {
            m.rhs(black_box(0.0), black_box(&x), black_box(&x_r), &mut out);
            black_box(out)
        });
    }

    #[divan::bench]
    fn tape(b: divan::Bencher) {
        let imps = imps();
        let m: &dyn Model = &imps.tape;
        let (x, x_r) = fixed_state();
        let mut out = [0.0; 6];
        b.bench_local(|| {
            m.rhs(black_box(0.0), black_box(&x), black_box(&x_r), &mut out);
            black_box(out)
        });
    }
}

mod tyre_outputs {
    use super::*;

    #[divan::bench]
    fn generated(b: divan::Bencher) {
        let imps = imps();
        let m = &imps.generated;
        let (x, x_r) = fixed_state();
        b.bench(|| m.tyre_outputs(black_box(0.0), black_box(&x), black_box(&x_r)));
    }

    #[divan::bench]
    fn hand_written(b: divan::Bencher) {
        let imps = imps();
        let m = &imps.hand;
        let (x, x_r) = fixed_state();
        b.bench(|| m.tyre_outputs(black_box(0.0), black_box(&x), black_box(&x_r)));
    }

    #[divan::bench]
    fn tape(b: divan::Bencher) {
        let imps = imps();
        let m: &dyn Model = &imps.tape;
        let (x, x_r) = fixed_state();
        let mut out = [TyreOutput::default(); 6];
        b.bench_local(|| {
            m.tyre_outputs(black_box(0.0), black_box(&x), black_box(&x_r), &mut out);
            black_box(out)
        });
    }
}

mod suspended_rhs {
    use super::*;

    #[divan::bench]
    fn generated(b: divan::Bencher) {
        let pair = suspended();
        let m = &pair.generated;
        let (x, x_r) = fixed_state();
        b.bench(|| m.rhs(black_box(0.0), black_box(&x), black_box(&x_r)));
    }

    #[divan::bench]
    fn hand_written(b: divan::Bencher) {
        let pair = suspended();
        let m = &pair.hand;
        let (x, x_r) = fixed_state();
        b.bench(|| m.rhs(black_box(0.0), black_box(&x), black_box(&x_r)));
    }

    /// Through the `runtime::Model` trait object, as the integrator calls it.
    /// Hand-written tyre by tyre (`benchmarks::hand_suspended::DirectSuspended`).
    #[divan::bench]
    fn hand_tyre_by_tyre(b: divan::Bencher) {
        let pair = suspended();
        let m = benchmarks::hand_suspended::DirectSuspended(pair.hand);
        let (x, x_r) = fixed_state();
        b.bench(|| m.rhs(black_box(0.0), black_box(&x), black_box(&x_r)));
    }

    #[divan::bench]
    fn generated_dyn(b: divan::Bencher) {
        let pair = suspended();
        let m: &dyn Model = &pair.generated;
        let (x, x_r) = fixed_state();
        let mut out = [0.0; 6];
        b.bench_local(|| {
            m.rhs(black_box(0.0), black_box(&x), black_box(&x_r), &mut out);
            black_box(out)
        });
    }

    #[divan::bench]
    fn hand_written_dyn(b: divan::Bencher) {
        let pair = suspended();
        let m: &dyn Model = &pair.hand;
        let (x, x_r) = fixed_state();
        let mut out = [0.0; 6];
        b.bench_local(|| {
            m.rhs(black_box(0.0), black_box(&x), black_box(&x_r), &mut out);
            black_box(out)
        });
    }
}

mod suspended_tyre_outputs {
    use super::*;

    #[divan::bench]
    fn generated(b: divan::Bencher) {
        let pair = suspended();
        let m = &pair.generated;
        let (x, x_r) = fixed_state();
        b.bench(|| m.tyre_outputs(black_box(0.0), black_box(&x), black_box(&x_r)));
    }

    #[divan::bench]
    fn hand_written(b: divan::Bencher) {
        let pair = suspended();
        let m = &pair.hand;
        let (x, x_r) = fixed_state();
        b.bench(|| m.tyre_outputs(black_box(0.0), black_box(&x), black_box(&x_r)));
    }
}

/// States per iteration of the `*_batch` benchmarks.
const BATCH: usize = 64;

/// `BATCH` random states and inputs, the same for every batch benchmark.
fn batch() -> Vec<([f64; 6], [f64; 12])> {
    benchmarks::random_states(BATCH, 0xBA7C)
}

/// Evaluates `rhs` at every state of `states` and returns the derivatives,
/// so that no evaluation can be skipped.
fn run_batch(
    states: &[([f64; 6], [f64; 12])],
    rhs: impl Fn(&[f64; 6], &[f64; 12]) -> [f64; 6],
) -> [[f64; 6]; BATCH] {
    let mut out = [[0.0; 6]; BATCH];
    for (o, (x, u)) in out.iter_mut().zip(states) {
        *o = rhs(x, u);
    }
    out
}

mod rhs_batch {
    use super::*;
    use benchmarks::probes;

    #[divan::bench]
    fn generated(b: divan::Bencher) {
        let imps = imps();
        let m = &imps.generated;
        let states = batch();
        b.bench(|| run_batch(black_box(&states), |x, u| probes::generated_rhs(m, x, u)));
    }

    #[divan::bench]
    fn hand_written(b: divan::Bencher) {
        let imps = imps();
        let m = &imps.hand;
        let states = batch();
        b.bench(|| run_batch(black_box(&states), |x, u| probes::hand_rhs(m, x, u)));
    }
}

mod suspended_rhs_batch {
    use super::*;
    use benchmarks::probes;

    #[divan::bench]
    fn generated(b: divan::Bencher) {
        let pair = suspended();
        let m = &pair.generated;
        let states = batch();
        b.bench(|| {
            run_batch(black_box(&states), |x, u| {
                probes::suspended_generated_rhs(m, x, u)
            })
        });
    }

    #[divan::bench]
    fn hand_written(b: divan::Bencher) {
        let pair = suspended();
        let m = &pair.hand;
        let states = batch();
        b.bench(|| {
            run_batch(black_box(&states), |x, u| {
                probes::suspended_hand_rhs(m, x, u)
            })
        });
    }

    /// Hand-written tyre by tyre (`benchmarks::hand_suspended::DirectSuspended`).
    #[divan::bench]
    fn hand_tyre_by_tyre(b: divan::Bencher) {
        let pair = suspended();
        let m = benchmarks::hand_suspended::DirectSuspended(pair.hand);
        let states = batch();
        b.bench(|| {
            run_batch(black_box(&states), |x, u| {
                probes::suspended_direct_rhs(&m, x, u)
            })
        });
    }
}
