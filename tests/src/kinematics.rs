//! Hand-written kinematics of docs/model.md §2–3, generic over a num-dual scalar.
//!
//! Frames: inertial X forward, Y right, Z down. Each body's rows of `A` are its
//! unit vectors i (front), j (right), k (down) in inertial components, so
//! `e_body = A e_inertial` and `A^T` maps body components to inertial ones.
//! Every Euler triple is inertial (not relative) and applied in the 3-2-1 order:
//! yaw `psi` about k, then pitch `theta` about the new j, then roll `phi` about
//! the new i, i.e. `A = R1(phi) R2(theta) R3(psi)` with frame-rotation matrices.
//!
//! Coordinates (docs/model.md §2), N = 3n + 9:
//! `0..3` = x1, y1, z1 (inertial CG of torso 1); `3i..3i+3` = psi_i, theta_i,
//! phi_i for torso element i = 1..n; `3n+3..3n+6` = psi_h, theta_h, phi_h;
//! `3n+6..3n+9` = x, y, z, the neck-head joint N-H relative to the neck-torso
//! joint N-T in torso-1 axes.
//!
//! Reference orientations (docs/model.md §3, *beyond the seed*): each body's Euler
//! angles are measured from its constant `A0` (`Occupant::anchors`), so its rotation
//! matrix is `A = A_euler(psi, theta, phi) · A0`. Its body-axis angular velocity is
//! still 4.3.6 (A0 is constant, so `Ȧ Aᵀ = Ȧ_e A_eᵀ`); positions, and through them
//! every velocity and derivative, see A0 through `A`.
//!
//! The only hand-written mechanics are positions, rotations and the body angular
//! velocity (4.3.6). CG velocities are the directional derivative of the CG
//! positions along `qdot` (a `Dual<S>` evaluation), never a hand chain rule.

use crate::occupant::Occupant;
use num_dual::{Dual, DualNum};

/// Scalar usable by the reference model: any `Copy` num-dual number over f64
/// (f64 itself, `Dual64`, `HyperDual64`, nested duals …).
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// 3-vector as a plain array (components in whatever frame the caller states).
pub type V3<S> = [S; 3];
/// 3×3 matrix, row-major: `m[row][col]`.
pub type M3<S> = [[S; 3]; 3];

/// A body of the model: a torso element (1-based, 1..=n) or the head.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Seg {
    /// Torso element `i`, 1-based (1 = uppermost).
    Torso(usize),
    /// The head.
    Head,
}

/// Number of generalized coordinates, N = 3n + 9.
pub fn n_coords(n: usize) -> usize {
    3 * n + 9
}

/// Index of x1 (then y1, z1).
pub const POS_INDEX: usize = 0;

/// Index of the yaw psi of a body (pitch and roll follow at +1, +2).
pub fn euler_index(n: usize, seg: Seg) -> usize {
    match seg {
        Seg::Torso(i) => {
            assert!((1..=n).contains(&i), "torso element {i} out of 1..={n}");
            3 * i
        }
        Seg::Head => 3 * n + 3,
    }
}

/// Index of the neck coordinate x (then y, z).
pub fn neck_index(n: usize) -> usize {
    3 * n + 6
}

/// Human-readable name of coordinate `idx` (e.g. "theta_2", "psi_h", "z").
pub fn coord_name(n: usize, idx: usize) -> String {
    let e = ["psi", "theta", "phi"];
    match idx {
        0 => "x1".into(),
        1 => "y1".into(),
        2 => "z1".into(),
        _ if idx < 3 * n + 3 => format!("{}_{}", e[idx % 3], idx / 3),
        _ if idx < 3 * n + 6 => format!("{}_h", e[idx % 3]),
        _ if idx < 3 * n + 9 => ["x", "y", "z"][idx - 3 * n - 6].into(),
        _ => panic!("coordinate {idx} out of range for n = {n}"),
    }
}

/// `S` constant from an f64.
#[inline]
pub fn k<S: Scalar>(x: f64) -> S {
    S::from(x)
}

/// Rotation matrix A(psi, theta, phi) of docs/model.md §3 (rows = body unit vectors
/// in inertial components, 3-2-1 inertial Euler angles).
pub fn rotation<S: Scalar>(psi: S, theta: S, phi: S) -> M3<S> {
    let (sps, cps) = psi.sin_cos();
    let (sth, cth) = theta.sin_cos();
    let (sph, cph) = phi.sin_cos();
    [
        [cth * cps, cth * sps, -sth],
        [
            sph * sth * cps - cph * sps,
            sph * sth * sps + cph * cps,
            sph * cth,
        ],
        [
            cph * sth * cps + sph * sps,
            cph * sth * sps - sph * cps,
            cph * cth,
        ],
    ]
}

