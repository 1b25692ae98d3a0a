//! Numeric evaluation of the DAG: a flat tape for many evaluations, and one-shot helpers.
//!
//! The evaluator is the engine's own truth for tests (CSE output and emitted Rust are
//! compared against it) and the fallback for models that were not generated. Its
//! arithmetic is the same, operation for operation, as the emitted code's, so the two
//! agree to the last bit.

use crate::expr::{Context, ExprId, Node};

/// `x^n` exactly as the emitted code computes it: `x*x` and `x*x*x` for 2 and 3,
/// `powi` otherwise.
pub fn powi(x: f64, n: i32) -> f64 {
    match n {
        2 => x * x,
        3 => x * x * x,
        -1 => 1.0 / x,
        -2 => 1.0 / (x * x),
        _ => x.powi(n),
    }
}

/// One tape instruction: operation on earlier slots.
#[derive(Clone, Copy, Debug)]
enum Instr {
    Const(f64),
    Sym(usize),
    Add(usize, usize),
    Sub(usize, usize),
    Mul(usize, usize),
    Div(usize, usize),
    Neg(usize),
    Powi(usize, i32),
    Sin(usize),
    Cos(usize),
    Sqrt(usize),
    Acos(usize),
    Atan2(usize, usize),
}

/// A compiled evaluation order for a fixed set of output expressions.
///
/// Build once, evaluate many times with no allocation: symbol values are given by
/// symbol index (see [`Context::symbol`]), outputs come back in the order given.
#[derive(Clone, Debug)]
pub struct Tape {
    instrs: Vec<Instr>,
    outputs: Vec<usize>,
    symbol_count: usize,
}

impl Tape {
    /// Compile the evaluation of `roots` in `ctx`.
    pub fn new(ctx: &Context, roots: &[ExprId]) -> Self {
        let order = ctx.reachable(roots);
        let mut slot = vec![usize::MAX; ctx.len()];
        let mut instrs = Vec::with_capacity(order.len());
        for (k, &e) in order.iter().enumerate() {
            slot[e.index()] = k;
            let s = |x: ExprId| slot[x.index()];
            instrs.push(match ctx.node(e) {
                Node::Const(bits) => Instr::Const(f64::from_bits(bits)),
                Node::Sym(sym) => Instr::Sym(sym.index()),
                Node::Add(a, b) => Instr::Add(s(a), s(b)),
                Node::Sub(a, b) => Instr::Sub(s(a), s(b)),
                Node::Mul(a, b) => Instr::Mul(s(a), s(b)),
                Node::Div(a, b) => Instr::Div(s(a), s(b)),
                Node::Neg(a) => Instr::Neg(s(a)),
                Node::Powi(a, n) => Instr::Powi(s(a), n),
                Node::Sin(a) => Instr::Sin(s(a)),
                Node::Cos(a) => Instr::Cos(s(a)),
                Node::Sqrt(a) => Instr::Sqrt(s(a)),
                Node::Acos(a) => Instr::Acos(s(a)),
                Node::Atan2(a, b) => Instr::Atan2(s(a), s(b)),
            });
        }
        let outputs = roots.iter().map(|r| slot[r.index()]).collect();
        Tape {
            instrs,
            outputs,
            symbol_count: ctx.symbol_count(),
        }
    }

    /// Number of instructions (reachable nodes, leaves included).
    pub fn len(&self) -> usize {
        self.instrs.len()
    }

    /// True when the tape evaluates nothing.
    pub fn is_empty(&self) -> bool {
        self.instrs.is_empty()
    }

    /// Size of the scratch buffer [`Tape::eval_into`] needs.
    pub fn scratch_len(&self) -> usize {
        self.instrs.len()
    }

    /// Evaluate into `out` (one value per root) using `scratch` (length
    /// [`Tape::scratch_len`]); `symbols` holds a value for every symbol of the context.
    ///
    /// # Panics
    /// If a buffer has the wrong length: these are programming errors, not input errors.
    pub fn eval_into(&self, symbols: &[f64], scratch: &mut [f64], out: &mut [f64]) {
        assert!(symbols.len() >= self.symbol_count, "too few symbol values");
        assert_eq!(scratch.len(), self.instrs.len(), "scratch length");
        assert_eq!(out.len(), self.outputs.len(), "output length");
        for k in 0..self.instrs.len() {
            let v = match self.instrs[k] {
                Instr::Const(c) => c,
                Instr::Sym(s) => symbols[s],
                Instr::Add(a, b) => scratch[a] + scratch[b],
                Instr::Sub(a, b) => scratch[a] - scratch[b],
                Instr::Mul(a, b) => scratch[a] * scratch[b],
                Instr::Div(a, b) => scratch[a] / scratch[b],
                Instr::Neg(a) => -scratch[a],
                Instr::Powi(a, n) => powi(scratch[a], n),
                Instr::Sin(a) => scratch[a].sin(),
                Instr::Cos(a) => scratch[a].cos(),
                Instr::Sqrt(a) => scratch[a].sqrt(),
                Instr::Acos(a) => scratch[a].acos(),
                Instr::Atan2(a, b) => scratch[a].atan2(scratch[b]),
            };
            scratch[k] = v;
        }
        for (o, &s) in out.iter_mut().zip(&self.outputs) {
            *o = scratch[s];
        }
    }

    /// Evaluate, allocating the scratch and output buffers (convenient in tests).
    pub fn eval(&self, symbols: &[f64]) -> Vec<f64> {
        let mut scratch = vec![0.0; self.instrs.len()];
        let mut out = vec![0.0; self.outputs.len()];
        self.eval_into(symbols, &mut scratch, &mut out);
        out
    }
}

impl Context {
    /// Evaluate `roots` once at the given symbol values (indexed by symbol).
    pub fn eval(&self, roots: &[ExprId], symbols: &[f64]) -> Vec<f64> {
        Tape::new(self, roots).eval(symbols)
    }
}
