//! Exact symbolic differentiation, memoised: partial derivatives, directional
//! derivatives (forward mode along a tangent such as `d/dt` along `qdot`), gradients,
//! Jacobians and Hessians.
//!
//! A *direction* maps some symbols to tangent expressions; the derivative of an
//! expression along it is `Σ ∂e/∂s · tangent(s)`, computed in one forward pass (no sum
//! of partials is formed). A partial derivative is the direction `{s ↦ 1}`. Results are
//! memoised per (node, direction) for the life of the context, so the shared
//! subexpressions of a DAG are differentiated once, and the Bloom filter of each node's
//! symbols skips subgraphs that cannot depend on the direction.

use std::collections::HashMap;

use crate::expr::{Context, ExprId, Node, SymId};

/// Handle of a registered differentiation direction.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct DirId(u32);

struct Direction {
    tangents: HashMap<SymId, ExprId>,
    bloom: u64,
}

/// Registered directions and the derivative memo table.
#[derive(Default)]
pub(crate) struct Directions {
    list: Vec<Direction>,
    by_key: HashMap<Vec<(SymId, ExprId)>, DirId>,
    memo: HashMap<(ExprId, DirId), ExprId>,
}

impl Context {
    /// Register (or find) the direction that moves each symbol `s` at rate `t`, given as
    /// pairs `(s, t)`; `s` must be a symbol expression. Symbols not named move at rate 0.
    ///
    /// # Panics
    /// If a first element is not a symbol (a programming error).
    pub fn direction(&mut self, pairs: &[(ExprId, ExprId)]) -> DirId {
        let mut key: Vec<(SymId, ExprId)> = pairs
            .iter()
            .map(|&(s, t)| {
                let sym = self.as_symbol(s).expect("a direction moves symbols only");
                (sym, t)
            })
            .filter(|&(_, t)| self.as_const(t) != Some(0.0))
            .collect();
        key.sort_unstable();
        key.dedup_by_key(|p| p.0);
        if let Some(&d) = self.directions.by_key.get(&key) {
            return d;
        }
        let bloom = key
            .iter()
            .fold(0u64, |acc, (s, _)| acc | (1u64 << (s.0 % 64)));
        let id = DirId(u32::try_from(self.directions.list.len()).expect("too many directions"));
        self.directions.list.push(Direction {
            tangents: key.iter().copied().collect(),
            bloom,
        });
        self.directions.by_key.insert(key, id);
        id
    }

    /// The derivative of `e` along direction `d` (forward mode, memoised).
    pub fn tangent(&mut self, e: ExprId, d: DirId) -> ExprId {
        let bloom = self.directions.list[d.0 as usize].bloom;
        let mut stack = vec![(e, false)];
        while let Some((x, expanded)) = stack.pop() {
            if self.directions.memo.contains_key(&(x, d)) {
                continue;
            }
            if self.deps[x.index()] & bloom == 0 {
                let z = self.zero();
                self.directions.memo.insert((x, d), z);
                continue;
            }
            let node = self.node(x);
            if !expanded {
                stack.push((x, true));
                for c in node.children() {
                    if !self.directions.memo.contains_key(&(c, d)) {
                        stack.push((c, false));
                    }
                }
                continue;
            }
            let result = self.tangent_rule(x, node, d);
            self.directions.memo.insert((x, d), result);
        }
        self.directions.memo[&(e, d)]
    }

    /// The tangent of node `x` (whose operands' tangents along `d` are memoised) by
    /// the rule of its operation.
    fn tangent_rule(&mut self, x: ExprId, node: Node, d: DirId) -> ExprId {
        let t = |ctx: &Context, c: ExprId| ctx.directions.memo[&(c, d)];
        match node {
            Node::Const(_) => self.zero(),
            Node::Sym(s) => match self.directions.list[d.0 as usize].tangents.get(&s) {
                Some(&v) => v,
                None => self.zero(),
            },
            Node::Add(a, b) => {
                let (ta, tb) = (t(self, a), t(self, b));
                self.add(ta, tb)
            }
            Node::Sub(a, b) => {
                let (ta, tb) = (t(self, a), t(self, b));
                self.sub(ta, tb)
            }
            Node::Mul(a, b) => {
                let (ta, tb) = (t(self, a), t(self, b));
                let p = self.mul(ta, b);
                let q = self.mul(a, tb);
                self.add(p, q)
            }
            Node::Div(a, b) => {
                // d(a/b) = (da - (a/b) db) / b, reusing the quotient node itself.
                let (ta, tb) = (t(self, a), t(self, b));
                let p = self.mul(x, tb);
                let num = self.sub(ta, p);
                self.div(num, b)
            }
            Node::Neg(a) => {
                let ta = t(self, a);
                self.neg(ta)
            }
            Node::Powi(a, n) => {
                let ta = t(self, a);
                let p = self.powi(a, n - 1);
                let p = self.scale(f64::from(n), p);
                self.mul(p, ta)
            }
            Node::Sin(a) => {
                let ta = t(self, a);
                let c = self.cos(a);
                self.mul(c, ta)
            }
            Node::Cos(a) => {
                let ta = t(self, a);
                let s = self.sin(a);
                let p = self.mul(s, ta);
                self.neg(p)
            }
            Node::Sqrt(a) => {
                let ta = t(self, a);
                let h = self.scale(0.5, ta);
                self.div(h, x)
            }
            Node::Acos(a) => {
                // d acos a = -da / sqrt(1 - a²)
                let ta = t(self, a);
                let one = self.one();
                let a2 = self.square(a);
                let r = self.sub(one, a2);
                let r = self.sqrt(r);
                let q = self.div(ta, r);
                self.neg(q)
            }
            Node::Atan2(y, xx) => {
                // d atan2(y, x) = (x dy - y dx) / (x² + y²)
                let (ty, tx) = (t(self, y), t(self, xx));
                let p = self.mul(xx, ty);
                let q = self.mul(y, tx);
                let num = self.sub(p, q);
                let x2 = self.square(xx);
                let y2 = self.square(y);
                let den = self.add(x2, y2);
                self.div(num, den)
            }
        }
    }

    /// `∂e/∂var` for a symbol `var`.
    pub fn diff(&mut self, e: ExprId, var: ExprId) -> ExprId {
        let one = self.one();
        let d = self.direction(&[(var, one)]);
        self.tangent(e, d)
    }

    /// The gradient `[∂e/∂v for v in vars]`.
    pub fn gradient(&mut self, e: ExprId, vars: &[ExprId]) -> Vec<ExprId> {
        vars.iter().map(|&v| self.diff(e, v)).collect()
    }

    /// The Jacobian, one row per expression.
    pub fn jacobian(&mut self, es: &[ExprId], vars: &[ExprId]) -> Vec<Vec<ExprId>> {
        es.iter().map(|&e| self.gradient(e, vars)).collect()
    }

    /// The Hessian of `e` in `vars` (symmetric: the upper triangle is derived and
    /// mirrored, so `h[i][j]` and `h[j][i]` are the same node).
    pub fn hessian(&mut self, e: ExprId, vars: &[ExprId]) -> Vec<Vec<ExprId>> {
        let g = self.gradient(e, vars);
        let n = vars.len();
        let zero = self.zero();
        let mut h = vec![vec![zero; n]; n];
        for i in 0..n {
            for j in i..n {
                let v = self.diff(g[i], vars[j]);
                h[i][j] = v;
                h[j][i] = v;
            }
        }
        h
    }
}
