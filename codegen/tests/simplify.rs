//! Simplification at construction preserves values, checked against direct `f64`
//! evaluation of a test-local AST (no `codegen` involved), and specific rewrites produce
//! exactly the node they document (checked by node identity in the hash-consed DAG).

mod common;

use codegen::{Context, ExprId, Node};
use common::{NVARS, build, close, eval_ast, point, symbols};
use proptest::prelude::*;

/// Relative tolerance: rewrites may only change rounding.
const TOL: f64 = 1e-12;
/// Largest intermediate magnitude allowed: a rewrite reorders rounding, so cancellation
/// after large intermediates could otherwise exceed the tolerance legitimately.
const LIMIT: f64 = 1e3;

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 500,
        max_global_rejects: 4096,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn simplified_dag_evaluates_like_the_tree(
        ast in common::ast(6),
        pts in prop::collection::vec(point(), 4),
    ) {
        let mut cx = Context::new();
        let xs = symbols(&mut cx);
        let f = build(&mut cx, &ast, &xs);
        let mut checked = 0;
        for p in &pts {
            let Some(want) = eval_ast::<f64>(&ast, p, LIMIT) else { continue };
            let got = cx.eval(&[f], p)[0];
            prop_assert!(
                close(got, want, TOL),
                "{ast:?} at {p:?}: simplified DAG gives {got}, direct f64 evaluation {want}"
            );
            checked += 1;
        }
        prop_assume!(checked > 0, "no well-conditioned point");
    }

    #[test]
    fn building_twice_is_hash_consed(ast in common::ast(6)) {
        let mut cx = Context::new();
        let xs = symbols(&mut cx);
        let f = build(&mut cx, &ast, &xs);
        let n = cx.len();
        let g = build(&mut cx, &ast, &xs);
        prop_assert_eq!(f, g);
        prop_assert_eq!(cx.len(), n, "rebuilding an expression created new nodes");
    }
}

/// A context with symbols `x`, `y`, `z`.
fn xyz() -> (Context, ExprId, ExprId, ExprId) {
    let mut cx = Context::new();
    let x = cx.symbol("x");
    let y = cx.symbol("y");
    let z = cx.symbol("z");
    (cx, x, y, z)
}

#[test]
fn symbols_are_interned_by_name() {
    let (mut cx, x, y, _) = xyz();
    assert_eq!(cx.symbol("x"), x);
    assert_ne!(x, y);
    assert_eq!(cx.symbol_count(), 3);
    assert_eq!(cx.symbol_name(cx.as_symbol(y).unwrap()), "y");
}

#[test]
fn x_plus_x_is_two_x() {
    let (mut cx, x, _, _) = xyz();
    let s = cx.add(x, x);
    let two = cx.constant(2.0);
    assert_eq!(s, cx.scale(2.0, x));
    assert_eq!(cx.node(s), Node::Mul(two, x));
    // Like terms with coefficients: 2x + 3x = 5x, 2x - 3x = -x.
    let (a, b) = (cx.scale(2.0, x), cx.scale(3.0, x));
    let five_x = cx.scale(5.0, x);
    assert_eq!(cx.add(a, b), five_x);
    let d = cx.sub(a, b);
    assert_eq!(d, cx.neg(x));
    assert_eq!(cx.node(d), Node::Neg(x));
}

#[test]
fn x_minus_x_is_zero() {
    let (mut cx, x, y, _) = xyz();
    let zero = cx.zero();
    assert_eq!(cx.sub(x, x), zero);
    assert_eq!(cx.as_const(zero), Some(0.0));
    let s = cx.sin(y);
    let p = cx.mul(x, s);
    assert_eq!(cx.sub(p, p), zero);
    // x + (-x) = 0 through like terms.
    let m = cx.neg(x);
    assert_eq!(cx.add(x, m), zero);
}

#[test]
fn x_times_x_is_powi_2() {
    let (mut cx, x, _, _) = xyz();
    let p = cx.mul(x, x);
    assert_eq!(p, cx.powi(x, 2));
    assert_eq!(p, cx.square(x));
    assert_eq!(cx.node(p), Node::Powi(x, 2));
    // x² · x³ = x⁵, x³ / x = x², x / x = 1, x / x³ = x⁻².
    let (x2, x3) = (cx.powi(x, 2), cx.powi(x, 3));
    let x5 = cx.mul(x2, x3);
    assert_eq!(cx.node(x5), Node::Powi(x, 5));
    assert_eq!(cx.div(x3, x), x2);
    let one = cx.one();
    assert_eq!(cx.div(x, x), one);
    let q = cx.div(x, x3);
    assert_eq!(cx.node(q), Node::Powi(x, -2));
    // x · x⁻¹ = 1.
    let r = cx.powi(x, -1);
    assert_eq!(cx.mul(x, r), one);
}

