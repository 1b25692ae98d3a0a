//! The nonlinear Kelvin law of docs/model.md §5 (the seed's "linear, quadratic and cubic
//! components"), odd in its argument: spring `k1 d + k2 d|d| + k3 d³`, damper
//! `c1 v + c2 v|v| + c3 v³`, with the spring's stored energy and the damper's power.

use crate::input::occupant::Kelvin;

impl Kelvin {
    /// Spring force (or moment) at deformation `d`.
    pub fn spring(&self, d: f64) -> f64 {
        let [k1, k2, k3] = self.k;
        d * (k1 + k2 * d.abs() + k3 * d * d)
    }

    /// Energy stored by the spring at deformation `d`: `∫₀^d spring`.
    pub fn spring_energy(&self, d: f64) -> f64 {
        let [k1, k2, k3] = self.k;
        let a = d.abs();
        d * d * (0.5 * k1 + k2 * a / 3.0 + 0.25 * k3 * d * d)
    }

    /// Damper force (or moment) at rate `v`.
    pub fn damper(&self, v: f64) -> f64 {
        let [c1, c2, c3] = self.c;
        v * (c1 + c2 * v.abs() + c3 * v * v)
    }

    /// Whether the spring has any coefficient.
    pub fn has_spring(&self) -> bool {
        self.k.iter().any(|&k| k != 0.0)
    }

    /// Whether the damper has any coefficient.
    pub fn has_damper(&self) -> bool {
        self.c.iter().any(|&c| c != 0.0)
    }
}
