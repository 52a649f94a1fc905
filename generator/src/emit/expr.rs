//! Expressions as Rust tokens, with only the parentheses precedence needs.

use super::names::float;
use crate::plan::Split;
use crate::symbolic::{Context, ExprId, Func, Node};
use proc_macro2::TokenStream;
use quote::quote;
use std::collections::HashMap;

/// Operator precedence of an emitted expression, loosest first.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Unary,
    Method,
    Atom,
}

/// Emits expressions; nodes in `bound` are written as the given tokens
/// (a `let` name, a constant slot, a parameter field).
pub(crate) struct ExprWriter<'a> {
    pub ctx: &'a Context,
    pub bound: &'a HashMap<ExprId, TokenStream>,
    /// Sums and products whose parameter-only operands are one grouped node.
    pub splits: &'a HashMap<ExprId, Split>,
}

impl ExprWriter<'_> {
    /// The expression `e` as tokens.
    pub(crate) fn write(&self, e: ExprId) -> Result<TokenStream, String> {
        self.top(e).map(|(t, _)| t)
    }

    /// The expression `e` ignoring its own binding (for the `let` that defines it).
    pub(crate) fn write_definition(&self, e: ExprId) -> Result<TokenStream, String> {
        self.node(e).map(|(t, _)| t)
    }

    fn top(&self, e: ExprId) -> Result<(TokenStream, Prec), String> {
        match self.bound.get(&e) {
            Some(t) => Ok((t.clone(), Prec::Atom)),
            None => self.node(e),
        }
    }

    fn at_least(&self, e: ExprId, prec: Prec) -> Result<TokenStream, String> {
        let (t, p) = self.top(e)?;
        Ok(if p < prec { quote!((#t)) } else { t })
    }

    fn node(&self, e: ExprId) -> Result<(TokenStream, Prec), String> {
        match self.ctx.node(e) {
            Node::Const(c) => {
                let lit = float(c.abs())?;
                Ok(if *c < 0.0 {
                    (quote!(-#lit), Prec::Unary)
                } else {
                    (lit, Prec::Atom)
                })
            }
            // Symbols are interned: the name comes from the symbol table.
            Node::Symbol(id) => Err(format!(
                "internal error: symbol `{}` has no binding",
                self.ctx.symbol_name(*id)
            )),
            // An undefined constant has no value to emit.
            Node::Undefined(why) => Err(format!("undefined expression: {why}")),
            Node::Add(_) | Node::Mul(_) if self.splits.contains_key(&e) => {
                let operands = crate::plan::operands(self.ctx, e, self.splits);
                let coefficient = self.splits.get(&e).map_or(1.0, |s| s.coefficient);
                if matches!(self.ctx.node(e), Node::Add(_)) {
                    self.sum(&operands)
                } else {
                    let (t, p) = self.product_with(coefficient.abs(), &operands)?;
                    if coefficient < 0.0 {
                        let t = if p < Prec::Unary { quote!((#t)) } else { t };
                        Ok((quote!(-#t), Prec::Unary))
                    } else {
                        Ok((t, p))
                    }
                }
            }
            Node::Add(terms) => self.sum(terms),
            Node::Mul(factors) => self.product(factors),
            Node::Pow(base, exponent) => self.power(*base, *exponent),
            Node::Func(f, a) => self.function(*f, *a),
        }
    }

    /// A term of a sum as a numeric coefficient times factors (no factors
    /// for a constant term); a bound node is one opaque factor.
    fn signed_term(&self, e: ExprId) -> (f64, Vec<ExprId>) {
        if self.bound.contains_key(&e) {
            return (1.0, vec![e]);
        }
        if let Some(split) = self.splits.get(&e) {
            if matches!(self.ctx.node(e), Node::Mul(_)) {
                return (
                    split.coefficient,
                    crate::plan::operands(self.ctx, e, self.splits),
                );
            }
            return (1.0, vec![e]);
        }
        match self.ctx.node(e) {
            Node::Const(c) => (*c, Vec::new()),
            Node::Mul(factors) => match factors.first().map(|&f| self.ctx.node(f)) {
                Some(Node::Const(c)) => (*c, factors[1..].to_vec()),
                _ => (1.0, factors.clone()),
            },
            _ => (1.0, vec![e]),
        }
    }

    fn sum(&self, terms: &[ExprId]) -> Result<(TokenStream, Prec), String> {
        let signed: Vec<(f64, Vec<ExprId>)> = terms.iter().map(|&t| self.signed_term(t)).collect();
        self.signed_sum(signed)
    }

    /// A sum of signed terms, with a factor common to several terms taken
    /// out (`a*f + b*f` as `f*(a + b)`: one product fewer), and the terms
    /// ordered so the sum reads `a - b` rather than `-b + a`.
    fn signed_sum(&self, terms: Vec<(f64, Vec<ExprId>)>) -> Result<(TokenStream, Prec), String> {
        if let Some(common) = most_common_factor(&terms) {
            let mut inner = Vec::new();
            let mut others = Vec::new();
            for (c, mut factors) in terms {
                match factors.iter().position(|&f| f == common) {
                    Some(k) => {
                        factors.remove(k);
                        inner.push((c, factors));
                    }
                    None => others.push((c, factors)),
                }
            }
            let f = self.at_least(common, Prec::Unary)?;
            let (sum, _) = self.signed_sum(inner)?;
            let grouped = quote!(#f * (#sum));
            if others.is_empty() {
                return Ok((grouped, Prec::Product));
            }
            let (rest, _) = self.signed_sum(others)?;
            return Ok((quote!(#grouped + #rest), Prec::Sum));
        }
        let mut ordered = terms;
        if let Some(pos) = ordered.iter().position(|(c, _)| *c >= 0.0) {
            let first = ordered.remove(pos);
            ordered.insert(0, first);
        }
        let mut out = TokenStream::new();
        for (i, (c, factors)) in ordered.iter().enumerate() {
            let (magnitude, prec) = if factors.is_empty() {
                (float(c.abs())?, Prec::Atom)
            } else {
                self.product_with(c.abs(), factors)?
            };
            // `-a*b` is `-(a*b)` exactly (negation is exact), so a product
            // needs no parentheses after a sign; a sum after one does.
            let needs = if i == 0 && *c >= 0.0 {
                Prec::Sum
            } else {
                Prec::Product
            };
            let magnitude = if prec < needs {
                quote!((#magnitude))
            } else {
                magnitude
            };
            match (i, *c < 0.0) {
                (0, true) => out.extend(quote!(-#magnitude)),
                (0, false) => out.extend(magnitude),
                (_, true) => out.extend(quote!(- #magnitude)),
                (_, false) => out.extend(quote!(+ #magnitude)),
            }
        }
        Ok((out, Prec::Sum))
    }

    fn product(&self, factors: &[ExprId]) -> Result<(TokenStream, Prec), String> {
        match factors.first().map(|&f| self.ctx.node(f)) {
            Some(Node::Const(c)) => {
                let c = *c;
                let (t, p) = self.product_with(c.abs(), &factors[1..])?;
                if c < 0.0 {
                    let t = if p < Prec::Unary { quote!((#t)) } else { t };
                    Ok((quote!(-#t), Prec::Unary))
                } else {
                    Ok((t, p))
                }
            }
            _ => self.product_with(1.0, factors),
        }
    }

    /// `coefficient * numerator / denominator`, the factors with negative
    /// constant exponents going below the line.
    fn product_with(
        &self,
        coefficient: f64,
        factors: &[ExprId],
    ) -> Result<(TokenStream, Prec), String> {
        let mut numerator = Vec::new();
        let mut denominator = Vec::new();
        for &f in factors {
            match self.ctx.node(f) {
                Node::Pow(base, exponent) if !self.bound.contains_key(&f) => {
                    match self.ctx.as_const(*exponent) {
                        Some(n) if n < 0.0 => denominator.push(Factor::Power(*base, -n)),
                        _ => numerator.push(Factor::Plain(f)),
                    }
                }
                _ => numerator.push(Factor::Plain(f)),
            }
        }
        let mut top = Vec::new();
        if coefficient != 1.0 || numerator.is_empty() {
            top.push(float(coefficient)?);
        }
        for f in &numerator {
            top.push(self.factor(f, Prec::Unary)?);
        }
        let mut out = TokenStream::new();
        for (i, t) in top.iter().enumerate() {
            if i > 0 {
                out.extend(quote!(*));
            }
            out.extend(t.clone());
        }
        if !denominator.is_empty() {
            let parts: Vec<TokenStream> = denominator
                .iter()
                .map(|f| self.factor(f, Prec::Unary))
                .collect::<Result<_, _>>()?;
            let below = match parts.as_slice() {
                [single] => single.clone(),
                _ => {
                    let mut joined = TokenStream::new();
                    for (i, part) in parts.iter().enumerate() {
                        if i > 0 {
                            joined.extend(quote!(*));
                        }
                        joined.extend(part.clone());
                    }
                    quote!((#joined))
                }
            };
            out.extend(quote!(/ #below));
        }
        let prec = if top.len() == 1 && denominator.is_empty() {
            Prec::Unary
        } else {
            Prec::Product
        };
        Ok((out, prec))
    }

    fn factor(&self, f: &Factor, prec: Prec) -> Result<TokenStream, String> {
        match f {
            Factor::Plain(e) => self.at_least(*e, prec),
            Factor::Power(base, n) => {
                let (t, p) = self.power_value(*base, *n)?;
                Ok(if p < prec { quote!((#t)) } else { t })
            }
        }
    }

    fn power(&self, base: ExprId, exponent: ExprId) -> Result<(TokenStream, Prec), String> {
        match self.ctx.as_const(exponent) {
            Some(n) if n < 0.0 => {
                let (t, p) = self.power_value(base, -n)?;
                let t = if p < Prec::Unary { quote!((#t)) } else { t };
                let one = float(1.0)?;
                Ok((quote!(#one / #t), Prec::Product))
            }
            Some(n) => self.power_value(base, n),
            None => {
                let b = self.at_least(base, Prec::Method)?;
                let e = self.write(exponent)?;
                Ok((quote!(#b.powf(#e)), Prec::Method))
            }
        }
    }

    /// `base^n` for a constant, non-negative `n`.
    fn power_value(&self, base: ExprId, n: f64) -> Result<(TokenStream, Prec), String> {
        let b = self.at_least(base, Prec::Method)?;
        if n == 1.0 {
            return self.top(base);
        }
        if n == 0.5 {
            return Ok((quote!(#b.sqrt()), Prec::Method));
        }
        if n.fract() == 0.0 && n <= f64::from(i32::MAX) {
            // Exact: the exponent is an integer that fits i32.
            let k = proc_macro2::Literal::i32_unsuffixed(n as i32);
            return Ok((quote!(#b.powi(#k)), Prec::Method));
        }
        let lit = float(n)?;
        Ok((quote!(#b.powf(#lit)), Prec::Method))
    }

    fn function(&self, f: Func, a: ExprId) -> Result<(TokenStream, Prec), String> {
        let x = self.at_least(a, Prec::Method)?;
        let zero = float(0.0)?;
        let one = float(1.0)?;
        let t = match f {
            Func::Sin => quote!(#x.sin()),
            Func::Cos => quote!(#x.cos()),
            Func::Tan => quote!(#x.tan()),
            Func::Asin => quote!(#x.asin()),
            Func::Acos => quote!(#x.acos()),
            Func::Atan => quote!(#x.atan()),
            Func::Sqrt => quote!(#x.sqrt()),
            Func::Exp => quote!(#x.exp()),
            Func::Ln => quote!(#x.ln()),
            Func::Abs => quote!(#x.abs()),
            // Both propagate NaN, like the engine's evaluation: a NaN radial
            // force must not look like a lifted tyre. The block evaluates the
            // argument once.
            Func::Ramp => {
                let inner = self.write(a)?;
                return Ok((
                    quote!({ let v = #inner; if v <= #zero { #zero } else { v } }),
                    Prec::Atom,
                ));
            }
            Func::Heaviside => {
                let inner = self.write(a)?;
                return Ok((
                    quote!({ let v = #inner; if v > #zero { #one } else if v <= #zero { #zero } else { v } }),
                    Prec::Atom,
                ));
            }
        };
        Ok((t, Prec::Method))
    }
}

enum Factor {
    Plain(ExprId),
    Power(ExprId, f64),
}

/// The factor that appears in the most terms (at least two), the first such
/// in term order on ties: deterministic.
fn most_common_factor(terms: &[(f64, Vec<ExprId>)]) -> Option<ExprId> {
    let mut counts: Vec<(ExprId, usize)> = Vec::new();
    for (_, factors) in terms {
        let mut seen: Vec<ExprId> = Vec::new();
        for &f in factors {
            if seen.contains(&f) {
                continue;
            }
            seen.push(f);
            match counts.iter_mut().find(|(g, _)| *g == f) {
                Some((_, n)) => *n += 1,
                None => counts.push((f, 1)),
            }
        }
    }
    let mut best: Option<(ExprId, usize)> = None;
    for (f, n) in counts {
        if n >= 2 && best.is_none_or(|(_, m)| n > m) {
            best = Some((f, n));
        }
    }
    best.map(|(f, _)| f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::parse;

    fn emit(src: &str, bound_symbols: &[&str]) -> String {
        let mut ctx = Context::new();
        let e = parse(&mut ctx, src).unwrap().expr;
        let mut bound = HashMap::new();
        for s in bound_symbols {
            let id = ctx.symbol(s);
            let name = proc_macro2::Ident::new(s, proc_macro2::Span::call_site());
            bound.insert(id, quote!(#name));
        }
        let splits = HashMap::new();
        ExprWriter {
            ctx: &ctx,
            bound: &bound,
            splits: &splits,
        }
        .write(e)
        .unwrap()
        .to_string()
    }

    #[test]
    fn a_factor_common_to_terms_is_taken_out_once() {
        // b*F2 - b*F1 + h*G: `b` appears in two terms, `h` in one.
        let out = emit("b*F2 - b*F1 + h*G", &["b", "F1", "F2", "h", "G"]);
        assert_eq!(out.matches('b').count(), 1, "{out}");
        assert!(out.contains("b * (F2 - F1)"), "{out}");
    }

    #[test]
    fn most_common_factor_prefers_the_most_frequent_then_the_first() {
        let mut ctx = Context::new();
        let [a, b, c] = ["a", "b", "c"].map(|n| ctx.symbol(n));
        let terms = vec![
            (1.0, vec![a, b]),
            (2.0, vec![b, c]),
            (-1.0, vec![a, c]),
            (1.0, vec![b]),
        ];
        assert_eq!(most_common_factor(&terms), Some(b));
        let single = vec![(1.0, vec![a]), (1.0, vec![b])];
        assert_eq!(most_common_factor(&single), None);
    }

    #[test]
    fn signs_read_as_subtraction_and_products_need_no_parentheses() {
        assert_eq!(emit("x - 2*y", &["x", "y"]), "x - 2.0_f64 * y");
        assert_eq!(emit("-x*y + z", &["x", "y", "z"]), "z - x * y");
    }
}
