//! Joint-stop geometry: the half-ellipse stop angle `f(Theta)` of a bending stop
//! (seed 4.6.13–4.6.17, docs/model.md §5) with its derivative, and the linear damping ramp
//! over the first `Delta` of deformation (footnote of 4.6.2).

use crate::input::occupant::BendingStop;

impl BendingStop {
    /// The stop angle `f(Theta)` and `f'(Theta)`. Front half (|Theta| ≤ 90°):
    /// `f = a_f a_s / sqrt(a_s² cos² Theta + a_f² sin² Theta)`; back half with `a_b`.
    /// A degenerate ellipse (`a_s = 0`, a hinge) gives `a_f` or `a_b` straight
    /// forward or back and 0 elsewhere, never 0/0.
    pub fn angle(&self, theta: f64) -> (f64, f64) {
        let (s, c) = theta.sin_cos();
        let a = if c >= 0.0 { self.front } else { self.back };
        let b = self.side;
        let d = b * b * c * c + a * a * s * s;
        if d <= 0.0 || (b == 0.0 && s.abs() <= f64::EPSILON) {
            // sin Theta = 0 with a_s = 0 (or a = 0): the hinge direction itself.
            return (if b == 0.0 { a } else { 0.0 }, 0.0);
        }
        let r = d.sqrt();
        let f = a * b / r;
        // f' = -a b s c (a² - b²) / d^{3/2}
        let fp = -a * b * s * c * (a * a - b * b) / (d * r);
        (f, fp)
    }
}

/// The damping ramp: damper coefficients scale from 0 at first contact to their full
/// value at a deformation of `delta_ramp` (`delta_ramp = 0`: no ramp).
pub fn ramp(deformation: f64, delta_ramp: f64) -> f64 {
    if delta_ramp <= 0.0 {
        1.0
    } else {
        (deformation / delta_ramp).clamp(0.0, 1.0)
    }
}
