//! Three-vectors and 3×3 matrices of expressions, and the few operations the
//! mechanics needs, written once so the model reads like the equations.

use codegen::{Context, ExprId};

/// A column vector of three expressions.
pub type V3 = [ExprId; 3];

/// A 3×3 matrix of expressions, row-major.
pub type M3 = [[ExprId; 3]; 3];

/// The vector of three symbols or constants given as values.
pub fn constant(cx: &mut Context, v: [f64; 3]) -> V3 {
    v.map(|x| cx.constant(x))
}

/// `a + b`.
pub fn add(cx: &mut Context, a: V3, b: V3) -> V3 {
    [cx.add(a[0], b[0]), cx.add(a[1], b[1]), cx.add(a[2], b[2])]
}

/// `a - b`.
pub fn sub(cx: &mut Context, a: V3, b: V3) -> V3 {
    [cx.sub(a[0], b[0]), cx.sub(a[1], b[1]), cx.sub(a[2], b[2])]
}

/// `s a` for a scalar expression `s`.
pub fn scale(cx: &mut Context, s: ExprId, a: V3) -> V3 {
    [cx.mul(s, a[0]), cx.mul(s, a[1]), cx.mul(s, a[2])]
}

/// `-a`.
pub fn neg(cx: &mut Context, a: V3) -> V3 {
    [cx.neg(a[0]), cx.neg(a[1]), cx.neg(a[2])]
}

/// `a · b`.
pub fn dot(cx: &mut Context, a: V3, b: V3) -> ExprId {
    cx.dot(&a, &b)
}

/// `a × b`.
pub fn cross(cx: &mut Context, a: V3, b: V3) -> V3 {
    let c0 = {
        let p = cx.mul(a[1], b[2]);
        let q = cx.mul(a[2], b[1]);
        cx.sub(p, q)
    };
    let c1 = {
        let p = cx.mul(a[2], b[0]);
        let q = cx.mul(a[0], b[2]);
        cx.sub(p, q)
    };
    let c2 = {
        let p = cx.mul(a[0], b[1]);
        let q = cx.mul(a[1], b[0]);
        cx.sub(p, q)
    };
    [c0, c1, c2]
}

/// `M v`.
pub fn mul(cx: &mut Context, m: &M3, v: V3) -> V3 {
    [dot(cx, m[0], v), dot(cx, m[1], v), dot(cx, m[2], v)]
}

/// `Mᵀ v`: the sum of the rows of `M` weighted by the components of `v`.
pub fn mul_transpose(cx: &mut Context, m: &M3, v: V3) -> V3 {
    let mut out = [cx.zero(); 3];
    for (r, &vr) in m.iter().zip(&v) {
        for (o, &mri) in out.iter_mut().zip(r) {
            let p = cx.mul(vr, mri);
            *o = cx.add(*o, p);
        }
    }
    out
}

/// `a bᵀ`-free form of `[λ]ₓᵀ[λ]ₓ = |λ|² 1 - λ λᵀ` scaled by `m`: the inertia of a
/// point mass `m` at `λ` about the origin.
pub fn point_inertia(cx: &mut Context, m: ExprId, l: V3) -> M3 {
    let sq = l.map(|x| cx.square(x));
    let zero = cx.zero();
    let mut out = [[zero; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let v = if i == j {
                let (a, b) = (sq[(i + 1) % 3], sq[(i + 2) % 3]);
                cx.add(a, b)
            } else {
                let p = cx.mul(l[i], l[j]);
                cx.neg(p)
            };
            out[i][j] = cx.mul(m, v);
        }
    }
    out
}

/// `a + b` for matrices.
pub fn add_m(cx: &mut Context, a: &M3, b: &M3) -> M3 {
    let mut out = *a;
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = cx.add(a[i][j], b[i][j]);
        }
    }
    out
}
