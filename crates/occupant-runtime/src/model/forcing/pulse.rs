//! Acceleration pulses, integrated exactly from their initial values.

use std::f64::consts::PI;

use super::{ForcingError, Prescription};

/// One piece of an integrated pulse, valid from `t0` to the next piece.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Piece {
    /// `a = a0 + j τ`, `v = v0 + a0 τ + j τ²/2`, `q = q0 + v0 τ + a0 τ²/2 + j τ³/6`.
    Cubic {
        t0: f64,
        q0: f64,
        v0: f64,
        a0: f64,
        j: f64,
    },
    /// `a = A sin ω τ`, `v = v0 + (A/ω)(1 − cos ω τ)`,
    /// `q = q0 + v0 τ + (A/ω)(τ − sin(ω τ)/ω)`.
    HalfSine {
        t0: f64,
        q0: f64,
        v0: f64,
        peak: f64,
        omega: f64,
    },
}

impl Piece {
    fn start(&self) -> f64 {
        match *self {
            Piece::Cubic { t0, .. } | Piece::HalfSine { t0, .. } => t0,
        }
    }

    fn eval(&self, t: f64) -> (f64, f64, f64) {
        match *self {
            Piece::Cubic { t0, q0, v0, a0, j } => {
                let tau = t - t0;
                (
                    q0 + tau * (v0 + tau * (a0 / 2.0 + tau * j / 6.0)),
                    v0 + tau * (a0 + tau * j / 2.0),
                    a0 + tau * j,
                )
            }
            Piece::HalfSine {
                t0,
                q0,
                v0,
                peak,
                omega,
            } => {
                let tau = t - t0;
                let (s, c) = (omega * tau).sin_cos();
                let k = peak / omega;
                (
                    q0 + v0 * tau + k * (tau - s / omega),
                    v0 + k * (1.0 - c),
                    peak * s,
                )
            }
        }
    }
}

/// An acceleration pulse integrated exactly to velocity and position from `q0`,
/// `v0` at t = 0. The acceleration is zero outside the pulse.
#[derive(Clone, Debug, PartialEq)]
pub struct Pulse {
    pieces: Vec<Piece>,
}

fn finite(source: &str, key: &str, v: f64) -> Result<f64, ForcingError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ForcingError::new(source, key, "not a finite number"))
    }
}

/// Every named parameter of a pulse built in code must be finite.
fn all_finite(values: &[(&str, f64)]) -> Result<(), ForcingError> {
    values
        .iter()
        .try_for_each(|&(k, v)| finite("", k, v).map(|_| ()))
}

impl Pulse {
    /// A piecewise-linear acceleration through the nodes `(t_i, a_i)` (SI), zero
    /// before the first node and after the last, with `q(0) = q0`, `q̇(0) = v0`.
    /// Times must not be negative (the initial values are those at t = 0) and must
    /// not decrease; two equal consecutive times make a jump in the acceleration.
    pub fn piecewise_linear(t: &[f64], a: &[f64], q0: f64, v0: f64) -> Result<Pulse, ForcingError> {
        Pulse::piecewise_linear_in("", t, a, q0, v0)
    }

    pub(crate) fn piecewise_linear_in(
        source: &str,
        t: &[f64],
        a: &[f64],
        q0: f64,
        v0: f64,
    ) -> Result<Pulse, ForcingError> {
        finite(source, "q0", q0)?;
        finite(source, "v0", v0)?;
        if t.len() < 2 {
            return Err(ForcingError::new(
                source,
                "t",
                format!("a pulse table needs at least 2 nodes, found {}", t.len()),
            ));
        }
        if a.len() != t.len() {
            return Err(ForcingError::new(
                source,
                "a",
                format!("{} accelerations for {} times", a.len(), t.len()),
            ));
        }
        for (name, c) in [("t", t), ("a", a)] {
            if let Some(i) = c.iter().position(|v| !v.is_finite()) {
                return Err(ForcingError::new(
                    source,
                    format!("{name}[{i}]"),
                    "not a finite number",
                ));
            }
        }
        if t[0] < 0.0 {
            return Err(ForcingError::new(
                source,
                "t[0]",
                format!(
                    "a pulse must not start before t = 0 (q0 and v0 are the values at t = 0), found {} s",
                    t[0]
                ),
            ));
        }
        if let Some(i) = t.windows(2).position(|w| w[1] < w[0]) {
            return Err(ForcingError::new(
                source,
                format!("t[{}]", i + 1),
                format!("times must not decrease: {} s follows {} s", t[i + 1], t[i]),
            ));
        }
        if let Some(i) = t.windows(3).position(|w| w[0] == w[2]) {
            return Err(ForcingError::new(
                source,
                format!("t[{}]", i + 2),
                "three equal times (one jump is two equal times)",
            ));
        }
        let mut b = Builder::new(q0, v0);
        b.coast_to(t[0]);
        for i in 0..t.len() - 1 {
            let dt = t[i + 1] - t[i];
            if dt > 0.0 {
                b.push(Piece::Cubic {
                    t0: t[i],
                    q0: b.q,
                    v0: b.v,
                    a0: a[i],
                    j: (a[i + 1] - a[i]) / dt,
                });
                b.advance(t[i + 1]);
            }
        }
        b.coast_from(t[t.len() - 1]);
        Ok(b.finish())
    }