#[test]
fn power_of_power_multiplies_exponents() {
    let (mut cx, x, _, _) = xyz();
    let x2 = cx.powi(x, 2);
    let p = cx.powi(x2, 3);
    assert_eq!(cx.node(p), Node::Powi(x, 6));
    assert_eq!(p, cx.powi(x, 6));
    // x^0 = 1 and x^1 = x.
    let one = cx.one();
    assert_eq!(cx.powi(x, 0), one);
    assert_eq!(cx.powi(x, 1), x);
    // (-x)^2 = x^2, (-x)^3 = -(x^3), sqrt(x)^4 = x^2.
    let m = cx.neg(x);
    assert_eq!(cx.powi(m, 2), x2);
    let x3 = cx.powi(x, 3);
    let m3 = cx.powi(m, 3);
    assert_eq!(cx.node(m3), Node::Neg(x3));
    let r = cx.sqrt(x);
    assert_eq!(cx.powi(r, 4), x2);
}

#[test]
fn commutative_operations_are_one_node() {
    let (mut cx, x, y, z) = xyz();
    let n = cx.len();
    let a = cx.add(x, y);
    assert_eq!(cx.add(y, x), a);
    let m = cx.mul(y, z);
    assert_eq!(cx.mul(z, y), m);
    assert_eq!(cx.len(), n + 2, "a+b, b+a, y*z, z*y must be two nodes");
    // Subtraction, division and atan2 are not commutative.
    assert_ne!(cx.sub(x, y), cx.sub(y, x));
    assert_ne!(cx.div(x, y), cx.div(y, x));
    assert_ne!(cx.atan2(x, y), cx.atan2(y, x));
}

#[test]
fn sine_is_odd_and_cosine_even() {
    let (mut cx, x, _, _) = xyz();
    let m = cx.neg(x);
    let s = cx.sin(x);
    let sm = cx.sin(m);
    assert_eq!(sm, cx.neg(s));
    assert_eq!(cx.node(sm), Node::Neg(s));
    let c = cx.cos(x);
    assert_eq!(cx.cos(m), c);
}

#[test]
fn negations_and_coefficients_move_outward() {
    let (mut cx, x, y, _) = xyz();
    let m = cx.neg(x);
    assert_eq!(cx.neg(m), x);
    let d = cx.sub(x, y);
    let e = cx.sub(y, x);
    assert_eq!(cx.neg(d), e);
    // x · (2y) = 2 (x y); (-x) · y = -(x y); x / (-y) = -(x / y).
    let xy = cx.mul(x, y);
    let y2 = cx.scale(2.0, y);
    let two_xy = cx.scale(2.0, xy);
    assert_eq!(cx.mul(x, y2), two_xy);
    let neg_xy = cx.neg(xy);
    assert_eq!(cx.mul(m, y), neg_xy);
    let my = cx.neg(y);
    let q = cx.div(x, y);
    let nq = cx.neg(q);
    assert_eq!(cx.div(x, my), nq);
    // a + (-b) = a - b, (-a) - b = -(a + b).
    assert_eq!(cx.add(x, my), d);
    let s = cx.add(x, y);
    let ns = cx.neg(s);
    assert_eq!(cx.sub(m, y), ns);
    // Division by a constant is a multiplication by its reciprocal.
    let four = cx.constant(4.0);
    let q4 = cx.div(x, four);
    assert_eq!(q4, cx.scale(0.25, x));
}

#[test]
fn identities_with_zero_and_one() {
    let (mut cx, x, _, _) = xyz();
    let (zero, one) = (cx.zero(), cx.one());
    assert_eq!(cx.add(x, zero), x);
    assert_eq!(cx.add(zero, x), x);
    assert_eq!(cx.sub(x, zero), x);
    let m = cx.neg(x);
    assert_eq!(cx.sub(zero, x), m);
    assert_eq!(cx.mul(x, one), x);
    assert_eq!(cx.mul(zero, x), zero);
    assert_eq!(cx.div(x, one), x);
    assert_eq!(cx.div(zero, x), zero);
    let minus_one = cx.constant(-1.0);
    assert_eq!(cx.mul(minus_one, x), m);
    assert_eq!(cx.div(x, minus_one), m);
}

