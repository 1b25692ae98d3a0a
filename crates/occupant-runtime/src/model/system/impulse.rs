//! The impulsive stop of a body point (the seed's frontal impact, Chapter 10): the
//! velocity Jacobian of a point fixed in a body and the velocities just after the
//! point is brought to rest.

use super::{OccupantSystem, SystemError};
use crate::kernel::BodyMotion;
use crate::model::orientation;
use crate::model::solve::{Cholesky, NotPositiveDefinite, packed_index};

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

    /// The mass matrix `G(q)` (nq × nq, row-major, full), from the kernel.
    pub fn mass_matrix(&mut self, q: &[f64]) -> Vec<f64> {
        let nq = self.nq();
        let mut f = vec![0.0; nq];
        let zero = vec![0.0; nq];
        let mut blocks = vec![0.0; self.k.layout().solve_blocks_len];
        self.k.dynamics(
            q,
            &zero,
            &self.params,
            &mut self.g_upper,
            &mut f,
            &mut blocks,
        );
        let mut g = vec![0.0; nq * nq];
        for r in 0..nq {
            for c in r..nq {
                let v = self.g_upper[packed_index(nq, r, c)];
                g[r * nq + c] = v;
                g[c * nq + r] = v;
            }
        }
        g
    }

    /// Velocities just after an impulsive constraint brings a point of body `b` to
    /// rest (the seed's frontal impact, Chapter 10), with the `prescribed`
    /// coordinates keeping their rates (their histories are given, so the impulse
    /// cannot change them; their Lagrange equations are dropped, as in the run):
    /// on the free set F, `G_FF (q̇⁺ − q̇⁻)_F = J_Fᵀ λ` with `J q̇⁺ = 0`, so
    /// `λ = −(J_F G_FF⁻¹ J_Fᵀ)⁻¹ J q̇⁻`. A direction in which the free coordinates
    /// cannot move the point (the lateral one of a planar run with the lateral
    /// coordinates prescribed) is left out of the constraint if the point does not
    /// move along it already, and is an error otherwise.
    pub fn impulsive_stop(
        &mut self,
        q: &[f64],
        qdot: &[f64],
        b: usize,
        point: [f64; 3],
        prescribed: &[usize],
    ) -> Result<Vec<f64>, SystemError> {
        let nq = self.nq();
        let free: Vec<usize> = (0..nq).filter(|k| !prescribed.contains(k)).collect();
        let nf = free.len();
        let j = self.point_jacobian(q, b, point);
        let mut f = vec![0.0; nq];
        let mut blocks = vec![0.0; self.k.layout().solve_blocks_len];
        self.k.dynamics(
            q,
            qdot,
            &self.params,
            &mut self.g_upper,
            &mut f,
            &mut blocks,
        );
        let packed_ff = packed_subset(&self.g_upper, nq, &free);
        let mut chol = Cholesky::new(nf);
        chol.factor(&packed_ff).map_err(|mut error| {
            error.column = free[error.column];
            SystemError::mass_matrix(self.k, error).with_cause(self.k, &self.params, (q, qdot))
        })?;
        // Columns G_FF⁻¹ J_Fᵀ (3 × nf) and the 3 × 3 matrix J_F G_FF⁻¹ J_Fᵀ.
        let jf: Vec<[f64; 3]> = free
            .iter()
            .map(|&k| [0, 1, 2].map(|r| j[r * nq + k]))
            .collect();
        let gij: Vec<Vec<f64>> = (0..3)
            .map(|r| {
                let mut col: Vec<f64> = jf.iter().map(|c| c[r]).collect();
                chol.solve(&mut col);
                col
            })
            .collect();
        let m = [0, 1, 2]
            .map(|r| [0, 1, 2].map(|c| (0..nf).map(|i| jf[i][r] * gij[c][i]).sum::<f64>()));
        let v: [f64; 3] = [0, 1, 2].map(|r| (0..nq).map(|k| j[r * nq + k] * qdot[k]).sum::<f64>());
        let lambda = constraint_impulse(&m, &v)?;
        let mut after = qdot.to_vec();
        for (i, &k) in free.iter().enumerate() {
            after[k] += (0..3).map(|r| gij[r][i] * lambda[r]).sum::<f64>();
        }
        Ok(after)
    }
}

/// The packed upper triangle of the rows and columns `keep` (ascending) of a
/// packed upper-triangular `n × n` matrix.
fn packed_subset(upper: &[f64], n: usize, keep: &[usize]) -> Vec<f64> {
    let at = |r: usize, c: usize| upper[packed_index(n, r, c)];
    let mut out = Vec::with_capacity(keep.len() * (keep.len() + 1) / 2);
    for (i, &r) in keep.iter().enumerate() {
        for &c in &keep[i..] {
            out.push(at(r, c));
        }
    }
    out
}

/// λ with `m λ = −v` over the constraint directions the free coordinates control
/// (`m` symmetric positive semi-definite); a direction with `m_rr` negligible is
/// dropped when the point does not move along it, and is an error when it does.
fn constraint_impulse(m: &[[f64; 3]; 3], v: &[f64; 3]) -> Result<[f64; 3], SystemError> {
    const NAMES: [&str; 3] = [
        "impact constraint x",
        "impact constraint y",
        "impact constraint z",
    ];
    let trace = m[0][0] + m[1][1] + m[2][2];
    let speed = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let rows: Vec<usize> = (0..3).filter(|&r| m[r][r] > 1e-12 * trace).collect();
    if let Some(r) = (0..3).find(|r| !rows.contains(r) && v[*r].abs() > 1e-12 * speed.max(1e-300)) {
        return Err(SystemError::NotPositiveDefinite {
            error: NotPositiveDefinite {
                column: r,
                pivot: m[r][r],
            },
            name: NAMES[r],
            cause: format!(
                "the impact point moves at {} m/s along inertial {} but no free coordinate \
                 can change that (the point is fixed to a prescribed body, or the coordinates \
                 that move it that way are prescribed)",
                v[r],
                ["X", "Y", "Z"][r]
            ),
        });
    }
    let k = rows.len();
    let mut packed = Vec::new();
    for (i, &r) in rows.iter().enumerate() {
        for &c in &rows[i..] {
            packed.push(m[r][c]);
        }
    }
    let mut small = Cholesky::new(k);
    small
        .factor(&packed)
        .map_err(|error| SystemError::NotPositiveDefinite {
            error,
            name: NAMES[rows[error.column]],
            cause: "the constraint directions are dependent: the free coordinates cannot bring \
                the point to rest"
                .into(),
        })?;
    let mut l: Vec<f64> = rows.iter().map(|&r| -v[r]).collect();
    small.solve(&mut l);
    let mut lambda = [0.0; 3];
    for (i, &r) in rows.iter().enumerate() {
        lambda[r] = l[i];
    }
    Ok(lambda)
}
