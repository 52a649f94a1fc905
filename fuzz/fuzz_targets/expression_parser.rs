//! Arbitrary UTF-8 into the expression parser: whatever parses must print
//! and re-parse to the same node, and evaluating it must not panic.
#![no_main]

use generator::symbolic::{parse, Context};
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
    // Every symbol 0.5, then every symbol 0: errors are fine, panics are not.
    let _ = ctx.eval(parsed.expr, &|_| Some(0.5));
    let _ = ctx.eval(parsed.expr, &|_| Some(0.0));
    let _ = ctx.latex(parsed.expr);
});
