//! Arbitrary UTF-8 into the expression parser: whatever parses must print
//! and re-parse to the same node, evaluating it must not panic, an undefined
//! result is located and never evaluates to a number, and expansion stays
//! within its node budget.
#![no_main]

use generator::symbolic::{parse, Context, MAX_EXPAND_WORK};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let mut ctx = Context::new();
    let Ok(parsed) = parse(&mut ctx, text) else {
        return;
    };
    for (name, range) in &parsed.symbols {
        assert_eq!(text.get(range.clone()), Some(name.as_str()));
    }
    let printed = ctx.display(parsed.expr);
    match parse(&mut ctx, &printed) {
        Ok(back) => assert_eq!(
            back.expr,
            parsed.expr,
            "{text:?} printed as {printed:?} re-parses as {:?}",
            ctx.display(back.expr)
        ),
        Err(e) => panic!("{text:?} printed as {printed:?} does not parse: {e}"),
    }
    // Undefined (0/0, ln(0), ...) is located in the source and absorbing.
    assert_eq!(parsed.undefined.is_some(), ctx.is_undefined(parsed.expr));
    if let Some((_, range)) = &parsed.undefined {
        assert!(text.get(range.clone()).is_some_and(|s| !s.is_empty()));
        assert!(ctx.eval(parsed.expr, &|_| Some(0.5)).is_err());
    }
    // Every symbol 0.5, then every symbol 0: errors are fine, panics are not.
    let _ = ctx.eval(parsed.expr, &|_| Some(0.5));
    let _ = ctx.eval(parsed.expr, &|_| Some(0.0));
    let _ = ctx.latex(parsed.expr);
    let before = ctx.len();
    let expanded = ctx.expand(parsed.expr);
    assert!(ctx.len() - before <= 4 * MAX_EXPAND_WORK, "expansion of {text:?} over budget");
    assert_eq!(ctx.is_undefined(expanded), ctx.is_undefined(parsed.expr));
});
