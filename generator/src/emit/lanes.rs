//! Two bodies of the same make computed side by side (docs/architecture.md,
//! "Lanes"): a pass over the emitted statements of a right-hand side that
//! finds, for each statement of one body, the statement that computes the
//! same thing for its partner body, and writes the pair once on the
//! runtime's two-lane vector (first statement in lane 0, its partner in
//! lane 1).
//!
//! The pairing is superword-level parallelism (Larsen and Amarasinghe,
//! "Exploiting superword level parallelism with multimedia instruction sets",
//! PLDI 2000) seeded by the vehicle rather than by memory layout: the
//! *image* of a statement swaps every identifier of one body (coordinates,
//! rates, tyre inputs) for its partner's and every already paired statement
//! for its partner; a statement whose image is another statement's
//! expression (up to the order of the operands of `+` and `*`, exact in IEEE
//! arithmetic) is paired with it. Lane 0 computes the first statement's
//! expression and lane 1 the second's, each operation rounding as the scalar
//! one does, so the paired code gives the scalar code's values bit for bit.
//! Statements that have no partner (the car body's, the sums over both
//! bogies) stay scalar and read the lanes through `let [a, b] = split(l)`.

use super::names::{ident, visit_idents, Namer};
use crate::vehicle::{guideway_name, guideway_rate_name, rate_name, Vehicle};
use proc_macro2::TokenStream;
use quote::{quote, ToTokens};
use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::ops::ControlFlow;
use syn::{BinOp, Expr, Pat, Stmt, UnOp};

/// The identifiers of partner bodies, the first body's first: bodies with
/// the same coordinates (motion and axis, in order) and the same tyre pairs
/// (in order) are partners, the first with the second, the third with the
/// fourth, and so on.
pub(crate) fn partners(v: &Vehicle) -> Vec<(String, String)> {
    let mut by_make: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    for b in 0..v.bodies.len() {
        let coordinates: Vec<String> = v
            .coordinates
            .iter()
            .filter(|c| c.body == b)
            .map(|c| format!("{:?}{:?}", c.motion, c.axis))
            .collect();
        if coordinates.is_empty() {
            continue;
        }
        let tyres: Vec<&str> = v
            .tyres
            .iter()
            .filter(|t| t.body == b)
            .map(|t| t.pair.as_str())
            .collect();
        by_make
            .entry(format!("{coordinates:?}{tyres:?}"))
            .or_default()
            .push(b);
    }
    let mut map = Vec::new();
    let mut swap = |a: String, b: String| map.push((ident(&a).to_string(), ident(&b).to_string()));
    for bodies in by_make.values() {
        for pair in bodies.chunks_exact(2) {
            let (first, second) = (pair[0], pair[1]);
            let coordinates = |b: usize| v.coordinates.iter().filter(move |c| c.body == b);
            for (c1, c2) in coordinates(first).zip(coordinates(second)) {
                swap(c1.name.clone(), c2.name.clone());
                swap(rate_name(&c1.name), rate_name(&c2.name));
            }
            let tyres = |b: usize| v.tyres.iter().filter(move |t| t.body == b);
            for (t1, t2) in tyres(first).zip(tyres(second)) {
                swap(guideway_name(&t1.name), guideway_name(&t2.name));
                swap(guideway_rate_name(&t1.name), guideway_rate_name(&t2.name));
            }
        }
    }
    map
}

/// One statement: its name (for a result, none) and value.
pub(super) struct Statement {
    pub(super) name: Option<String>,
    pub(super) expr: Expr,
    pub(super) tokens: TokenStream,
}

