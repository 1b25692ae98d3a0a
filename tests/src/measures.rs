//! Deformation measures of docs/model.md §4 with their gradients d/dq (num-dual).
//!
//! Torso joint i (1 ≤ i ≤ n-1) joins element i (above) to i+1 (below); with
//! `C = A_{i+1} A_i^T` (components of element-i axes in element-(i+1) axes):
//! - `R_i = acos(C_33)`, evaluated as `atan2(|(c_1, c_2)|, c_3)` with
//!   `c = C e_3` (same value and gradient for unit c, accurate near 0);
//! - `Theta_i = atan2(rho_2, rho_1)`, rho = CG(i) − CG(i+1) in axes of i+1,
//!   whose horizontal part is `t_i [(C e_1) − e_1]_{1,2} − (l_i/2)(C e_3)_{1,2}`
//!   (4.6.2; 0 = bending forward, +90° = to the right);
//! - twist `psi_{i+1}_rel = atan2(B_12 − w B_21, B_11 + w B_22)`, `B = A_{i+1} A_i^T`,
//!   with w = `Occupant::twist_swing` (docs/model.md §4): w = 1 the twist of the
//!   swing–twist decomposition about k, `2 atan2(q_z, q_w)` for the quaternion of the
//!   relative rotation `B^T`; w = 0 the seed's relative yaw `atan2(B_12, B_11)`
//!   (4.6.45); elastic twist `psi_{i+1}_el = psi_rel(q) − psi_rel(q0)`;
//! - elastic bending `S_i = angle(c(q0), c(q))`.
//!
//! Neck, `(x, y, z)` the N-H position relative to N-T in torso-1 axes,
//! `l = |(x,y,z)|`, `lhat = (x,y,z)/l`, `w = -(A_h A_1^T) lhat` (head axes):
//! `neck_l = l`, `neck_R = acos(-z/l)`, `neck_Theta = atan2(y, x)`,
//! `neck_Rp = acos(w_3)`, `neck_Thetap = atan2(w_2, w_1)`,
//! `psi_h_rel` the same twist of `B = A_h A_1^T`, `psi_h_el` its change
//! from q0, `neck_S = angle(lhat(q0), lhat(q))`, `neck_Sp = angle(w(q0), w(q))`.
//! All `acos` are evaluated in the equivalent `atan2` form.
//!
//! Singular points (a measure that is a cone point, e.g. R = 0, S = 0, or an
//! undefined heading with zero horizontal part) return the value with a ZERO
//! gradient; they do not occur at random states. Angles are in radians.

use crate::kinematics::{
    M3, Scalar, V3, angle_between, atan2, k, mat_mul_t, mat_vec, n_coords, neck_index, norm,
    rotations, scale,
};
use crate::occupant::Occupant;
use nalgebra::{DMatrix, DVector, RowDVector};
use num_dual::Dual64;

/// The vectors the generated kernels emit, as functions of q.
#[derive(Clone, Debug)]
pub struct JointVectors<S> {
    /// `c_i = C e_3` for torso joints 1..n-1 (axes of element i+1).
    pub c: Vec<V3<S>>,
    /// Horizontal part (rho_1, rho_2) of rho_i for torso joints 1..n-1.
    pub rho_h: Vec<[S; 2]>,
    /// (B_11, B_12, B_21, B_22) of `B = A_{i+1} A_i^T` for torso joints 1..n-1.
    pub b_twist: Vec<[S; 4]>,
    /// The whole relative rotation `B = A_{i+1} A_i^T` of each torso joint.
    pub relative: Vec<M3<S>>,
    /// Neck vector (x, y, z), torso-1 axes.
    pub neck: V3<S>,
    /// lhat = (x, y, z)/l, torso-1 axes.
    pub lhat: V3<S>,
    /// w = -(A_h A_1^T) lhat, head axes.
    pub w: V3<S>,
    /// (B_11, B_12, B_21, B_22) of `B = A_h A_1^T`.
    pub b_head: [S; 4],
    /// The whole `D = A_h A_1^T`.
    pub d: M3<S>,
    /// The neck vector in head axes, `u = D (x, y, z)`.
    pub u: V3<S>,
}

/// The twist `atan2(B_12 − w B_21, B_11 + w B_22)` from `(B_11, B_12, B_21, B_22)`.
pub fn twist<S: Scalar>(b: [S; 4], w: f64) -> S {
    let [b11, b12, b21, b22] = b;
    atan2(b12 - b21 * w, b11 + b22 * w)
}