/// Body-axis angular velocity (alpha, beta, gamma) about (i, j, k), 4.3.6:
/// `alpha = phidot - psidot sθ`, `beta = thetadot cφ + psidot cθ sφ`,
/// `gamma = -thetadot sφ + psidot cθ cφ`. `angles` = (psi, theta, phi).
pub fn body_rates<S: Scalar>(angles: V3<S>, rates: V3<S>) -> V3<S> {
    let [_, theta, phi] = angles;
    let [psid, thd, phid] = rates;
    let (sth, cth) = theta.sin_cos();
    let (sph, cph) = phi.sin_cos();
    [
        phid - psid * sth,
        thd * cph + psid * cth * sph,
        -thd * sph + psid * cth * cph,
    ]
}

/// Euler triple of a body from q.
pub fn euler<S: Scalar>(n: usize, q: &[S], seg: Seg) -> V3<S> {
    let e = euler_index(n, seg);
    [q[e], q[e + 1], q[e + 2]]
}

/// Rotation matrices `A = A_euler · A0` of torso 1..n then head (length n + 1), with
/// each body's reference orientation `A0` from `occ.anchors`.
pub fn rotations<S: Scalar>(occ: &Occupant, q: &[S]) -> Vec<M3<S>> {
    let n = occ.n;
    assert_eq!(q.len(), n_coords(n), "q has wrong length");
    assert_eq!(
        occ.anchors.len(),
        n + 1,
        "one reference orientation per body"
    );
    (1..=n)
        .map(Seg::Torso)
        .chain(std::iter::once(Seg::Head))
        .zip(&occ.anchors)
        .map(|(s, a0)| {
            let [a, b, c] = euler(n, q, s);
            mat_mul(&rotation(a, b, c), &a0.map(|row| row.map(k)))
        })
        .collect()
}

/// Body angular velocities (body components) of torso 1..n then head.
pub fn angular_velocities<S: Scalar>(occ: &Occupant, q: &[S], qdot: &[S]) -> Vec<V3<S>> {
    let n = occ.n;
    (1..=n)
        .map(Seg::Torso)
        .chain(std::iter::once(Seg::Head))
        .map(|s| body_rates(euler(n, q, s), euler(n, qdot, s)))
        .collect()
}

/// Positions (inertial) produced by the constraint loops.
#[derive(Clone, Debug)]
pub struct Positions<S> {
    /// CG positions of torso 1..n then the head (length n + 1).
    pub cg: Vec<V3<S>>,
    /// Neck-torso joint N-T.
    pub r_nt: V3<S>,
    /// Neck-head joint N-H.
    pub r_nh: V3<S>,
    /// Torso joints 1..n-1 (joint i between elements i and i+1).
    pub joints: Vec<V3<S>>,
}

/// Constraint loops of docs/model.md §3 (Figure 8, 4.5.4):
/// `r_1 = (x1, y1, z1)`;
/// `r_{i+1} = r_i + A_i^T (-t_i, 0, l_i/2) - A_{i+1}^T (-t_i, 0, -l_{i+1}/2)`;
/// `r_NT = r_1 + A_1^T (-t_0, 0, -l_1/2)`; `r_NH = r_NT + A_1^T (x, y, z)`;
/// `r_h = r_NH + A_h^T (d, 0, -r)`.
pub fn positions<S: Scalar>(occ: &Occupant, q: &[S]) -> Positions<S> {
    occ.validate();
    let n = occ.n;
    let a = rotations(occ, q);
    let z = k::<S>(0.0);
    let mut cg = Vec::with_capacity(n + 1);
    let mut joints = Vec::with_capacity(n.saturating_sub(1));
    cg.push([q[0], q[1], q[2]]);
    for e in 0..n - 1 {
        // 0-based element e is element e+1; the joint below it is joint e+1.
        let tj = occ.t[e + 1];
        let lower_of_e = [k(-tj), z, k(occ.l[e] / 2.0)];
        let upper_of_next = [k(-tj), z, k(-occ.l[e + 1] / 2.0)];
        let joint = add(cg[e], mat_t_vec(&a[e], lower_of_e));
        let next = sub(joint, mat_t_vec(&a[e + 1], upper_of_next));
        joints.push(joint);
        cg.push(next);
    }
    let r_nt = add(
        cg[0],
        mat_t_vec(&a[0], [k(-occ.t[0]), z, k(-occ.l[0] / 2.0)]),
    );
    let nk = neck_index(n);
    let r_nh = add(r_nt, mat_t_vec(&a[0], [q[nk], q[nk + 1], q[nk + 2]]));
    let r_h = add(r_nh, mat_t_vec(&a[n], [k(occ.d), z, k(-occ.r)]));
    cg.push(r_h);
    Positions {
        cg,
        r_nt,
        r_nh,
        joints,
    }
}

