//! A structure-aware complement to the `spec_loader` fuzz target, run by
//! `cargo test`: the paper spec with random line-level and expression-level
//! mutations (delete, duplicate or swap lines, replace a quoted string or a
//! number, truncate) goes through load, derive, emit and the model-4 tape
//! without a panic. libFuzzer's byte mutations mostly break the TOML syntax;
//! these keep it and reach the generator.

// Test helpers outside `#[test]` functions may panic too.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use proptest::sample::select;
use runtime::Model;

fn paper_lines() -> Vec<String> {
    model_spec::EMBEDDED_SPECS
        .iter()
        .find(|(n, _)| *n == "paper")
        .map(|(_, t)| t.lines().map(str::to_string).collect())
        .expect("paper spec")
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize),
    Duplicate(usize),
    Swap(usize, usize),
    /// Replace the first quoted string of a line.
    ReplaceString(usize, String),
    /// Replace the first number of a line.
    ReplaceNumber(usize, String),
    Truncate(usize),
}

fn replacement_strings() -> Vec<String> {
    [
        "",
        "y",
        "ydot",
        "y_r",
        "0",
        "-1",
        "1/0",
        "1/y",
        "asin(2)",
        "ln(0)",
        "sqrt(-1)",
        "1e308*1e308",
        "ramp(y)",
        "heaviside(z)",
        "M*g",
        "-M*g",
        "kq*(1 + z)",
        "p1",
        "q1",
        "Vx",
        "x",
        "rotation",
        "translation",
        "z",
        "constant",
        "load-dependent",
        "given",
        "rigid",
        "unilateral",
        "((((",
        "sin(",
        "2^2^2^2^2",
        "thetadot/(B - y)",
        "F0_q",
        // Reserved names: functions and per-tyre quantities.
        "sin",
        "ramp",
        "dS_p1",
        "ks0_q1",
        "F_s_r1",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn mutation(n: usize) -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0..n).prop_map(Mutation::Delete),
        (0..n).prop_map(Mutation::Duplicate),
        (0..n, 0..n).prop_map(|(a, b)| Mutation::Swap(a, b)),
        (0..n, select(replacement_strings())).prop_map(|(i, s)| Mutation::ReplaceString(i, s)),
        (
            0..n,
            select(vec![
                "0", "-1", "0.0", "1e-300", "1e300", "nan", "inf", "\"1\"", "true"
            ])
        )
            .prop_map(|(i, s)| Mutation::ReplaceNumber(i, s.to_string())),
        (0..n).prop_map(Mutation::Truncate),
    ]
}

fn apply(lines: &mut Vec<String>, m: &Mutation) {
    let n = lines.len();
    match m {
        Mutation::Delete(i) if *i < n => {
            lines.remove(*i);
        }
        Mutation::Duplicate(i) if *i < n => {
            let l = lines[*i].clone();
            lines.insert(*i, l);
        }
        Mutation::Swap(a, b) if *a < n && *b < n => lines.swap(*a, *b),
        Mutation::ReplaceString(i, s) if *i < n => {
            let l = &lines[*i];
            let mut parts = l.splitn(3, '"');
            if let (Some(head), Some(_), Some(tail)) = (parts.next(), parts.next(), parts.next()) {
                lines[*i] = format!("{head}\"{s}\"{tail}");
            }
        }
        Mutation::ReplaceNumber(i, s) if *i < n => {
            let l = &lines[*i];
            if let Some(start) = l.find(|c: char| c.is_ascii_digit()) {
                let end = l[start..]
                    .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                    .map_or(l.len(), |k| start + k);
                lines[*i] = format!("{}{s}{}", &l[..start], &l[end..]);
            }
        }
        Mutation::Truncate(i) => lines.truncate(*i),
        _ => {}
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mutated_paper_specs_never_panic(ms in prop::collection::vec(mutation(262), 1..4)) {
        let mut lines = paper_lines();
        for m in &ms {
            apply(&mut lines, m);
        }
        let text = lines.join("\n");
        let Ok(spec) = model_spec::load_str("mutated.toml", &text) else { return Ok(()) };
        let Ok(d) = generator::derive(&spec) else { return Ok(()) };
        let _ = generator::emit_spec(&d, &generator::EmitOptions::default());
        let Ok(model) = generator::tape::tape_model(&d, 4) else { return Ok(()) };
        let desc = model.description();
        let mut dx = vec![0.0; desc.state_len()];
        model.rhs(0.0, &vec![0.0; desc.state_len()], &vec![0.0; desc.input_len()], &mut dx);
        // A spec that derives is in equilibrium at rest (the generator checks it).
        prop_assert!(dx.iter().all(|v| v.is_finite()), "{:?}", dx);
    }
}
