//! Shared test support: a test-local expression AST, independent of `codegen`, with a
//! proptest strategy, a direct evaluator over any `num-dual` number type (`f64`
//! included) that reports ill-conditioned points, and a converter into a `codegen`
//! [`Context`].
//!
//! Each integration test uses only part of this module.
#![allow(dead_code)]

use codegen::{Context, ExprId};
use num_dual::{Dual64, DualNum, HyperDual64};
use proptest::prelude::*;

/// Number of variables `x0 … x{NVARS-1}` the generated expressions use.
pub const NVARS: usize = 4;

/// A test-local expression tree (no sharing, no simplification).
#[derive(Clone, Debug)]
pub enum Ast {
    Const(f64),
    Var(usize),
    Add(Box<Ast>, Box<Ast>),
    Sub(Box<Ast>, Box<Ast>),
    Mul(Box<Ast>, Box<Ast>),
    Div(Box<Ast>, Box<Ast>),
    Neg(Box<Ast>),
    Powi(Box<Ast>, i32),
    Sin(Box<Ast>),
    Cos(Box<Ast>),
    Sqrt(Box<Ast>),
    Acos(Box<Ast>),
    Atan2(Box<Ast>, Box<Ast>),
}

use Ast::*;

fn b(a: Ast) -> Box<Ast> {
    Box::new(a)
}

/// Constants: the special values simplification cares about, plus arbitrary ones.
fn constant() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(1.0),
        Just(-1.0),
        Just(2.0),
        Just(0.5),
        Just(-3.0),
        -3.0..3.0f64,
    ]
}

fn leaf() -> impl Strategy<Value = Ast> {
    prop_oneof![
        3 => (0..NVARS).prop_map(Var),
        1 => constant().prop_map(Const),
    ]
}

/// Random expressions over `x0..x3`, of depth at most `depth`.
///
/// Besides plain random operands, binary operations are sometimes given the same
/// operand twice (so `x+x`, `x-x`, `x*x`, `x/x` rewrites fire), and `sqrt`/`acos` are
/// sometimes given operands that are in their domain by construction
/// (`sqrt(e² + c)`, `acos(0.9 sin e)`) so that fewer points are rejected.
pub fn ast(depth: u32) -> impl Strategy<Value = Ast> {
    leaf().prop_recursive(depth, 256, 2, |inner| {
        let i = inner.clone();
        prop_oneof![
            4 => (i.clone(), i.clone()).prop_map(|(x, y)| Add(b(x), b(y))),
            3 => (i.clone(), i.clone()).prop_map(|(x, y)| Sub(b(x), b(y))),
            4 => (i.clone(), i.clone()).prop_map(|(x, y)| Mul(b(x), b(y))),
            2 => (i.clone(), i.clone()).prop_map(|(x, y)| Div(b(x), b(y))),
            1 => i.clone().prop_map(|x| Add(b(x.clone()), b(x))),
            1 => i.clone().prop_map(|x| Sub(b(x.clone()), b(x))),
            1 => i.clone().prop_map(|x| Mul(b(x.clone()), b(x))),
            1 => i.clone().prop_map(|x| Div(b(x.clone()), b(x))),
            2 => i.clone().prop_map(|x| Neg(b(x))),
            3 => (i.clone(), -3..=4i32).prop_map(|(x, n)| Powi(b(x), n)),
            2 => i.clone().prop_map(|x| Sin(b(x))),
            2 => i.clone().prop_map(|x| Cos(b(x))),
            1 => i.clone().prop_map(|x| Sqrt(b(x))),
            1 => (i.clone(), 0.1..2.0f64)
                .prop_map(|(x, c)| Sqrt(b(Add(b(Powi(b(x), 2)), b(Const(c)))))),
            1 => i.clone().prop_map(|x| Acos(b(x))),
            1 => i
                .clone()
                .prop_map(|x| Acos(b(Mul(b(Const(0.9)), b(Sin(b(x))))))),
            2 => (i.clone(), i).prop_map(|(y, x)| Atan2(b(y), b(x))),
        ]
    })
}

/// A random evaluation point in `[-2, 2]^4`.
pub fn point() -> impl Strategy<Value = [f64; NVARS]> {
    prop::array::uniform4(-2.0..2.0f64)
}

/// The real and derivative parts of a number, for conditioning checks.
pub trait Parts: DualNum<Primitive = f64> + Copy {
    fn parts(&self) -> Vec<f64>;
}

impl Parts for f64 {
    fn parts(&self) -> Vec<f64> {
        vec![*self]
    }
}

impl Parts for Dual64 {
    fn parts(&self) -> Vec<f64> {
        vec![self.re, self.eps]
    }
}

impl Parts for HyperDual64 {
    fn parts(&self) -> Vec<f64> {
        vec![self.re, self.eps1, self.eps2, self.eps1eps2]
    }
}

