//! The accelerations: `G_FF q̈_F = f_F − G_FP q̈_P` for the free coordinates, by one
//! of two paths chosen once per system by op count ([`SolvePath`]).

use super::{OccupantSystem, SystemError};
use crate::model::solve::{NotPositiveDefinite, packed_index};

/// Where entry (i, j) of a symmetric matrix sits in its packed upper triangle.
fn packed_symmetric(nq: usize, i: usize, j: usize) -> usize {
    packed_index(nq, i.min(j), i.max(j))
}

/// How `G_FF q̈_F = f_F − G_FP q̈_P` is solved, chosen once per system.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolvePath {
    /// The kernel's generated structured solve (`Kernel::solve_structured`: the tree's
    /// 3 × 3 blocks from the tips in, linear in n), for a system with no coordinate
    /// prescribed.
    Structured,
    /// The kernel's generated sparse LDLᵀ over all coordinates, prescribed rows and
    /// columns replaced by the identity (their q̈ is the right-hand side).
    Generated,
    /// A dense Cholesky of the free block (cheaper when few coordinates are free).
    Reduced,
}

impl SolvePath {
    /// The cheaper path for `nf` free coordinates: a dense Cholesky factor and two
    /// triangular solves cost about nf³/3 + 2nf² operations, the generated solve its
    /// emitted op count.
    pub fn choose(nf: usize, generated_ops: u64) -> SolvePath {
        let nf = nf as u64;
        // (The structured solve needs the full G: [`SolvePath::for_system`] picks it
        // when nothing is prescribed.)
        if nf * nf * nf / 3 + 2 * nf * nf < generated_ops {
            SolvePath::Reduced
        } else {
            SolvePath::Generated
        }
    }
}

impl SolvePath {
    /// The path for `nf` free of `nq` coordinates: the structured solve when every
    /// coordinate is free (its op count is linear in n, below the sparse LDLᵀ's at every
    /// n), otherwise the cheaper of the sparse and the reduced dense solve.
    pub fn for_system(nf: usize, nq: usize, generated_ops: u64) -> SolvePath {
        if nf == nq {
            SolvePath::Structured
        } else {
            SolvePath::choose(nf, generated_ops)
        }
    }
}

impl OccupantSystem {
    /// `qdd` from `g_upper`, `f` by the generated structured solve, with the blocks the
    /// last fused pass wrote (no coordinate is prescribed on this path).
    pub(super) fn solve_structured(&mut self) -> Result<(), SystemError> {
        self.k.solve_structured(
            &self.g_upper,
            &self.f,
            &self.ms.solve_blocks,
            &mut self.qdd,
            &mut self.pivots,
        );
        self.check_pivots(self.k.layout().structured_order)
    }

    /// G is positive definite exactly when every pivot is positive (one branch-free
    /// pass; `p > 0` is false for NaN); otherwise the error names the coordinate of the
    /// first failed pivot (`order[k]` is pivot k's).
    fn check_pivots(&self, order: &[usize]) -> Result<(), SystemError> {
        let ok = self
            .pivots
            .iter()
            .fold(true, |ok, &p| ok & (p > 0.0) & (p < f64::INFINITY));
        if ok {
            return Ok(());
        }
        let k = self
            .pivots
            .iter()
            .position(|&p| !(p > 0.0 && p < f64::INFINITY))
            .unwrap_or(0);
        Err(SystemError::mass_matrix(
            self.k,
            NotPositiveDefinite {
                column: order[k],
                pivot: self.pivots[k],
            },
        ))
    }

    /// `qdd` from `g_upper`, `f`, `qdd_p` by the generated sparse solve. With prescribed
    /// coordinates, `b_F = f_F − G_FP q̈_P`, `b_P = q̈_P`, and G's prescribed rows and
    /// columns become the identity (in place: `g_upper` is rewritten every evaluation).
    pub(super) fn solve_generated(&mut self) -> Result<(), SystemError> {
        let nq = self.nq();
        let g = &mut self.g_upper;
        let b = &mut self.f;
        if !self.prescribed.is_empty() {
            for &i in &self.free {
                for (j, _) in &self.prescribed {
                    let j = *j;
                    b[i] -= g[packed_symmetric(nq, i, j)] * self.qdd_p[j];
                }
            }
            for (j, _) in &self.prescribed {
                let j = *j;
                b[j] = self.qdd_p[j];
                for i in 0..nq {
                    g[packed_symmetric(nq, i, j)] = if i == j { 1.0 } else { 0.0 };
                }
            }
        }
        self.k.solve(g, b, &mut self.qdd, &mut self.pivots);
        self.check_pivots(self.k.layout().solve_order)
    }

    /// `qdd` from `g_upper`, `f`, `qdd_p` by a dense Cholesky of the free block.
    pub(super) fn solve_reduced(&mut self) -> Result<(), SystemError> {
        let nq = self.nq();
        let nf = self.free.len();
        let mut idx = 0;
        for (a, &i) in self.free.iter().enumerate() {
            let mut s = self.f[i];
            // −G_FP q̈_P over the prescribed coordinates only.
            for (j, _) in &self.prescribed {
                let j = *j;
                s -= self.g_upper[packed_symmetric(nq, i, j)] * self.qdd_p[j];
            }
            self.rhs_f[a] = s;
            for &j in &self.free[a..] {
                self.g_ff[idx] = self.g_upper[packed_index(nq, i, j)];
                idx += 1;
            }
        }
        debug_assert_eq!(idx, nf * (nf + 1) / 2);
        self.chol.factor(&self.g_ff).map_err(|e| {
            let column = self.free[e.column];
            let pivot = e.pivot;
            SystemError::mass_matrix(self.k, NotPositiveDefinite { column, pivot })
        })?;
        self.chol.solve(&mut self.rhs_f);
        self.qdd.copy_from_slice(&self.qdd_p);
        for (a, &i) in self.free.iter().enumerate() {
            self.qdd[i] = self.rhs_f[a];
        }
        Ok(())
    }
}
