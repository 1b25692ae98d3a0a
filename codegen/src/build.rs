//! Smart constructors: build nodes and simplify at construction.
//!
//! Every rewrite here is an algebraic identity on the reals (constant folding, 0/1
//! identities, negation pulled outward, like terms `c1·x + c2·x → (c1+c2)·x`, powers of
//! one base `x^m · x^n → x^(m+n)`, `sin(-x) → -sin x`, …). Folded constants are
//! rounded once, so a value may change by rounding only, never otherwise; a fold whose
//! result would not be finite (e.g. `1/0`) is not done and the node is kept.
//! Coefficients float to the top of products (`x · (2·y) → 2·(x·y)`) so that like
//! terms meet; operands of commutative operations are ordered so that `a+b` and
//! `b+a` are one node.

use crate::expr::{Context, ExprId, Node};

fn const_bits(v: f64) -> u64 {
    // Normalise -0.0 so that 0 has one representation.
    if v == 0.0 { 0 } else { v.to_bits() }
}

/// `x` split as `coefficient · rest`, where rest is not itself scaled.
struct Scaled {
    coeff: f64,
    rest: ExprId,
}

impl Context {
    /// A constant. Non-finite values are refused (they would poison every result).
    pub fn constant(&mut self, v: f64) -> ExprId {
        assert!(v.is_finite(), "codegen constants must be finite, got {v}");
        self.intern(Node::Const(const_bits(v)))
    }

    /// The constant 0.
    pub fn zero(&mut self) -> ExprId {
        self.constant(0.0)
    }

    /// The constant 1.
    pub fn one(&mut self) -> ExprId {
        self.constant(1.0)
    }

    fn is_const(&self, e: ExprId, v: f64) -> bool {
        self.as_const(e) == Some(v)
    }

    fn split_scaled(&mut self, e: ExprId) -> Scaled {
        match self.node(e) {
            Node::Const(bits) => Scaled {
                coeff: f64::from_bits(bits),
                rest: self.one(),
            },
            Node::Neg(x) => {
                let s = self.split_scaled(x);
                Scaled {
                    coeff: -s.coeff,
                    rest: s.rest,
                }
            }
            Node::Mul(a, b) => match (self.as_const(a), self.as_const(b)) {
                (Some(c), _) => Scaled { coeff: c, rest: b },
                (_, Some(c)) => Scaled { coeff: c, rest: a },
                _ => Scaled {
                    coeff: 1.0,
                    rest: e,
                },
            },
            _ => Scaled {
                coeff: 1.0,
                rest: e,
            },
        }
    }

    /// `c · x` in canonical form (`0`, `x`, `-x`, a constant, or `Mul(c, x)`).
    pub fn scale(&mut self, c: f64, x: ExprId) -> ExprId {
        if c == 0.0 {
            return self.zero();
        }
        if let Some(v) = self.as_const(x) {
            let p = c * v;
            if p.is_finite() {
                return self.constant(p);
            }
        }
        if c == 1.0 {
            return x;
        }
        if c == -1.0 {
            return self.neg(x);
        }
        let s = self.split_scaled(x);
        let coeff = c * s.coeff;
        if s.coeff != 1.0 && coeff.is_finite() {
            return self.scale(coeff, s.rest);
        }
        // The only constructor of scaled products: the coefficient always comes first.
        let k = self.constant(c);
        self.intern(Node::Mul(k, x))
    }

    fn intern_commutative(
        &mut self,
        a: ExprId,
        b: ExprId,
        make: fn(ExprId, ExprId) -> Node,
    ) -> ExprId {
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        self.intern(make(lo, hi))
    }