/// Domain margins: points closer than this to a singularity are rejected.
pub const MARGIN: f64 = 1e-3;

/// Evaluate `ast` directly (no `codegen` involved) at `xs`, in any dual number type.
///
/// Returns `None` when the point is not well conditioned: a `sqrt` argument below
/// [`MARGIN`], an `acos` argument with `|a| > 0.999`, a division (or negative power) by
/// something smaller than [`MARGIN`], an `atan2` radius or `x` below [`MARGIN`] or its
/// argument within [`MARGIN`] of the branch cut, or any part of
/// any intermediate value non-finite or larger than `limit` in magnitude.
pub fn eval_ast<D: Parts>(ast: &Ast, xs: &[D], limit: f64) -> Option<D> {
    let v = match ast {
        Const(c) => D::from(*c),
        Var(i) => xs[*i],
        Add(x, y) => eval_ast(x, xs, limit)? + eval_ast(y, xs, limit)?,
        Sub(x, y) => eval_ast(x, xs, limit)? - eval_ast(y, xs, limit)?,
        Mul(x, y) => eval_ast(x, xs, limit)? * eval_ast(y, xs, limit)?,
        Div(x, y) => {
            let (x, y) = (eval_ast(x, xs, limit)?, eval_ast(y, xs, limit)?);
            if y.re().abs() < MARGIN {
                return None;
            }
            x / y
        }
        Neg(x) => -eval_ast(x, xs, limit)?,
        Powi(x, n) => {
            let x = eval_ast(x, xs, limit)?;
            if *n < 0 && x.re().abs() < MARGIN {
                return None;
            }
            x.powi(*n)
        }
        Sin(x) => eval_ast(x, xs, limit)?.sin(),
        Cos(x) => eval_ast(x, xs, limit)?.cos(),
        Sqrt(x) => {
            let x = eval_ast(x, xs, limit)?;
            if x.re() < MARGIN {
                return None;
            }
            x.sqrt()
        }
        Acos(x) => {
            let x = eval_ast(x, xs, limit)?;
            if x.re().abs() > 0.999 {
                return None;
            }
            x.acos()
        }
        Atan2(y, x) => {
            let (y, x) = (eval_ast(y, xs, limit)?, eval_ast(x, xs, limit)?);
            // num-dual differentiates atan2 through atan(y/x): keep x away from 0 too.
            // Near the branch cut (y ≈ 0, x < 0) the value jumps by 2π, and the engine
            // normalises -0.0 to 0.0: reject that neighbourhood as ill-conditioned.
            let cut = x.re() < 0.0 && y.re().abs() < MARGIN;
            if y.re().hypot(x.re()) < MARGIN || x.re().abs() < MARGIN || cut {
                return None;
            }
            y.atan2(x)
        }
    };
    if v.parts().iter().all(|p| p.is_finite() && p.abs() <= limit) {
        Some(v)
    } else {
        None
    }
}

/// Create the symbols `x0..x3` in a fresh context (symbol indices 0..3).
pub fn symbols(cx: &mut Context) -> Vec<ExprId> {
    (0..NVARS).map(|i| cx.symbol(&format!("x{i}"))).collect()
}

/// Build `ast` in `cx` through the simplifying smart constructors.
pub fn build(cx: &mut Context, ast: &Ast, xs: &[ExprId]) -> ExprId {
    match ast {
        Const(c) => cx.constant(*c),
        Var(i) => xs[*i],
        Add(x, y) => {
            let (x, y) = (build(cx, x, xs), build(cx, y, xs));
            cx.add(x, y)
        }
        Sub(x, y) => {
            let (x, y) = (build(cx, x, xs), build(cx, y, xs));
            cx.sub(x, y)
        }
        Mul(x, y) => {
            let (x, y) = (build(cx, x, xs), build(cx, y, xs));
            cx.mul(x, y)
        }
        Div(x, y) => {
            let (x, y) = (build(cx, x, xs), build(cx, y, xs));
            cx.div(x, y)
        }
        Neg(x) => {
            let x = build(cx, x, xs);
            cx.neg(x)
        }
        Powi(x, n) => {
            let x = build(cx, x, xs);
            cx.powi(x, *n)
        }
        Sin(x) => {
            let x = build(cx, x, xs);
            cx.sin(x)
        }
        Cos(x) => {
            let x = build(cx, x, xs);
            cx.cos(x)
        }
        Sqrt(x) => {
            let x = build(cx, x, xs);
            cx.sqrt(x)
        }
        Acos(x) => {
            let x = build(cx, x, xs);
            cx.acos(x)
        }
        Atan2(y, x) => {
            let (y, x) = (build(cx, y, xs), build(cx, x, xs));
            cx.atan2(y, x)
        }
    }
}

/// `|a - b| ≤ tol · max(1, |a|, |b|)`.
pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * 1f64.max(a.abs()).max(b.abs())
}
