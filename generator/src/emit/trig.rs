//! The sines and cosines of the coordinates, computed together
//! (docs/architecture.md, "Trigonometry"): a body's rotation reads the sine
//! and cosine of each of its angles, which are coordinates, so every one of
//! them is known when a function starts. This pass gathers the `sin`/`cos`
//! statements of coordinates (scalar `q.sin()`, and the lane pass's
//! `map(l, f64::sin)` of a pair of coordinates) into one
//! `runtime::trig::sin_cos_batch` call at the top, two angles a vector. One
//! sine or cosine is a chain of some sixty dependent operations; the batch
//! interleaves the chains instead of waiting on each (BENCHMARKS.md section
//! 13). The kernel is lane by lane one function of the angle, so a statement
//! gives the same bits wherever its angle sits in the batch: the paired and
//! the scalar right-hand sides still agree bit for bit.

use super::lanes::parse_let;
use super::names::{visit_idents, Namer};
use proc_macro2::TokenStream;
use quote::quote;
use std::collections::{BTreeSet, HashMap};
use std::ops::ControlFlow;
use syn::Expr;

/// Which of the pair a statement takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Part {
    Sin,
    Cos,
}

/// What a statement computes, if the pass gathers it.
enum Angle {
    /// `q.sin()` / `q.cos()` of a coordinate `q`.
    Scalar(String, Part),
    /// `map(l, f64::sin)` of a lane vector `l = pair(q1, q2)` of coordinates.
    Lanes(String, Part),
}

fn part(name: &str) -> Option<Part> {
    match name {
        "sin" => Some(Part::Sin),
        "cos" => Some(Part::Cos),
        _ => None,
    }
}

fn ident_of(e: &Expr) -> Option<String> {
    match e {
        Expr::Path(p) => p.path.get_ident().map(|i| i.to_string()),
        Expr::Paren(p) => ident_of(&p.expr),
        _ => None,
    }
}

/// The last segment of a called path (`::runtime::lanes::pair` -> `pair`)
/// and the segment before it.
fn callee(e: &Expr) -> Option<(String, String)> {
    let Expr::Path(p) = e else { return None };
    let n = p.path.segments.len();
    if n < 2 {
        return None;
    }
    let last = p.path.segments[n - 1].ident.to_string();
    let module = p.path.segments[n - 2].ident.to_string();
    Some((module, last))
}

/// Whether `e` is `pair(q1, q2)` of two coordinates (a lane vector of angles).
fn coordinate_pair(e: &Expr, coordinates: &BTreeSet<String>) -> bool {
    let Expr::Call(c) = e else { return false };
    let is_pair = callee(&c.func).is_some_and(|f| f == ("lanes".to_string(), "pair".to_string()));
    is_pair
        && c.args.len() == 2
        && c.args
            .iter()
            .all(|a| ident_of(a).is_some_and(|q| coordinates.contains(&q)))
}

/// One vector of the batch: a lane vector as it is, or one or two scalar
/// angles (one fills both lanes).
enum Slot {
    Lanes(String),
    Scalars(String, Option<String>),
}

fn angle(
    e: &Expr,
    coordinates: &BTreeSet<String>,
    pairs: &HashMap<String, usize>,
) -> Option<Angle> {
    match e {
        Expr::MethodCall(m) if m.args.is_empty() => {
            let q = ident_of(&m.receiver)?;
            let p = part(&m.method.to_string())?;
            coordinates.contains(&q).then_some(Angle::Scalar(q, p))
        }
        Expr::Call(c) if c.args.len() == 2 => {
            if callee(&c.func)? != ("lanes".to_string(), "map".to_string()) {
                return None;
            }
            let l = ident_of(&c.args[0])?;
            let (module, f) = callee(&c.args[1])?;
            if module != "f64" || !pairs.contains_key(&l) {
                return None;
            }
            Some(Angle::Lanes(l, part(&f)?))
        }
        _ => None,
    }
}

