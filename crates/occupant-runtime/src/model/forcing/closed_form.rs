//! Prescriptions in closed form: constants, polynomials and sines.

use super::Prescription;

/// `q = value`, `q̇ = q̈ = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constant {
    /// The value, SI.
    pub value: f64,
}

impl Prescription for Constant {
    fn at(&self, _t: f64) -> (f64, f64, f64) {
        (self.value, 0.0, 0.0)
    }
}

/// `q = Σ_k c_k t^k` (k from 0), with `c_k` in SI units of q per s^k.
#[derive(Clone, Debug, PartialEq)]
pub struct Polynomial {
    /// Coefficients `c_0, c_1, …`.
    pub coefficients: Vec<f64>,
}

impl Prescription for Polynomial {
    fn at(&self, t: f64) -> (f64, f64, f64) {
        // Horner for p, p' and p'' together.
        let (mut p, mut d1, mut d2) = (0.0, 0.0, 0.0);
        for &c in self.coefficients.iter().rev() {
            d2 = d2 * t + 2.0 * d1;
            d1 = d1 * t + p;
            p = p * t + c;
        }
        (p, d1, d2)
    }
}

/// `q = offset + amplitude · sin(omega · t + phase)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sine {
    /// Offset, SI units of q.
    pub offset: f64,
    /// Amplitude, SI units of q (may be negative).
    pub amplitude: f64,
    /// Circular frequency ω, rad/s.
    pub omega: f64,
    /// Phase, rad.
    pub phase: f64,
}

impl Sine {
    /// The seed's 7.3 excitation `q = A (1 − sin ω t)`.
    pub fn one_minus_sine(a: f64, omega: f64) -> Sine {
        Sine {
            offset: a,
            amplitude: -a,
            omega,
            phase: 0.0,
        }
    }
}

impl Prescription for Sine {
    fn at(&self, t: f64) -> (f64, f64, f64) {
        let (s, c) = (self.omega * t + self.phase).sin_cos();
        let a = self.amplitude;
        let w = self.omega;
        (self.offset + a * s, a * w * c, -a * w * w * s)
    }
}
