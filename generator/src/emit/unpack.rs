//! The state and the inputs read where a right-hand side first needs them:
//! `let y_fb = x[20];` just before the first statement that reads `y_fb`,
//! not all of them at the top. A value loaded at the top lives in a
//! register, or on the stack, from the first line to its last reader; on
//! the full vehicle's model 4 the compiler copied every input to the stack
//! first (BENCHMARKS.md section 15).

use proc_macro2::{Ident, TokenStream, TokenTree};
use quote::quote;
use std::collections::{HashMap, HashSet};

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
        let mut read = Vec::new();
        reads(statement.clone(), &index, &mut read);
        for k in read {
            if !bound[k] {
                bound[k] = true;
                let (name, source) = &inputs[k];
                out.push(quote!(let #name = #source;));
            }
        }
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

/// The inputs `tokens` reads, in order of first reading, each once: an
/// identifier among `index` that is not a field (`p.y` is a parameter).
fn reads(tokens: TokenStream, index: &HashMap<String, usize>, out: &mut Vec<usize>) {
    let mut seen: HashSet<usize> = out.iter().copied().collect();
    let mut after_dot = false;
    for tree in tokens {
        match &tree {
            TokenTree::Ident(id) if !after_dot => {
                if let Some(&k) = index.get(&id.to_string()) {
                    if seen.insert(k) {
                        out.push(k);
                    }
                }
            }
            TokenTree::Group(g) => {
                reads(g.stream(), index, out);
                seen.extend(out.iter().copied());
            }
            _ => {}
        }
        after_dot = matches!(&tree, TokenTree::Punct(p) if p.as_char() == '.');
    }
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
