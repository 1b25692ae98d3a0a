//! The mass-matrix solve `G x = b`, written out as a sparse LDLᵀ factorisation for one
//! structural pattern of G (SD/FAST and RobCoGen do the same).
//!
//! G of this model has structural zeros: torso elements 2..n do not couple with the
//! head and neck (the head hangs from torso 1), yaw rates do not couple with Z
//! translation, the neck components not with each other. A dense Cholesky ignores
//! them and, in the coordinate order, fills them in. Here the coordinates are first
//! put in a minimum-degree elimination order (greedy, ties to the highest coordinate,
//! so the order is deterministic): eliminating the torso-2..n and head/neck blocks
//! before the torso-1 and translation coordinates keeps the two blocks apart in L.
//! The factorisation is then built symbolically in a fresh [`Context`] whose
//! constructors drop every product with a structural zero, and emitted as flat code.
//!
//! The emitted function computes the pivots `d` too: the runtime checks them (G must
//! be positive definite) and reports the coordinate of a failed pivot.

use std::collections::BTreeSet;

use codegen::{Context, ExprId, Function, Input, Output};

/// A symbolic sparse solve for one pattern.
pub struct SparseSolve {
    /// The context the expressions live in (separate from the model's).
    pub cx: Context,
    /// `order[k]` = the coordinate eliminated k-th (pivot k belongs to it).
    pub order: Vec<usize>,
    /// The function `solve(g, b, x, pivot)`.
    pub function: Function,
    /// Structurally nonzero entries of L below the diagonal (fill included).
    pub l_nonzeros: usize,
    /// Structurally nonzero entries of G's strict upper triangle.
    pub g_nonzeros: usize,
}

/// Index of entry (i, j), j ≥ i, in the packed row-major upper triangle of an `n × n`
/// matrix.
pub fn packed(n: usize, i: usize, j: usize) -> usize {
    let (i, j) = if i <= j { (i, j) } else { (j, i) };
    i * n - i * i.saturating_sub(1) / 2 + (j - i)
}

/// A greedy minimum-degree elimination order for the symmetric pattern
/// `nonzero(i, j)` (i ≠ j): repeatedly eliminate the coordinate with the fewest
/// remaining neighbours, joining its neighbours pairwise, ties to the highest index.
/// The coordinates in `root` come last. For the occupant the root is the free base
/// body (torso 1 and the translations), the separator every other body hangs from:
/// putting it last keeps the fill minimal and lets the torso-2..n chain and the
/// head/neck chain be factored independently (a shallow elimination tree, so the
/// two chains' pivots can overlap in the processor instead of forming one chain).
pub fn minimum_degree_order(
    n: usize,
    nonzero: impl Fn(usize, usize) -> bool,
    root: &[usize],
) -> Vec<usize> {
    let mut adj: Vec<BTreeSet<usize>> = (0..n)
        .map(|i| (0..n).filter(|&j| j != i && nonzero(i, j)).collect())
        .collect();
    let mut alive: BTreeSet<usize> = (0..n).collect();
    let mut order = Vec::with_capacity(n);
    while let Some(&v) = alive
        .iter()
        .min_by_key(|&&v| (root.contains(&v), adj[v].len(), std::cmp::Reverse(v)))
    {
        let nb: Vec<usize> = adj[v].iter().copied().collect();
        for &a in &nb {
            adj[a].remove(&v);
            for &b in &nb {
                if a != b {
                    adj[a].insert(b);
                }
            }
        }
        adj[v].clear();
        alive.remove(&v);
        order.push(v);
    }
    order
}

/// Build the solve for an `n × n` G whose packed upper entry `k` is structurally
/// zero when `zero[k]`, eliminating the coordinates `root` last.
pub fn sparse_solve(n: usize, zero: &[bool], root: &[usize]) -> SparseSolve {
    assert_eq!(zero.len(), n * (n + 1) / 2, "pattern length");
    let nonzero = |i: usize, j: usize| !zero[packed(n, i, j)];
    let order = minimum_degree_order(n, nonzero, root);
    let mut cx = Context::new();
    let g_syms: Vec<ExprId> = (0..zero.len())
        .map(|k| cx.symbol(&format!("g_{k}")))
        .collect();
    let b_syms: Vec<ExprId> = (0..n).map(|i| cx.symbol(&format!("b_{i}"))).collect();
    let zero_e = cx.zero();
    // A = Pᵀ G P in elimination order.
    let a = |i: usize, j: usize| {
        let (ci, cj) = (order[i], order[j]);
        if nonzero(ci, cj) || ci == cj {
            g_syms[packed(n, ci, cj)]
        } else {
            zero_e
        }
    };
    let (l, d, inv) = factor(&mut cx, n, a);
    let l_nonzeros = (0..n)
        .flat_map(|i| (0..i).map(move |j| (i, j)))
        .filter(|&(i, j)| l[i][j] != zero_e)
        .count();
    let g_nonzeros = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .filter(|&(i, j)| nonzero(i, j))
        .count();
    let x = substitute(&mut cx, &l, &inv, &b_syms, &order);
    let function = solve_function(g_syms, b_syms, x, d);
    SparseSolve {
        cx,
        order,
        function,
        l_nonzeros,
        g_nonzeros,
    }
}

