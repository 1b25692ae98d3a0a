//! Symbolic derivatives against an independent truth: forward-mode dual numbers.
//!
//! Random expressions (a test-local AST, see `common`) are evaluated directly with
//! `num-dual` (`Dual64` for first derivatives, `HyperDual64` for second ones), with no
//! `codegen` code involved, and also built in a `codegen::Context` and differentiated
//! symbolically (`diff`, `hessian`, `direction`/`tangent`). The symbolic results,
//! evaluated numerically, must agree with the duals to a relative error of 1e-9 at every
//! well-conditioned random point.

mod common;

use codegen::{Context, ExprId, Tape};
use common::{Ast, NVARS, build, close, eval_ast, point, symbols};
use num_dual::{Dual64, HyperDual64};
use proptest::prelude::*;

const TOL: f64 = 1e-9;
/// Largest magnitude allowed for any intermediate value or derivative part: beyond it
/// rounding alone could exceed the tolerance after cancellation.
const LIMIT: f64 = 1e5;

/// Derivatives of `ast` at `p` from dual numbers: value, gradient, Hessian.
struct Truth {
    value: f64,
    grad: [f64; NVARS],
    hess: [[f64; NVARS]; NVARS],
}

fn truth(ast: &Ast, p: &[f64; NVARS]) -> Option<Truth> {
    let value = eval_ast(ast, p, LIMIT)?;
    let mut grad = [0.0; NVARS];
    for (i, g) in grad.iter_mut().enumerate() {
        let xs: Vec<Dual64> = (0..NVARS)
            .map(|k| Dual64::new(p[k], if k == i { 1.0 } else { 0.0 }))
            .collect();
        let d = eval_ast(ast, &xs, LIMIT)?;
        *g = d.eps;
    }
    let mut hess = [[0.0; NVARS]; NVARS];
    for (i, j) in (0..NVARS).flat_map(|i| (i..NVARS).map(move |j| (i, j))) {
        let xs: Vec<HyperDual64> = (0..NVARS)
            .map(|k| {
                let e1 = if k == i { 1.0 } else { 0.0 };
                let e2 = if k == j { 1.0 } else { 0.0 };
                HyperDual64::new(p[k], e1, e2, 0.0)
            })
            .collect();
        let h = eval_ast(ast, &xs, LIMIT)?;
        hess[i][j] = h.eps1eps2;
        hess[j][i] = h.eps1eps2;
    }
    let t = Truth { value, grad, hess };
    if t.components().any(|v| !v.is_finite() || v.abs() > 1e8) {
        return None;
    }
    Some(t)
}

impl Truth {
    fn components(&self) -> impl Iterator<Item = f64> + '_ {
        std::iter::once(self.value)
            .chain(self.grad)
            .chain(self.hess.iter().flatten().copied())
    }
}

/// [`truth`], kept only where it is numerically stable: the duals' own rounding can be
/// amplified (e.g. `x²/x²` at small `x`, whose exact derivatives vanish), so the truth is
/// recomputed at the point moved by a few ulps; if any component moves by more than a
/// tenth of the tolerance, the point is not well conditioned and is skipped.
fn stable_truth(ast: &Ast, p: &[f64; NVARS]) -> Option<Truth> {
    let t = truth(ast, p)?;
    for sign in [1.0, -1.0] {
        let q: [f64; NVARS] =
            std::array::from_fn(|i| p[i] * (1.0 + sign * (i as f64 + 2.0) * f64::EPSILON));
        let u = truth(ast, &q)?;
        if t.components()
            .zip(u.components())
            .any(|(a, b)| !close(a, b, TOL / 10.0))
        {
            return None;
        }
    }
    Some(t)
}

/// The symbolic side: every derivative the test checks, as roots of one tape.
struct Symbolic {
    roots: Vec<ExprId>,
}

impl Symbolic {
    const VALUE: usize = 0;
    const GRAD: usize = 1;
    const HESS: usize = 1 + NVARS;
    const DIR: usize = 1 + NVARS + NVARS * NVARS;
    const DIR2: usize = Self::DIR + 1;
}

/// Build `ast` and its derivatives. Symbols: `x0..x3` (indices 0..3), tangents
/// `v0..v3` (4..7), tangent rates `a0..a3` (8..11).
fn symbolic(cx: &mut Context, ast: &Ast) -> Symbolic {
    let xs = symbols(cx);
    let vs: Vec<ExprId> = (0..NVARS).map(|i| cx.symbol(&format!("v{i}"))).collect();
    let accs: Vec<ExprId> = (0..NVARS).map(|i| cx.symbol(&format!("a{i}"))).collect();
    let f = build(cx, ast, &xs);
    let mut roots = vec![f];
    for &x in &xs {
        roots.push(cx.diff(f, x));
    }
    let h = cx.hessian(f, &xs);
    for (i, row) in h.iter().enumerate() {
        for (j, &e) in row.iter().enumerate() {
            // The Hessian is built symmetric: mirrored entries are one node.
            assert_eq!(e, h[j][i]);
            roots.push(e);
        }
    }
    // First derivative along x_i ↦ v_i.
    let pairs: Vec<(ExprId, ExprId)> = xs.iter().copied().zip(vs.iter().copied()).collect();
    let d = cx.direction(&pairs);
    roots.push(cx.tangent(f, d));
    // Second time derivative along x_i ↦ v_i, v_i ↦ a_i: vᵀ H v + ∇f · a.
    let mut pairs2 = pairs;
    pairs2.extend(vs.iter().copied().zip(accs.iter().copied()));
    let d2 = cx.direction(&pairs2);
    let df = cx.tangent(f, d2);
    roots.push(cx.tangent(df, d2));
    Symbolic { roots }
}

