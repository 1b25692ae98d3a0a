//! f64 API of the reference dynamics (nalgebra vectors), all derivatives by
//! num-dual automatic differentiation of the generic energies.
//!
//! Lagrange's equations of docs/model.md §3 (5.1, 5.2) without joints or forcing:
//! `G(q) qdd = f_free(q, qdot)` with `G_ki = ∂²T/∂qdot_k ∂qdot_i` and
//! `f_k = -(Σ_j ∂²T/∂qdot_k ∂q_j qdot_j - ∂T/∂q_k) - ∂V/∂q_k`.
//! Vectors in inertial components (X forward, Y right, Z down) unless a function
//! says body axes; bodies are ordered torso 1..n then head.

use crate::energy;
use crate::kinematics::{self, M3, V3};
use crate::occupant::Occupant;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use num_dual::{Dual64, HyperDual64};

fn check(occ: &Occupant, q: &DVector<f64>) {
    assert_eq!(
        q.len(),
        occ.n_coords(),
        "q has wrong length for n = {}",
        occ.n
    );
}

fn v3(a: V3<f64>) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn m3(a: &M3<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| a[r][c])
}

/// Kinetic energy T(q, qdot).
pub fn kinetic_energy(occ: &Occupant, q: &DVector<f64>, qdot: &DVector<f64>) -> f64 {
    check(occ, q);
    energy::kinetic_energy(occ, q.as_slice(), qdot.as_slice())
}

/// Potential energy V(q) = -g Σ m Z_cg.
pub fn potential_energy(occ: &Occupant, q: &DVector<f64>) -> f64 {
    check(occ, q);
    energy::potential_energy(occ, q.as_slice())
}

/// Mass matrix `G = ∂²T/∂qdot²` (symmetric, N×N), by hyper-dual numbers
/// (`eps1` on qdot_k, `eps2` on qdot_i; T is quadratic in qdot so the point of
/// expansion in qdot is irrelevant and zero is used).
pub fn mass_matrix(occ: &Occupant, q: &DVector<f64>) -> DMatrix<f64> {
    check(occ, q);
    let nq = q.len();
    let qh: Vec<HyperDual64> = q.iter().map(|&x| HyperDual64::from(x)).collect();
    let mut g = DMatrix::zeros(nq, nq);
    for kk in 0..nq {
        for i in 0..=kk {
            let mut qd = vec![HyperDual64::from(0.0); nq];
            qd[kk].eps1 = 1.0;
            qd[i].eps2 = 1.0;
            let t = energy::kinetic_energy(occ, &qh, &qd);
            g[(kk, i)] = t.eps1eps2;
            g[(i, kk)] = t.eps1eps2;
        }
    }
    g
}

/// `∂T/∂qdot` (= G qdot, the generalized momentum).
pub fn dt_dqdot(occ: &Occupant, q: &DVector<f64>, qdot: &DVector<f64>) -> DVector<f64> {
    check(occ, q);
    let qd: Vec<Dual64> = q.iter().map(|&x| Dual64::from(x)).collect();
    DVector::from_fn(q.len(), |kk, _| {
        let v: Vec<Dual64> = (0..q.len())
            .map(|j| Dual64::new(qdot[j], if j == kk { 1.0 } else { 0.0 }))
            .collect();
        energy::kinetic_energy(occ, &qd, &v).eps
    })
}

/// `∂T/∂q` at fixed qdot.
pub fn dt_dq(occ: &Occupant, q: &DVector<f64>, qdot: &DVector<f64>) -> DVector<f64> {
    check(occ, q);
    let v: Vec<Dual64> = qdot.iter().map(|&x| Dual64::from(x)).collect();
    DVector::from_fn(q.len(), |kk, _| {
        let qd: Vec<Dual64> = (0..q.len())
            .map(|j| Dual64::new(q[j], if j == kk { 1.0 } else { 0.0 }))
            .collect();
        energy::kinetic_energy(occ, &qd, &v).eps
    })
}

/// `∂V/∂q`.
pub fn dv_dq(occ: &Occupant, q: &DVector<f64>) -> DVector<f64> {
    check(occ, q);
    DVector::from_fn(q.len(), |kk, _| {
        let qd: Vec<Dual64> = (0..q.len())
            .map(|j| Dual64::new(q[j], if j == kk { 1.0 } else { 0.0 }))
            .collect();
        energy::potential_energy(occ, &qd).eps
    })
}

/// `Σ_j ∂²T/∂qdot_k ∂q_j qdot_j` for every k: hyper-dual with `eps1` on qdot_k
/// and `eps2` on q along the direction qdot (one pass per k).
pub fn d2t_dqdot_dq_qdot(occ: &Occupant, q: &DVector<f64>, qdot: &DVector<f64>) -> DVector<f64> {
    check(occ, q);
    let nq = q.len();
    let qh: Vec<HyperDual64> = (0..nq)
        .map(|j| HyperDual64::new(q[j], 0.0, qdot[j], 0.0))
        .collect();
    DVector::from_fn(nq, |kk, _| {
        let v: Vec<HyperDual64> = (0..nq)
            .map(|j| HyperDual64::new(qdot[j], if j == kk { 1.0 } else { 0.0 }, 0.0, 0.0))
            .collect();
        energy::kinetic_energy(occ, &qh, &v).eps1eps2
    })
}

