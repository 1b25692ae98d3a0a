//! The deformation measures of docs/model.md §4 as generated code: the angles the runtime's
//! `measures` module forms from the joint vectors (every one an `atan2` of smooth
//! quantities), with their gradients on each joint's own columns, derived by the
//! chain rule through the kernel's joint-vector Jacobians.
//!
//! The runtime keeps its hand-written measures as the path for singular points: with
//! every measure this function also writes the squared radius of its `atan2` (or of
//! the norm it divides by). Where one is below the runtime's threshold — an unbent
//! joint, S = 0 — the gradient formula divides by zero, and the runtime uses its
//! guarded code (zero gradient or the directional limit) instead. Away from them the
//! two agree to round-off (a test checks it).
//!
//! Order and names follow the layout's measure table (`Layout::measure_sites`): per torso joint i
//! `R_i, Theta_i, psi_{i+1}_rel, psi_{i+1}_el, S_i`; then `neck_l, neck_R, neck_Theta,
//! neck_Rp, neck_Thetap, psi_h_rel, psi_h_el, neck_S, neck_Sp`. An elastic twist
//! (`_el`) is written as its relative twist: the runtime subtracts the reference twist
//! and wraps the difference into (−π, π], which has the same gradient.
//!
//! The twist (torso joints and H-T) is `atan2(C12 - w C21, C11 + w C22)` with the
//! parameter w = `twist_swing` (docs/model.md §4): w = 1 is the twist of the swing–twist
//! decomposition about k, continuous up to 180° of bending; w = 0 the seed's relative
//! 3-2-1 yaw `atan2(C12, C11)`, which jumps by 180° where the bending passes 90°.
//! Derivation: the relative rotation of the lower body in the upper body's axes is
//! `R = Cᵀ` (its columns are the lower body's unit vectors), with quaternion
//! (q_w, q_x, q_y, q_z). From the quaternion form of R, `R21 - R12 = 4 q_w q_z` and
//! `R11 + R22 = 2(1 - q_x² - q_y²) - 4 q_z² = 2(q_w² - q_z²)`, so
//! `atan2(C12 - C21, C11 + C22) = atan2(2 q_w q_z, q_w² - q_z²) = 2 atan2(q_z, q_w)`,
//! the angle of the twist factor `(q_w, 0, 0, q_z)/√(q_w² + q_z²)` of `R = swing · twist`.
//! Its radius `(C12 - C21)² + (C11 + C22)² = 4 (q_w² + q_z²)² = 4 cos⁴(R_bend/2)` vanishes
//! only at 180° of bending. At zero bending `C = R3(ψ)` (C12 = -C21 = sin ψ,
//! C11 = C22 = cos ψ) and every w gives ψ.

use std::collections::HashMap;

use codegen::{Context, ExprId};

use crate::kinematics::Kinematics;
use crate::measures::JointVector;
use crate::vec3::{self, V3};

/// The generated measures of one model.
pub struct MeasureExprs {
    /// The elastic-reference inputs: `c(0)` of each torso joint, then `n(0)`, `u(0)`.
    pub reference: Vec<ExprId>,
    /// Measure names (`Layout::measure_sites`).
    pub names: Vec<String>,
    /// Measure values, in the runtime's order.
    pub values: Vec<ExprId>,
    /// Gradients, measure by measure, each on its joint's columns in their order.
    pub gradients: Vec<ExprId>,
    /// Squared radius per measure: its gradient exists where this is positive.
    pub radii: Vec<ExprId>,
}

/// One measure over local symbols `s` (the joint's vector values) and the neck
/// coordinates: its value and singularity radius.
struct Local {
    value: ExprId,
    radius: ExprId,
}

fn sq(cx: &mut Context, a: &[ExprId]) -> ExprId {
    let t: Vec<ExprId> = a.iter().map(|&x| cx.square(x)).collect();
    cx.sum(t)
}

/// `atan2(y, x)` with radius `x² + y²`.
fn angle(cx: &mut Context, y: ExprId, x: ExprId) -> Local {
    Local {
        value: cx.atan2(y, x),
        radius: sq(cx, &[x, y]),
    }
}

/// A bending angle `atan2(|(a, b)|, vertical)`, singular where `a² + b²` vanishes.
fn bend(cx: &mut Context, a: ExprId, b: ExprId, vertical: ExprId) -> Local {
    let h2 = sq(cx, &[a, b]);
    let h = cx.sqrt(h2);
    Local {
        value: cx.atan2(h, vertical),
        radius: h2,
    }
}

/// The angle between a fixed `a0` and `a`: `atan2(|a0 × a|, a0 · a)`, singular where
/// they are parallel.
fn between(cx: &mut Context, a0: V3, a: V3) -> Local {
    let c = vec3::cross(cx, a0, a);
    let s2 = sq(cx, &c);
    let s = cx.sqrt(s2);
    let k = vec3::dot(cx, a0, a);
    Local {
        value: cx.atan2(s, k),
        radius: s2,
    }
}

/// The twist `atan2(y - w y', x + w x')` of the blend w = `twist_swing`, with radius
/// `(y - w y')² + (x + w x')²` (`(y, x, y', x') = (C12, C11, C21, C22)`).
fn twist(
    cx: &mut Context,
    w: ExprId,
    (y, x): (ExprId, ExprId),
    (y2, x2): (ExprId, ExprId),
) -> Local {
    let wy = cx.mul(w, y2);
    let wx = cx.mul(w, x2);
    let yy = cx.sub(y, wy);
    let xx = cx.add(x, wx);
    angle(cx, yy, xx)
}