fn check(ast: &Ast, points: &[([f64; NVARS], [f64; NVARS], [f64; NVARS])]) -> usize {
    let mut cx = Context::new();
    let s = symbolic(&mut cx, ast);
    let tape = Tape::new(&cx, &s.roots);
    let mut checked = 0;
    for (p, v, a) in points {
        let Some(t) = stable_truth(ast, p) else {
            continue;
        };
        let mut syms = Vec::with_capacity(3 * NVARS);
        syms.extend_from_slice(p);
        syms.extend_from_slice(v);
        syms.extend_from_slice(a);
        let got = tape.eval(&syms);
        let ctx = |what: &str| format!("{what} of {ast:?} at x={p:?} v={v:?} a={a:?}");
        assert!(
            close(got[Symbolic::VALUE], t.value, TOL),
            "{}: codegen {} vs dual {}",
            ctx("value"),
            got[Symbolic::VALUE],
            t.value
        );
        for i in 0..NVARS {
            let g = got[Symbolic::GRAD + i];
            assert!(
                close(g, t.grad[i], TOL),
                "{}: codegen {g} vs dual {}",
                ctx(&format!("d/dx{i}")),
                t.grad[i]
            );
            for j in 0..NVARS {
                let h = got[Symbolic::HESS + NVARS * i + j];
                assert!(
                    close(h, t.hess[i][j], TOL),
                    "{}: codegen {h} vs hyperdual {}",
                    ctx(&format!("d2/dx{i}dx{j}")),
                    t.hess[i][j]
                );
            }
        }
        let dir: f64 = (0..NVARS).map(|i| t.grad[i] * v[i]).sum();
        let dir_scale: f64 = (0..NVARS).map(|i| (t.grad[i] * v[i]).abs()).sum();
        let g = got[Symbolic::DIR];
        assert!(
            (g - dir).abs() <= TOL * 1f64.max(dir_scale).max(g.abs()),
            "{}: codegen {g} vs Σ ∂f/∂x_i v_i = {dir}",
            ctx("directional derivative")
        );
        let mut dir2 = 0.0;
        let mut dir2_scale = 0.0;
        for i in 0..NVARS {
            let term = t.grad[i] * a[i];
            dir2 += term;
            dir2_scale += term.abs();
            for j in 0..NVARS {
                let term = t.hess[i][j] * v[i] * v[j];
                dir2 += term;
                dir2_scale += term.abs();
            }
        }
        let g = got[Symbolic::DIR2];
        assert!(
            (g - dir2).abs() <= TOL * 1f64.max(dir2_scale).max(g.abs()),
            "{}: codegen {g} vs vᵀHv + ∇f·a = {dir2}",
            ctx("second directional derivative")
        );
        checked += 1;
    }
    checked
}

fn points() -> impl Strategy<Value = Vec<([f64; NVARS], [f64; NVARS], [f64; NVARS])>> {
    prop::collection::vec((point(), point(), point()), 4)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 500,
        max_global_rejects: 4096,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn symbolic_derivatives_match_dual_numbers(ast in common::ast(6), pts in points()) {
        let checked = check(&ast, &pts);
        prop_assume!(checked > 0, "no well-conditioned point");
    }
}

/// Hand-picked expressions every node kind appears in, at fixed points, so the
/// comparison above is known to run on each derivative rule at least once.
#[test]
fn every_rule_at_fixed_points() {
    use Ast::*;
    let x = |i| Box::new(Var(i));
    let c = |v| Box::new(Const(v));
    let cases = vec![
        Mul(x(0), Box::new(Sin(x(1)))),
        Div(Box::new(Cos(x(0))), Box::new(Add(x(1), c(3.0)))),
        Powi(Box::new(Sub(x(0), x(2))), 4),
        Powi(Box::new(Add(x(0), c(3.0))), -3),
        Powi(x(3), -1),
        Sqrt(Box::new(Add(Box::new(Powi(x(0), 2)), c(1.0)))),
        Acos(Box::new(Mul(c(0.4), x(1)))),
        Atan2(x(2), Box::new(Add(x(3), c(5.0)))),
        Neg(Box::new(Mul(
            x(0),
            Box::new(Mul(x(1), Box::new(Mul(x(2), x(3))))),
        ))),
        Div(Box::new(Sin(x(0))), Box::new(Sin(x(0)))),
    ];
    let pts = [
        (
            [0.3, -0.7, 1.1, 0.9],
            [0.5, 1.5, -0.25, 2.0],
            [-1.0, 0.1, 0.7, 0.3],
        ),
        (
            [1.2, 0.4, -0.6, -1.3],
            [-0.5, 0.5, 1.0, -2.0],
            [0.2, -0.3, 0.4, 1.5],
        ),
    ];
    for ast in &cases {
        assert_eq!(
            check(ast, &pts),
            pts.len(),
            "{ast:?} was not checked at every point"
        );
    }
}
