//! The mass-matrix solve `G x = b` by the tree's structure: one 3 × 3 elimination per
//! body from the tips inward, then a 6 × 6 one for the base body, so its cost grows
//! linearly with n (the sparse LDLᵀ of [`crate::sparse_solve`] grows about as n³: the
//! torso chain's block of G is dense).
//!
//! Why it works. Every Euler triple is inertial, so a body's angles turn only that body
//! and translate everything hanging below it rigidly: the partial velocity of any body
//! below torso j's lower joint for a rate of torso j is the same block `P_j`
//! ([`crate::dynamics::Dynamics::solve_blocks`]). Hence G's coupling of a node k
//! (3 coordinates) with any node i inboard of it is `P_iᵀ w_k`, with `w_k` G's block
//! on the translations' rows (the translations' partial velocity is the identity).
//! Eliminating the tip node k from the equations leaves that form intact for the
//! nodes inboard, with the scalar mass below k replaced by a 3 × 3 matrix: the
//! translational articulated inertia of the composite-rigid-body and articulated-body
//! algorithms (Featherstone), here with the rotations already apart. Per node, with
//! `Δ` and `c` the deficit of mass and the force carried from the nodes outboard
//! (both zero at a tip):
//!
//! ```text
//! G'_kk = G_kk − P_kᵀ Δ P_k      w_k = G_xk − Δ P_k      f'_k = b_k − P_kᵀ c
//! Δ ← Δ + w_k G'_kk⁻¹ w_kᵀ       c ← c + w_k G'_kk⁻¹ f'_k
//! ```
//!
//! and at the base body (translations and torso 1, attached through `C = [I | P]`, P
//! the block of torso 1's rates for the branch's first joint) `G_root ← G_root − Cᵀ Δ C`,
//! `b_root ← b_root − Cᵀ c` per branch (the torso chain at joint 1 with `P_1`; the head
//! through the neck at N-T with `C_h`, the neck node's block being `R = A_1ᵀ`). Then the
//! accelerations outward: `a = C q̈_root`, `q̈_k = G'_kk⁻¹ f'_k − (w_k G'_kk⁻¹)ᵀ a`,
//! `a ← a + P_k q̈_k`.
//!
//! The pivots are those of every node's 3 × 3 LDLᵀ and of the base body's 6 × 6: Schur
//! complements of a symmetric matrix, so G is positive definite exactly when all of
//! them are positive, as for the sparse solve. Valid for the full G only: a run with
//! prescribed coordinates (whose rows and columns the runtime replaces) uses the sparse
//! solve.

use codegen::{Context, ExprId, Function, Input, Output};

use crate::layout::Layout;
use crate::sparse_solve::{factor, packed, substitute};
use crate::vec3::{M3 as M, V3 as V};

/// A symbolic structured solve for one torso count.
pub struct StructuredSolve {
    /// The context its expressions live in.
    pub cx: Context,
    /// `order[k]` = the coordinate of pivot k.
    pub order: Vec<usize>,
    /// The function `solve_structured(g, b, blocks, x, pivot)`.
    pub function: Function,
}

/// The symbols of G, b and the blocks, read by block.
struct Syms {
    nq: usize,
    g: Vec<ExprId>,
    b: Vec<ExprId>,
    blocks: Vec<ExprId>,
}

impl Syms {
    /// `G[rows, cols]` as a 3 × 3 block.
    fn g(&self, rows: [usize; 3], cols: [usize; 3]) -> M {
        rows.map(|r| cols.map(|c| self.g[packed(self.nq, r, c)]))
    }
    /// Block `k` of the inputs (stored column by column).
    fn block(&self, k: usize) -> M {
        [0, 1, 2].map(|r| [0, 1, 2].map(|c| self.blocks[9 * k + 3 * c + r]))
    }
    fn b(&self, coords: [usize; 3]) -> V {
        coords.map(|i| self.b[i])
    }
}

