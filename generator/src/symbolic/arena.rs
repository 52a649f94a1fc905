//! The arena: node storage, hash-consing and the symbol table.

use rustc_hash::{FxHashMap, FxHasher};
use std::hash::{Hash, Hasher};

use super::node::{ExprId, Node, SymbolId, Undefined};

/// Largest integer exponent handled with `powi`; larger ones use `powf`.
const POWI_LIMIT: f64 = 1_073_741_824.0;

/// Is `v` an integer small enough for exact integer-power arithmetic?
pub(crate) fn as_int_exponent(v: f64) -> Option<f64> {
    (v.fract() == 0.0 && v.abs() <= POWI_LIMIT).then_some(v)
}

/// The arena: owns every node and hash-conses them, so equal expressions get
/// equal [`ExprId`]s. Symbols are interned: each name has one dense
/// [`SymbolId`].
#[derive(Debug, Clone)]
pub struct Context {
    nodes: Vec<Node>,
    /// The operands of `Pow` and `Func` nodes (`[base, exponent]`,
    /// `[argument, _]`), kept beside the nodes so that
    /// [`Context::children`] can return a slice for every node kind.
    pairs: Vec<[ExprId; 2]>,
    /// Hash-consing index: node hash to the first node with that hash, and
    /// the rare further nodes sharing a hash. Keyed by hash rather than by
    /// node so that each node (a 10^5-operand sum, say) is stored once.
    index: FxHashMap<u64, ExprId>,
    collisions: FxHashMap<u64, Vec<ExprId>>,
    names: Vec<String>,
    symbol_ids: FxHashMap<String, SymbolId>,
    /// The node of each symbol, indexed by id.
    symbol_nodes: Vec<ExprId>,
    pub(super) zero: ExprId,
    pub(super) one: ExprId,
}

impl Default for Context {
    fn default() -> Self {
        Self::new()
    }
}

impl Context {
    /// An empty arena (holding only the constants 0 and 1).
    pub fn new() -> Self {
        let mut ctx = Context {
            nodes: Vec::new(),
            pairs: Vec::new(),
            index: FxHashMap::default(),
            collisions: FxHashMap::default(),
            names: Vec::new(),
            symbol_ids: FxHashMap::default(),
            symbol_nodes: Vec::new(),
            zero: ExprId(0),
            one: ExprId(0),
        };
        ctx.zero = ctx.intern(Node::Const(0.0));
        ctx.one = ctx.intern(Node::Const(1.0));
        ctx
    }

    /// The node behind a handle.
    ///
    /// Panics if `e` comes from another context (a programming error; handles
    /// never come from user input).
    pub fn node(&self, e: ExprId) -> &Node {
        &self.nodes[e.index()]
    }

    /// Number of nodes in the arena (including intermediate ones).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the arena is empty; never true, since 0 and 1 are preallocated.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The handle of `node`, adding it if it is new. Callers pass nodes in
    /// canonical form (the constructors guarantee it).
    pub(super) fn intern(&mut self, node: Node) -> ExprId {
        // FxHash: hash-consing needs speed, not resistance to chosen keys
        // (collisions are resolved by comparing the nodes).
        let mut hasher = FxHasher::default();
        node.hash(&mut hasher);
        self.intern_hashed(node, hasher.finish())
    }

    /// [`Context::intern`] with the node's hash `h` given.
    fn intern_hashed(&mut self, node: Node, h: u64) -> ExprId {
        let id = ExprId(self.nodes.len() as u32);
        match self.index.get(&h) {
            Some(&first) if self.nodes[first.index()] == node => return first,
            Some(_) => {
                let others = self.collisions.entry(h).or_default();
                if let Some(&same) = others.iter().find(|o| self.nodes[o.index()] == node) {
                    return same;
                }
                others.push(id);
            }
            None => {
                self.index.insert(h, id);
            }
        }
        let pair = match node {
            Node::Pow(a, b) => [a, b],
            Node::Func(_, a) => [a, a],
            _ => [id, id],
        };
        self.pairs.push(pair);
        self.nodes.push(node);
        id
    }

    /// The constant `v`. Callers guarantee `v` is finite (the parser rejects
    /// non-finite literals and folding never creates them).
    pub fn num(&mut self, v: f64) -> ExprId {
        debug_assert!(v.is_finite(), "non-finite constant {v}");
        // Normalise -0.0 so that 0 has a single node.
        let v = if v == 0.0 { 0.0 } else { v };
        self.intern(Node::Const(v))
    }

    /// The symbol `name`, interned on first use.
    pub fn symbol(&mut self, name: &str) -> ExprId {
        if let Some(id) = self.symbol_ids.get(name) {
            return self.symbol_nodes[id.index()];
        }
        let id = SymbolId(self.names.len() as u32);
        self.names.push(name.to_string());
        self.symbol_ids.insert(name.to_string(), id);
        let e = self.intern(Node::Symbol(id));
        self.symbol_nodes.push(e);
        e
    }

    /// The node of an interned symbol.
    pub fn symbol_expr(&self, id: SymbolId) -> ExprId {
        self.symbol_nodes[id.index()]
    }

    /// The id of the symbol `name`, if it has been interned (no new symbol
    /// is created).
    pub fn find_symbol(&self, name: &str) -> Option<SymbolId> {
        self.symbol_ids.get(name).copied()
    }

    /// The name of an interned symbol.
    pub fn symbol_name(&self, id: SymbolId) -> &str {
        &self.names[id.index()]
    }