    /// A half-sine pulse `a = peak · sin(π (t − start)/duration)` on
    /// `[start, start + duration]`, zero elsewhere; the initial state is `(q(0), q̇(0))`.
    /// Its velocity change is `2 · peak · duration / π`.
    pub fn half_sine(
        start: f64,
        duration: f64,
        peak: f64,
        (q0, v0): (f64, f64),
    ) -> Result<Pulse, ForcingError> {
        all_finite(&[
            ("start", start),
            ("duration", duration),
            ("peak", peak),
            ("q0", q0),
            ("v0", v0),
        ])?;
        if start < 0.0 {
            return Err(ForcingError::new(
                "",
                "start",
                "a pulse must not start before t = 0",
            ));
        }
        if duration <= 0.0 {
            return Err(ForcingError::new("", "duration", "must be positive"));
        }
        let mut b = Builder::new(q0, v0);
        b.coast_to(start);
        b.push(Piece::HalfSine {
            t0: start,
            q0: b.q,
            v0: b.v,
            peak,
            omega: PI / duration,
        });
        // Exact end state: sin π = 0, cos π = −1.
        b.q += b.v * duration + peak * duration * duration / PI;
        b.v += 2.0 * peak * duration / PI;
        b.t = start + duration;
        b.coast_from(start + duration);
        Ok(b.finish())
    }

    /// A trapezoidal pulse: from 0 at `start` linearly up to `peak` over `rise`,
    /// held for `hold`, back to 0 over `fall` (each ≥ 0, not all 0; a zero rise or
    /// fall is a jump); zero elsewhere; `q(0) = q0`, `q̇(0) = v0`.
    pub fn trapezoid(
        start: f64,
        (rise, hold, fall): (f64, f64, f64),
        peak: f64,
        (q0, v0): (f64, f64),
    ) -> Result<Pulse, ForcingError> {
        all_finite(&[
            ("start", start),
            ("rise", rise),
            ("hold", hold),
            ("fall", fall),
            ("peak", peak),
        ])?;
        for (k, v) in [("rise", rise), ("hold", hold), ("fall", fall)] {
            if v < 0.0 {
                return Err(ForcingError::new("", k, "must not be negative"));
            }
        }
        if rise + hold + fall <= 0.0 {
            return Err(ForcingError::new(
                "",
                "hold",
                "rise + hold + fall must be positive",
            ));
        }
        let t1 = start + rise;
        let t2 = t1 + hold;
        let t3 = t2 + fall;
        // Drop a zero-length plateau so no three times coincide.
        let (t, a): (Vec<f64>, Vec<f64>) = if hold > 0.0 {
            (vec![start, t1, t2, t3], vec![0.0, peak, peak, 0.0])
        } else {
            (vec![start, t1, t3], vec![0.0, peak, 0.0])
        };
        Pulse::piecewise_linear(&t, &a, q0, v0)
    }
}

/// Accumulates pieces while tracking the exact state at the current time.
struct Builder {
    t: f64,
    q: f64,
    v: f64,
    pieces: Vec<Piece>,
}

impl Builder {
    fn new(q0: f64, v0: f64) -> Self {
        Builder {
            t: 0.0,
            q: q0,
            v: v0,
            pieces: Vec::new(),
        }
    }

    fn push(&mut self, p: Piece) {
        self.pieces.push(p);
    }

    /// Evaluate the last piece at `t` and make that the current state.
    fn advance(&mut self, t: f64) {
        if let Some(p) = self.pieces.last() {
            let (q, v, _) = p.eval(t);
            self.q = q;
            self.v = v;
        }
        self.t = t;
    }

    /// Zero acceleration from the current time to `t`.
    fn coast_to(&mut self, t: f64) {
        if t > self.t {
            self.coast_from(self.t);
            self.advance(t);
        }
    }

    /// Zero acceleration from `t` on.
    fn coast_from(&mut self, t: f64) {
        self.push(Piece::Cubic {
            t0: t,
            q0: self.q,
            v0: self.v,
            a0: 0.0,
            j: 0.0,
        });
    }

    fn finish(self) -> Pulse {
        Pulse {
            pieces: self.pieces,
        }
    }
}

impl Prescription for Pulse {
    fn at(&self, t: f64) -> (f64, f64, f64) {
        let i = self
            .pieces
            .partition_point(|p| p.start() <= t)
            .saturating_sub(1);
        match self.pieces.get(i) {
            Some(p) => p.eval(t),
            None => (0.0, 0.0, 0.0),
        }
    }
}