/// Free generalized force (no joints, no forcing):
/// `f = -(∂²T/∂qdot∂q · qdot - ∂T/∂q) - ∂V/∂q`.
pub fn f_free(occ: &Occupant, q: &DVector<f64>, qdot: &DVector<f64>) -> DVector<f64> {
    let m = d2t_dqdot_dq_qdot(occ, q, qdot);
    let tq = dt_dq(occ, q, qdot);
    let vq = dv_dq(occ, q);
    -(m - tq) - vq
}

/// Free accelerations `qdd = G^{-1} f_free` by Cholesky; `None` if G is not
/// numerically positive definite.
pub fn qdd_free(occ: &Occupant, q: &DVector<f64>, qdot: &DVector<f64>) -> Option<DVector<f64>> {
    let g = mass_matrix(occ, q);
    let f = f_free(occ, q, qdot);
    g.cholesky().map(|c| c.solve(&f))
}

/// Rotation matrices A (rows = body unit vectors, inertial components) of
/// torso 1..n then head.
pub fn rotation_matrices(occ: &Occupant, q: &DVector<f64>) -> Vec<Matrix3<f64>> {
    check(occ, q);
    kinematics::rotations(occ, q.as_slice())
        .iter()
        .map(m3)
        .collect()
}

/// CG positions (inertial) of torso 1..n then head.
pub fn cg_positions(occ: &Occupant, q: &DVector<f64>) -> Vec<Vector3<f64>> {
    check(occ, q);
    kinematics::cg_positions(occ, q.as_slice())
        .into_iter()
        .map(v3)
        .collect()
}

/// Joint positions (inertial): (N-T, N-H, torso joints 1..n-1).
pub fn joint_positions(
    occ: &Occupant,
    q: &DVector<f64>,
) -> (Vector3<f64>, Vector3<f64>, Vec<Vector3<f64>>) {
    check(occ, q);
    let p = kinematics::positions(occ, q.as_slice());
    (
        v3(p.r_nt),
        v3(p.r_nh),
        p.joints.into_iter().map(v3).collect(),
    )
}

/// CG velocities (inertial) of torso 1..n then head.
pub fn cg_velocities(occ: &Occupant, q: &DVector<f64>, qdot: &DVector<f64>) -> Vec<Vector3<f64>> {
    check(occ, q);
    kinematics::cg_velocities(occ, q.as_slice(), qdot.as_slice())
        .into_iter()
        .map(v3)
        .collect()
}

/// Body-axis angular velocities (alpha, beta, gamma) of torso 1..n then head.
pub fn angular_velocities(
    occ: &Occupant,
    q: &DVector<f64>,
    qdot: &DVector<f64>,
) -> Vec<Vector3<f64>> {
    check(occ, q);
    kinematics::angular_velocities(occ, q.as_slice(), qdot.as_slice())
        .into_iter()
        .map(v3)
        .collect()
}

/// Per-body contributions `m rdot` to the linear momentum (torso 1..n, head).
pub fn linear_momentum_parts(
    occ: &Occupant,
    q: &DVector<f64>,
    qdot: &DVector<f64>,
) -> Vec<Vector3<f64>> {
    cg_velocities(occ, q, qdot)
        .into_iter()
        .zip(occ.bodies())
        .map(|(v, b)| v * b.m)
        .collect()
}

/// Total linear momentum Σ m rdot (inertial).
pub fn linear_momentum(occ: &Occupant, q: &DVector<f64>, qdot: &DVector<f64>) -> Vector3<f64> {
    linear_momentum_parts(occ, q, qdot).iter().sum()
}

/// Per-body contributions `r × m rdot + A^T diag(I,J,K) ω` to the angular
/// momentum about the inertial origin (torso 1..n, head).
pub fn angular_momentum_parts(
    occ: &Occupant,
    q: &DVector<f64>,
    qdot: &DVector<f64>,
) -> Vec<Vector3<f64>> {
    let r = cg_positions(occ, q);
    let v = cg_velocities(occ, q, qdot);
    let w = angular_velocities(occ, q, qdot);
    let a = rotation_matrices(occ, q);
    occ.bodies()
        .iter()
        .enumerate()
        .map(|(b, body)| {
            let spin = Vector3::new(body.i * w[b].x, body.j * w[b].y, body.k * w[b].z);
            r[b].cross(&(v[b] * body.m)) + a[b].transpose() * spin
        })
        .collect()
}

/// Total angular momentum about the inertial origin (inertial components).
pub fn angular_momentum(occ: &Occupant, q: &DVector<f64>, qdot: &DVector<f64>) -> Vector3<f64> {
    angular_momentum_parts(occ, q, qdot).iter().sum()
}
