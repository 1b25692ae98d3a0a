//! Rotations of the bodies, as numbers (docs/model.md §3): the 3-2-1 Euler matrix, a
//! body's full rotation `A = A_euler(psi, theta, phi) · A0` from its reference
//! orientation `A0`, the body-axis angular velocity of Euler-angle rates, and the
//! ways a user reads a rotation — inertial 3-2-1 angles chosen continuous from sample
//! to sample, a unit quaternion and a rotation vector.
//!
//! Matrices have the body unit vectors as rows in inertial components
//! (`e_body = A e_inertial`), as the generated kernels do.

use std::f64::consts::{PI, TAU};

/// A 3 × 3 matrix, row-major.
pub type M3 = [[f64; 3]; 3];

/// The identity.
pub const IDENTITY: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Rotation matrix of inertial 3-2-1 Euler angles (rows: body unit vectors in
/// inertial components), docs/model.md §3.
pub fn rotation(psi: f64, theta: f64, phi: f64) -> M3 {
    let (sp, cp) = psi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sf, cf) = phi.sin_cos();
    [
        [ct * cp, ct * sp, -st],
        [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
        [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct],
    ]
}

/// `a · b`.
pub fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for (r, row) in c.iter_mut().enumerate() {
        for (col, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[r][k] * b[k][col]).sum();
        }
    }
    c
}

/// `aᵀ`.
pub fn transpose(a: &M3) -> M3 {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| a[c][r]))
}

/// `a v`.
pub fn apply(a: &M3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|r| a[r][0] * v[0] + a[r][1] * v[1] + a[r][2] * v[2])
}

