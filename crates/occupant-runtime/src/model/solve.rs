//! Solving `G q̈ = f` (docs/model.md §7): Cholesky factorisation of the mass matrix in the
//! kernels' packed upper-triangle layout, in a buffer sized once, with no allocation
//! per call.
//!
//! `G = Uᵀ U` with `U` upper triangular, stored in the same packed row-major layout as
//! G (entry (i, j ≥ i) at `i·n − i(i−1)/2 + (j − i)`). A non-positive pivot means G is
//! not positive definite — impossible for a valid occupant (T > 0 for any motion), so
//! it is reported with the column, never papered over.

use std::fmt;

/// G was not positive definite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NotPositiveDefinite {
    /// The coordinate (column) whose pivot failed.
    pub column: usize,
    /// The pivot found (≤ 0 or not finite).
    pub pivot: f64,
}

impl fmt::Display for NotPositiveDefinite {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the mass matrix is not positive definite: pivot {} at coordinate {}",
            self.pivot, self.column
        )
    }
}

impl std::error::Error for NotPositiveDefinite {}

/// A Cholesky factor of an `n × n` symmetric positive definite matrix.
#[derive(Clone, Debug)]
pub struct Cholesky {
    n: usize,
    u: Vec<f64>,
}

/// Index of entry (i, j), j ≥ i, in the packed upper triangle of an n × n matrix.
#[inline]
pub fn packed_index(n: usize, i: usize, j: usize) -> usize {
    debug_assert!(j >= i && j < n);
    row_start(n, i) + (j - i)
}

/// Where row i of a packed upper triangle begins.
#[inline]
fn row_start(n: usize, i: usize) -> usize {
    i * n - i * i.saturating_sub(1) / 2
}

impl Cholesky {
    /// A factor buffer for `n × n` matrices.
    pub fn new(n: usize) -> Self {
        Cholesky {
            n,
            u: vec![0.0; n * n],
        }
    }

    /// Factor `G` given as its packed upper triangle (`U` is kept as a full row-major
    /// matrix whose rows are contiguous, so the updates below are slice operations).
    pub fn factor(&mut self, g_upper: &[f64]) -> Result<(), NotPositiveDefinite> {
        let n = self.n;
        assert_eq!(
            g_upper.len(),
            n * (n + 1) / 2,
            "packed upper triangle length"
        );
        let u = &mut self.u;
        let mut src = 0;
        for i in 0..n {
            let len = n - i;
            u[i * n + i..(i + 1) * n].copy_from_slice(&g_upper[src..src + len]);
            src += len;
        }
        for i in 0..n {
            // Rows above i are final; subtract their contributions from row i.
            let (done, rest) = u.split_at_mut(i * n);
            let row_i = &mut rest[i..n];
            for k in 0..i {
                let row_k = &done[k * n + i..(k + 1) * n];
                let uki = row_k[0];
                for (x, &y) in row_i.iter_mut().zip(row_k) {
                    *x -= uki * y;
                }
            }
            let pivot = row_i[0];
            if pivot.is_nan() || pivot <= 0.0 || pivot.is_infinite() {
                return Err(NotPositiveDefinite { column: i, pivot });
            }
            let d = pivot.sqrt();
            row_i[0] = d;
            let inv = 1.0 / d;
            for x in &mut row_i[1..] {
                *x *= inv;
            }
        }
        Ok(())
    }

    /// Solve `G x = b` in place with the last factor.
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        assert_eq!(b.len(), n, "right-hand side length");
        let u = &self.u;
        // Uᵀ y = b (forward, by rows of U).
        for i in 0..n {
            let row = &u[i * n + i..(i + 1) * n];
            let yi = b[i] / row[0];
            b[i] = yi;
            for (bj, &uij) in b[i + 1..].iter_mut().zip(&row[1..]) {
                *bj -= uij * yi;
            }
        }
        // U x = y (backward).
        for i in (0..n).rev() {
            let row = &u[i * n + i..(i + 1) * n];
            let s: f64 = row[1..].iter().zip(&b[i + 1..]).map(|(a, x)| a * x).sum();
            b[i] = (b[i] - s) / row[0];
        }
    }
}

/// A Cholesky factor for a size known at compile time (the kernels' `NQ`): the
/// same algorithm as [`Cholesky`] on a fixed array, so loops have constant bounds.
#[derive(Clone, Debug)]
pub struct FixedCholesky<const N: usize> {
    u: [[f64; N]; N],
}

impl<const N: usize> Default for FixedCholesky<N> {
    fn default() -> Self {
        FixedCholesky { u: [[0.0; N]; N] }
    }
}

