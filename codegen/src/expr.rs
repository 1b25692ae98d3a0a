//! The hash-consed expression DAG: node kinds, the arena and symbol table.
//!
//! Every expression lives in one [`Context`]. A node is stored once: building the
//! same operation on the same operands twice returns the same [`ExprId`], so identical
//! subexpressions are shared by construction (the first half of common-subexpression
//! elimination). Children are always created before their parents, hence a node's id
//! is larger than the ids of its operands: ascending id order is a topological order,
//! which the evaluator, the differentiator and the scheduler rely on.
//!
//! Smart constructors (in [`crate::build`]) simplify while they build; this module only
//! stores, interns and describes nodes.

use std::collections::HashMap;

/// Handle of a node in a [`Context`]. Cheap to copy; only meaningful in its context.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct ExprId(pub(crate) u32);

impl ExprId {
    /// Position of the node in its context's arena (also its topological rank).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Handle of a symbol (an input of the generated code: coordinate, rate, parameter).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct SymId(pub(crate) u32);

impl SymId {
    /// Position of the symbol in its context's symbol table.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One operation of the DAG. Binary commutative operations keep their operands in
/// ascending id order so that `a + b` and `b + a` intern to one node.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// A finite constant, stored by its bits (`-0.0` is normalised to `0.0`).
    Const(u64),
    /// An input symbol.
    Sym(SymId),
    /// `a + b` (operands ordered).
    Add(ExprId, ExprId),
    /// `a - b`.
    Sub(ExprId, ExprId),
    /// `a * b` (operands ordered).
    Mul(ExprId, ExprId),
    /// `a / b`.
    Div(ExprId, ExprId),
    /// `-a`.
    Neg(ExprId),
    /// `a^n` for an integer `n` with `n ∉ {0, 1}`.
    Powi(ExprId, i32),
    /// `sin a`.
    Sin(ExprId),
    /// `cos a`.
    Cos(ExprId),
    /// `sqrt a` (principal root).
    Sqrt(ExprId),
    /// `acos a`, in `[0, π]`.
    Acos(ExprId),
    /// `atan2(y, x)`, in `(-π, π]`; operands in that order.
    Atan2(ExprId, ExprId),
}

impl Node {
    /// The operands of this node, in order (at most two).
    pub fn children(&self) -> impl Iterator<Item = ExprId> {
        let (a, b) = match *self {
            Node::Const(_) | Node::Sym(_) => (None, None),
            Node::Neg(a)
            | Node::Powi(a, _)
            | Node::Sin(a)
            | Node::Cos(a)
            | Node::Sqrt(a)
            | Node::Acos(a) => (Some(a), None),
            Node::Add(a, b)
            | Node::Sub(a, b)
            | Node::Mul(a, b)
            | Node::Div(a, b)
            | Node::Atan2(a, b) => (Some(a), Some(b)),
        };
        a.into_iter().chain(b)
    }

    /// True for leaves (constants and symbols), which cost nothing to evaluate.
    pub fn is_leaf(&self) -> bool {
        matches!(self, Node::Const(_) | Node::Sym(_))
    }
}

/// The arena of nodes, the interning table and the symbol table.
///
/// Derivative memo tables also live here (see [`crate::diff`]) so that repeated
/// differentiation of shared subexpressions is done once.
#[derive(Default)]
pub struct Context {
    pub(crate) nodes: Vec<Node>,
    /// A 64-bit Bloom filter of the symbols each node depends on (bit `sym % 64`):
    /// a clear bit proves independence, so differentiation can skip whole subgraphs.
    pub(crate) deps: Vec<u64>,
    intern: HashMap<Node, ExprId>,
    pub(crate) sym_names: Vec<String>,
    sym_by_name: HashMap<String, SymId>,
    pub(crate) sym_nodes: Vec<ExprId>,
    pub(crate) directions: crate::diff::Directions,
}

impl Context {
    /// An empty context.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of nodes stored so far (the DAG size, all expressions together).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True when no node has been built yet.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind an id.
    pub fn node(&self, e: ExprId) -> Node {
        self.nodes[e.index()]
    }

    /// Intern a node: return the existing id of an identical node or store a new one.
    /// Callers (the smart constructors) are responsible for simplification.
    pub(crate) fn intern(&mut self, node: Node) -> ExprId {
        if let Some(&id) = self.intern.get(&node) {
            return id;
        }
        let deps = match node {
            Node::Const(_) => 0,
            Node::Sym(s) => 1u64 << (s.0 % 64),
            _ => node.children().fold(0, |acc, c| acc | self.deps[c.index()]),
        };
        let id =
            ExprId(u32::try_from(self.nodes.len()).expect("expression DAG exceeds 2^32 nodes"));
        self.nodes.push(node);
        self.deps.push(deps);
        self.intern.insert(node, id);
        id
    }

    /// The id of an identical node, if one has been built (no node is created).
    pub fn find(&self, node: &Node) -> Option<ExprId> {
        self.intern.get(node).copied()
    }

    /// The symbol called `name`, created on first use. Names are identifiers in the
    /// emitted code, so they must be valid Rust identifiers (checked at emission).
    pub fn symbol(&mut self, name: &str) -> ExprId {
        if let Some(&s) = self.sym_by_name.get(name) {
            return self.sym_nodes[s.index()];
        }
        let s = SymId(u32::try_from(self.sym_names.len()).expect("more than 2^32 symbols"));
        self.sym_names.push(name.to_owned());
        self.sym_by_name.insert(name.to_owned(), s);
        let id = self.intern(Node::Sym(s));
        self.sym_nodes.push(id);
        id
    }

    /// Number of symbols defined.
    pub fn symbol_count(&self) -> usize {
        self.sym_names.len()
    }

    /// The name of a symbol.
    pub fn symbol_name(&self, s: SymId) -> &str {
        &self.sym_names[s.index()]
    }

    /// The symbol behind an expression, if it is one.
    pub fn as_symbol(&self, e: ExprId) -> Option<SymId> {
        match self.node(e) {
            Node::Sym(s) => Some(s),
            _ => None,
        }
    }

    /// The value of a constant node, if it is one.
    pub fn as_const(&self, e: ExprId) -> Option<f64> {
        match self.node(e) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    /// All nodes reachable from `roots`, in ascending id (topological) order.
    pub fn reachable(&self, roots: &[ExprId]) -> Vec<ExprId> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<ExprId> = roots.to_vec();
        let mut out = Vec::new();
        while let Some(e) = stack.pop() {
            if std::mem::replace(&mut seen[e.index()], true) {
                continue;
            }
            out.push(e);
            stack.extend(self.nodes[e.index()].children());
        }
        out.sort_unstable();
        out
    }
}