/// One eliminated node: its coordinates, `Y = w G'⁻¹`, `z = G'⁻¹ f'` and the block to
/// the next node outward (`None` at the tip).
struct Node {
    coords: [usize; 3],
    y: M,
    z: V,
    next: Option<M>,
}

fn mat_mul(cx: &mut Context, a: &M, b: &M) -> M {
    [0, 1, 2].map(|r| {
        [0, 1, 2].map(|c| {
            let row = a[r];
            let col = [b[0][c], b[1][c], b[2][c]];
            cx.dot_balanced(&row, &col)
        })
    })
}

/// `aᵀ b` where it is known to be symmetric: the upper triangle, mirrored.
fn mat_tmul_upper(cx: &mut Context, a: &M, b: &M) -> M {
    let mut out: M = [[cx.zero(); 3]; 3];
    for r in 0..3 {
        for c in r..3 {
            let col_a = [a[0][r], a[1][r], a[2][r]];
            let col_b = [b[0][c], b[1][c], b[2][c]];
            out[r][c] = cx.dot_balanced(&col_a, &col_b);
            out[c][r] = out[r][c];
        }
    }
    out
}

fn mat_sub(cx: &mut Context, a: &M, b: &M) -> M {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| cx.sub(a[r][c], b[r][c])))
}

/// `aᵀ v`.
fn tmul_vec(cx: &mut Context, a: &M, v: V) -> V {
    [0, 1, 2].map(|c| cx.dot_balanced(&[a[0][c], a[1][c], a[2][c]], &v))
}

fn mul_vec(cx: &mut Context, a: &M, v: V) -> V {
    [0, 1, 2].map(|r| cx.dot_balanced(&a[r], &v))
}

/// `G'⁻¹ v` from the factors of `factor` (unit lower L, 1/d): the sparse solve's
/// substitutions in the identity order.
fn ldl_solve(cx: &mut Context, l: &[Vec<ExprId>], inv: &[ExprId], v: &[ExprId]) -> Vec<ExprId> {
    let identity: Vec<usize> = (0..v.len()).collect();
    substitute(cx, l, inv, v, &identity)
}

/// What a branch hands its base body: the mass deficit `Δ` and force `c` at its
/// attachment point, its eliminated nodes (outward order) and their pivots.
struct Branch {
    delta: Option<M>,
    c: Option<V>,
    nodes: Vec<Node>,
    pivots: Vec<(usize, ExprId)>,
}

/// Eliminate a branch given outward as (coordinates, block to the next node).
fn eliminate(
    cx: &mut Context,
    s: &Syms,
    x: [usize; 3],
    chain: &[([usize; 3], Option<M>)],
) -> Branch {
    let mut delta: Option<M> = None;
    let mut c: Option<V> = None;
    let mut nodes = Vec::new();
    let mut pivots = Vec::new();
    for (coords, next) in chain.iter().rev() {
        let gkk = s.g(*coords, *coords);
        let gxk = s.g(x, *coords);
        let bk = s.b(*coords);
        let (g_red, w, f_red) = match (next, delta) {
            (Some(p), Some(d)) => {
                let u = mat_mul(cx, &d, p);
                // Symmetric: the upper triangle only, mirrored.
                let ptu = mat_tmul_upper(cx, p, &u);
                let g_red = mat_sub(cx, &gkk, &ptu);
                let w = mat_sub(cx, &gxk, &u);
                let ptc = tmul_vec(cx, p, c.expect("c with delta"));
                let f_red = [0, 1, 2].map(|i| cx.sub(bk[i], ptc[i]));
                (g_red, w, f_red)
            }
            _ => (gkk, gxk, bk),
        };
        // Symmetric by construction: read the upper triangle.
        let (l, d, inv) = factor(cx, 3, |i, j| g_red[i.min(j)][i.max(j)]);
        let y: M = [0, 1, 2].map(|r| {
            let row = ldl_solve(cx, &l, &inv, &w[r]);
            [row[0], row[1], row[2]]
        });
        let z = ldl_solve(cx, &l, &inv, &f_red);
        let z = [z[0], z[1], z[2]];
        // Δ += Y wᵀ (symmetric), c += w z.
        // Y wᵀ = w G'⁻¹ wᵀ is symmetric: the upper triangle, mirrored.
        let mut add: M = [[cx.zero(); 3]; 3];
        for r in 0..3 {
            for q in r..3 {
                add[r][q] = cx.dot_balanced(&y[r], &w[q]);
                add[q][r] = add[r][q];
            }
        }
        delta = Some(match delta {
            Some(old) => [0, 1, 2].map(|r| [0, 1, 2].map(|q| cx.add(old[r][q], add[r][q]))),
            None => add,
        });
        let wz = mul_vec(cx, &w, z);
        c = Some(match c {
            Some(old) => [0, 1, 2].map(|i| cx.add(old[i], wz[i])),
            None => wz,
        });
        pivots.extend(coords.iter().copied().zip(d));
        nodes.push(Node {
            coords: *coords,
            y,
            z,
            next: *next,
        });
    }
    nodes.reverse();
    Branch {
        delta,
        c,
        nodes,
        pivots,
    }
}

