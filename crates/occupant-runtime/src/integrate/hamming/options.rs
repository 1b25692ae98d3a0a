//! The options of [`Hamming`](super::Hamming).

use crate::integrate::IntegrateError;

/// Options of [`Hamming`](super::Hamming) (DHPCG's `PRMT(3)`, `PRMT(4)` and `DERY` on input).
#[derive(Clone, Debug, PartialEq)]
pub struct HammingOptions {
    /// The prescribed maximum step `H` (the starter halves it at least once).
    pub h_max: f64,
    /// Upper bound `ε` of the weighted error measures.
    pub bound: f64,
    /// Error weights `w_i ≥ 0` (DHPCG requires their sum to be 1); empty = `1/n` each.
    pub weights: Vec<f64>,
    /// Halvings of `h_max` allowed (DHPCG and the seed: 10).
    pub max_halvings: u32,
    /// Maximum number of accepted steps.
    pub max_steps: usize,
}

impl Default for HammingOptions {
    fn default() -> Self {
        HammingOptions {
            h_max: 1e-3,
            bound: 1e-6,
            weights: Vec::new(),
            max_halvings: 10,
            max_steps: 10_000_000,
        }
    }
}

impl HammingOptions {
    pub(super) fn check(&self, n: usize) -> Result<(), IntegrateError> {
        let bad = |m: String| Err(IntegrateError::InvalidInput(m));
        if !(self.h_max > 0.0 && self.h_max.is_finite()) {
            return bad(format!("h_max = {} must be positive", self.h_max));
        }
        if self.bound.is_nan() || self.bound <= 0.0 {
            return bad(format!("error bound = {} must be positive", self.bound));
        }
        if !self.weights.is_empty()
            && (self.weights.len() != n
                || self.weights.iter().any(|w| !(*w >= 0.0 && w.is_finite())))
        {
            return bad(format!(
                "weights: need {n} finite non-negative entries, have {}",
                self.weights.len()
            ));
        }
        if self.max_halvings == 0 || self.max_halvings > 60 {
            return bad(format!(
                "max_halvings = {} out of 1..=60",
                self.max_halvings
            ));
        }
        Ok(())
    }
}
