//! Expressions as Rust tokens, with only the parentheses precedence needs.

use super::names::float;
use super::plan::Split;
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
            Node::Symbol(name) => Err(format!("internal error: symbol `{name}` has no binding")),
            Node::Add(_) | Node::Mul(_) if self.splits.contains_key(&e) => {
                let operands = super::plan::operands(self.ctx, e, self.splits);
                if matches!(self.ctx.node(e), Node::Add(_)) {
                    self.sum(&operands)
                } else {
                    self.product_with(1.0, &operands)
                }
            }
            Node::Add(terms) => self.sum(terms),
            Node::Mul(factors) => self.product(factors),
            Node::Pow(base, exponent) => self.power(*base, *exponent),
            Node::Func(f, a) => self.function(*f, *a),
        }
    }

    /// Splits a term into its sign and magnitude, for `a - b` instead of `a + -1*b`.
    fn negated_term(&self, e: ExprId) -> Option<Negated> {
        if self.bound.contains_key(&e) || self.splits.contains_key(&e) {
            return None;
        }
        match self.ctx.node(e) {
            Node::Const(c) if *c < 0.0 => Some(Negated::Const(-c)),
            Node::Mul(factors) => match factors.first().map(|&f| self.ctx.node(f)) {
                Some(Node::Const(c)) if *c < 0.0 => {
                    Some(Negated::Product(-c, factors[1..].to_vec()))
                }
                _ => None,
            },
            _ => None,
        }
    }

    fn sum(&self, terms: &[ExprId]) -> Result<(TokenStream, Prec), String> {
        // Put a positive term first when there is one, so the sum reads `a - b`.
        let mut ordered: Vec<ExprId> = terms.to_vec();
        if let Some(pos) = ordered.iter().position(|&t| self.negated_term(t).is_none()) {
            let first = ordered.remove(pos);
            ordered.insert(0, first);
        }
        let mut out = TokenStream::new();
        for (i, &t) in ordered.iter().enumerate() {
            match (i, self.negated_term(t)) {
                (0, _) => out.extend(self.at_least(t, Prec::Sum)?),
                (_, Some(neg)) => {
                    let magnitude = self.negated_tokens(neg)?;
                    out.extend(quote!(- #magnitude));
                }
                (_, None) => {
                    let term = self.at_least(t, Prec::Product)?;
                    out.extend(quote!(+ #term));
                }
            }
        }
        Ok((out, Prec::Sum))
    }

    fn negated_tokens(&self, neg: Negated) -> Result<TokenStream, String> {
        match neg {
            Negated::Const(c) => float(c),
            Negated::Product(c, rest) => {
                let (t, p) = self.product_with(c, &rest)?;
                Ok(if p < Prec::Product { quote!((#t)) } else { t })
            }
        }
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

enum Negated {
    Const(f64),
    Product(f64, Vec<ExprId>),
}

enum Factor {
    Plain(ExprId),
    Power(ExprId, f64),
}