/// The base body's share of a branch attached through `C = [I | p]` (3 × 6):
/// `G_root −= Cᵀ Δ C` (upper triangle, mirrored) and `b_root −= Cᵀ c`.
fn take_branch(
    cx: &mut Context,
    branch: &Branch,
    p: &M,
    (g_root, b_root): (&mut [Vec<ExprId>], &mut [ExprId]),
) {
    let (zero, one) = (cx.zero(), cx.one());
    let cm: [[ExprId; 6]; 3] = [0, 1, 2].map(|r| {
        let mut row = [zero; 6];
        row[r] = one;
        row[3..].copy_from_slice(&p[r]);
        row
    });
    let (Some(d), Some(c)) = (branch.delta, branch.c) else {
        return;
    };
    // Δ C (3 × 6), then Cᵀ (Δ C).
    let dc: Vec<[ExprId; 6]> = (0..3)
        .map(|r| {
            let mut row = [zero; 6];
            for (k, v) in row.iter_mut().enumerate() {
                let col = [cm[0][k], cm[1][k], cm[2][k]];
                *v = cx.dot_balanced(&d[r], &col);
            }
            row
        })
        .collect();
    for a in 0..6 {
        let col_c = [cm[0][a], cm[1][a], cm[2][a]];
        for b in a..6 {
            let col_dc = [dc[0][b], dc[1][b], dc[2][b]];
            let s = cx.dot_balanced(&col_c, &col_dc);
            g_root[a][b] = cx.sub(g_root[a][b], s);
            g_root[b][a] = g_root[a][b];
        }
        let s = cx.dot_balanced(&col_c, &c);
        b_root[a] = cx.sub(b_root[a], s);
    }
}