/// LDLᵀ of the `n × n` matrix `a` (in elimination order): unit lower `L` (row-major
/// dense of ids), `d` and `1/d`.
///
/// Sums are balanced trees (`dot_balanced`): the factorisation is a chain of
/// pivots, and left-to-right sums would put every product of a row on it (n = 3
/// solve: 408 ns with left folds, 327 ns balanced).
#[allow(
    clippy::type_complexity,
    reason = "the three factors, named at the call"
)]
pub(crate) fn factor(
    cx: &mut Context,
    n: usize,
    a: impl Fn(usize, usize) -> ExprId,
) -> (Vec<Vec<ExprId>>, Vec<ExprId>, Vec<ExprId>) {
    let zero_e = cx.zero();
    let one = cx.one();
    let mut l = vec![vec![zero_e; n]; n];
    let mut d = vec![zero_e; n];
    let mut inv = vec![zero_e; n];
    for j in 0..n {
        // w_k = L_jk d_k, shared by the pivot and the column below it.
        let w: Vec<ExprId> = (0..j).map(|k| cx.mul(l[j][k], d[k])).collect();
        let s = cx.dot_balanced(&w, &l[j][..j]);
        d[j] = cx.sub(a(j, j), s);
        inv[j] = cx.div(one, d[j]);
        for i in j + 1..n {
            let s = cx.dot_balanced(&w, &l[i][..j]);
            let num = cx.sub(a(i, j), s);
            l[i][j] = cx.mul(num, inv[j]);
        }
    }
    (l, d, inv)
}

/// The substitutions `L y = Pᵀ b; z = y / d; Lᵀ x' = z; x = P x'` (with `order` the
/// identity: `G⁻¹ b` from the factors of [`factor`]).
pub(crate) fn substitute(
    cx: &mut Context,
    l: &[Vec<ExprId>],
    inv: &[ExprId],
    b_syms: &[ExprId],
    order: &[usize],
) -> Vec<ExprId> {
    let n = order.len();
    let zero_e = cx.zero();
    let mut y = vec![zero_e; n];
    for i in 0..n {
        let s = cx.dot_balanced(&l[i][..i], &y[..i]);
        y[i] = cx.sub(b_syms[order[i]], s);
    }
    let mut xp = vec![zero_e; n];
    for i in (0..n).rev() {
        let z = cx.mul(y[i], inv[i]);
        let col: Vec<ExprId> = (i + 1..n).map(|k| l[k][i]).collect();
        let s = cx.dot_balanced(&col, &xp[i + 1..]);
        xp[i] = cx.sub(z, s);
    }
    let mut x = vec![zero_e; n];
    for (k, &c) in order.iter().enumerate() {
        x[c] = xp[k];
    }
    x
}