/// Whether `tokens` hold one of `idents` anywhere (a scan, no parse).
fn names_any(tokens: &TokenStream, idents: &[&str]) -> bool {
    visit_idents(tokens, &mut |id, _| {
        if idents.iter().any(|name| id == name) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .is_break()
}

/// `lets` with the coordinates' sines and cosines computed by one batch at
/// the top; unchanged when fewer than two angles are read (nothing to
/// interleave) or a statement is not of the form the emitter writes.
pub(crate) fn batch_statements(
    lets: Vec<TokenStream>,
    coordinates: &[String],
    runtime: &syn::Path,
    namer: &mut Namer,
) -> Vec<TokenStream> {
    let coordinates: BTreeSet<String> = coordinates.iter().cloned().collect();
    // Only a statement that names `sin`, `cos` or `pair` can be an angle or a
    // coordinate pair: the others (most of a long function) are not parsed.
    let parsed: Vec<Option<(String, Expr)>> = lets
        .iter()
        .map(|s| {
            if names_any(s, &["sin", "cos", "pair"]) {
                parse_let(s)
            } else {
                None
            }
        })
        .collect();
    // The lane vectors of two coordinates, by name: their statement.
    let mut pairs: HashMap<String, usize> = HashMap::new();
    for (i, p) in parsed.iter().enumerate() {
        if let Some((name, e)) = p {
            if coordinate_pair(e, &coordinates) {
                pairs.insert(name.clone(), i);
            }
        }
    }
    let angles: Vec<Option<Angle>> = parsed
        .iter()
        .map(|p| p.as_ref().and_then(|(_, e)| angle(e, &coordinates, &pairs)))
        .collect();
    // The batch's vectors, in order of first use: a lane vector as it is,
    // scalar angles two by two.
    let mut slot_of_pair: HashMap<String, usize> = HashMap::new();
    let mut lane_of_scalar: HashMap<String, (usize, usize)> = HashMap::new();
    let mut vectors: Vec<Slot> = Vec::new();
    let mut open_scalar: Option<usize> = None;
    for a in angles.iter().flatten() {
        match a {
            Angle::Lanes(l, _) => {
                if !slot_of_pair.contains_key(l) {
                    slot_of_pair.insert(l.clone(), vectors.len());
                    vectors.push(Slot::Lanes(l.clone()));
                }
            }
            Angle::Scalar(q, _) => {
                if lane_of_scalar.contains_key(q) {
                    continue;
                }
                let open = open_scalar.take().map(|slot| (slot, &mut vectors[slot]));
                match open {
                    Some((slot, Slot::Scalars(_, second @ None))) => {
                        *second = Some(q.clone());
                        lane_of_scalar.insert(q.clone(), (slot, 1));
                    }
                    _ => {
                        open_scalar = Some(vectors.len());
                        lane_of_scalar.insert(q.clone(), (vectors.len(), 0));
                        vectors.push(Slot::Scalars(q.clone(), None));
                    }
                }
            }
        }
    }
    let angle_count = slot_of_pair.len() * 2 + lane_of_scalar.len();
    if angle_count < 2 {
        return lets;
    }
    let rt = runtime;
    let id = super::names::printed_ident;
    let inputs: Vec<TokenStream> = vectors
        .iter()
        .map(|v| match v {
            Slot::Lanes(l) => {
                let l = id(l);
                quote!(#l)
            }
            Slot::Scalars(a, b) => {
                let a = id(a);
                let b = b.as_deref().map_or_else(|| a.clone(), id);
                quote!(#rt::lanes::pair(#a, #b))
            }
        })
        .collect();
    let sines = namer.fresh("sines", 0);
    let cosines = namer.fresh("cosines", 0);
    // The pairs the batch reads come first: they read only coordinates.
    let moved: BTreeSet<usize> = pairs
        .iter()
        .filter(|(name, _)| slot_of_pair.contains_key(*name))
        .map(|(_, &i)| i)
        .collect();
    let mut out: Vec<TokenStream> = moved.iter().map(|&i| lets[i].clone()).collect();
    out.push(quote!(let (#sines, #cosines) = #rt::trig::sin_cos_batch([#(#inputs),*]);));
    for (i, tokens) in lets.into_iter().enumerate() {
        if moved.contains(&i) {
            continue;
        }
        let replacement = match (&angles[i], &parsed[i]) {
            (Some(a), Some((name, _))) => {
                let name = id(name);
                let (slot, lane, p) = match a {
                    Angle::Lanes(l, p) => (slot_of_pair[l], None, *p),
                    Angle::Scalar(q, p) => {
                        let (slot, lane) = lane_of_scalar[q];
                        (slot, Some(lane), *p)
                    }
                };
                let source = if p == Part::Sin { &sines } else { &cosines };
                let slot = super::names::index(slot);
                Some(match lane {
                    None => quote!(let #name = #source[#slot];),
                    Some(lane) => {
                        let lane = super::names::index(lane);
                        quote!(let #name = #rt::lanes::split(#source[#slot])[#lane];)
                    }
                })
            }
            _ => None,
        };
        out.push(replacement.unwrap_or(tokens));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(lets: &[&str], coordinates: &[&str]) -> Vec<String> {
        let lets = lets.iter().map(|s| s.parse().unwrap()).collect();
        let coordinates: Vec<String> = coordinates.iter().map(|s| s.to_string()).collect();
        let runtime: syn::Path = syn::parse_str("::runtime").unwrap();
        let mut namer = Namer::new(["a", "b", "c", "x"]);
        batch_statements(lets, &coordinates, &runtime, &mut namer)
            .iter()
            .map(|t| t.to_string().replace(' ', ""))
            .collect()
    }

    /// The coordinates' sines and cosines come from one batch: a lane vector
    /// of two coordinates as it is, scalar angles two by two (an odd one in
    /// both lanes), each statement reading its angle's slot and lane; a
    /// function of anything else stays as it was.
    #[test]
    fn gathers_the_coordinates_angles_into_one_batch() {
        let out = run(
            &[
                "let t1 = a.sin();",
                "let t2 = x.cos();",
                "let l0 = ::runtime::lanes::pair(b, c);",
                "let l1 = ::runtime::lanes::map(l0, f64::cos);",
                "let t3 = a.cos();",
                "let l2 = ::runtime::lanes::map((l0 * l1), f64::sin);",
                "let t4 = t1 * t3;",
            ],
            &["a", "b", "c"],
        );
        let want = [
            "letl0=::runtime::lanes::pair(b,c);",
            "let(sines0,cosines0)=::runtime::trig::sin_cos_batch([::runtime::lanes::pair(a,a),l0]);",
            "lett1=::runtime::lanes::split(sines0[0])[0];",
            "lett2=x.cos();",
            "letl1=cosines0[1];",
            "lett3=::runtime::lanes::split(cosines0[0])[0];",
            "letl2=::runtime::lanes::map((l0*l1),f64::sin);",
            "lett4=t1*t3;",
        ];
        assert_eq!(out, want);
    }

    /// Two scalar angles share a vector in order of first use.
    #[test]
    fn two_scalar_angles_share_a_vector() {
        let out = run(
            &[
                "let t1 = b.cos();",
                "let t2 = a.sin();",
                "let t3 = b.sin();",
            ],
            &["a", "b"],
        );
        assert_eq!(
            out,
            [
                "let(sines0,cosines0)=::runtime::trig::sin_cos_batch([::runtime::lanes::pair(b,a)]);",
                "lett1=::runtime::lanes::split(cosines0[0])[0];",
                "lett2=::runtime::lanes::split(sines0[0])[1];",
                "lett3=::runtime::lanes::split(sines0[0])[0];",
            ]
        );
    }

    /// Coordinates named after keywords are raw identifiers (`r#type`).
    #[test]
    fn raw_identifiers_survive() {
        let out = run(
            &["let t1 = r#type.sin();", "let t2 = r#loop.cos();"],
            &["r#type", "r#loop"],
        );
        assert_eq!(
            out[0],
            "let(sines0,cosines0)=::runtime::trig::sin_cos_batch([::runtime::lanes::pair(r#type,r#loop)]);"
        );
    }

    /// One angle has nothing to interleave with: left to libm.
    #[test]
    fn a_single_angle_is_left_alone() {
        let lets = ["let t1 = a.sin();", "let t2 = a.cos();"];
        assert_eq!(run(&lets, &["a"]), ["lett1=a.sin();", "lett2=a.cos();"]);
    }
}
