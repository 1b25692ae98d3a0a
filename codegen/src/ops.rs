//! Operation counts: what a kernel costs, before and after sharing.
//!
//! *After CSE* counts each distinct operation node reachable from the outputs once
//! (what the emitted code executes). *Before CSE* counts the outputs as if written out
//! as trees with no sharing at all (the expression swell a naive printer would emit);
//! it saturates instead of overflowing.

use crate::expr::{Context, ExprId, Node};

/// Counted operations. Integer powers are counted as the multiplications (and, for
/// negative exponents, the division) of square-and-multiply; `atan2` and `acos` count
/// as trigonometric.
#[derive(Clone, Copy, Default, Debug, PartialEq, Eq, Hash)]
pub struct OpCounts {
    /// Additions and subtractions.
    pub add: u64,
    /// Multiplications.
    pub mul: u64,
    /// Divisions.
    pub div: u64,
    /// Negations.
    pub neg: u64,
    /// sin, cos, acos, atan2.
    pub trig: u64,
    /// Square roots.
    pub sqrt: u64,
}

impl OpCounts {
    /// All operations together.
    pub fn total(&self) -> u64 {
        self.add
            .saturating_add(self.mul)
            .saturating_add(self.div)
            .saturating_add(self.neg)
            .saturating_add(self.trig)
            .saturating_add(self.sqrt)
    }

    /// The cost of one node's own operation (operands excluded).
    pub fn of_node(node: &Node) -> OpCounts {
        let mut c = OpCounts::default();
        match *node {
            Node::Const(_) | Node::Sym(_) => {}
            Node::Add(..) | Node::Sub(..) => c.add = 1,
            Node::Mul(..) => c.mul = 1,
            Node::Div(..) => c.div = 1,
            Node::Neg(_) => c.neg = 1,
            Node::Powi(_, n) => {
                let m = n.unsigned_abs();
                c.mul = u64::from(31 - m.leading_zeros() + m.count_ones() - 1);
                if n < 0 {
                    c.div = 1;
                }
            }
            Node::Sin(_) | Node::Cos(_) | Node::Acos(_) | Node::Atan2(..) => c.trig = 1,
            Node::Sqrt(_) => c.sqrt = 1,
        }
        c
    }

    /// Component-wise saturating sum.
    pub fn plus(self, o: OpCounts) -> OpCounts {
        OpCounts {
            add: self.add.saturating_add(o.add),
            mul: self.mul.saturating_add(o.mul),
            div: self.div.saturating_add(o.div),
            neg: self.neg.saturating_add(o.neg),
            trig: self.trig.saturating_add(o.trig),
            sqrt: self.sqrt.saturating_add(o.sqrt),
        }
    }
}

impl std::fmt::Display for OpCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ops ({} add, {} mul, {} div, {} neg, {} trig, {} sqrt)",
            self.total(),
            self.add,
            self.mul,
            self.div,
            self.neg,
            self.trig,
            self.sqrt
        )
    }
}

impl Context {
    /// Operations executed to evaluate all `roots` with full sharing.
    pub fn ops_after_cse(&self, roots: &[ExprId]) -> OpCounts {
        self.reachable(roots)
            .into_iter()
            .fold(OpCounts::default(), |acc, e| {
                acc.plus(OpCounts::of_node(&self.node(e)))
            })
    }

    /// Operations of the `roots` written out as trees (no sharing), saturating.
    pub fn ops_before_cse(&self, roots: &[ExprId]) -> OpCounts {
        let order = self.reachable(roots);
        let mut tree = vec![OpCounts::default(); self.len()];
        for &e in &order {
            let node = self.node(e);
            tree[e.index()] = node
                .children()
                .fold(OpCounts::of_node(&node), |acc, c| acc.plus(tree[c.index()]));
        }
        roots
            .iter()
            .fold(OpCounts::default(), |acc, r| acc.plus(tree[r.index()]))
    }
}