/// The function `solve(g, b, x, pivot)`.
fn solve_function(
    g_syms: Vec<ExprId>,
    b_syms: Vec<ExprId>,
    x: Vec<ExprId>,
    d: Vec<ExprId>,
) -> Function {
    Function {
        name: "solve".into(),
        doc: vec![
            "`x = G⁻¹ b` for a G with this model's structural zeros (packed upper triangle,".into(),
            "as `dynamics` writes it), by LDLᵀ in the elimination order `SOLVE_ORDER`. `pivot[k]`"
                .into(),
            "is the k-th pivot (of coordinate `SOLVE_ORDER[k]`): G is positive definite exactly"
                .into(),
            "when every pivot is positive, which the caller checks.".into(),
        ],
        inputs: vec![
            Input {
                name: "g".into(),
                symbols: g_syms,
            },
            Input {
                name: "b".into(),
                symbols: b_syms,
            },
        ],
        outputs: vec![Output::new("x", &x), Output::new("pivot", &d)],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random SPD matrix with the given zero pattern: B = Σ_e u_e u_eᵀ over
    /// "element" vectors supported on cliques of the pattern is hard to construct in
    /// general, so use diagonal dominance instead.
    fn spd_with_pattern(n: usize, zero: &[bool], seed: u64) -> Vec<Vec<f64>> {
        let mut s = seed;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut a = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in i + 1..n {
                if !zero[packed(n, i, j)] {
                    let v = rnd();
                    a[i][j] = v;
                    a[j][i] = v;
                }
            }
        }
        for i in 0..n {
            let off: f64 = (0..n).map(|j| a[i][j].abs()).sum();
            a[i][i] = off + 0.5 + rnd().abs();
        }
        a
    }

    fn dense_solve(a: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
        let n = b.len();
        let mut m: Vec<Vec<f64>> = a.to_vec();
        let mut x = b.to_vec();
        for k in 0..n {
            for i in k + 1..n {
                let f = m[i][k] / m[k][k];
                for j in k..n {
                    m[i][j] -= f * m[k][j];
                }
                x[i] -= f * x[k];
            }
        }
        for i in (0..n).rev() {
            let s: f64 = (i + 1..n).map(|j| m[i][j] * x[j]).sum();
            x[i] = (x[i] - s) / m[i][i];
        }
        x
    }

    #[test]
    fn minimum_degree_keeps_independent_blocks_apart() {
        // Arrow: 0 couples with everyone, 1..4 only with 0. Eliminating 0 first
        // would fill everything; minimum degree takes it last.
        let order = minimum_degree_order(5, |i, j| i == 0 || j == 0, &[]);
        assert_eq!(order, vec![4, 3, 2, 1, 0]);
        // A root goes last whatever its degree.
        let order = minimum_degree_order(5, |i, j| i == 0 || j == 0, &[3]);
        assert_eq!(order, vec![4, 2, 1, 0, 3]);
    }

    #[test]
    fn solves_match_dense_elimination_on_a_sparse_pattern() {
        let n = 9;
        // Two blocks {3,4,5} and {6,7,8} joined only through {0,1,2}; 0-1 zero.
        let mut zero = vec![false; n * (n + 1) / 2];
        for i in 3..6 {
            for j in 6..9 {
                zero[packed(n, i, j)] = true;
            }
        }
        zero[packed(n, 0, 1)] = true;
        let s = sparse_solve(n, &zero, &[0, 1, 2]);
        assert!(
            s.l_nonzeros <= s.g_nonzeros + 3,
            "little fill: {}",
            s.l_nonzeros
        );
        for seed in 0..20 {
            let a = spd_with_pattern(n, &zero, seed);
            let b: Vec<f64> = (0..n)
                .map(|i| (i as f64 * 0.7 + seed as f64).sin())
                .collect();
            let mut symbols = vec![0.0; s.cx.symbol_count()];
            let gsyms = &s.function.inputs[0].symbols;
            for i in 0..n {
                for j in i..n {
                    let id = gsyms[packed(n, i, j)];
                    let sym = s.cx.as_symbol(id).expect("symbol");
                    symbols[sym.index()] = a[i][j];
                }
            }
            for (i, &id) in s.function.inputs[1].symbols.iter().enumerate() {
                symbols[s.cx.as_symbol(id).expect("symbol").index()] = b[i];
            }
            let x = s.cx.eval(&s.function.outputs[0].exprs, &symbols);
            let pivots = s.cx.eval(&s.function.outputs[1].exprs, &symbols);
            let want = dense_solve(&a, &b);
            for i in 0..n {
                assert!(
                    (x[i] - want[i]).abs() < 1e-12,
                    "x[{i}] {} vs {}",
                    x[i],
                    want[i]
                );
            }
            assert!(pivots.iter().all(|&p| p > 0.0));
            // The pivots' product is det G, whatever the order.
            let det: f64 = pivots.iter().product();
            let mut m = a.clone();
            let mut det_ref = 1.0;
            for k in 0..n {
                det_ref *= m[k][k];
                for i in k + 1..n {
                    let f = m[i][k] / m[k][k];
                    for j in k..n {
                        m[i][j] -= f * m[k][j];
                    }
                }
            }
            assert!((det / det_ref - 1.0).abs() < 1e-12);
        }
    }
}