    /// Number of interned symbols: ids are `0..symbol_count()`.
    pub fn symbol_count(&self) -> usize {
        self.names.len()
    }

    /// The undefined value carrying `why` (see [`Node::Undefined`]).
    pub fn undefined(&mut self, why: Undefined) -> ExprId {
        self.intern(Node::Undefined(why))
    }

    /// The constant 0.
    pub fn zero(&mut self) -> ExprId {
        self.zero
    }

    /// The constant 1.
    pub fn one(&mut self) -> ExprId {
        self.one
    }

    /// The value of a constant node.
    pub fn as_const(&self, e: ExprId) -> Option<f64> {
        match self.node(e) {
            Node::Const(v) => Some(*v),
            _ => None,
        }
    }

    /// The name of a symbol node.
    pub fn as_symbol(&self, e: ExprId) -> Option<&str> {
        self.symbol_id(e).map(|id| self.symbol_name(id))
    }

    /// The id of a symbol node.
    pub fn symbol_id(&self, e: ExprId) -> Option<SymbolId> {
        match self.node(e) {
            Node::Symbol(id) => Some(*id),
            _ => None,
        }
    }

    /// Why `e` is undefined, if it is. Undefined absorbs every operation, so
    /// this also answers whether `e` contains an undefined part.
    pub fn as_undefined(&self, e: ExprId) -> Option<Undefined> {
        match self.node(e) {
            Node::Undefined(u) => Some(*u),
            _ => None,
        }
    }

    /// Whether `e` is (equivalently, contains) an undefined constant
    /// operation such as `0/0` or `ln(0)`.
    pub fn is_undefined(&self, e: ExprId) -> bool {
        self.as_undefined(e).is_some()
    }

    /// The operands of a node, in order (empty for leaves); no allocation.
    pub fn children(&self, e: ExprId) -> &[ExprId] {
        match &self.nodes[e.index()] {
            Node::Const(_) | Node::Symbol(_) | Node::Undefined(_) => &[],
            Node::Add(xs) | Node::Mul(xs) => xs,
            Node::Pow(..) => &self.pairs[e.index()][..],
            Node::Func(..) => &self.pairs[e.index()][..1],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::{parse, Func};

    #[test]
    fn accessors() {
        let mut c = Context::new();
        let e = parse(&mut c, "x^2 + sin(y)").unwrap().expr;
        let x = c.symbol("x");
        let y = c.symbol("y");
        let z = c.symbol("z");
        assert_eq!(c.as_symbol(x), Some("x"));
        assert_eq!(c.as_const(x), None);
        assert_eq!(c.children(e).len(), 2);
        assert!(c.children(x).is_empty());
        let order = c.topo_order(&[e]);
        assert!(order.contains(&y));
        assert!(!order.contains(&z));
        let names: Vec<String> = c.free_symbols(e).into_iter().collect();
        assert_eq!(names, ["x", "y"]);
        assert_eq!(Func::from_name("heaviside"), Some(Func::Heaviside));
        assert_eq!(Func::from_name("Sin"), None);
        for f in Func::ALL {
            assert_eq!(Func::from_name(f.name()), Some(f));
        }
        assert_eq!(Func::Ramp.apply(-2.0), 0.0);
        assert_eq!(Func::Ramp.apply(2.0), 2.0);
        assert_eq!(Func::Heaviside.apply(0.0), 0.0);
        assert_eq!(Func::Heaviside.apply(1e-9), 1.0);
    }

    #[test]
    fn symbols_are_interned_densely() {
        let mut c = Context::new();
        let y = c.symbol("y");
        let x = c.symbol("x");
        assert_eq!(c.symbol("y"), y);
        assert_eq!(c.symbol_count(), 2);
        let (iy, ix) = (c.symbol_id(y).unwrap(), c.symbol_id(x).unwrap());
        assert_eq!((iy.index(), ix.index()), (0, 1));
        assert_eq!(c.symbol_name(ix), "x");
        assert_eq!(c.symbol_expr(iy), y);
        assert_eq!(c.find_symbol("x"), Some(ix));
        assert_eq!(c.find_symbol("w"), None);
        assert_eq!(c.symbol_count(), 2, "find_symbol creates nothing");
        let one = c.one();
        assert_eq!(c.symbol_id(one), None);
    }

    #[test]
    fn nodes_sharing_a_hash_stay_distinct() {
        let mut c = Context::new();
        let a = c.intern_hashed(Node::Const(2.0), 7);
        let b = c.intern_hashed(Node::Const(3.0), 7);
        let d = c.intern_hashed(Node::Const(4.0), 7);
        assert_ne!(a, b);
        assert_ne!(b, d);
        assert_eq!(c.intern_hashed(Node::Const(3.0), 7), b);
        assert_eq!(c.intern_hashed(Node::Const(4.0), 7), d);
        assert_eq!(c.intern_hashed(Node::Const(2.0), 7), a);
        assert_eq!(c.as_const(d), Some(4.0));
    }

    #[test]
    fn children_of_every_kind_are_slices() {
        let mut c = Context::new();
        let e = parse(&mut c, "x^y").unwrap().expr;
        let (x, y) = (c.symbol("x"), c.symbol("y"));
        assert_eq!(c.children(e), &[x, y]);
        let s = parse(&mut c, "sin(x)").unwrap().expr;
        assert_eq!(c.children(s), &[x]);
        let a = parse(&mut c, "x + y").unwrap().expr;
        assert_eq!(c.children(a), &[x, y]);
        let u = c.undefined(Undefined::DivisionByZero);
        assert!(c.children(u).is_empty());
    }
}