/// Computes the joint vectors at q.
pub fn joint_vectors<S: Scalar>(occ: &Occupant, q: &[S]) -> JointVectors<S> {
    let n = occ.n;
    let a = rotations(occ, q);
    let mut c = Vec::new();
    let mut rho_h = Vec::new();
    let mut b_twist = Vec::new();
    let mut relative = Vec::new();
    for i in 1..n {
        // 1-based joint i: upper element i = a[i-1], lower element i+1 = a[i].
        let cm = mat_mul_t(&a[i], &a[i - 1]);
        let ce3 = [cm[0][2], cm[1][2], cm[2][2]];
        let ce1 = [cm[0][0], cm[1][0], cm[2][0]];
        let ti = occ.t[i];
        let half = occ.l[i - 1] / 2.0;
        rho_h.push([
            (ce1[0] - 1.0) * ti - ce3[0] * half,
            ce1[1] * ti - ce3[1] * half,
        ]);
        c.push(ce3);
        b_twist.push([cm[0][0], cm[0][1], cm[1][0], cm[1][1]]);
        relative.push(cm);
    }
    let nk = neck_index(n);
    let neck = [q[nk], q[nk + 1], q[nk + 2]];
    let l = norm(&neck);
    let lhat = scale(l.recip(), neck);
    let bh = mat_mul_t(&a[n], &a[0]);
    let w = mat_vec(&bh, lhat).map(|x| -x);
    JointVectors {
        c,
        rho_h,
        b_twist,
        relative,
        neck,
        lhat,
        w,
        b_head: [bh[0][0], bh[0][1], bh[1][0], bh[1][1]],
        u: mat_vec(&bh, neck),
        d: bh,
    }
}

/// Polar angle of a unit vector from +e_3: `acos(u_3)` as `atan2(|u_12|, u_3)`.
fn polar<S: Scalar>(u: V3<S>) -> S {
    atan2(norm(&u[..2]), u[2])
}

fn konst<S: Scalar>(v: V3<f64>) -> V3<S> {
    v.map(k)
}

/// All scalar measures at q (named, in a fixed order) given the reference state
/// q0 of the elastic measures.
pub fn measure_values<S: Scalar>(
    occ: &Occupant,
    q: &[S],
    ref0: &JointVectors<f64>,
) -> Vec<(String, S)> {
    let n = occ.n;
    let v = joint_vectors(occ, q);
    let mut out = Vec::new();
    for i in 1..n {
        let j = i - 1;
        let c = v.c[j];
        out.push((format!("R_{i}"), polar(c)));
        out.push((format!("Theta_{i}"), atan2(v.rho_h[j][1], v.rho_h[j][0])));
        let psi = twist(v.b_twist[j], occ.twist_swing);
        let psi0 = twist(ref0.b_twist[j], occ.twist_swing);
        out.push((format!("psi_{}_rel", i + 1), psi));
        out.push((format!("psi_{}_el", i + 1), psi - psi0));
        out.push((format!("S_{i}"), angle_between(konst(ref0.c[j]), c)));
    }
    let [x, y, z] = v.neck;
    out.push(("neck_l".into(), norm(&v.neck)));
    out.push(("neck_R".into(), atan2(norm(&[x, y]), -z)));
    out.push(("neck_Theta".into(), atan2(y, x)));
    out.push(("neck_Rp".into(), polar(v.w)));
    out.push(("neck_Thetap".into(), atan2(v.w[1], v.w[0])));
    let psih = twist(v.b_head, occ.twist_swing);
    let psih0 = twist(ref0.b_head, occ.twist_swing);
    out.push(("psi_h_rel".into(), psih));
    out.push(("psi_h_el".into(), psih - psih0));
    out.push(("neck_S".into(), angle_between(konst(ref0.lhat), v.lhat)));
    out.push(("neck_Sp".into(), angle_between(konst(ref0.w), v.w)));
    out
}

/// The joint vectors flattened into named component lists (fixed order).
pub fn vector_values<S: Scalar>(v: &JointVectors<S>) -> Vec<(String, Vec<S>)> {
    let mut out = Vec::new();
    for (j, c) in v.c.iter().enumerate() {
        let i = j + 1;
        out.push((format!("c_{i}"), c.to_vec()));
        out.push((format!("rho_h_{i}"), v.rho_h[j].to_vec()));
        out.push((format!("B_{}_rel", i + 1), v.b_twist[j].to_vec()));
        out.push((format!("C_{i}"), v.relative[j].concat()));
    }
    out.push(("neck_xyz".into(), v.neck.to_vec()));
    out.push(("neck_lhat".into(), v.lhat.to_vec()));
    out.push(("neck_w".into(), v.w.to_vec()));
    out.push(("B_h_rel".into(), v.b_head.to_vec()));
    out.push(("D".into(), v.d.concat()));
    out.push(("neck_u".into(), v.u.to_vec()));
    out
}