/// The measures of torso joint `i` (`[C11, C12, C21, C13, C23, C33, C22]` in `s`) over
/// its local symbols, and the reference symbols `c(0)`.
fn torso_locals(
    cx: &mut Context,
    k: &Kinematics,
    i: usize,
    s: &[ExprId],
) -> (Vec<Local>, Vec<ExprId>) {
    let (t_i, l_i) = (k.p.t[i], k.p.l[i - 1]);
    let c0: [ExprId; 3] = [0, 1, 2].map(|a| cx.symbol(&format!("c0_{i}_{a}")));
    let mut locals = vec![bend(cx, s[3], s[4], s[5])];
    let half_l = cx.scale(0.5, l_i);
    let one = cx.one();
    let c11m1 = cx.sub(s[0], one);
    let a = cx.mul(t_i, c11m1);
    let b = cx.mul(half_l, s[3]);
    let rho1 = cx.sub(a, b);
    let a = cx.mul(t_i, s[2]);
    let b = cx.mul(half_l, s[4]);
    let rho2 = cx.sub(a, b);
    locals.push(angle(cx, rho2, rho1));
    // The twist, then the elastic twist (the runtime subtracts and wraps).
    let w = k.p.twist_swing;
    locals.push(twist(cx, w, (s[1], s[0]), (s[2], s[6])));
    locals.push(twist(cx, w, (s[1], s[0]), (s[2], s[6])));
    locals.push(between(cx, c0, [s[3], s[4], s[5]]));
    (locals, c0.to_vec())
}

/// The neck's measures (`[u1, u2, u3, D11, D12, D13, D23, D33, D21, D22]` in `s`; n is
/// coordinates), and the reference symbols `n(0)`, `u(0)`.
fn neck_locals(cx: &mut Context, k: &Kinematics, s: &[ExprId]) -> (Vec<Local>, Vec<ExprId>) {
    let lay = k.layout;
    let n = [0, 1, 2].map(|a| k.q[lay.neck(a)]);
    let n0: [ExprId; 3] = [0, 1, 2].map(|a| cx.symbol(&format!("n0_{a}")));
    let u0: [ExprId; 3] = [0, 1, 2].map(|a| cx.symbol(&format!("u0_{a}")));
    let l2 = sq(cx, &n);
    let mut locals = vec![Local {
        value: cx.sqrt(l2),
        radius: l2,
    }];
    let mz = cx.neg(n[2]);
    locals.push(bend(cx, n[0], n[1], mz));
    locals.push(angle(cx, n[1], n[0]));
    let mu3 = cx.neg(s[2]);
    locals.push(bend(cx, s[0], s[1], mu3));
    let (mu1, mu2) = (cx.neg(s[0]), cx.neg(s[1]));
    locals.push(angle(cx, mu2, mu1));
    let w = k.p.twist_swing;
    locals.push(twist(cx, w, (s[4], s[3]), (s[8], s[9])));
    locals.push(twist(cx, w, (s[4], s[3]), (s[8], s[9])));
    locals.push(between(cx, n0, n));
    locals.push(between(cx, u0, [s[0], s[1], s[2]]));
    (locals, [n0, u0].concat())
}

/// Value, radius and gradient of each local measure of joint `j`: partials over the
/// local symbols `s`, substituted by the joint's values, chained through its
/// Jacobian (`Σ_r ∂F/∂s_r · J[r][c] + ∂F/∂q_c` for the neck's own coordinates).
fn assemble(
    cx: &mut Context,
    k: &Kinematics,
    j: &JointVector,
    s: &[ExprId],
    locals: &[Local],
    out: &mut MeasureExprs,
) {
    let map: HashMap<ExprId, ExprId> = s.iter().copied().zip(j.values.iter().copied()).collect();
    for m in locals {
        let partials: Vec<ExprId> = s.iter().map(|&x| cx.diff(m.value, x)).collect();
        let direct: Vec<ExprId> = j
            .columns
            .iter()
            .map(|&c| cx.diff(m.value, k.q[c]))
            .collect();
        let mut roots = vec![m.value, m.radius];
        roots.extend(&partials);
        roots.extend(&direct);
        let sub = cx.substitute(&roots, &map);
        let (value, radius) = (sub[0], sub[1]);
        let partials = &sub[2..2 + s.len()];
        let direct = &sub[2 + s.len()..];
        out.values.push(value);
        out.radii.push(radius);
        for (ci, _) in j.columns.iter().enumerate() {
            let col: Vec<ExprId> = j.jacobian.iter().map(|row| row[ci]).collect();
            let chain = cx.dot(partials, &col);
            let g = cx.add(chain, direct[ci]);
            out.gradients.push(g);
        }
    }
}

/// Build every measure from the hoisted joint vectors `joints` of `k`.
pub fn measure_exprs(cx: &mut Context, k: &Kinematics, joints: &[JointVector]) -> MeasureExprs {
    let mut out = MeasureExprs {
        reference: Vec::new(),
        names: Vec::new(),
        values: Vec::new(),
        gradients: Vec::new(),
        radii: Vec::new(),
    };
    for (gi, j) in joints.iter().enumerate() {
        // Local symbols for the group's values; measures are built over them.
        let s: Vec<ExprId> = (0..j.values.len())
            .map(|r| cx.symbol(&format!("jv_{gi}_{r}")))
            .collect();
        let (locals, reference) = if j.joint != "neck" {
            torso_locals(cx, k, gi + 1, &s)
        } else {
            neck_locals(cx, k, &s)
        };
        out.reference.extend(reference);
        assemble(cx, k, j, &s, &locals, &mut out);
    }
    // Named by the layout's one measure table, which lists them in this order (one
    // entry per measure, checked where the table is emitted).
    out.names = k
        .layout
        .measure_sites()
        .into_iter()
        .map(|m| m.name)
        .collect();
    out
}
