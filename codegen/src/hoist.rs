//! Substitution and hoisting of slow subexpressions.
//!
//! Kernels take parameters as symbols so that one kernel serves every occupant; but
//! work that depends on parameters only (mass sums, composite inertias) need not be
//! redone at every call. [`Context::hoist`] finds the largest parameter-only
//! subexpressions the outputs use, replaces each by a fresh symbol, and returns their
//! definitions, to be emitted as a separate precompute function run once per
//! parameter set.

use std::collections::HashMap;

use crate::expr::{Context, ExprId, Node};

/// The result of [`Context::hoist`].
#[derive(Clone, Debug)]
pub struct Hoisted {
    /// The fresh symbols standing for hoisted subexpressions, in id order.
    pub symbols: Vec<ExprId>,
    /// Their definitions (expressions of the slow symbols only), same order.
    pub definitions: Vec<ExprId>,
    /// The outputs rewritten in terms of the fresh symbols.
    pub roots: Vec<ExprId>,
}

impl Context {
    /// Rebuild `roots` with every node in `map` replaced by its image. Rebuilding goes
    /// through the smart constructors, so the result is simplified again.
    pub fn substitute(&mut self, roots: &[ExprId], map: &HashMap<ExprId, ExprId>) -> Vec<ExprId> {
        let order = self.reachable(roots);
        let mut image: HashMap<ExprId, ExprId> = HashMap::with_capacity(order.len());
        for e in order {
            let new = if let Some(&m) = map.get(&e) {
                m
            } else {
                let node = self.node(e);
                let im = |x: ExprId| image[&x];
                match node {
                    Node::Const(_) | Node::Sym(_) => e,
                    Node::Add(a, b) => self.add(im(a), im(b)),
                    Node::Sub(a, b) => self.sub(im(a), im(b)),
                    Node::Mul(a, b) => self.mul(im(a), im(b)),
                    Node::Div(a, b) => self.div(im(a), im(b)),
                    Node::Neg(a) => self.neg(im(a)),
                    Node::Powi(a, n) => self.powi(im(a), n),
                    Node::Sin(a) => self.sin(im(a)),
                    Node::Cos(a) => self.cos(im(a)),
                    Node::Sqrt(a) => self.sqrt(im(a)),
                    Node::Acos(a) => self.acos(im(a)),
                    Node::Atan2(y, x) => self.atan2(im(y), im(x)),
                }
            };
            image.insert(e, new);
        }
        roots.iter().map(|r| image[r]).collect()
    }

    /// Hoist the maximal subexpressions of `roots` that depend on the `slow` symbols
    /// only. Fresh symbols are named `{prefix}{k}` for k = 0, 1, …
    pub fn hoist(&mut self, roots: &[ExprId], slow: &[ExprId], prefix: &str) -> Hoisted {
        let order = self.reachable(roots);
        let mut slow_only: HashMap<ExprId, bool> = HashMap::with_capacity(order.len());
        for &e in &order {
            let node = self.node(e);
            let v = match node {
                Node::Const(_) => true,
                Node::Sym(_) => slow.contains(&e),
                _ => node.children().all(|c| slow_only[&c]),
            };
            slow_only.insert(e, v);
        }
        let is_candidate_op = |cx: &Context, e: ExprId| slow_only[&e] && !cx.node(e).is_leaf();
        let mut wanted: Vec<ExprId> = roots
            .iter()
            .copied()
            .filter(|&r| is_candidate_op(self, r))
            .collect();
        for &e in &order {
            if slow_only[&e] {
                continue;
            }
            for c in self.node(e).children() {
                if is_candidate_op(self, c) {
                    wanted.push(c);
                }
            }
        }
        wanted.sort_unstable();
        wanted.dedup();
        let mut map = HashMap::new();
        let mut symbols = Vec::with_capacity(wanted.len());
        for (k, &e) in wanted.iter().enumerate() {
            let s = self.symbol(&format!("{prefix}{k}"));
            map.insert(e, s);
            symbols.push(s);
        }
        let new_roots = self.substitute(roots, &map);
        Hoisted {
            symbols,
            definitions: wanted,
            roots: new_roots,
        }
    }
}
