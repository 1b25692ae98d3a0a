//! The options of [`Dopri5`](super::Dopri5) and Hairer's PI step-size controller built
//! from them.

use crate::integrate::IntegrateError;

/// Options of [`Dopri5`](super::Dopri5).
#[derive(Clone, Debug, PartialEq)]
pub struct Dopri5Options {
    /// Relative tolerance (> 0).
    pub rtol: f64,
    /// Absolute tolerance (> 0), used for every component unless `atol_components` is set.
    pub atol: f64,
    /// Per-component absolute tolerances (empty = `atol` everywhere).
    pub atol_components: Vec<f64>,
    /// Largest step.
    pub h_max: f64,
    /// Smallest step the controller may ask for before the run fails.
    pub h_min: f64,
    /// First step (0 = Hairer's estimate, one extra rhs evaluation).
    pub h_init: f64,
    /// Maximum number of step attempts (accepted + rejected).
    pub max_steps: usize,
    /// Safety factor of the controller.
    pub safety: f64,
    /// Bounds of `h_new / h`.
    pub fac_min: f64,
    pub fac_max: f64,
    /// PI stabilisation exponent β (0 = standard controller; Hairer recommends 0.04).
    pub beta: f64,
    /// Relative width in t to which events are located.
    pub event_rtol: f64,
    /// Interior points per step (equally spaced in θ, on the dense output) at which the
    /// event functions are also evaluated, to catch a function that changes side twice
    /// within one step (0 = step ends only). Costs `event_checks` calls of
    /// [`OdeSystem::events`](crate::integrate::OdeSystem::events) per step, no rhs evaluations.
    pub event_checks: usize,
}

impl Default for Dopri5Options {
    fn default() -> Self {
        Dopri5Options {
            rtol: 1e-6,
            atol: 1e-9,
            atol_components: Vec::new(),
            h_max: f64::INFINITY,
            h_min: 0.0,
            h_init: 0.0,
            max_steps: 10_000_000,
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 10.0,
            beta: 0.04,
            event_rtol: 1e-12,
            event_checks: 0,
        }
    }
}

impl Dopri5Options {
    /// The absolute tolerance of component `i`.
    pub(super) fn atol_of(&self, i: usize) -> f64 {
        if self.atol_components.is_empty() {
            self.atol
        } else {
            self.atol_components[i]
        }
    }

    pub(super) fn check(&self, dim: usize) -> Result<(), IntegrateError> {
        let bad = |m: String| Err(IntegrateError::InvalidInput(m));
        if !(self.rtol > 0.0 && self.rtol.is_finite()) {
            return bad(format!("rtol = {} must be positive", self.rtol));
        }
        if self.atol_components.is_empty() {
            if !(self.atol > 0.0 && self.atol.is_finite()) {
                return bad(format!("atol = {} must be positive", self.atol));
            }
        } else if self.atol_components.len() != dim
            || self
                .atol_components
                .iter()
                .any(|a| !(*a > 0.0 && a.is_finite()))
        {
            return bad(format!(
                "atol_components needs {dim} positive entries, has {}",
                self.atol_components.len()
            ));
        }
        let steps_ok = self.h_max > 0.0 && self.h_min >= 0.0 && self.h_min <= self.h_max;
        if !steps_ok {
            return bad(format!(
                "need 0 ≤ h_min ≤ h_max, h_max > 0 (h_min = {}, h_max = {})",
                self.h_min, self.h_max
            ));
        }
        if !(self.h_init >= 0.0 && self.h_init.is_finite()) {
            return bad(format!("h_init = {} must be ≥ 0", self.h_init));
        }
        let controller_ok = self.safety > 0.0
            && self.safety <= 1.0
            && self.fac_min > 0.0
            && self.fac_min < 1.0
            && self.fac_max > 1.0
            && self.fac_max.is_finite()
            && (0.0..0.2).contains(&self.beta);
        if !controller_ok {
            return bad(
                "controller: need 0 < safety ≤ 1, 0 < fac_min < 1 < fac_max, 0 ≤ β < 0.2".into(),
            );
        }
        if !(self.event_rtol > 0.0 && self.event_rtol < 1e-2) {
            return bad(format!("event_rtol = {} out of (0, 1e-2)", self.event_rtol));
        }
        Ok(())
    }
}

/// Hairer's PI step-size controller.
pub(super) struct Controller {
    safety: f64,
    beta: f64,
    /// The error exponent `0.2 − 0.75β`.
    exponent: f64,
    inv_fac_min: f64,
    inv_fac_max: f64,
    /// The previous accepted step's error (at least 1e-4).
    err_old: f64,
    rejected_last: bool,
}

impl Controller {
    pub(super) fn new(o: &Dopri5Options) -> Self {
        Controller {
            safety: o.safety,
            beta: o.beta,
            exponent: 0.2 - 0.75 * o.beta,
            inv_fac_min: 1.0 / o.fac_min,
            inv_fac_max: 1.0 / o.fac_max,
            err_old: 1e-4,
            rejected_last: false,
        }
    }

    /// `err^(0.2 − 0.75β)`, the factor both decisions start from.
    pub(super) fn scale(&self, err: f64) -> f64 {
        err.powf(self.exponent)
    }

    /// The step after a rejection.
    pub(super) fn rejected(&mut self, h: f64, scale: f64) -> f64 {
        self.rejected_last = true;
        h / self.inv_fac_min.min(scale / self.safety)
    }

    /// The step the PI controller proposes after an acceptable step of `h`.
    pub(super) fn proposal(&self, h: f64, scale: f64) -> f64 {
        let fac = (scale / self.err_old.powf(self.beta) / self.safety)
            .clamp(self.inv_fac_max, self.inv_fac_min);
        h / fac
    }

    /// The next step after accepting `h` with error `err` (no increase after a rejection).
    pub(super) fn accepted(&mut self, h: f64, err: f64, scale: f64) -> f64 {
        let mut h_new = self.proposal(h, scale);
        self.err_old = err.max(1e-4);
        if self.rejected_last {
            h_new = h_new.min(h);
        }
        self.rejected_last = false;
        h_new
    }
}