/// CG positions of torso 1..n then head.
pub fn cg_positions<S: Scalar>(occ: &Occupant, q: &[S]) -> Vec<V3<S>> {
    positions(occ, q).cg
}

/// CG velocities of torso 1..n then head: the directional derivative of the CG
/// positions along `qdot`, `d/de r(q + e qdot)` at e = 0, by a `Dual<S>` pass.
pub fn cg_velocities<S: Scalar>(occ: &Occupant, q: &[S], qdot: &[S]) -> Vec<V3<S>> {
    assert_eq!(q.len(), qdot.len(), "q and qdot lengths differ");
    let qd: Vec<Dual<S>> = q.iter().zip(qdot).map(|(&a, &b)| Dual::new(a, b)).collect();
    cg_positions(occ, &qd)
        .into_iter()
        .map(|r| r.map(|c| c.eps))
        .collect()
}

// ---- small linear algebra on arrays -------------------------------------------------

/// a + b.
pub fn add<S: Scalar>(a: V3<S>, b: V3<S>) -> V3<S> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// a - b.
pub fn sub<S: Scalar>(a: V3<S>, b: V3<S>) -> V3<S> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// s a.
pub fn scale<S: Scalar>(s: S, a: V3<S>) -> V3<S> {
    [s * a[0], s * a[1], s * a[2]]
}

/// a · b.
pub fn dot<S: Scalar>(a: V3<S>, b: V3<S>) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a × b.
pub fn cross<S: Scalar>(a: V3<S>, b: V3<S>) -> V3<S> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// M v.
pub fn mat_vec<S: Scalar>(m: &M3<S>, v: V3<S>) -> V3<S> {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// M^T v.
pub fn mat_t_vec<S: Scalar>(m: &M3<S>, v: V3<S>) -> V3<S> {
    let c = |j: usize| m[0][j] * v[0] + m[1][j] * v[1] + m[2][j] * v[2];
    [c(0), c(1), c(2)]
}

/// A B.
pub fn mat_mul<S: Scalar>(a: &M3<S>, b: &M3<S>) -> M3<S> {
    let mut out = [[k::<S>(0.0); 3]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            *x = a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c];
        }
    }
    out
}

/// A B^T (e.g. `C = A_{i+1} A_i^T`).
pub fn mat_mul_t<S: Scalar>(a: &M3<S>, b: &M3<S>) -> M3<S> {
    let mut out = [[k::<S>(0.0); 3]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            *x = dot(a[r], b[c]);
        }
    }
    out
}

/// Four-quadrant arctangent `atan2(y, x)` with derivatives that stay finite
/// whenever (x, y) ≠ 0 (num-dual's own `atan2` differentiates `atan(y/x)` and
/// so breaks at x = 0). Value from the real parts; at (0, 0) returns 0 with zero
/// derivative (the angle is undefined there).
pub fn atan2<S: Scalar>(y: S, x: S) -> S {
    let (yr, xr) = (y.re(), x.re());
    if yr == 0.0 && xr == 0.0 {
        return k(0.0);
    }
    let pi = std::f64::consts::PI;
    if xr.abs() >= yr.abs() {
        let base = (y / x).atan();
        if xr < 0.0 {
            base + if yr >= 0.0 { pi } else { -pi }
        } else {
            base
        }
    } else {
        -(x / y).atan() + if yr > 0.0 { pi / 2.0 } else { -pi / 2.0 }
    }
}

/// sqrt(a² + b²) (+ c²), with zero derivative when the value is exactly zero
/// (the norm is not differentiable there).
pub fn norm<S: Scalar>(v: &[S]) -> S {
    let s: S = v.iter().fold(k(0.0), |acc, &x| acc + x * x);
    if s.re() == 0.0 { k(0.0) } else { s.sqrt() }
}

/// Angle between two 3-vectors, `atan2(|a × b|, a · b)` in [0, π]; accurate near
/// 0 and π (unlike `acos` of the normalized dot product). Zero derivative at an
/// exactly zero angle (a cone point: no gradient exists there).
pub fn angle_between<S: Scalar>(a: V3<S>, b: V3<S>) -> S {
    let c = cross(a, b);
    atan2(norm(&c), dot(a, b))
}