/// A scalar measure with its gradient (a length-N row).
#[derive(Clone, Debug)]
pub struct Measure {
    /// Name, e.g. "R_1", "neck_Thetap".
    pub name: String,
    /// Value (rad, or m for `neck_l`).
    pub value: f64,
    /// d value / dq.
    pub gradient: RowDVector<f64>,
}

/// A vector quantity with its Jacobian (components × N).
#[derive(Clone, Debug)]
pub struct VectorQuantity {
    /// Name, e.g. "c_1", "rho_h_1", "B_2_rel" (= (B_11, B_12, B_21, B_22)), "C_1"
    /// (the whole relative rotation of joint 1, row-major), "neck_w", "D", "neck_u".
    pub name: String,
    /// Components.
    pub value: DVector<f64>,
    /// d value / dq, one row per component.
    pub jacobian: DMatrix<f64>,
}

/// Every measure and underlying vector at q, with reference state q0.
#[derive(Clone, Debug)]
pub struct Measures {
    /// Scalar measures (order: per torso joint i: R_i, Theta_i, psi_{i+1}_rel,
    /// psi_{i+1}_el, S_i; then neck_l, neck_R, neck_Theta, neck_Rp, neck_Thetap,
    /// psi_h_rel, psi_h_el, neck_S, neck_Sp).
    pub scalars: Vec<Measure>,
    /// Vector quantities (order: per torso joint c_i, rho_h_i, B_{i+1}_rel, C_i; then
    /// neck_xyz, neck_lhat, neck_w, B_h_rel, D, neck_u).
    pub vectors: Vec<VectorQuantity>,
}

impl Measures {
    /// Scalar measure by name.
    pub fn get(&self, name: &str) -> Option<&Measure> {
        self.scalars.iter().find(|m| m.name == name)
    }

    /// Vector quantity by name.
    pub fn vector(&self, name: &str) -> Option<&VectorQuantity> {
        self.vectors.iter().find(|m| m.name == name)
    }
}

/// Scalar measure values only (f64) at q with reference q0.
pub fn measure_values_f64(
    occ: &Occupant,
    q: &DVector<f64>,
    q0: &DVector<f64>,
) -> Vec<(String, f64)> {
    let ref0 = joint_vectors(occ, q0.as_slice());
    measure_values(occ, q.as_slice(), &ref0)
}

/// All measures and vectors with gradients (one Dual64 pass per coordinate).
pub fn measures(occ: &Occupant, q: &DVector<f64>, q0: &DVector<f64>) -> Measures {
    let nq = n_coords(occ.n);
    assert_eq!(q.len(), nq, "q has wrong length");
    assert_eq!(q0.len(), nq, "q0 has wrong length");
    let ref0 = joint_vectors(occ, q0.as_slice());
    let base_s = measure_values(occ, q.as_slice(), &ref0);
    let base_v = vector_values(&joint_vectors(occ, q.as_slice()));
    let mut scalars: Vec<Measure> = base_s
        .into_iter()
        .map(|(name, value)| Measure {
            name,
            value,
            gradient: RowDVector::zeros(nq),
        })
        .collect();
    let mut vectors: Vec<VectorQuantity> = base_v
        .into_iter()
        .map(|(name, value)| VectorQuantity {
            name,
            jacobian: DMatrix::zeros(value.len(), nq),
            value: DVector::from_vec(value),
        })
        .collect();
    for col in 0..nq {
        let qd: Vec<Dual64> = (0..nq)
            .map(|j| Dual64::new(q[j], if j == col { 1.0 } else { 0.0 }))
            .collect();
        for (m, (_, d)) in scalars.iter_mut().zip(measure_values(occ, &qd, &ref0)) {
            m.gradient[col] = d.eps;
        }
        for (vq, (_, d)) in vectors
            .iter_mut()
            .zip(vector_values(&joint_vectors(occ, &qd)))
        {
            for (r, x) in d.iter().enumerate() {
                vq.jacobian[(r, col)] = x.eps;
            }
        }
    }
    Measures { scalars, vectors }
}
