//! The guarded calculus of the hand-written measures: `atan2`, `hypot` and the angle
//! between two vectors, each with its gradient by the chain rule, and the limits used
//! where a gradient does not exist.
//!
//! Every singular-point decision of the runtime's measures is made here, against one
//! threshold ([`SINGULAR_RADIUS2`]): the generated path falls back to the guarded one
//! when a generated radius is at or below it, and the guarded functions set a gradient
//! to zero (flagging the measure singular) when their own radius is. With the rates at
//! hand, [`directional_bend`] and [`directional_angle`] replace such a zero gradient by
//! its limit along the motion (docs/model.md §4).

/// Squared radius below which an `atan2` is treated as undefined (its gradient is
/// not formed). The vectors involved are of order 1 (direction cosines) or of the
/// neck length, so this is far below any physical deformation.
pub(super) const SINGULAR_RADIUS2: f64 = 1e-28;

/// A value and its gradient over a joint group's columns.
pub(super) struct Smooth<'a> {
    pub value: f64,
    pub grad: &'a [f64],
}

/// `atan2(y, x)` with its gradient in `out`; singular (zero gradient) at the origin.
pub(super) fn atan2_grad(y: &Smooth, x: &Smooth, out: &mut [f64]) -> (f64, bool) {
    let r2 = y.value * y.value + x.value * x.value;
    let value = y.value.atan2(x.value);
    if r2 <= SINGULAR_RADIUS2 {
        out.fill(0.0);
        return (value, true);
    }
    for ((o, dy), dx) in out.iter_mut().zip(y.grad).zip(x.grad) {
        *o = (x.value * dy - y.value * dx) / r2;
    }
    (value, false)
}

/// A bending angle `atan2(h, vertical)` from the horizontal magnitude `h` (with its
/// gradient) and the vertical component: singular, with a zero gradient, when `h`
/// vanishes (the joint is unbent and the direction of bending undefined).
fn bend_angle(h: &Smooth, vertical: &Smooth, out: &mut [f64]) -> (f64, bool) {
    let (value, singular) = atan2_grad(h, vertical, out);
    if h.value * h.value <= SINGULAR_RADIUS2 {
        out.fill(0.0);
        return (value, true);
    }
    (value, singular)
}

/// `sqrt(a² + b²)` of two smooth values, with its gradient (zero at the origin).
fn hypot_grad(a: &Smooth, b: &Smooth, out: &mut [f64]) -> f64 {
    let h = a.value.hypot(b.value);
    if h * h <= SINGULAR_RADIUS2 {
        out.fill(0.0);
        return h;
    }
    for ((o, da), db) in out.iter_mut().zip(a.grad).zip(b.grad) {
        *o = (a.value * da + b.value * db) / h;
    }
    h
}

/// The bending angle `atan2(|(x, y)|, vertical)` of a joint (docs/model.md §4), its
/// gradient in `out` (`h_grad`: scratch for the gradient of `|(x, y)|`). At `h = 0`
/// the gradient is zero, or with `rates` its limit along the motion.
pub(super) fn bending(
    (x, y): (&Smooth, &Smooth),
    vertical: &Smooth,
    rates: Option<&[f64]>,
    h_grad: &mut [f64],
    out: &mut [f64],
) -> (f64, bool) {
    let h = hypot_grad(x, y, h_grad);
    let h = Smooth {
        value: h,
        grad: h_grad,
    };
    let (value, singular) = bend_angle(&h, vertical, out);
    if let (true, Some(qd)) = (singular, rates) {
        directional_bend(x.grad, y.grad, vertical.value, qd, out);
    }
    (value, singular)
}

/// The angle between a fixed vector `a0` and a moving vector `a` (rows of `da`):
/// `atan2(|a0 × a|, a0 · a)`.
fn angle_between_grad(
    a0: [f64; 3],
    a: [f64; 3],
    da: [&[f64]; 3],
    (ds, dk): (&mut [f64], &mut [f64]),
    out: &mut [f64],
) -> (f64, bool) {
    let nq = out.len();
    let cr = cross(a0, a);
    let s = norm(cr);
    let k = dot(a0, a);
    let value = s.atan2(k);
    if s * s <= SINGULAR_RADIUS2 || s * s + k * k <= SINGULAR_RADIUS2 {
        out.fill(0.0);
        return (value, true);
    }
    // ds = (a0×a)·(a0×da)/s, dk = a0·da.
    for c in 0..nq {
        let d = [da[0][c], da[1][c], da[2][c]];
        ds[c] = dot(cr, cross(a0, d)) / s;
        dk[c] = dot(a0, d);
    }
    let r2 = s * s + k * k;
    for c in 0..nq {
        out[c] = (k * ds[c] - s * dk[c]) / r2;
    }
    (value, false)
}

/// An elastic angle S: the angle between the reference `a0` and `a` (rows `da`), its
/// gradient in `out` (`scratch`: two rows). Where they are parallel the gradient is
/// zero, or with `rates` its limit along the motion.
pub(super) fn elastic_angle(
    (a0, a): ([f64; 3], [f64; 3]),
    da: [&[f64]; 3],
    rates: Option<&[f64]>,
    scratch: (&mut [f64], &mut [f64]),
    out: &mut [f64],
) -> (f64, bool) {
    let (value, singular) = angle_between_grad(a0, a, da, scratch, out);
    if let (true, Some(qd)) = (singular, rates) {
        directional_angle(a, da, qd, out);
    }
    (value, singular)
}

fn row_dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The limit, along `qdot`, of the gradient of a bending angle `atan2(|h|, v)` at
/// `h = 0` (`v > 0`): `R ≈ |h|/v`, so `Ṙ = |ḣ|/v` and the gradient is
/// `(ḣ/|ḣ|)·∂h/∂q / v`. Left as it is (zero) without motion out of the point.
fn directional_bend(hx: &[f64], hy: &[f64], vertical: f64, qdot: &[f64], out: &mut [f64]) {
    let (a, b) = (row_dot(hx, qdot), row_dot(hy, qdot));
    let r = a.hypot(b);
    if r > 0.0 && vertical > 0.0 {
        for c in 0..out.len() {
            out[c] = (a * hx[c] + b * hy[c]) / (r * vertical);
        }
    }
}

/// The limit, along `qdot`, of the gradient of the angle between a fixed vector and
/// `a(q)` where they are parallel: `Ṡ = |ȧ_⊥|/|a|`, gradient `(ȧ_⊥/|ȧ_⊥|)·∂a/∂q / |a|`.
fn directional_angle(a: [f64; 3], rows: [&[f64]; 3], qdot: &[f64], out: &mut [f64]) {
    let an = norm(a);
    if an == 0.0 {
        return;
    }
    let ah = [a[0] / an, a[1] / an, a[2] / an];
    let ad = [
        row_dot(rows[0], qdot),
        row_dot(rows[1], qdot),
        row_dot(rows[2], qdot),
    ];
    let along = dot(ad, ah);
    let perp = [
        ad[0] - along * ah[0],
        ad[1] - along * ah[1],
        ad[2] - along * ah[2],
    ];
    let r = norm(perp);
    if r > 0.0 {
        for c in 0..out.len() {
            out[c] =
                (perp[0] * rows[0][c] + perp[1] * rows[1][c] + perp[2] * rows[2][c]) / (r * an);
        }
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(super) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Wrap an angle difference into (-π, π].
pub fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a - t * (a / t).round();
    if w <= -std::f64::consts::PI { w + t } else { w }
}