impl<const N: usize> FixedCholesky<N> {
    /// Factor `G` given as its packed upper triangle (length `N (N + 1) / 2`).
    pub fn factor(&mut self, g_upper: &[f64]) -> Result<(), NotPositiveDefinite> {
        assert_eq!(
            g_upper.len(),
            N * (N + 1) / 2,
            "packed upper triangle length"
        );
        let u = &mut self.u;
        let mut src = 0;
        for (i, row) in u.iter_mut().enumerate() {
            row[i..].copy_from_slice(&g_upper[src..src + N - i]);
            src += N - i;
        }
        for i in 0..N {
            let (done, rest) = u.split_at_mut(i);
            let row_i = &mut rest[0];
            for row_k in done.iter() {
                let uki = row_k[i];
                for j in i..N {
                    row_i[j] -= uki * row_k[j];
                }
            }
            let pivot = row_i[i];
            if pivot.is_nan() || pivot <= 0.0 || pivot.is_infinite() {
                return Err(NotPositiveDefinite { column: i, pivot });
            }
            let d = pivot.sqrt();
            row_i[i] = d;
            let inv = 1.0 / d;
            for x in &mut row_i[i + 1..] {
                *x *= inv;
            }
        }
        Ok(())
    }

    /// Solve `G x = b` in place with the last factor.
    pub fn solve(&self, b: &mut [f64; N]) {
        let u = &self.u;
        for i in 0..N {
            let yi = b[i] / u[i][i];
            b[i] = yi;
            for j in i + 1..N {
                b[j] -= u[i][j] * yi;
            }
        }
        for i in (0..N).rev() {
            let mut s = b[i];
            for j in i + 1..N {
                s -= u[i][j] * b[j];
            }
            b[i] = s / u[i][i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random SPD matrix `A = Bᵀ B + n I` (packed upper) and its full form.
    fn spd(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut s = seed;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let b: Vec<f64> = (0..n * n).map(|_| rnd()).collect();
        let mut full = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                full[i * n + j] = (0..n).map(|k| b[k * n + i] * b[k * n + j]).sum::<f64>()
                    + if i == j { n as f64 } else { 0.0 };
            }
        }
        let upper = (0..n)
            .flat_map(|i| (i..n).map(move |j| (i, j)))
            .map(|(i, j)| full[i * n + j])
            .collect();
        (upper, full)
    }

    #[test]
    fn solves_spd_systems_to_rounding() {
        for n in [1, 2, 5, 18, 24] {
            let (upper, full) = spd(n, n as u64);
            for (i, j) in [(0, 0), (0, n - 1), (n - 1, n - 1)] {
                assert_eq!(upper[packed_index(n, i, j)], full[i * n + j]);
            }
            let mut ch = Cholesky::new(n);
            ch.factor(&upper).expect("SPD");
            let x_true: Vec<f64> = (0..n).map(|i| 1.0 + i as f64 * 0.1).collect();
            let mut b: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| full[i * n + j] * x_true[j]).sum())
                .collect();
            ch.solve(&mut b);
            for (x, t) in b.iter().zip(&x_true) {
                assert!((x - t).abs() < 1e-12, "n = {n}: {x} vs {t}");
            }
        }
    }

    #[test]
    fn fixed_size_factor_agrees_with_the_dynamic_one() {
        let (upper, _) = spd(18, 7);
        let mut a = Cholesky::new(18);
        let mut b = FixedCholesky::<18>::default();
        a.factor(&upper).unwrap();
        b.factor(&upper).unwrap();
        let mut x: Vec<f64> = (0..18).map(|i| i as f64 - 4.0).collect();
        let mut y: [f64; 18] = std::array::from_fn(|i| i as f64 - 4.0);
        a.solve(&mut x);
        b.solve(&mut y);
        for (p, q) in x.iter().zip(&y) {
            assert!((p - q).abs() <= 1e-14 * p.abs().max(1.0));
        }
        let e = FixedCholesky::<2>::default()
            .factor(&[1.0, 2.0, 1.0])
            .unwrap_err();
        assert_eq!(e.column, 1);
    }

    #[test]
    fn indefinite_matrix_is_reported_with_its_column() {
        // [[1, 2], [2, 1]] has eigenvalues 3 and -1: the second pivot is 1 - 4 = -3.
        let mut ch = Cholesky::new(2);
        let e = ch.factor(&[1.0, 2.0, 1.0]).unwrap_err();
        assert_eq!(e.column, 1);
        assert!(e.pivot < 0.0);
        assert!(e.to_string().contains("coordinate 1"));
        let e = Cholesky::new(1).factor(&[f64::NAN]).unwrap_err();
        assert_eq!(e.column, 0);
    }
}
