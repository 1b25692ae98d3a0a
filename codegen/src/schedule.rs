//! Scheduling: turn the shared DAG of a set of outputs into a flat list of `let`
//! statements (common-subexpression elimination made explicit).
//!
//! Every operation node used more than once gets a `let`; a node used once is written
//! inline into its single user while the inlined expression stays small (at most
//! [`Schedule::INLINE_LIMIT`] operations), so the emitted code reads like formulas
//! rather than three-address code without risking deep nesting. Statements come in
//! ascending node id order, which is topological, and hence deterministic.

use crate::expr::{Context, ExprId, Node};

/// How one reachable node is written in the emitted code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    /// A literal written in place.
    Literal,
    /// An input symbol, loaded once at the top of the function.
    Input,
    /// An operation written inline into its single user.
    Inline,
    /// An operation bound to a `let`.
    Let,
}

/// The evaluation plan for one set of outputs.
#[derive(Clone, Debug)]
pub struct Schedule {
    /// The output expressions, in output order.
    pub outputs: Vec<ExprId>,
    /// Reachable nodes in topological order.
    pub order: Vec<ExprId>,
    /// Binding of each node of `order` (same positions).
    pub bindings: Vec<Binding>,
}

impl Schedule {
    /// Largest number of operations written inline as one expression.
    pub const INLINE_LIMIT: usize = 12;

    /// Plan the evaluation of `outputs`.
    pub fn new(ctx: &Context, outputs: &[ExprId]) -> Self {
        let order = ctx.reachable(outputs);
        let mut pos = std::collections::HashMap::with_capacity(order.len());
        for (k, &e) in order.iter().enumerate() {
            pos.insert(e, k);
        }
        let mut uses = vec![0usize; order.len()];
        for &e in &order {
            for c in ctx.node(e).children() {
                uses[pos[&c]] += 1;
            }
        }
        for o in outputs {
            // An output written once is inlined into its `out[k] = …` statement.
            uses[pos[o]] += 1;
        }
        // `x²`, `x³` and `1/x²` are written as products of `x`, so `x` must be a name or
        // a literal, never an inline expression written twice.
        let mut must_bind = vec![false; order.len()];
        for &e in &order {
            if let Node::Powi(a, 2 | 3 | -2) = ctx.node(e) {
                must_bind[pos[&a]] = true;
            }
        }
        let mut bindings = Vec::with_capacity(order.len());
        let mut inline_size = vec![0usize; order.len()];
        for (k, &e) in order.iter().enumerate() {
            let node = ctx.node(e);
            let b = match node {
                Node::Const(_) => Binding::Literal,
                Node::Sym(_) => Binding::Input,
                _ => {
                    let size = 1 + node
                        .children()
                        .map(|c| {
                            let j = pos[&c];
                            if bindings[j] == Binding::Inline {
                                inline_size[j]
                            } else {
                                0
                            }
                        })
                        .sum::<usize>();
                    inline_size[k] = size;
                    if uses[k] == 1 && size <= Self::INLINE_LIMIT && !must_bind[k] {
                        Binding::Inline
                    } else {
                        Binding::Let
                    }
                }
            };
            bindings.push(b);
        }
        Schedule {
            outputs: outputs.to_vec(),
            order,
            bindings,
        }
    }

    /// Number of `let` statements for operations.
    pub fn let_count(&self) -> usize {
        self.bindings.iter().filter(|b| **b == Binding::Let).count()
    }
}
