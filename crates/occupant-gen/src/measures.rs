//! The joint vectors behind every deformation measure of docs/model.md §4 (the seed's
//! Sections 3.3, 4.6, 4.7), with their Jacobians.
//!
//! The kernel emits smooth quantities only — entries of relative rotation matrices and
//! the neck vector in head axes — never `acos`/`atan2`, so it cannot produce NaN at
//! R = 0 or S = 0; the runtime turns them into angles with guards. Each vector depends
//! on few coordinates, so its Jacobian is emitted for those columns only.
//!
//! Torso joint i (element i above, i+1 below), `C = A_{i+1} A_iᵀ`:
//! `[C11, C12, C21, C13, C23, C33, C22]`, giving `cos R_i = C33` and `c = C e3 = (C13,
//! C23, C33)` (4.6.2, 4.6.57–62: R_i and S_i), the heading vector
//! `ρ_h = t_i ((C11, C21) - (1, 0)) - (l_i/2)(C13, C23)` (4.6.2) and the twist
//! `psi' = atan2(C12 - w C21, C11 + w C22)` (w = `twist_swing`: 1 the swing–twist twist,
//! 0 the seed's `atan2(C12, C11)`, 4.6.45).
//! Neck, `D = A_h A_1ᵀ`: `u = D n` (so `w = -u/|n|`, R' and Theta', 4.7.x),
//! `[D11, D12]` and `[D21, D22]` (head-torso twist psi^h, 4.7.28, in the same blend) and
//! `[D13, D23, D33]` (with D11, D12: the head's relative Euler angles, an output the seed
//! prints). Entries added after the seed's (C22; D21, D22) come last, so the earlier
//! components keep their indices. The neck vector n itself is three coordinates, whose
//! Jacobian is the identity: the runtime reads it from q.

use codegen::{Context, ExprId};

use crate::kinematics::Kinematics;
use crate::vec3;

/// One group of joint quantities: values and their Jacobian on a few coordinates.
#[derive(Clone, Debug)]
pub struct JointVector {
    /// Name of the joint (`joint_1`, `neck`).
    pub joint: String,
    /// Names of the components.
    pub names: Vec<String>,
    /// The component expressions.
    pub values: Vec<ExprId>,
    /// Coordinate indices of the Jacobian columns.
    pub columns: Vec<usize>,
    /// `jacobian[r][c] = ∂values[r]/∂q[columns[c]]`.
    pub jacobian: Vec<Vec<ExprId>>,
}

fn jacobian(
    cx: &mut Context,
    k: &Kinematics,
    values: &[ExprId],
    columns: &[usize],
) -> Vec<Vec<ExprId>> {
    let vars: Vec<ExprId> = columns.iter().map(|&c| k.q[c]).collect();
    cx.jacobian(values, &vars)
}

/// The joint vectors of every torso joint and of the neck.
pub fn joint_vectors(cx: &mut Context, k: &Kinematics) -> Vec<JointVector> {
    let lay = k.layout;
    let mut out = Vec::new();
    for i in 1..lay.n {
        let (upper, lower) = (&k.torso_frame(i).a, &k.torso_frame(i + 1).a);
        // C_rc = row_r(A_{i+1}) · row_c(A_i).
        let entries = [(0, 0), (0, 1), (1, 0), (0, 2), (1, 2), (2, 2), (1, 1)];
        let values: Vec<ExprId> = entries
            .iter()
            .map(|&(r, c)| vec3::dot(cx, lower[r], upper[c]))
            .collect();
        let columns: Vec<usize> = (0..3)
            .map(|a| lay.torso_angle(i, a))
            .chain((0..3).map(|a| lay.torso_angle(i + 1, a)))
            .collect();
        let jac = jacobian(cx, k, &values, &columns);
        out.push(JointVector {
            joint: format!("joint_{i}"),
            names: ["C11", "C12", "C21", "C13", "C23", "C33", "C22"]
                .map(String::from)
                .to_vec(),
            values,
            columns,
            jacobian: jac,
        });
    }
    // Neck: u = A_h (A_1ᵀ n), D11 = row1(A_h)·row1(A_1), D12 = row1(A_h)·row2(A_1).
    let (a1, ah) = (&k.torso_frame(1).a, &k.head.a);
    let n_inertial = vec3::mul_transpose(cx, a1, k.neck());
    let u = vec3::mul(cx, ah, n_inertial);
    let d11 = vec3::dot(cx, ah[0], a1[0]);
    let d12 = vec3::dot(cx, ah[0], a1[1]);
    // D13, D23, D33 complete the head's relative Euler angles (outputs only).
    let d13 = vec3::dot(cx, ah[0], a1[2]);
    let d23 = vec3::dot(cx, ah[1], a1[2]);
    let d33 = vec3::dot(cx, ah[2], a1[2]);
    // D21, D22 complete the swing–twist twist (appended: earlier indices stay).
    let d21 = vec3::dot(cx, ah[1], a1[0]);
    let d22 = vec3::dot(cx, ah[1], a1[1]);
    let values = vec![u[0], u[1], u[2], d11, d12, d13, d23, d33, d21, d22];
    let columns: Vec<usize> = (0..3)
        .map(|a| lay.torso_angle(1, a))
        .chain((0..3).map(|a| lay.head_angle(a)))
        .chain((0..3).map(|a| lay.neck(a)))
        .collect();
    let jac = jacobian(cx, k, &values, &columns);
    out.push(JointVector {
        joint: "neck".into(),
        names: [
            "u1", "u2", "u3", "D11", "D12", "D13", "D23", "D33", "D21", "D22",
        ]
        .map(String::from)
        .to_vec(),
        values,
        columns,
        jacobian: jac,
    });
    out
}
