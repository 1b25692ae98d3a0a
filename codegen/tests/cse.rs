//! Sharing (hash-consing, the tape and the `let` schedule) changes no value, checked
//! against a test-local evaluator that walks the derived expressions as *trees*, with no
//! sharing at all; and the schedule and operation counts are checked against
//! test-local recomputations from the node graph.

mod common;

use std::collections::{HashMap, HashSet};

use codegen::schedule::Binding;
use codegen::{Context, ExprId, Node, OpCounts, Schedule, Tape};
use common::{NVARS, build, point, symbols};
use proptest::prelude::*;

/// `x^n` as the engine documents it (`x*x`, `x*x*x`, `1/x`, `1/(x*x)`, else `powi`).
fn powi(x: f64, n: i32) -> f64 {
    match n {
        2 => x * x,
        3 => x * x * x,
        -1 => 1.0 / x,
        -2 => 1.0 / (x * x),
        _ => x.powi(n),
    }
}

fn apply(node: Node, v: impl Fn(ExprId) -> f64, syms: &[f64]) -> f64 {
    match node {
        Node::Const(bits) => f64::from_bits(bits),
        Node::Sym(s) => syms[s.index()],
        Node::Add(a, b) => v(a) + v(b),
        Node::Sub(a, b) => v(a) - v(b),
        Node::Mul(a, b) => v(a) * v(b),
        Node::Div(a, b) => v(a) / v(b),
        Node::Neg(a) => -v(a),
        Node::Powi(a, n) => powi(v(a), n),
        Node::Sin(a) => v(a).sin(),
        Node::Cos(a) => v(a).cos(),
        Node::Sqrt(a) => v(a).sqrt(),
        Node::Acos(a) => v(a).acos(),
        Node::Atan2(y, x) => v(y).atan2(v(x)),
    }
}

/// Evaluate `e` as a tree: every use of a shared node re-evaluates it.
fn tree_eval(cx: &Context, e: ExprId, syms: &[f64]) -> f64 {
    apply(cx.node(e), |c| tree_eval(cx, c, syms), syms)
}