#[test]
fn constants_are_folded() {
    let (mut cx, x, _, _) = xyz();
    let (two, three) = (cx.constant(2.0), cx.constant(3.0));
    let c = |cx: &Context, e| cx.as_const(e).expect("folded to a constant");
    let s = cx.add(two, three);
    assert_eq!(c(&cx, s), 5.0);
    let d = cx.sub(two, three);
    assert_eq!(c(&cx, d), -1.0);
    let p = cx.mul(two, three);
    assert_eq!(c(&cx, p), 6.0);
    let q = cx.div(three, two);
    assert_eq!(c(&cx, q), 1.5);
    let n = cx.neg(two);
    assert_eq!(c(&cx, n), -2.0);
    let w = cx.powi(two, -2);
    assert_eq!(c(&cx, w), 0.25);
    let w = cx.powi(three, 5);
    assert_eq!(c(&cx, w), 243.0);
    let v = cx.sin(two);
    assert_eq!(c(&cx, v), 2f64.sin());
    let v = cx.cos(two);
    assert_eq!(c(&cx, v), 2f64.cos());
    let v = cx.sqrt(two);
    assert_eq!(c(&cx, v), 2f64.sqrt());
    let h = cx.constant(0.5);
    let v = cx.acos(h);
    assert_eq!(c(&cx, v), 0.5f64.acos());
    let v = cx.atan2(two, three);
    assert_eq!(c(&cx, v), 2f64.atan2(3.0));
    // Folding inside larger expressions: (2 + 3) · x = 5 x.
    let k = cx.add(two, three);
    let five_x = cx.scale(5.0, x);
    assert_eq!(cx.mul(k, x), five_x);
    // -0.0 and 0.0 are one constant.
    assert_eq!(cx.constant(-0.0), cx.zero());
    let sum = cx.sum([two, three, x]);
    let expected = cx.add(k, x);
    assert_eq!(sum, expected);
}

#[test]
fn non_finite_folds_are_not_done() {
    let (mut cx, _, _, _) = xyz();
    let (zero, one) = (cx.zero(), cx.one());
    let q = cx.div(one, zero);
    assert_eq!(
        cx.node(q),
        Node::Div(one, zero),
        "1/0 must be kept as a node"
    );
    assert_eq!(cx.eval(&[q], &[0.0; 3])[0], f64::INFINITY);
    let q = cx.div(zero, zero);
    assert_eq!(
        cx.node(q),
        Node::Div(zero, zero),
        "0/0 must be kept as a node"
    );
    assert!(cx.eval(&[q], &[0.0; 3])[0].is_nan());
    let p = cx.powi(zero, -1);
    assert_eq!(cx.node(p), Node::Powi(zero, -1));
    let m = cx.constant(-1.0);
    let r = cx.sqrt(m);
    assert_eq!(cx.node(r), Node::Sqrt(m));
    let two = cx.constant(2.0);
    let a = cx.acos(two);
    assert_eq!(cx.node(a), Node::Acos(two));
    let big = cx.constant(1e300);
    let p = cx.mul(big, big);
    assert_eq!(cx.node(p), Node::Powi(big, 2));
    assert_eq!(cx.eval(&[p], &[0.0; 3])[0], f64::INFINITY);
    // Overflowing sums and differences of constants are kept too (they used to reach
    // `Context::constant(inf)`, which panics).
    let max = cx.constant(f64::MAX);
    let s = cx.add(max, max);
    assert_eq!(cx.node(s), Node::Add(max, max));
    assert_eq!(cx.eval(&[s], &[0.0; 3])[0], f64::INFINITY);
    let min = cx.constant(-f64::MAX);
    let d = cx.sub(max, min);
    assert_eq!(cx.node(d), Node::Sub(max, min));
    assert_eq!(cx.eval(&[d], &[0.0; 3])[0], f64::INFINITY);
    let p = cx.scale(f64::MAX, max);
    assert_eq!(cx.eval(&[p], &[0.0; 3])[0], f64::INFINITY);
}