/// `a × b`.
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a + b`.
pub fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// A body's full rotation from its Euler angles (measured from `anchor`) and its
/// reference orientation: `A_euler(angles) · anchor`.
pub fn body_rotation(angles: [f64; 3], anchor: &M3) -> M3 {
    mul(&rotation(angles[0], angles[1], angles[2]), anchor)
}

/// Body-axis angular velocity of Euler-angle rates at `angles` (4.3.6; the reference
/// orientation is constant, so it does not enter):
/// `Ω = ψ̇ (−sθ, sφcθ, cφcθ) + θ̇ (0, cφ, −sφ) + φ̇ (1, 0, 0)`.
pub fn body_omega([_, theta, phi]: [f64; 3], [dpsi, dtheta, dphi]: [f64; 3]) -> [f64; 3] {
    let (st, ct) = theta.sin_cos();
    let (sf, cf) = phi.sin_cos();
    [
        -st * dpsi + dphi,
        sf * ct * dpsi + cf * dtheta,
        cf * ct * dpsi - sf * dtheta,
    ]
}

/// The body-axis angular acceleration at zero Euler-angle accelerations,
/// `Ω̇⁰ = (∂Ω/∂(ψ,θ,φ)) · (ψ̇,θ̇,φ̇)`, so that `α = W(θ, φ) ä + Ω̇⁰` (the kernels' frames
/// write the same): `Ω̇⁰_x = −ψ̇θ̇ cθ`, `Ω̇⁰_y = ψ̇φ̇ cθcφ − ψ̇θ̇ sθsφ − θ̇φ̇ sφ`,
/// `Ω̇⁰_z = −(ψ̇φ̇ cθsφ + ψ̇θ̇ sθcφ) − θ̇φ̇ cφ`.
pub fn omega_dot_at_rest([_, theta, phi]: [f64; 3], [dpsi, dtheta, dphi]: [f64; 3]) -> [f64; 3] {
    let (st, ct) = theta.sin_cos();
    let (sf, cf) = phi.sin_cos();
    [
        -dpsi * dtheta * ct,
        dpsi * dphi * ct * cf - dpsi * dtheta * st * sf - dtheta * dphi * sf,
        -(dpsi * dphi * ct * sf + dpsi * dtheta * st * cf) - dtheta * dphi * cf,
    ]
}

/// Euler-angle rates of the body-axis angular velocity `omega` at `angles`, the
/// inverse of [`body_omega`]; it divides by cos θ (singular at θ = ±90°).
pub fn euler_rates([_, theta, phi]: [f64; 3], omega: [f64; 3]) -> [f64; 3] {
    let (st, ct) = theta.sin_cos();
    let (sf, cf) = phi.sin_cos();
    let dpsi = (sf * omega[1] + cf * omega[2]) / ct;
    [dpsi, cf * omega[1] - sf * omega[2], omega[0] + st * dpsi]
}

/// Where a 3-2-1 decomposition counts as singular: |cos θ| below this (θ within 0.81°
/// of ±90°), yaw and roll are no longer separately meaningful.
pub const EULER_SINGULAR_COS: f64 = 1.0 / 70.0;

/// The inertial 3-2-1 angles of `a` nearest `previous`: of the two decompositions
/// `(ψ, θ, φ)` and `(ψ + π, π − θ, φ + π)`, each angle moved by whole turns to lie
/// within π of `previous`, the one closer to it. Returns the angles and whether the
/// decomposition is singular there ([`EULER_SINGULAR_COS`]). So a pitch carried
/// through 90° reads 95°, not 85° with yaw and roll flipped.
pub fn euler_angles_near(a: &M3, previous: [f64; 3]) -> ([f64; 3], bool) {
    let theta = (-a[0][2]).clamp(-1.0, 1.0).asin();
    let singular = theta.cos() < EULER_SINGULAR_COS;
    let (psi, phi) = if singular {
        // Yaw and roll are one angle here: keep the previous yaw, give roll the rest.
        let psi = previous[0];
        let (sp, cp) = psi.sin_cos();
        // Row 1 is (sφsθcψ − cφsψ, sφsθsψ + cφcψ, ·): solve for φ with ψ fixed.
        let s = theta.signum();
        let x = a[1][1] * cp - a[1][0] * sp;
        let y = s * (a[1][0] * cp + a[1][1] * sp);
        (psi, y.atan2(x))
    } else {
        (a[0][1].atan2(a[0][0]), a[1][2].atan2(a[2][2]))
    };
    let first = [psi, theta, phi];
    let second = [psi + PI, PI - theta, phi + PI];
    let near = |cand: [f64; 3]| {
        let moved = [0, 1, 2].map(|i| unwrap_near(cand[i], previous[i]));
        let d: f64 = (0..3).map(|i| (moved[i] - previous[i]).abs()).sum();
        (moved, d)
    };
    let (a1, d1) = near(first);
    let (a2, d2) = near(second);
    (if d2 < d1 { a2 } else { a1 }, singular)
}

/// `x` moved by whole turns to lie within π of `reference`.
pub fn unwrap_near(x: f64, reference: f64) -> f64 {
    x - TAU * ((x - reference) / TAU).round()
}

/// The unit quaternion `(w, x, y, z)` of the rotation that takes the inertial axes to
/// the body's (`A = R(q)ᵀ` in the usual active convention), with `w ≥ 0` unless that
/// would flip the sign against `previous` (pass `None` for the canonical sign).
pub fn quaternion(a: &M3, previous: Option<[f64; 4]>) -> [f64; 4] {
    // R = Aᵀ: body axes in inertial components as columns.
    let r = transpose(a);
    let tr = r[0][0] + r[1][1] + r[2][2];
    let q = if tr > 0.0 {
        let s = 2.0 * (1.0 + tr).sqrt();
        [
            s / 4.0,
            (r[2][1] - r[1][2]) / s,
            (r[0][2] - r[2][0]) / s,
            (r[1][0] - r[0][1]) / s,
        ]
    } else if r[0][0] > r[1][1] && r[0][0] > r[2][2] {
        let s = 2.0 * (1.0 + r[0][0] - r[1][1] - r[2][2]).sqrt();
        [
            (r[2][1] - r[1][2]) / s,
            s / 4.0,
            (r[0][1] + r[1][0]) / s,
            (r[0][2] + r[2][0]) / s,
        ]
    } else if r[1][1] > r[2][2] {
        let s = 2.0 * (1.0 + r[1][1] - r[0][0] - r[2][2]).sqrt();
        [
            (r[0][2] - r[2][0]) / s,
            (r[0][1] + r[1][0]) / s,
            s / 4.0,
            (r[1][2] + r[2][1]) / s,
        ]
    } else {
        let s = 2.0 * (1.0 + r[2][2] - r[0][0] - r[1][1]).sqrt();
        [
            (r[1][0] - r[0][1]) / s,
            (r[0][2] + r[2][0]) / s,
            (r[1][2] + r[2][1]) / s,
            s / 4.0,
        ]
    };
    let flip = match previous {
        Some(p) => (0..4).map(|i| p[i] * q[i]).sum::<f64>() < 0.0,
        None => q[0] < 0.0,
    };
    if flip { q.map(|v| -v) } else { q }
}

/// The rotation vector (axis times angle, rad, inertial components) of the unit
/// quaternion `q`: `2 atan2(|v|, w) v / |v|`, continuous with `q`'s sign (the angle
/// runs past π rather than jumping when `q` is kept continuous).
pub fn rotation_vector(q: [f64; 4]) -> [f64; 3] {
    let v = [q[1], q[2], q[3]];
    let s = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if s < 1e-300 {
        return [0.0; 3];
    }
    let angle = 2.0 * s.atan2(q[0]);
    v.map(|c| c / s * angle)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &M3, b: &M3) -> f64 {
        (0..3)
            .flat_map(|r| (0..3).map(move |c| (r, c)))
            .map(|(r, c)| (a[r][c] - b[r][c]).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn omega_dot_at_rest_is_the_derivative_of_omega_at_constant_rates() {
        let (angles, rates) = ([0.3, -0.7, 1.1], [1.5, -0.8, 2.2]);
        let h = 1e-6;
        let at = |s: f64| body_omega([0, 1, 2].map(|i| angles[i] + s * rates[i]), rates);
        let (a, b) = (at(h), at(-h));
        let rest = omega_dot_at_rest(angles, rates);
        for c in 0..3 {
            let fd = (a[c] - b[c]) / (2.0 * h);
            assert!((fd - rest[c]).abs() < 1e-8, "{c}: {fd} vs {}", rest[c]);
        }
    }

    #[test]
    fn euler_rates_invert_body_omega() {
        let angles = [0.3, -1.1, 2.0];
        let rates = [1.5, -0.7, 0.4];
        let back = euler_rates(angles, body_omega(angles, rates));
        for i in 0..3 {
            assert!((back[i] - rates[i]).abs() < 1e-12, "{back:?}");
        }
    }

    #[test]
    fn angles_near_reproduce_the_matrix_and_follow_a_pitch_through_90_degrees() {
        let mut previous = [0.2, 0.0, -0.3];
        // The pitch runs 0..150 deg with yaw and roll fixed: the decomposition must
        // follow it (the principal one would turn back at 90 deg).
        for k in 0..=150 {
            let theta = (k as f64).to_radians();
            let a = rotation(0.2, theta, -0.3);
            let (angles, singular) = euler_angles_near(&a, previous);
            let back = rotation(angles[0], angles[1], angles[2]);
            assert!(close(&a, &back) < 1e-9, "k = {k}: {angles:?}");
            if !singular {
                assert!((angles[1] - theta).abs() < 1e-9, "k = {k}: {angles:?}");
                assert!((angles[0] - 0.2).abs() < 1e-9 && (angles[2] + 0.3).abs() < 1e-9);
            }
            previous = angles;
        }
    }

    #[test]
    fn quaternion_and_rotation_vector_describe_the_rotation() {
        let a = rotation(0.4, -0.9, 1.3);
        let q = quaternion(&a, None);
        let n: f64 = q.iter().map(|v| v * v).sum();
        assert!((n - 1.0).abs() < 1e-14);
        // Rodrigues from the rotation vector gives R = Aᵀ back.
        let v = rotation_vector(q);
        let angle = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let u = v.map(|c| c / angle);
        let (s, c) = angle.sin_cos();
        let r: M3 = [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                let kron = if i == j { 1.0 } else { 0.0 };
                let cross = match (i, j) {
                    (0, 1) => -u[2],
                    (0, 2) => u[1],
                    (1, 0) => u[2],
                    (1, 2) => -u[0],
                    (2, 0) => -u[1],
                    (2, 1) => u[0],
                    _ => 0.0,
                };
                c * kron + s * cross + (1.0 - c) * u[i] * u[j]
            })
        });
        assert!(close(&r, &transpose(&a)) < 1e-12);
    }
}