/// Execute a [`Schedule`] as the emitted code would: `let` nodes once, in order;
/// inline nodes at their (single) use. Counts how often each inline node is expanded.
fn run_schedule(
    cx: &Context,
    s: &Schedule,
    syms: &[f64],
    expanded: &mut HashMap<ExprId, usize>,
) -> Vec<f64> {
    let binding: HashMap<ExprId, Binding> = s
        .order
        .iter()
        .copied()
        .zip(s.bindings.iter().copied())
        .collect();
    let mut lets: HashMap<ExprId, f64> = HashMap::new();
    fn value(
        cx: &Context,
        e: ExprId,
        binding: &HashMap<ExprId, Binding>,
        lets: &HashMap<ExprId, f64>,
        syms: &[f64],
        expanded: &mut HashMap<ExprId, usize>,
    ) -> f64 {
        match binding[&e] {
            Binding::Literal => cx.as_const(e).expect("literal is a constant"),
            Binding::Input => syms[cx.as_symbol(e).expect("input is a symbol").index()],
            Binding::Let => *lets.get(&e).expect("let used before its statement"),
            Binding::Inline => {
                *expanded.entry(e).or_default() += 1;
                define(cx, e, binding, lets, syms, expanded)
            }
        }
    }
    fn define(
        cx: &Context,
        e: ExprId,
        binding: &HashMap<ExprId, Binding>,
        lets: &HashMap<ExprId, f64>,
        syms: &[f64],
        expanded: &mut HashMap<ExprId, usize>,
    ) -> f64 {
        let node = cx.node(e);
        let vals: Vec<f64> = node
            .children()
            .map(|c| value(cx, c, binding, lets, syms, expanded))
            .collect();
        let kids: Vec<ExprId> = node.children().collect();
        apply(
            node,
            |c| vals[kids.iter().position(|&k| k == c).unwrap()],
            syms,
        )
    }
    for (&e, &b) in s.order.iter().zip(&s.bindings) {
        if b == Binding::Let {
            let v = define(cx, e, &binding, &lets, syms, expanded);
            lets.insert(e, v);
        }
    }
    s.outputs
        .iter()
        .map(|&o| value(cx, o, &binding, &lets, syms, expanded))
        .collect()
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// The cost of one node, from the documented model (square-and-multiply for powers).
fn cost(node: Node) -> OpCounts {
    let mut c = OpCounts::default();
    match node {
        Node::Const(_) | Node::Sym(_) => {}
        Node::Add(..) | Node::Sub(..) => c.add = 1,
        Node::Mul(..) => c.mul = 1,
        Node::Div(..) => c.div = 1,
        Node::Neg(_) => c.neg = 1,
        Node::Powi(_, n) => {
            let mut m = n.unsigned_abs();
            let mut muls = 0;
            let mut first = true;
            // Count the multiplications of binary exponentiation explicitly.
            while m > 0 {
                if m & 1 == 1 {
                    if !first {
                        muls += 1;
                    }
                    first = false;
                }
                m >>= 1;
                if m > 0 {
                    muls += 1; // squaring
                }
            }
            c.mul = muls;
            c.div = u64::from(n < 0);
        }
        Node::Sin(_) | Node::Cos(_) | Node::Acos(_) | Node::Atan2(..) => c.trig = 1,
        Node::Sqrt(_) => c.sqrt = 1,
    }
    c
}

fn plus(a: OpCounts, b: OpCounts) -> OpCounts {
    OpCounts {
        add: a.add + b.add,
        mul: a.mul + b.mul,
        div: a.div + b.div,
        neg: a.neg + b.neg,
        trig: a.trig + b.trig,
        sqrt: a.sqrt + b.sqrt,
    }
}

/// Reachable nodes by an independent depth-first walk.
fn reachable(cx: &Context, roots: &[ExprId]) -> HashSet<ExprId> {
    let mut seen = HashSet::new();
    let mut stack = roots.to_vec();
    while let Some(e) = stack.pop() {
        if seen.insert(e) {
            stack.extend(cx.node(e).children());
        }
    }
    seen
}

/// Operations of the roots written as trees, counted by walking the trees.
fn tree_ops(cx: &Context, e: ExprId) -> OpCounts {
    let node = cx.node(e);
    node.children()
        .fold(cost(node), |acc, c| plus(acc, tree_ops(cx, c)))
}

/// Largest tree size (operations) for which the tree walks are run.
const TREE_BUDGET: u64 = 200_000;

/// The derived expressions of one case: value, gradient, a directional derivative.
fn derived(cx: &mut Context, ast: &common::Ast) -> Vec<ExprId> {
    let xs = symbols(cx);
    let f = build(cx, ast, &xs);
    let mut roots = vec![f];
    roots.extend(cx.gradient(f, &xs));
    let v: Vec<ExprId> = (0..NVARS).map(|i| cx.symbol(&format!("v{i}"))).collect();
    let pairs: Vec<(ExprId, ExprId)> = xs.iter().copied().zip(v).collect();
    let d = cx.direction(&pairs);
    let t = cx.tangent(f, d);
    roots.push(t);
    // And its derivative in x0: shares heavily with the gradient.
    roots.push(cx.diff(t, xs[0]));
    roots
}

fn check_schedule(cx: &Context, roots: &[ExprId]) -> Result<(), TestCaseError> {
    let s = Schedule::new(cx, roots);
    prop_assert_eq!(&s.outputs, &roots.to_vec());
    prop_assert_eq!(s.order.len(), s.bindings.len());
    let reach = reachable(cx, roots);
    let mut sorted: Vec<ExprId> = reach.iter().copied().collect();
    sorted.sort_unstable();
    // Every reachable node exactly once, in ascending (topological) order.
    prop_assert_eq!(&s.order, &sorted);
    let mut uses: HashMap<ExprId, usize> = HashMap::new();
    for &e in &reach {
        for c in cx.node(e).children() {
            *uses.entry(c).or_default() += 1;
        }
    }
    for &r in roots {
        *uses.entry(r).or_default() += 1;
    }
    let mut powered: HashSet<ExprId> = HashSet::new();
    for &e in &reach {
        if let Node::Powi(a, 2 | 3 | -2) = cx.node(e) {
            powered.insert(a);
        }
    }
    for (&e, &b) in s.order.iter().zip(&s.bindings) {
        let node = cx.node(e);
        match node {
            Node::Const(_) => prop_assert_eq!(b, Binding::Literal),
            Node::Sym(_) => prop_assert_eq!(b, Binding::Input),
            _ => {
                prop_assert!(matches!(b, Binding::Let | Binding::Inline), "{e:?}: {b:?}");
                if b == Binding::Inline {
                    prop_assert_eq!(uses[&e], 1, "inline node {:?} is used more than once", e);
                    prop_assert!(!powered.contains(&e), "x of x², x³ or x⁻² inlined: {e:?}");
                }
                if uses[&e] > 1 {
                    prop_assert_eq!(b, Binding::Let, "shared node {:?} is not a let", e);
                }
            }
        }
    }
    let lets = s.bindings.iter().filter(|b| **b == Binding::Let).count();
    prop_assert_eq!(s.let_count(), lets);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 300,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn shared_evaluation_equals_tree_evaluation(
        ast in common::ast(6),
        pts in prop::collection::vec(point(), 3),
    ) {
        let mut cx = Context::new();
        let roots = derived(&mut cx, &ast);
        let before = cx.ops_before_cse(&roots);
        prop_assume!(before.total() <= TREE_BUDGET, "trees too large to walk");
        let tape = Tape::new(&cx, &roots);
        let schedule = Schedule::new(&cx, &roots);
        for p in &pts {
            // Symbols: x0..x3 then v0..v3.
            let syms: Vec<f64> = p.iter().chain(p.iter().rev()).copied().collect();
            let shared = tape.eval(&syms);
            let mut expanded = HashMap::new();
            let scheduled = run_schedule(&cx, &schedule, &syms, &mut expanded);
            for (k, &r) in roots.iter().enumerate() {
                let tree = tree_eval(&cx, r, &syms);
                prop_assert!(
                    same(shared[k], tree),
                    "root {k} of {ast:?} at {syms:?}: tape {} vs tree {tree}", shared[k]
                );
                prop_assert!(
                    same(scheduled[k], tree),
                    "root {k} of {ast:?} at {syms:?}: schedule {} vs tree {tree}", scheduled[k]
                );
            }
            for (e, n) in expanded {
                prop_assert_eq!(n, 1, "inline node {:?} expanded {} times", e, n);
            }
        }
    }

    #[test]
    fn op_counts_and_schedule(ast in common::ast(6)) {
        let mut cx = Context::new();
        let roots = derived(&mut cx, &ast);
        let before = cx.ops_before_cse(&roots);
        let after = cx.ops_after_cse(&roots);
        for (b, a) in [
            (before.add, after.add),
            (before.mul, after.mul),
            (before.div, after.div),
            (before.neg, after.neg),
            (before.trig, after.trig),
            (before.sqrt, after.sqrt),
        ] {
            prop_assert!(a <= b, "after CSE {after} exceeds before CSE {before}");
        }
        prop_assert!(after.total() <= before.total());
        // After CSE: each distinct reachable node once.
        let independent_after = reachable(&cx, &roots)
            .into_iter()
            .fold(OpCounts::default(), |acc, e| plus(acc, cost(cx.node(e))));
        prop_assert_eq!(after, independent_after);
        // Before CSE: the trees, walked.
        if before.total() <= TREE_BUDGET {
            let independent_before = roots
                .iter()
                .fold(OpCounts::default(), |acc, &r| plus(acc, tree_ops(&cx, r)));
            prop_assert_eq!(before, independent_before);
        }
        check_schedule(&cx, &roots)?;
    }
}

#[test]
fn shared_subexpression_counted_once() {
    // f = s·s + s with s = sin(x·y): after CSE one sin, one mul for x·y.
    let mut cx = Context::new();
    let x = cx.symbol("x");
    let y = cx.symbol("y");
    let xy = cx.mul(x, y);
    let s = cx.sin(xy);
    let c = cx.cos(xy);
    let p = cx.mul(s, c);
    let f = cx.add(p, s);
    let after = cx.ops_after_cse(&[f]);
    let before = cx.ops_before_cse(&[f]);
    assert_eq!(
        after,
        OpCounts {
            add: 1,
            mul: 2,
            trig: 2,
            ..OpCounts::default()
        },
        "{after}"
    );
    assert_eq!(
        before,
        OpCounts {
            add: 1,
            mul: 4,
            trig: 3,
            ..OpCounts::default()
        },
        "{before}"
    );
    let sch = Schedule::new(&cx, &[f]);
    let bind = |e| sch.bindings[sch.order.iter().position(|&o| o == e).unwrap()];
    assert_eq!(bind(xy), Binding::Let);
    assert_eq!(bind(s), Binding::Let);
    assert_eq!(bind(c), Binding::Inline);
    assert_eq!(bind(p), Binding::Inline);
    assert_eq!(bind(f), Binding::Inline);
    // Powers are counted as square-and-multiply: x^5 = 3 mul, x^-3 = 2 mul + 1 div.
    let x5 = cx.powi(x, 5);
    assert_eq!(
        cx.ops_after_cse(&[x5]),
        OpCounts {
            mul: 3,
            ..OpCounts::default()
        }
    );
    let xm3 = cx.powi(x, -3);
    assert_eq!(
        cx.ops_after_cse(&[xm3]),
        OpCounts {
            mul: 2,
            div: 1,
            ..OpCounts::default()
        }
    );
}

#[test]
fn inline_limit_forces_lets() {
    // A long chain used once must still be cut into lets of bounded size.
    let mut cx = Context::new();
    let x = cx.symbol("x");
    let mut e = x;
    for k in 0..40 {
        let s = cx.sin(e);
        let c = cx.constant(f64::from(k) + 0.5);
        e = cx.add(s, c);
    }
    let sch = Schedule::new(&cx, &[e]);
    assert!(
        sch.let_count() >= 80 / Schedule::INLINE_LIMIT,
        "{}",
        sch.let_count()
    );
    let mut expanded = HashMap::new();
    let v = run_schedule(&cx, &sch, &[0.3], &mut expanded);
    assert!(same(v[0], tree_eval(&cx, e, &[0.3])));
}
