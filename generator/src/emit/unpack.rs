//! The state and the inputs read where a right-hand side first needs them:
//! `let y_fb = x[20];` just before the first statement that reads `y_fb`,
//! not all of them at the top. A value loaded at the top lives in a
//! register, or on the stack, from the first line to its last reader; on
//! the full vehicle's model 4 the compiler copied every input to the stack
//! first (BENCHMARKS.md section 15).

use super::names::visit_idents;
use proc_macro2::{Ident, TokenStream};
use quote::quote;
use std::collections::HashMap;
use std::ops::ControlFlow;

/// `lets` with each of `inputs` (a name and where it is read from, `x[3]`)
/// bound before the first statement that reads it, or before the results
/// if only they do; inputs nothing reads are not bound.
pub(super) fn bind_inputs_late(
    lets: Vec<TokenStream>,
    results: &[TokenStream],
    inputs: &[(Ident, TokenStream)],
) -> Vec<TokenStream> {
    let index: HashMap<String, usize> = inputs
        .iter()
        .enumerate()
        .map(|(k, (name, _))| (name.to_string(), k))
        .collect();
    let mut bound = vec![false; inputs.len()];
    let mut out = Vec::with_capacity(lets.len() + inputs.len());
    let mut bind = |statement: &TokenStream, out: &mut Vec<TokenStream>| {
        // A variable, not a field: `p.y` is a parameter.
        let _ = visit_idents(statement, &mut |id, field| {
            if let Some(&k) = (!field).then(|| index.get(&id.to_string())).flatten() {
                if !bound[k] {
                    bound[k] = true;
                    let (name, source) = &inputs[k];
                    out.push(quote!(let #name = #source;));
                }
            }
            ControlFlow::Continue(())
        });
    };
    for statement in lets {
        bind(&statement, &mut out);
        out.push(statement);
    }
    for r in results {
        bind(r, &mut out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proc_macro2::Span;

    #[test]
    fn each_input_is_bound_before_its_first_reader_only() {
        let input = |name: &str, k: usize| {
            let i = proc_macro2::Literal::usize_unsuffixed(k);
            (Ident::new(name, Span::call_site()), quote!(x[#i]))
        };
        let inputs = vec![input("y", 0), input("z", 1), input("w", 2), input("v", 3)];
        let lets = vec![
            quote!(let a = p.k * 2.0_f64;),
            // `p.y` is a parameter, not the input `y`.
            quote!(let b = p.y * (z + a);),
            quote!(let c = y * z + (z - y);),
        ];
        let out = bind_inputs_late(lets, &[quote!(c + w)], &inputs);
        let text: Vec<String> = out.iter().map(|t| t.to_string()).collect();
        assert_eq!(
            text,
            vec![
                "let a = p . k * 2.0_f64 ;",
                "let z = x [1] ;",
                "let b = p . y * (z + a) ;",
                "let y = x [0] ;",
                "let c = y * z + (z - y) ;",
                "let w = x [2] ;",
            ]
        );
    }
}
