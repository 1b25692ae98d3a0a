//! The impulsive stop of a body point (the seed's frontal impact, Chapter 10): the
//! velocity Jacobian of a point fixed in a body and the velocities just after the
//! point is brought to rest.

use super::{OccupantSystem, SystemError};
use crate::kernel::BodyMotion;
use crate::model::orientation;
use crate::model::solve::Cholesky;

impl OccupantSystem {
    /// The velocity Jacobian (3 × nq, row-major) of a point fixed in body `b` (torso
    /// 0..n-1, head n) at `point` (body axes, from its CG) at configuration `q`:
    /// `v_P = v_b + A_bᵀ (Ω_b × p)`, both linear in q̇, read column by column from the
    /// kernel's body velocities.
    pub fn point_jacobian(&self, q: &[f64], b: usize, point: [f64; 3]) -> Vec<f64> {
        let nq = self.nq();
        let nb = self.k.layout().body_output_len;
        let a = self.body_rotation(q, b);
        let (mut pos, mut vel, mut om) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
        let mut unit = vec![0.0; nq];
        let mut jac = vec![0.0; 3 * nq];
        for c in 0..nq {
            unit.fill(0.0);
            unit[c] = 1.0;
            let out = BodyMotion {
                position: &mut pos,
                velocity: &mut vel,
                omega: &mut om,
            };
            self.k.bodies(q, &unit, &self.params, out);
            let w = [om[3 * b], om[3 * b + 1], om[3 * b + 2]];
            let wxp = orientation::cross(w, point);
            for r in 0..3 {
                let spin: f64 = (0..3).map(|k| a[k][r] * wxp[k]).sum();
                jac[r * nq + c] = vel[3 * b + r] + spin;
            }
        }
        jac
    }

    /// Velocities just after an impulsive constraint brings a point of body `b` to
    /// rest (the seed's frontal impact, Chapter 10): `G (q̇⁺ − q̇⁻) = Jᵀ λ` with
    /// `J q̇⁺ = 0`, so `λ = −(J G⁻¹ Jᵀ)⁻¹ J q̇⁻`. Prescribed coordinates are not
    /// treated specially (give the impact before forcing starts).
    pub fn impulsive_stop(
        &mut self,
        q: &[f64],
        qdot: &[f64],
        b: usize,
        point: [f64; 3],
    ) -> Result<Vec<f64>, SystemError> {
        let nq = self.nq();
        let j = self.point_jacobian(q, b, point);
        let mut f = vec![0.0; nq];
        self.k
            .dynamics(q, qdot, &self.params, &mut self.g_upper, &mut f);
        let mut chol = Cholesky::new(nq);
        chol.factor(&self.g_upper).map_err(|error| {
            SystemError::mass_matrix(self.k, error).with_cause(self.k, &self.params, (q, qdot))
        })?;
        // Columns G⁻¹ Jᵀ (nq × 3) and the 3 × 3 matrix J G⁻¹ Jᵀ.
        let mut gij = vec![0.0; 3 * nq];
        for r in 0..3 {
            let mut col = j[r * nq..(r + 1) * nq].to_vec();
            chol.solve(&mut col);
            gij[r * nq..(r + 1) * nq].copy_from_slice(&col);
        }
        let mut m = [[0.0; 3]; 3];
        for r in 0..3 {
            for c in 0..3 {
                m[r][c] = (0..nq).map(|k| j[r * nq + k] * gij[c * nq + k]).sum();
            }
        }
        let v: [f64; 3] = [0, 1, 2].map(|r| (0..nq).map(|k| j[r * nq + k] * qdot[k]).sum::<f64>());
        // Solve m λ = −v (3 × 3, symmetric positive definite) by Cholesky.
        let packed = [m[0][0], m[0][1], m[0][2], m[1][1], m[1][2], m[2][2]];
        let mut small = Cholesky::new(3);
        small
            .factor(&packed)
            .map_err(|error| SystemError::NotPositiveDefinite {
                error,
                name: [
                    "impact constraint x",
                    "impact constraint y",
                    "impact constraint z",
                ][error.column],
                cause: "the impact point's velocity cannot be controlled by the free \
                        coordinates (the point is fixed to a prescribed body, or the three \
                        constraint directions are dependent)"
                    .into(),
            })?;
        let mut lambda = [-v[0], -v[1], -v[2]].to_vec();
        small.solve(&mut lambda);
        Ok((0..nq)
            .map(|k| qdot[k] + (0..3).map(|r| gij[r * nq + k] * lambda[r]).sum::<f64>())
            .collect())
    }
}