#[test]
fn derivatives_are_memoised() {
    let (mut cx, x, y, _) = xyz();
    let s = cx.sin(x);
    let p = cx.mul(s, y);
    let f = cx.atan2(p, x);
    let d1 = cx.diff(f, x);
    let n = cx.len();
    let d2 = cx.diff(f, x);
    assert_eq!(d1, d2);
    assert_eq!(
        cx.len(),
        n,
        "a memoised derivative must not build new nodes"
    );
    // Directions are registered once, whatever the order of their pairs.
    let (u, v) = (cx.symbol("u"), cx.symbol("v"));
    let da = cx.direction(&[(x, u), (y, v)]);
    let db = cx.direction(&[(y, v), (x, u)]);
    assert_eq!(da, db);
    let t1 = cx.tangent(f, da);
    let n = cx.len();
    assert_eq!(cx.tangent(f, db), t1);
    assert_eq!(cx.len(), n);
    // The derivative along {x ↦ 1} is the partial derivative, the same node.
    let one = cx.one();
    let dx = cx.direction(&[(x, one)]);
    assert_eq!(cx.tangent(f, dx), d1);
    // Independent of the direction: zero without expanding anything.
    let zero = cx.zero();
    let z = cx.symbol("z");
    assert_eq!(cx.diff(f, z), zero);
}

#[test]
fn hessian_is_symmetric_by_identity() {
    let (mut cx, x, y, z) = xyz();
    let xy = cx.mul(x, y);
    let s = cx.sin(xy);
    let f = cx.mul(s, z);
    let vars = [x, y, z];
    let h = cx.hessian(f, &vars);
    for (i, row) in h.iter().enumerate() {
        for (j, &e) in row.iter().enumerate() {
            assert_eq!(e, h[j][i]);
        }
    }
    let g = cx.gradient(f, &vars);
    assert_eq!(g[2], s);
    let j = cx.jacobian(&[f, s], &vars);
    assert_eq!(j[0], g);
    assert_eq!(h[0][1], cx.diff(g[0], y));
}

#[test]
fn tree_evaluation_of_a_known_expression() {
    // A sanity anchor for the property test: x0 x1 + sin x2 - x3 / 2.
    let mut cx = Context::new();
    let xs = symbols(&mut cx);
    let a = cx.mul(xs[0], xs[1]);
    let s = cx.sin(xs[2]);
    let two = cx.constant(2.0);
    let q = cx.div(xs[3], two);
    let t = cx.add(a, s);
    let f = cx.sub(t, q);
    let p = [0.5, -1.5, 0.25, 3.0];
    let want = 0.5 * -1.5 + 0.25f64.sin() - 3.0 / 2.0;
    assert_eq!(p.len(), NVARS);
    assert!(close(cx.eval(&[f], &p)[0], want, 1e-15));
}

/// `dot_balanced` is the dot product as a tree of depth ⌈log₂ n⌉: its value equals the
/// sum computed directly in `f64`, and zero factors drop out.
#[test]
fn balanced_dot_is_the_dot_product() {
    let mut cx = Context::new();
    let xs: Vec<ExprId> = (0..7).map(|i| cx.symbol(&format!("x{i}"))).collect();
    let zero = cx.zero();
    let mut ys: Vec<ExprId> = (0..7).map(|i| cx.symbol(&format!("y{i}"))).collect();
    ys[3] = zero;
    let e = cx.dot_balanced(&xs, &ys);
    let vals: Vec<f64> = (0..14).map(|i| 0.3 + 0.17 * i as f64).collect();
    let got = cx.eval(&[e], &vals)[0];
    let want: f64 = (0..7)
        .filter(|&i| i != 3)
        .map(|i| vals[i] * vals[7 + i])
        .sum();
    assert!((got - want).abs() <= 1e-14 * want.abs(), "{got} vs {want}");
    // Depth: 6 nonzero products give 3 levels of additions.
    fn depth(cx: &Context, e: ExprId) -> usize {
        match cx.node(e) {
            Node::Add(a, b) => 1 + depth(cx, a).max(depth(cx, b)),
            _ => 0,
        }
    }
    assert_eq!(depth(&cx, e), 3);
    assert_eq!(cx.dot_balanced(&[], &[]), zero);
}