    /// `a + b`.
    pub fn add(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b))
            && (x + y).is_finite()
        {
            return self.constant(x + y);
        }
        if self.is_const(a, 0.0) {
            return b;
        }
        if self.is_const(b, 0.0) {
            return a;
        }
        let (sa, sb) = (self.split_scaled(a), self.split_scaled(b));
        let c = sa.coeff + sb.coeff;
        if sa.rest == sb.rest && c.is_finite() {
            return self.scale(c, sa.rest);
        }
        if let Node::Neg(y) = self.node(b) {
            return self.sub(a, y);
        }
        if let Node::Neg(y) = self.node(a) {
            return self.sub(b, y);
        }
        self.intern_commutative(a, b, Node::Add)
    }

    /// `a - b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b))
            && (x - y).is_finite()
        {
            return self.constant(x - y);
        }
        if self.is_const(b, 0.0) {
            return a;
        }
        if self.is_const(a, 0.0) {
            return self.neg(b);
        }
        if a == b {
            return self.zero();
        }
        let (sa, sb) = (self.split_scaled(a), self.split_scaled(b));
        let c = sa.coeff - sb.coeff;
        if sa.rest == sb.rest && c.is_finite() {
            return self.scale(c, sa.rest);
        }
        if let Node::Neg(y) = self.node(b) {
            return self.add(a, y);
        }
        if let Node::Neg(y) = self.node(a) {
            // -y - b = -(y + b)
            let s = self.add(y, b);
            return self.neg(s);
        }
        self.intern(Node::Sub(a, b))
    }

    /// `-a`.
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        match self.node(a) {
            Node::Const(bits) => self.constant(-f64::from_bits(bits)),
            Node::Neg(x) => x,
            Node::Sub(x, y) => self.sub(y, x),
            Node::Mul(x, y) => match (self.as_const(x), self.as_const(y)) {
                (Some(c), _) => self.scale(-c, y),
                (_, Some(c)) => self.scale(-c, x),
                _ => self.intern(Node::Neg(a)),
            },
            _ => self.intern(Node::Neg(a)),
        }
    }

    fn power_of(&self, e: ExprId) -> (ExprId, i32) {
        match self.node(e) {
            Node::Powi(x, n) => (x, n),
            _ => (e, 1),
        }
    }

    /// `a · b`.
    pub fn mul(&mut self, a: ExprId, b: ExprId) -> ExprId {
        match (self.as_const(a), self.as_const(b)) {
            (Some(x), Some(y)) => {
                let p = x * y;
                if p.is_finite() {
                    return self.constant(p);
                }
            }
            (Some(c), None) => return self.scale(c, b),
            (None, Some(c)) => return self.scale(c, a),
            (None, None) => {}
        }
        // Pull negations and coefficients outward: (c1·x)(c2·y) = (c1 c2)·(x y).
        let (sa, sb) = (self.split_scaled(a), self.split_scaled(b));
        if sa.coeff != 1.0 || sb.coeff != 1.0 {
            let c = sa.coeff * sb.coeff;
            if c.is_finite() {
                let p = self.mul(sa.rest, sb.rest);
                return self.scale(c, p);
            }
        }
        let ((ba, na), (bb, nb)) = (self.power_of(a), self.power_of(b));
        if ba == bb
            && let Some(n) = na.checked_add(nb)
        {
            return self.powi(ba, n);
        }
        self.intern_commutative(a, b, Node::Mul)
    }

    /// `a / b`.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            let q = x / y;
            if q.is_finite() {
                return self.constant(q);
            }
            // Not foldable (x/0): keep the node rather than let `a == b` turn 0/0 into 1.
            return self.intern(Node::Div(a, b));
        }
        if self.is_const(b, 1.0) {
            return a;
        }
        if self.is_const(b, -1.0) {
            return self.neg(a);
        }
        if self.is_const(a, 0.0) && !self.is_const(b, 0.0) {
            return self.zero();
        }
        if a == b {
            return self.one();
        }
        if let Some(c) = self.as_const(b) {
            let r = 1.0 / c;
            if r.is_finite() && r != 0.0 {
                return self.scale(r, a);
            }
        }
        let sa = self.split_scaled(a);
        if sa.coeff != 1.0 && self.as_const(a).is_none() {
            let q = self.div(sa.rest, b);
            return self.scale(sa.coeff, q);
        }
        if let Node::Neg(y) = self.node(b) {
            let q = self.div(a, y);
            return self.neg(q);
        }
        let ((ba, na), (bb, nb)) = (self.power_of(a), self.power_of(b));
        if ba == bb
            && let Some(n) = na.checked_sub(nb)
        {
            return self.powi(ba, n);
        }
        self.intern(Node::Div(a, b))
    }

    /// `a^n` for an integer exponent.
    pub fn powi(&mut self, a: ExprId, n: i32) -> ExprId {
        match n {
            0 => return self.one(),
            1 => return a,
            _ => {}
        }
        if let Some(v) = self.as_const(a) {
            let p = crate::eval::powi(v, n);
            if p.is_finite() {
                return self.constant(p);
            }
        }
        match self.node(a) {
            Node::Powi(x, m) => {
                if let Some(k) = m.checked_mul(n) {
                    return self.powi(x, k);
                }
            }
            Node::Neg(x) => {
                let p = self.powi(x, n);
                return if n % 2 == 0 { p } else { self.neg(p) };
            }
            Node::Sqrt(x) if n % 2 == 0 => return self.powi(x, n / 2),
            _ => {}
        }
        self.intern(Node::Powi(a, n))
    }

    /// `a²`.
    pub fn square(&mut self, a: ExprId) -> ExprId {
        self.powi(a, 2)
    }

    /// `sin a`.
    pub fn sin(&mut self, a: ExprId) -> ExprId {
        if let Some(v) = self.as_const(a) {
            return self.constant(v.sin());
        }
        if let Node::Neg(x) = self.node(a) {
            let s = self.sin(x);
            return self.neg(s);
        }
        self.intern(Node::Sin(a))
    }

    /// `cos a`.
    pub fn cos(&mut self, a: ExprId) -> ExprId {
        if let Some(v) = self.as_const(a) {
            return self.constant(v.cos());
        }
        if let Node::Neg(x) = self.node(a) {
            return self.cos(x);
        }
        self.intern(Node::Cos(a))
    }

    /// `sqrt a`.
    pub fn sqrt(&mut self, a: ExprId) -> ExprId {
        if let Some(v) = self.as_const(a)
            && v >= 0.0
        {
            return self.constant(v.sqrt());
        }
        self.intern(Node::Sqrt(a))
    }

    /// `acos a`.
    pub fn acos(&mut self, a: ExprId) -> ExprId {
        if let Some(v) = self.as_const(a)
            && (-1.0..=1.0).contains(&v)
        {
            return self.constant(v.acos());
        }
        self.intern(Node::Acos(a))
    }

    /// `atan2(y, x)`.
    pub fn atan2(&mut self, y: ExprId, x: ExprId) -> ExprId {
        if let (Some(a), Some(b)) = (self.as_const(y), self.as_const(x)) {
            return self.constant(a.atan2(b));
        }
        self.intern(Node::Atan2(y, x))
    }

    /// The sum of many terms, folded left to right (empty sum = 0).
    pub fn sum(&mut self, terms: impl IntoIterator<Item = ExprId>) -> ExprId {
        let mut acc = self.zero();
        for t in terms {
            acc = self.add(acc, t);
        }
        acc
    }

    /// `Σ a_i b_i` summed as a balanced tree (zero products dropped): the same value
    /// as [`Context::dot`] up to rounding, with a dependency depth of log₂ of the terms
    /// instead of their number, for sums on a critical path.
    pub fn dot_balanced(&mut self, a: &[ExprId], b: &[ExprId]) -> ExprId {
        assert_eq!(a.len(), b.len(), "dot product of unequal lengths");
        let zero = self.zero();
        let mut terms: Vec<ExprId> = a
            .iter()
            .zip(b)
            .map(|(&x, &y)| self.mul(x, y))
            .filter(|&t| t != zero)
            .collect();
        if terms.is_empty() {
            return zero;
        }
        while terms.len() > 1 {
            terms = terms
                .chunks(2)
                .map(|c| {
                    if c.len() == 2 {
                        self.add(c[0], c[1])
                    } else {
                        c[0]
                    }
                })
                .collect();
        }
        terms[0]
    }

    /// The dot product `Σ a_i b_i` of two equally long slices.
    pub fn dot(&mut self, a: &[ExprId], b: &[ExprId]) -> ExprId {
        assert_eq!(a.len(), b.len(), "dot product of unequal lengths");
        let mut acc = self.zero();
        for (&x, &y) in a.iter().zip(b) {
            let p = self.mul(x, y);
            acc = self.add(acc, p);
        }
        acc
    }
}