impl Statement {
    /// `let name = expr;`, or the result `expr` without a name.
    pub(super) fn new(name: Option<String>, expr: Expr) -> Self {
        let tokens = match &name {
            Some(n) => {
                let id = ident_tokens(n);
                quote!(let #id = #expr;)
            }
            None => quote!(#expr),
        };
        Statement { name, expr, tokens }
    }
}

/// The statements the emitter wrote, the `let`s first, then the results;
/// `None` if one is not of the form it writes.
pub(super) fn parse_statements(
    lets: &[TokenStream],
    results: &[TokenStream],
) -> Option<Vec<Statement>> {
    let mut statements = Vec::with_capacity(lets.len() + results.len());
    for tokens in lets {
        let (name, expr) = parse_let(tokens)?;
        statements.push(Statement {
            name: Some(name),
            expr,
            tokens: tokens.clone(),
        });
    }
    for tokens in results {
        let expr = syn::parse2::<Expr>(tokens.clone()).ok()?;
        statements.push(Statement {
            name: None,
            expr,
            tokens: tokens.clone(),
        });
    }
    Some(statements)
}

/// The `let`s and the results of `statements`, each in order.
fn token_lists(statements: &[Statement]) -> (Vec<TokenStream>, Vec<TokenStream>) {
    let (lets, results): (Vec<&Statement>, Vec<&Statement>) =
        statements.iter().partition(|s| s.name.is_some());
    (
        lets.into_iter().map(|s| s.tokens.clone()).collect(),
        results.into_iter().map(|s| s.tokens.clone()).collect(),
    )
}

/// The paired form of a function body: the `let` statements, the result
/// values and whether any statement was paired (`false` when `pair` is
/// off, nothing pairs or the statements are not of the form the emitter
/// writes; then the statements come back unpaired).
///
/// Sums over both partner bodies are regrouped by body first
/// ([`super::mirror`]), with `pair` or without, so that the scalar code
/// (`pair` false) computes what the paired code computes.
pub(crate) fn pair_statements(
    lets: Vec<TokenStream>,
    results: Vec<TokenStream>,
    partners: &[(String, String)],
    pair: bool,
    runtime: &syn::Path,
    namer: &mut Namer,
) -> (Vec<TokenStream>, Vec<TokenStream>, bool) {
    if partners.is_empty() {
        return (lets, results, false);
    }
    let Some(mut statements) = parse_statements(&lets, &results) else {
        return (lets, results, false);
    };
    let (lets, results) = if super::mirror::group_partner_sums(&mut statements, partners, namer) {
        token_lists(&statements)
    } else {
        (lets, results)
    };
    if !pair {
        return (lets, results, false);
    }
    match Pairing::new(statements, partners) {
        Some(pairing) if !pairing.pairs.is_empty() => match pairing.emit(runtime, namer) {
            Some((lets, results)) => (lets, results, true),
            None => (lets, results, false),
        },
        _ => (lets, results, false),
    }
}

/// `let name = expr;` of a statement the emitter wrote.
pub(super) fn parse_let(tokens: &TokenStream) -> Option<(String, Expr)> {
    match syn::parse2::<Stmt>(tokens.clone()).ok()? {
        Stmt::Local(local) => {
            let Pat::Ident(p) = &local.pat else {
                return None;
            };
            let init = local.init?;
            if init.diverge.is_some() {
                return None;
            }
            Some((p.ident.to_string(), *init.expr))
        }
        _ => None,
    }
}

fn strip(e: &Expr) -> &Expr {
    match e {
        Expr::Paren(p) => strip(&p.expr),
        e => e,
    }
}

fn commutative(op: &BinOp) -> bool {
    matches!(op, BinOp::Add(_) | BinOp::Mul(_))
}

/// Methods the lanes compute: each is exact per lane.
fn lane_method(method: &str) -> bool {
    matches!(
        method,
        "sin" | "cos" | "tan" | "asin" | "acos" | "atan" | "exp" | "ln" | "sqrt" | "abs" | "powi"
    )
}

/// The most statements a function may have for the pass to pair them (the
/// transitive reads are `n^2` bits: 12.5 MB at the limit); a larger function
/// is written scalar.
const MAX_STATEMENTS: usize = 10_000;

/// The most candidate partners one statement is compared with (those of its
/// shape not yet paired, in order).
const MAX_CANDIDATES: usize = 512;

/// How many comparisons one compatibility check may make (operands of `+`
/// and `*` are tried in both orders): beyond it the statements stay scalar.
const COMPATIBILITY_BUDGET: usize = 4096;

/// The shape of `e`: its operations with every leaf a wildcard, the
/// operands of `+` and `*` in sorted order; `None` for a form the lanes do
/// not compute.
pub(super) fn shape(e: &Expr) -> Option<String> {
    Some(match strip(e) {
        Expr::Binary(b) => {
            let (l, r) = (shape(&b.left)?, shape(&b.right)?);
            let op = b.op.to_token_stream().to_string();
            if commutative(&b.op) && r < l {
                format!("({op} {r} {l})")
            } else {
                format!("({op} {l} {r})")
            }
        }
        Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => format!("(- {})", shape(&u.expr)?),
        Expr::MethodCall(m) if lane_method(&m.method.to_string()) => {
            let args = m.args.to_token_stream().to_string();
            if m.method == "powi" && syn::parse_str::<syn::LitInt>(&args).is_err() {
                return None;
            }
            format!("(.{} {} {args})", m.method, shape(&m.receiver)?)
        }
        Expr::Path(p) if p.path.get_ident().is_some() => String::from("?"),
        Expr::Field(_) | Expr::Index(_) | Expr::Lit(_) => String::from("?"),
        _ => return None,
    })
}

/// The two bodies' identifiers: each one's partner and lane (0 for the first
/// body, 1 for the second), for the coordinates, rates and inputs and for
/// every paired statement.
#[derive(Debug, Clone, Default)]
struct Bodies {
    partner: HashMap<String, (String, u8)>,
}

impl Bodies {
    fn new(partners: &[(String, String)]) -> Self {
        let mut b = Bodies::default();
        for (first, second) in partners {
            b.insert(first, second);
        }
        b
    }

    /// `first` in lane 0 and `second` in lane 1.
    fn insert(&mut self, first: &str, second: &str) {
        self.partner
            .insert(first.to_string(), (second.to_string(), 0));
        self.partner
            .insert(second.to_string(), (first.to_string(), 1));
    }

    /// The lane of the first body leaf of `e`, if it has one.
    fn lane(&self, e: &Expr) -> Option<u8> {
        let mut read = Vec::new();
        names(e, &mut read);
        read.iter()
            .find_map(|n| self.partner.get(n).map(|&(_, lane)| lane))
    }

    /// Whether `b` computes for the partner body what `a` computes for its
    /// own: the same operations, every body leaf of `a` matched by its
    /// partner in `b` and every other leaf by a leaf of no body. The score
    /// counts the other leaves that are equal.
    fn compatible(&self, a: &Expr, b: &Expr, budget: &mut usize) -> Option<usize> {
        if *budget == 0 {
            return None;
        }
        *budget -= 1;
        match (strip(a), strip(b)) {
            (Expr::Binary(x), Expr::Binary(y))
                if std::mem::discriminant(&x.op) == std::mem::discriminant(&y.op) =>
            {
                let straight = self
                    .compatible(&x.left, &y.left, budget)
                    .and_then(|l| Some(l + self.compatible(&x.right, &y.right, budget)?));
                if straight.is_some() || !commutative(&x.op) {
                    return straight;
                }
                let l = self.compatible(&x.left, &y.right, budget)?;
                Some(l + self.compatible(&x.right, &y.left, budget)?)
            }
            (Expr::Unary(x), Expr::Unary(y))
                if matches!(x.op, UnOp::Neg(_)) && matches!(y.op, UnOp::Neg(_)) =>
            {
                self.compatible(&x.expr, &y.expr, budget)
            }
            (Expr::MethodCall(x), Expr::MethodCall(y))
                if x.method == y.method
                    && lane_method(&x.method.to_string())
                    && x.args.to_token_stream().to_string()
                        == y.args.to_token_stream().to_string() =>
            {
                self.compatible(&x.receiver, &y.receiver, budget)
            }
            (
                x @ (Expr::Path(_) | Expr::Field(_) | Expr::Index(_) | Expr::Lit(_)),
                y @ (Expr::Path(_) | Expr::Field(_) | Expr::Index(_) | Expr::Lit(_)),
            ) => {
                let (sx, sy) = (
                    x.to_token_stream().to_string(),
                    y.to_token_stream().to_string(),
                );
                match (self.partner.get(&sx), self.partner.get(&sy)) {
                    (Some((image, _)), _) => (image == &sy).then_some(0),
                    (None, Some(_)) => None,
                    (None, None) => Some(usize::from(sx == sy)),
                }
            }
            _ => None,
        }
    }
}

/// The text of every leaf of `e` (names, fields, indexings, literals), in
/// order, as [`Bodies::compatible`] compares them.
fn leaf_texts(e: &Expr, out: &mut Vec<String>) {
    match strip(e) {
        Expr::Binary(b) => {
            leaf_texts(&b.left, out);
            leaf_texts(&b.right, out);
        }
        Expr::Unary(u) => leaf_texts(&u.expr, out),
        Expr::MethodCall(m) => leaf_texts(&m.receiver, out),
        e @ (Expr::Path(_) | Expr::Field(_) | Expr::Index(_) | Expr::Lit(_)) => {
            out.push(e.to_token_stream().to_string())
        }
        _ => {}
    }
}

/// The identifiers of `e` (its leaves that are plain names).
pub(super) fn names(e: &Expr, out: &mut Vec<String>) {
    match e {
        Expr::Paren(p) => names(&p.expr, out),
        Expr::Binary(b) => {
            names(&b.left, out);
            names(&b.right, out);
        }
        Expr::Unary(u) => names(&u.expr, out),
        Expr::MethodCall(m) => {
            names(&m.receiver, out);
            for a in &m.args {
                names(a, out);
            }
        }
        Expr::Path(p) => {
            if let Some(id) = p.path.get_ident() {
                out.push(id.to_string());
            }
        }
        Expr::Lit(_) => {}
        Expr::Field(f) => names(&f.base, out),
        Expr::Index(i) => {
            names(&i.expr, out);
            names(&i.index, out);
        }
        // Forms the lanes do not compute: a block reads names the pass does
        // not track, so it depends on every earlier statement.
        _ => out.push(String::from("*")),
    }
}

struct Pairing {
    statements: Vec<Statement>,
    /// Pairs of statement indices, lane 0 first.
    pairs: Vec<(usize, usize)>,
    /// Statement index -> index of its pair in `pairs`.
    pair_of: HashMap<usize, usize>,
    /// Statements each statement reads directly.
    deps: Vec<Vec<usize>>,
    /// The partner and lane of every body identifier and paired statement.
    bodies: Bodies,
}

impl Pairing {
    fn new(statements: Vec<Statement>, partners: &[(String, String)]) -> Option<Pairing> {
        let n = statements.len();
        if n > MAX_STATEMENTS {
            return None;
        }
        let mut index: HashMap<&str, usize> = HashMap::new();
        let mut deps = Vec::with_capacity(n);
        for (i, s) in statements.iter().enumerate() {
            let mut read = Vec::new();
            names(&s.expr, &mut read);
            let mut d: Vec<usize> = if read.iter().any(|r| r == "*") {
                (0..i).collect()
            } else {
                read.iter()
                    .filter_map(|r| index.get(r.as_str()).copied())
                    .collect()
            };
            d.sort_unstable();
            d.dedup();
            deps.push(d);
            if let Some(name) = &s.name {
                // A name bound twice would make the pairing ambiguous.
                if index.insert(name.as_str(), i).is_some() {
                    return None;
                }
            }
        }
        // Transitive reads, as bit sets: a statement is never paired with
        // one it depends on.
        let words = n.div_ceil(64);
        let mut ancestors = vec![0u64; n * words];
        for i in 0..n {
            for &d in &deps[i] {
                ancestors[i * words + d / 64] |= 1 << (d % 64);
                for w in 0..words {
                    let bits = ancestors[d * words + w];
                    ancestors[i * words + w] |= bits;
                }
            }
        }
        let reads = |i: usize, j: usize| ancestors[i * words + j / 64] & (1 << (j % 64)) != 0;

        // Candidates by shape (every leaf a wildcard); among those of the
        // same shape the partner is the one whose body leaves are the
        // images of this statement's, with the most invariant leaves equal.
        let shapes: Vec<Option<String>> = statements.iter().map(|s| shape(&s.expr)).collect();
        let mut by_shape: HashMap<&str, Vec<usize>> = HashMap::new();
        for (i, k) in shapes.iter().enumerate() {
            if let Some(k) = k {
                by_shape.entry(k.as_str()).or_default().push(i);
            }
        }
        let mut bodies = Bodies::new(partners);
        let mut pairs = Vec::new();
        let mut pair_of = HashMap::new();
        // Every statement's leaves as text, once: a candidate's body leaves
        // must be the images of this statement's (as multisets) before the
        // full comparison is worth making.
        let leaves: Vec<Vec<String>> = statements
            .iter()
            .map(|s| {
                let mut out = Vec::new();
                leaf_texts(&s.expr, &mut out);
                out
            })
            .collect();
        let signature = |bodies: &Bodies, k: usize, image: bool| -> Vec<String> {
            let mut sig: Vec<String> = leaves[k]
                .iter()
                .filter_map(|l| {
                    bodies
                        .partner
                        .get(l)
                        .map(|(p, _)| if image { p.clone() } else { l.clone() })
                })
                .collect();
            sig.sort_unstable();
            sig
        };
        for i in 0..n {
            let Some(shape_i) = shapes[i].as_deref() else {
                continue;
            };
            if shape_i == "?" {
                // A copy or a plain result: nothing to compute.
                continue;
            }
            if pair_of.contains_key(&i) {
                continue;
            }
            let Some(lane_i) = bodies.lane(&statements[i].expr) else {
                // No leaf of either body: computed once, as a scalar.
                continue;
            };
            let mut best: Option<(usize, usize)> = None;
            let wanted = signature(&bodies, i, true);
            let candidates = by_shape[shape_i]
                .iter()
                .copied()
                .filter(|&j| j != i && !pair_of.contains_key(&j))
                .take(MAX_CANDIDATES);
            for j in candidates {
                if statements[i].name.is_some() != statements[j].name.is_some()
                    || signature(&bodies, j, false) != wanted
                    || reads(i, j)
                    || reads(j, i)
                {
                    continue;
                }
                let mut budget = COMPATIBILITY_BUDGET;
                if let Some(score) =
                    bodies.compatible(&statements[i].expr, &statements[j].expr, &mut budget)
                {
                    if best.is_none_or(|(_, s)| score > s) {
                        best = Some((j, score));
                    }
                }
            }
            let Some((j, _)) = best else {
                continue;
            };
            let (first, second) = if lane_i == 0 { (i, j) } else { (j, i) };
            pair_of.insert(i, pairs.len());
            pair_of.insert(j, pairs.len());
            pairs.push((first, second));
            if let (Some(x), Some(y)) = (&statements[first].name, &statements[second].name) {
                bodies.insert(x, y);
            }
        }
        Some(Pairing {
            statements,
            pairs,
            pair_of,
            deps,
            bodies,
        })
    }

    /// The statements in an order that computes each pair after everything
    /// either of its statements reads (a topological order of the graph in
    /// which a pair is one node), or `None` if pairing made a cycle.
    fn order(&self) -> Option<Vec<Node>> {
        let n = self.statements.len();
        let node_of = |i: usize| match self.pair_of.get(&i) {
            Some(&p) => Node::Pair(p),
            None => Node::Single(i),
        };
        let members = |node: Node| match node {
            Node::Single(i) => vec![i],
            Node::Pair(p) => vec![self.pairs[p].0, self.pairs[p].1],
        };
        let nodes: Vec<Node> = {
            let mut seen = HashSet::new();
            (0..n)
                .map(node_of)
                .filter(|node| seen.insert(*node))
                .collect()
        };
        let mut sources_of: HashMap<Node, Vec<Node>> = HashMap::new();
        for &node in &nodes {
            let mut sources: Vec<Node> = members(node)
                .into_iter()
                .flat_map(|i| self.deps[i].iter().map(|&d| node_of(d)))
                .filter(|&s| s != node)
                .collect();
            sources.sort_unstable();
            sources.dedup();
            sources_of.insert(node, sources);
        }
        // Each statement as late as its first reader allows: a depth-first
        // walk from the results (their reads in order), then from whatever
        // no result reads, so that values live briefly and the compiler
        // spills fewer registers. A pair that reads itself through another
        // statement (a cycle) leaves the code scalar.
        let last = |node: Node| members(node).into_iter().max().unwrap_or(0);
        let mut roots = nodes.clone();
        roots.sort_by_key(|&node| {
            let result = members(node)
                .into_iter()
                .all(|i| self.statements[i].name.is_none());
            (!result, last(node))
        });
        let mut placed: HashSet<Node> = HashSet::new();
        let mut on_stack: HashSet<Node> = HashSet::new();
        let mut late = Vec::with_capacity(nodes.len());
        for root in roots {
            if placed.contains(&root) {
                continue;
            }
            // (node, index of the next source to visit)
            let mut stack = vec![(root, 0usize)];
            on_stack.insert(root);
            while let Some(&mut (node, ref mut next)) = stack.last_mut() {
                let sources = &sources_of[&node];
                if let Some(&s) = sources.get(*next) {
                    *next += 1;
                    if on_stack.contains(&s) {
                        return None;
                    }
                    if !placed.contains(&s) {
                        stack.push((s, 0));
                        on_stack.insert(s);
                    }
                } else {
                    stack.pop();
                    on_stack.remove(&node);
                    if placed.insert(node) {
                        late.push(node);
                    }
                }
            }
        }
        Some(late)
    }

    fn emit(
        &self,
        runtime: &syn::Path,
        namer: &mut Namer,
    ) -> Option<(Vec<TokenStream>, Vec<TokenStream>)> {
        let order = self.order()?;
        // Lane vectors by the scalars in their lanes: paired statements, and
        // the pairs of other leaves (coordinates, inputs, scalar values)
        // gathered once where first read.
        let lanes: RefCell<HashMap<(String, String), proc_macro2::Ident>> = RefCell::default();
        let namer = RefCell::new(namer);
        // Positions in `lets` of the `let [a, b] = split(l)` statements.
        let mut splits: HashMap<usize, [String; 2]> = HashMap::new();
        let mut lets = Vec::new();
        let mut results: Vec<Option<TokenStream>> = vec![None; self.statements.len()];
        for node in order {
            match node {
                Node::Single(i) => {
                    let s = &self.statements[i];
                    match s.name {
                        Some(_) => lets.push(s.tokens.clone()),
                        None => results[i] = Some(s.tokens.clone()),
                    }
                }
                Node::Pair(p) => {
                    let (i, j) = self.pairs[p];
                    let (a, b) = (&self.statements[i], &self.statements[j]);
                    let writer = LaneWriter {
                        runtime,
                        lanes: &lanes,
                        bodies: &self.bodies,
                        namer: &namer,
                        gathers: RefCell::default(),
                    };
                    let (value, is_lane) = writer.zip(&a.expr, &b.expr)?;
                    if !is_lane {
                        return None;
                    }
                    lets.extend(writer.gathers.take());
                    let lane = namer.borrow_mut().fresh("l", 0);
                    lets.push(quote!(let #lane = #value;));
                    let (x, y) = match (&a.name, &b.name) {
                        (Some(x), Some(y)) => (x.clone(), y.clone()),
                        _ => {
                            let x = namer.borrow_mut().fresh("r", 0).to_string();
                            let y = namer.borrow_mut().fresh("r", 0).to_string();
                            results[i] = Some(ident_tokens(&x));
                            results[j] = Some(ident_tokens(&y));
                            (x, y)
                        }
                    };
                    let (xi, yi) = (ident_tokens(&x), ident_tokens(&y));
                    splits.insert(lets.len(), [x.clone(), y.clone()]);
                    lets.push(quote!(let [#xi, #yi] = #runtime::lanes::split(#lane);));
                    lanes.borrow_mut().insert((x, y), lane);
                }
            }
        }
        let results = results
            .into_iter()
            .zip(&self.statements)
            .filter(|(_, s)| s.name.is_none())
            .map(|(r, _)| r)
            .collect::<Option<Vec<_>>>()?;
        // A pair's scalars are split out only where a scalar statement, a
        // gathered pair or a result reads one of them.
        let mut read: HashSet<String> = HashSet::new();
        for (k, statement) in lets.iter().enumerate() {
            if !splits.contains_key(&k) {
                identifiers(statement, &mut read);
            }
        }
        for r in &results {
            identifiers(r, &mut read);
        }
        let lets = lets
            .into_iter()
            .enumerate()
            .filter(|(k, _)| match splits.get(k) {
                Some([x, y]) => read.contains(x) || read.contains(y),
                None => true,
            })
            .map(|(_, statement)| statement)
            .collect();
        Some((lets, results))
    }
}

/// Every identifier in `tokens`.
fn identifiers(tokens: &TokenStream, out: &mut HashSet<String>) {
    let _ = visit_idents(tokens, &mut |id, _| {
        out.insert(id.to_string());
        ControlFlow::Continue(())
    });
}

fn ident_tokens(name: &str) -> TokenStream {
    let id = super::names::printed_ident(name);
    quote!(#id)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Node {
    Single(usize),
    Pair(usize),
}

/// Writes lane 0's and lane 1's expressions, of the same shape, as one
/// expression on the two-lane vector.
struct LaneWriter<'w> {
    runtime: &'w syn::Path,
    /// Lane vectors by the scalars in their lanes.
    lanes: &'w RefCell<HashMap<(String, String), proc_macro2::Ident>>,
    bodies: &'w Bodies,
    namer: &'w RefCell<&'w mut Namer>,
    /// The `let`s of leaf pairs this statement gathers first.
    gathers: RefCell<Vec<TokenStream>>,
}

impl LaneWriter<'_> {
    /// The pair `(a, b)` as tokens and whether it is a lane vector (`false`:
    /// the same scalar in both lanes).
    fn zip(&self, a: &Expr, b: &Expr) -> Option<(TokenStream, bool)> {
        let rt = self.runtime;
        let (a, b) = (strip(a), strip(b));
        match (a, b) {
            (Expr::Binary(x), Expr::Binary(y))
                if std::mem::discriminant(&x.op) == std::mem::discriminant(&y.op) =>
            {
                // The operands' order the pairing matched.
                let mut budget = COMPATIBILITY_BUDGET;
                let straight = !commutative(&x.op)
                    || (self
                        .bodies
                        .compatible(&x.left, &y.left, &mut budget)
                        .is_some()
                        && self
                            .bodies
                            .compatible(&x.right, &y.right, &mut budget)
                            .is_some());
                let (yl, yr) = if straight {
                    (&y.left, &y.right)
                } else {
                    (&y.right, &y.left)
                };
                let (l, ll) = self.zip(&x.left, yl)?;
                let (r, rl) = self.zip(&x.right, yr)?;
                let op = &x.op;
                Some((quote!((#l #op #r)), ll || rl))
            }
            (Expr::Unary(x), Expr::Unary(y))
                if matches!(x.op, UnOp::Neg(_)) && matches!(y.op, UnOp::Neg(_)) =>
            {
                let (t, lane) = self.zip(&x.expr, &y.expr)?;
                Some((quote!((-#t)), lane))
            }
            (Expr::MethodCall(x), Expr::MethodCall(y))
                if x.method == y.method
                    && lane_method(&x.method.to_string())
                    && x.args.to_token_stream().to_string()
                        == y.args.to_token_stream().to_string() =>
            {
                let (t, lane) = self.zip(&x.receiver, &y.receiver)?;
                let method = &x.method;
                let args = &x.args;
                if !lane {
                    return Some((quote!((#t).#method(#args)), false));
                }
                Some((
                    match method.to_string().as_str() {
                        "sqrt" | "abs" => quote!((#t).#method()),
                        "powi" => {
                            let n: i32 = syn::parse2::<syn::LitInt>(args.to_token_stream())
                                .ok()?
                                .base10_parse()
                                .ok()?;
                            if n == 2 {
                                quote!(#rt::lanes::square(#t))
                            } else {
                                quote!(#rt::lanes::powi(#t, #args))
                            }
                        }
                        _ => quote!(#rt::lanes::map(#t, f64::#method)),
                    },
                    true,
                ))
            }
            (
                Expr::Path(_) | Expr::Field(_) | Expr::Index(_) | Expr::Lit(_),
                Expr::Path(_) | Expr::Field(_) | Expr::Index(_) | Expr::Lit(_),
            ) => {
                let (ta, tb) = (a.to_token_stream(), b.to_token_stream());
                let (sa, sb) = (ta.to_string(), tb.to_string());
                if sa == sb {
                    return Some((ta, false));
                }
                if let Some(lane) = self.lanes.borrow().get(&(sa.clone(), sb.clone())) {
                    return Some((quote!(#lane), true));
                }
                let lane = self.namer.borrow_mut().fresh("l", 0);
                self.gathers
                    .borrow_mut()
                    .push(quote!(let #lane = #rt::lanes::pair(#ta, #tb);));
                self.lanes.borrow_mut().insert((sa, sb), lane.clone());
                Some((quote!(#lane), true))
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    fn partners() -> Vec<(String, String)> {
        [("y_f", "y_r"), ("w_f", "w_r")]
            .into_iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect()
    }

    fn run(lets: Vec<TokenStream>, results: Vec<TokenStream>) -> String {
        let rt: syn::Path = syn::parse_str("::runtime").unwrap_or_else(|_| unreachable!());
        let mut namer = Namer::new(["y_f", "y_r", "w_f", "w_r"]);
        let (lets, results, _) = pair_statements(lets, results, &partners(), true, &rt, &mut namer);
        let body = quote!(fn f() { #(#lets)* [#(#results),*] });
        let file: syn::File = syn::parse2(body).unwrap_or_else(|e| panic!("{e}"));
        prettyplease::unparse(&file)
    }

    /// Each body's statement and its partner's become one lane statement;
    /// operands of `+` in the other order still pair (lane 1 computes
    /// `w_r + a_r`, exact as `a_r + w_r`); a statement reading both bodies
    /// stays scalar and reads the lanes' names.
    #[test]
    fn partner_statements_share_a_lane_and_the_rest_stays_scalar() {
        let lets = vec![
            quote!(let a_f = p.k * y_f;),
            quote!(let a_r = p.k * y_r;),
            quote!(let b_f = (a_f + w_f).sin();),
            quote!(let b_r = (w_r + a_r).sin();),
            quote!(let c = b_f - b_r;),
        ];
        let results = vec![quote!(b_f * 2.0_f64), quote!(c), quote!(2.0_f64 * b_r)];
        let text = run(lets, results);
        // Each pair of leaves is gathered into a lane once, where first
        // read; `a_f` and `a_r` are read by lanes only, so never split out.
        let want = "\
fn f() {
    let l0 = ::runtime::lanes::pair(y_f, y_r);
    let l1 = (p.k * l0);
    let l2 = ::runtime::lanes::pair(w_f, w_r);
    let l3 = ::runtime::lanes::map((l1 + l2), f64::sin);
    let [b_f, b_r] = ::runtime::lanes::split(l3);
    let c = b_f - b_r;
    let l4 = (l3 * 2.0_f64);
    let [r0, r1] = ::runtime::lanes::split(l4);
    [r0, c, r1]
}
";
        assert_eq!(text, want);
    }

    /// Leaves of neither body may differ between the lanes (the car body's
    /// arms to the front and the rear bogie): each lane reads its own.
    #[test]
    fn other_leaves_may_differ_between_the_lanes() {
        let lets = vec![
            quote!(let t1 = p.u * 2.0_f64;),
            quote!(let t2 = p.v * 2.0_f64;),
            quote!(let a_f = t1 - y_f;),
            quote!(let a_r = t2 - y_r;),
        ];
        let text = run(lets, vec![quote!(a_f), quote!(a_r)]);
        let want = "\
fn f() {
    let t1 = p.u * 2.0_f64;
    let t2 = p.v * 2.0_f64;
    let l0 = ::runtime::lanes::pair(t1, t2);
    let l1 = ::runtime::lanes::pair(y_f, y_r);
    let l2 = (l0 - l1);
    let [a_f, a_r] = ::runtime::lanes::split(l2);
    [a_f, a_r]
}
";
        assert_eq!(text, want);
    }

    /// A subtraction's operands keep their order: `y_f - w_f` does not pair
    /// with `w_r - y_r`.
    #[test]
    fn subtraction_is_not_commutative() {
        let lets = vec![quote!(let a_f = y_f - w_f;), quote!(let a_r = w_r - y_r;)];
        let text = run(lets, vec![quote!(a_f), quote!(a_r)]);
        assert!(!text.contains("lanes"), "{text}");
    }

    /// Bodies whose coordinates are named after keywords (raw identifiers)
    /// pair as any others.
    #[test]
    fn raw_identifiers_pair() {
        let rt: syn::Path = syn::parse_str("::runtime").unwrap_or_else(|_| unreachable!());
        let partners = vec![("r#type".to_string(), "r#loop".to_string())];
        let mut namer = Namer::new(["type", "loop"]);
        let lets = vec![
            quote!(let a_f = p.k * r#type;),
            quote!(let a_r = p.k * r#loop;),
        ];
        let (lets, _, paired) = pair_statements(
            lets,
            vec![quote!(a_f), quote!(a_r)],
            &partners,
            true,
            &rt,
            &mut namer,
        );
        assert!(paired);
        let text = quote!(#(#lets)*).to_string();
        assert!(text.contains("pair (r#type , r#loop)"), "{text}");
    }

    /// A form the lanes do not compute (a block) leaves the code as written.
    #[test]
    fn unknown_forms_stay_scalar() {
        let lets = vec![
            quote!(let a_f = { let v = y_f; if v <= 0.0_f64 { 0.0_f64 } else { v } };),
            quote!(let a_r = { let v = y_r; if v <= 0.0_f64 { 0.0_f64 } else { v } };),
        ];
        let text = run(lets, vec![quote!(a_f), quote!(a_r)]);
        assert!(!text.contains("lanes"), "{text}");
    }

    /// Without partner bodies the pass changes nothing.
    #[test]
    fn no_partners_no_lanes() {
        let rt: syn::Path = syn::parse_str("::runtime").unwrap_or_else(|_| unreachable!());
        let mut namer = Namer::new(["y_f"]);
        let lets = vec![quote!(let a = y_f * 2.0_f64;)];
        let (out, results, paired) =
            pair_statements(lets.clone(), vec![quote!(a)], &[], true, &rt, &mut namer);
        assert!(!paired);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].to_string(), lets[0].to_string());
        assert_eq!(results[0].to_string(), "a");
    }
}