/// Build the structured solve for `n` torso elements.
pub fn structured_solve(n: usize) -> StructuredSolve {
    let lay = Layout::new(n);
    let nq = lay.nq();
    let mut cx = Context::new();
    let syms = Syms {
        nq,
        g: (0..nq * (nq + 1) / 2)
            .map(|k| cx.symbol(&format!("g_{k}")))
            .collect(),
        b: (0..nq).map(|i| cx.symbol(&format!("b_{i}"))).collect(),
        blocks: (0..9 * n + 9)
            .map(|k| cx.symbol(&format!("blocks_{k}")))
            .collect(),
    };
    let x = [0, 1, 2].map(|k| lay.translation(k));
    let torso = |j: usize| [0, 1, 2].map(|k| lay.torso_angle(j, k));
    // Torso chain 2..n (block P_j to the next element), attached at joint 1 by P_1.
    let chain: Vec<([usize; 3], Option<M>)> = (2..=n)
        .map(|j| (torso(j), (j < n).then(|| syms.block(j - 1))))
        .collect();
    let head = [0, 1, 2].map(|k| lay.head_angle(k));
    let neck = [0, 1, 2].map(|k| lay.neck(k));
    let head_chain = vec![(neck, Some(syms.block(n))), (head, None)];
    let branches = [
        (n >= 2).then(|| (eliminate(&mut cx, &syms, x, &chain), syms.block(0))),
        Some((eliminate(&mut cx, &syms, x, &head_chain), syms.block(n - 1))),
    ];
    // The base body: translations then torso 1.
    let root: Vec<usize> = x.iter().chain(&torso(1)).copied().collect();
    let zero = cx.zero();
    let mut g_root: Vec<Vec<ExprId>> = root
        .iter()
        .map(|&i| root.iter().map(|&j| syms.g[packed(nq, i, j)]).collect())
        .collect();
    let mut b_root: Vec<ExprId> = root.iter().map(|&i| syms.b[i]).collect();
    for (branch, p) in branches.iter().flatten() {
        take_branch(&mut cx, branch, p, (&mut g_root, &mut b_root));
    }
    let (l, d_root, inv) = factor(&mut cx, 6, |i, j| g_root[i][j]);
    let qdd_root = ldl_solve(&mut cx, &l, &inv, &b_root);
    let mut xs = vec![zero; nq];
    for (k, &i) in root.iter().enumerate() {
        xs[i] = qdd_root[k];
    }
    let mut order = Vec::with_capacity(nq);
    let mut pivots = Vec::with_capacity(nq);
    for (branch, p) in branches.iter().flatten() {
        outward(&mut cx, branch, p, &qdd_root, &mut xs);
        for &(coord, pivot) in &branch.pivots {
            order.push(coord);
            pivots.push(pivot);
        }
    }
    order.extend(&root);
    pivots.extend(d_root);
    let function = solve_function(&syms, &xs, &pivots);
    StructuredSolve {
        cx,
        order,
        function,
    }
}

/// The emitted function `solve_structured(g, b, blocks, x, pivot)`.
fn solve_function(syms: &Syms, xs: &[ExprId], pivots: &[ExprId]) -> Function {
    Function {
        name: "solve_structured".into(),
        doc: vec![
            "`x = G⁻¹ b` by the tree's structure (one 3 × 3 elimination per body from the tips in,"
                .into(),
            "then the base body's 6 × 6; linear in n), with `blocks` the partial-velocity blocks"
                .into(),
            "`dynamics_measures` writes. `pivot[k]` is the k-th pivot (of coordinate".into(),
            "`STRUCTURED_ORDER[k]`): G is positive definite exactly when every pivot is positive."
                .into(),
            "For the full G only (no coordinate prescribed).".into(),
        ],
        inputs: vec![
            Input {
                name: "g".into(),
                symbols: syms.g.clone(),
            },
            Input {
                name: "b".into(),
                symbols: syms.b.clone(),
            },
            Input {
                name: "blocks".into(),
                symbols: syms.blocks.clone(),
            },
        ],
        outputs: vec![Output::new("x", xs), Output::new("pivot", pivots)],
    }
}

/// A branch's accelerations, outward from the base body's: `a = C q̈_root`, then per
/// node `q̈_k = z_k − Y_kᵀ a` and `a += P_k q̈_k`, into `xs`.
fn outward(cx: &mut Context, branch: &Branch, p: &M, qdd_root: &[ExprId], xs: &mut [ExprId]) {
    let t1 = [qdd_root[3], qdd_root[4], qdd_root[5]];
    let pt = mul_vec(cx, p, t1);
    let mut a = [0, 1, 2].map(|r| cx.add(qdd_root[r], pt[r]));
    for node in &branch.nodes {
        let yta = tmul_vec(cx, &node.y, a);
        let qdd = [0, 1, 2].map(|i| cx.sub(node.z[i], yta[i]));
        for (k, &i) in node.coords.iter().enumerate() {
            xs[i] = qdd[k];
        }
        if let Some(next) = node.next {
            let pq = mul_vec(cx, &next, qdd);
            a = [0, 1, 2].map(|r| cx.add(a[r], pq[r]));
        }
    }
}
