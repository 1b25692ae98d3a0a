//! Kinetic and potential energy of docs/model.md §3, generic over a num-dual scalar
//! so that derivatives of any order can be taken by automatic differentiation.
//!
//! `T = Σ_b ½ m_b |rdot_b|² + ½ (I α² + J β² + K γ²)` over torso 1..n and head,
//! with `rdot_b` (inertial) the directional derivative of the CG position along
//! `qdot` and `(α, β, γ)` the body-axis rates of 4.3.6.
//! `V = -g Σ_b m_b Z_b` (inertial Z is down, gravity +g along Z).
//! Also the generic per-body momenta (so their time derivatives can be taken by
//! a dual pass): linear `m rdot` and angular about the inertial origin
//! `r × m rdot + A^T diag(I, J, K) ω`, inertial components.

use crate::kinematics::{
    Scalar, V3, add, angular_velocities, cg_positions, cg_velocities, cross, dot, k, mat_t_vec,
    rotations, scale,
};
use crate::occupant::Occupant;

/// Kinetic energy T(q, qdot), J.
pub fn kinetic_energy<S: Scalar>(occ: &Occupant, q: &[S], qdot: &[S]) -> S {
    let v = cg_velocities(occ, q, qdot);
    let w = angular_velocities(occ, q, qdot);
    occ.bodies()
        .iter()
        .zip(v.iter().zip(&w))
        .fold(k::<S>(0.0), |acc, (b, (v, w))| {
            acc + dot(*v, *v) * (0.5 * b.m)
                + (w[0] * w[0] * b.i + w[1] * w[1] * b.j + w[2] * w[2] * b.k) * 0.5
        })
}

/// Potential energy of gravity V(q) = -g Σ m Z_cg, J.
pub fn potential_energy<S: Scalar>(occ: &Occupant, q: &[S]) -> S {
    let r: Vec<V3<S>> = cg_positions(occ, q);
    occ.bodies()
        .iter()
        .zip(&r)
        .fold(k::<S>(0.0), |acc, (b, r)| acc - r[2] * (occ.g * b.m))
}

/// Total mechanical energy E = T + V.
pub fn total_energy<S: Scalar>(occ: &Occupant, q: &[S], qdot: &[S]) -> S {
    kinetic_energy(occ, q, qdot) + potential_energy(occ, q)
}

/// Per-body (linear, angular-about-origin) momenta of torso 1..n then head,
/// inertial components: `(m rdot, r × m rdot + A^T diag(I, J, K) ω)`.
pub fn momentum_parts<S: Scalar>(occ: &Occupant, q: &[S], qdot: &[S]) -> Vec<(V3<S>, V3<S>)> {
    let r = cg_positions(occ, q);
    let v = cg_velocities(occ, q, qdot);
    let w = angular_velocities(occ, q, qdot);
    let a = rotations(occ, q);
    occ.bodies()
        .iter()
        .enumerate()
        .map(|(b, body)| {
            let p = scale(k(body.m), v[b]);
            let spin = [w[b][0] * body.i, w[b][1] * body.j, w[b][2] * body.k];
            (p, add(cross(r[b], p), mat_t_vec(&a[b], spin)))
        })
        .collect()
}
