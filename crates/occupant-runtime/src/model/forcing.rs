//! Prescribed coordinates (the seed's Chapter 7; MODEL.md §6): any subset of the
//! generalized coordinates, leaving at least one free, may be given as a time history
//! `(q, q̇, q̈)`. The integrator then solves `G_FF q̈_F = f_F − G_FP q̈_P` for the free
//! subset and drops the Lagrange equations of the prescribed ones.
//!
//! A [`Prescription`] gives `(q, q̇, q̈)` at a time, in SI (m or rad and their rates).
//! The kinds:
//!
//! - [`Constant`]: `q = c`, rates zero (e.g. a non-participating coordinate held at 0,
//!   7.2.2).
//! - [`Polynomial`]: `q = Σ c_k t^k`, with its exact derivatives.
//! - [`Sine`]: `q = offset + amplitude · sin(ω t + phase)`; the seed's
//!   `z1 = A (1 − sin ω t)` is `offset = A, amplitude = −A, phase = 0`
//!   ([`Sine::one_minus_sine`]).
//! - [`Tabular`]: time histories of q, q̇ and q̈ at nodes, **each** linearly
//!   interpolated (the seed's footnote to 7.2.1). Missing rate columns are derived
//!   (see [`Tabular::from_columns`]). Outside the table's time range each of q, q̇, q̈
//!   is **held** at its value at the nearest end node (t is clamped).
//! - [`Pulse`]: an acceleration pulse (a sled pulse in `g` or m/s², or an angular
//!   acceleration), integrated **exactly** from initial values `q0, v0` at t = 0:
//!   piecewise-linear acceleration (a table, or a trapezoid) gives piecewise-quadratic
//!   velocity and piecewise-cubic position; a half-sine is integrated in closed form.
//!   The acceleration is zero outside the pulse (before its first node and after its
//!   last): the coordinate then moves at constant velocity.
//!
//! A [`Forcing`] set maps coordinate indices (MODEL.md §2 order, named as in the
//! kernels' roadmap: [`coordinate_names`]) to prescriptions, rejects a coordinate
//! prescribed twice and a set that leaves no coordinate free.
//!
//! # CSV tables
//!
//! [`CsvTable`] reads comma-separated tables whose header names every column with
//! its unit in square brackets; the first column is the time:
//!
//! ```text
//! # comment lines (starting with #) and blank lines are skipped
//! t [ms], theta_2 [deg], theta_2_dot [deg/s], theta_2_ddot [deg/s^2]
//! 0,      0,             0,                   0
//! 10,     1.5,           300,                 0
//! ```
//!
//! Units are those of [`crate::input::units`] (`[g]` is standard gravity, `[1]` a pure
//! number). Every error ([`ForcingError`]) names the file, the column (or key) and,
//! for CSV data, the line.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::fmt;
use std::path::Path;

use crate::input::units::{Dim, parse_quantity};

/// A prescribed time history of one generalized coordinate.
pub trait Prescription: Send + Sync {
    /// `(q, q̇, q̈)` at time `t` (s), in SI: m, m/s, m/s² or rad, rad/s, rad/s².
    fn at(&self, t: f64) -> (f64, f64, f64);
}

// ---------------------------------------------------------------------------------
// Coordinate names
// ---------------------------------------------------------------------------------

/// The generalized-coordinate names for `n` torso elements, in MODEL.md §2 order,
/// spelled as in the kernels' roadmap: `x_1, y_1, z_1, psi_1, theta_1, phi_1, …,
/// psi_n, theta_n, phi_n, psi_h, theta_h, phi_h, nx, ny, nz` (3n + 9 names).
pub fn coordinate_names(n: usize) -> Vec<String> {
    let mut out: Vec<String> = ["x_1", "y_1", "z_1"].map(String::from).to_vec();
    for i in 1..=n {
        for a in ["psi", "theta", "phi"] {
            out.push(format!("{a}_{i}"));
        }
    }
    for s in ["psi_h", "theta_h", "phi_h", "nx", "ny", "nz"] {
        out.push(s.to_owned());
    }
    out
}

/// The index of coordinate `name` for `n` torso elements.
pub fn coordinate_index(n: usize, name: &str) -> Option<usize> {
    coordinate_names(n).iter().position(|c| c == name)
}

/// The dimension of coordinate `k` for `n` torso elements: a length for the torso-1
/// CG and the neck vector, an angle for every Euler angle.
pub fn coordinate_dim(n: usize, k: usize) -> Dim {
    let nq = 3 * n + 9;
    if k < 3 || (k >= nq.saturating_sub(3) && k < nq) {
        Dim::LENGTH
    } else {
        Dim::ANGLE
    }
}

// ---------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------

/// Why a prescription or forcing set was rejected.
#[derive(Clone, Debug, PartialEq)]
pub struct ForcingError {
    /// The file concerned (a CSV path, a scenario), empty when built in code.
    pub source: String,
    /// The column or key concerned, e.g. `column theta_2_dot`, `theta_2`.
    pub key: String,
    /// 1-based line in `source`, where known.
    pub line: Option<usize>,
    /// What is wrong.
    pub reason: String,
}

impl ForcingError {
    fn new(source: &str, key: impl Into<String>, reason: impl Into<String>) -> Self {
        ForcingError {
            source: source.to_owned(),
            key: key.into(),
            line: None,
            reason: reason.into(),
        }
    }

    fn at_line(mut self, line: usize) -> Self {
        self.line = Some(line);
        self
    }
}

impl fmt::Display for ForcingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.source.is_empty(), self.line) {
            (false, Some(l)) => write!(f, "{}:{l}: ", self.source)?,
            (false, None) => write!(f, "{}: ", self.source)?,
            (true, Some(l)) => write!(f, "line {l}: ")?,
            (true, None) => {}
        }
        if !self.key.is_empty() {
            write!(f, "{}: ", self.key)?;
        }
        f.write_str(&self.reason)
    }
}

impl std::error::Error for ForcingError {}

// ---------------------------------------------------------------------------------
// Functional prescriptions
// ---------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------
// Tables
// ---------------------------------------------------------------------------------

/// Time histories of q, q̇ and q̈ at nodes, each linearly interpolated; outside the
/// node range each is held at its end-node value.
#[derive(Clone, Debug, PartialEq)]
pub struct Tabular {
    t: Vec<f64>,
    q: Vec<f64>,
    qdot: Vec<f64>,
    qddot: Vec<f64>,
}

/// Divided-difference parabola through three nodes: its slope and curvature at `x`.
fn parabola(ts: [f64; 3], qs: [f64; 3], x: f64) -> (f64, f64) {
    let f01 = (qs[1] - qs[0]) / (ts[1] - ts[0]);
    let f12 = (qs[2] - qs[1]) / (ts[2] - ts[1]);
    let f012 = (f12 - f01) / (ts[2] - ts[0]);
    (f01 + f012 * (2.0 * x - ts[0] - ts[1]), 2.0 * f012)
}

/// Nodal slope and curvature of `q` over the nodes `t` (see
/// [`Tabular::from_columns`]).
fn nodal_derivatives(t: &[f64], q: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let m = t.len();
    match m {
        0 | 1 => (vec![0.0; m], vec![0.0; m]),
        2 => {
            let s = (q[1] - q[0]) / (t[1] - t[0]);
            (vec![s; 2], vec![0.0; 2])
        }
        _ => (0..m)
            .map(|i| {
                // The three nodes centred on i (the first or last three at the ends).
                let j = i.clamp(1, m - 2) - 1;
                parabola([t[j], t[j + 1], t[j + 2]], [q[j], q[j + 1], q[j + 2]], t[i])
            })
            .unzip(),
    }
}

fn check_series(
    source: &str,
    key: &str,
    t: &[f64],
    columns: &[(&str, &[f64])],
) -> Result<(), ForcingError> {
    if t.is_empty() {
        return Err(ForcingError::new(source, key, "the table has no rows"));
    }
    for (name, c) in columns {
        if c.len() != t.len() {
            return Err(ForcingError::new(
                source,
                *name,
                format!("{} values for {} times", c.len(), t.len()),
            ));
        }
    }
    for (name, c) in std::iter::once(&("t", t)).chain(columns.iter()) {
        if let Some(i) = c.iter().position(|v| !v.is_finite()) {
            return Err(ForcingError::new(
                source,
                format!("{name}[{i}]"),
                "not a finite number",
            ));
        }
    }
    if let Some(i) = t.windows(2).position(|w| w[1] <= w[0]) {
        return Err(ForcingError::new(
            source,
            format!("t[{}]", i + 1),
            format!(
                "times must increase strictly: {} s follows {} s",
                t[i + 1],
                t[i]
            ),
        ));
    }
    Ok(())
}

impl Tabular {
    /// A table with every column given (SI). Times must increase strictly; every
    /// column has one value per time.
    pub fn new(
        t: Vec<f64>,
        q: Vec<f64>,
        qdot: Vec<f64>,
        qddot: Vec<f64>,
    ) -> Result<Tabular, ForcingError> {
        Tabular::from_columns(t, q, Some(qdot), Some(qddot))
    }

    /// A table of q alone; q̇ and q̈ are derived as in [`Tabular::from_columns`].
    pub fn from_q(t: Vec<f64>, q: Vec<f64>) -> Result<Tabular, ForcingError> {
        Tabular::from_columns(t, q, None, None)
    }

    /// A table from q and optionally q̇, q̈ (SI).
    ///
    /// # Derived rates
    ///
    /// A missing column is derived at the nodes from the next lower one by the
    /// parabola through three neighbouring nodes (the node and its two neighbours;
    /// the first or last three nodes at the ends):
    ///
    /// - q̇ missing: q̇_i is that parabola's slope at t_i (the second-order
    ///   non-uniform central difference, one-sided at the ends);
    /// - q̈ missing: q̈_i is the slope at t_i of the parabola through the q̇ nodes
    ///   when q̇ is given, and otherwise the curvature (twice the second divided
    ///   difference) of the parabola through the q nodes that gave q̇_i.
    ///
    /// So the triple (q_i, q̇_i, q̈_i) at each node is the value, slope and curvature
    /// of one local parabola: exact when q is a quadratic in t, second-order accurate
    /// in the node spacing otherwise. The derived nodal values are then linearly
    /// interpolated like given ones. Two nodes give a constant slope and q̈ = 0; one
    /// node a constant.
    pub fn from_columns(
        t: Vec<f64>,
        q: Vec<f64>,
        qdot: Option<Vec<f64>>,
        qddot: Option<Vec<f64>>,
    ) -> Result<Tabular, ForcingError> {
        let mut cols: Vec<(&str, &[f64])> = vec![("q", &q)];
        if let Some(v) = &qdot {
            cols.push(("qdot", v));
        }
        if let Some(a) = &qddot {
            cols.push(("qddot", a));
        }
        check_series("", "t", &t, &cols)?;
        let (slope_q, curvature_q) = nodal_derivatives(&t, &q);
        let qddot = match (&qdot, qddot) {
            (_, Some(a)) => a,
            (Some(v), None) => nodal_derivatives(&t, v).0,
            (None, None) => curvature_q,
        };
        let qdot = qdot.unwrap_or(slope_q);
        Ok(Tabular { t, q, qdot, qddot })
    }

    /// Column `column` of a CSV table as the q history of a coordinate of dimension
    /// `dim`, with `{column}_dot` and `{column}_ddot` as q̇ and q̈ where present
    /// (derived otherwise, [`Tabular::from_columns`]).
    pub fn from_csv(table: &CsvTable, column: &str, dim: Dim) -> Result<Tabular, ForcingError> {
        let q = table.require(column, dim)?;
        let v = table.optional(&format!("{column}_dot"), dim / Dim::TIME)?;
        let a = table.optional(&format!("{column}_ddot"), dim / Dim::TIME.powi(2))?;
        table.check_increasing(true)?;
        let t = table.times().to_vec();
        Tabular::from_columns(
            t,
            q.to_vec(),
            v.map(<[f64]>::to_vec),
            a.map(<[f64]>::to_vec),
        )
        .map_err(|mut e| {
            e.source = table.source.clone();
            e
        })
    }

    /// The node times, s.
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// The nodal q values.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The nodal q̇ values (given or derived).
    pub fn qdot(&self) -> &[f64] {
        &self.qdot
    }

    /// The nodal q̈ values (given or derived).
    pub fn qddot(&self) -> &[f64] {
        &self.qddot
    }

    /// The time range `[first, last]` of the nodes.
    pub fn range(&self) -> (f64, f64) {
        (
            self.t.first().copied().unwrap_or(0.0),
            self.t.last().copied().unwrap_or(0.0),
        )
    }
}

impl Prescription for Tabular {
    fn at(&self, t: f64) -> (f64, f64, f64) {
        let m = self.t.len();
        let (first, last) = self.range();
        if m == 0 {
            return (0.0, 0.0, 0.0);
        }
        if m == 1 || t <= first {
            return (self.q[0], self.qdot[0], self.qddot[0]);
        }
        if t >= last {
            return (self.q[m - 1], self.qdot[m - 1], self.qddot[m - 1]);
        }
        // first < t < last: the segment [t_i, t_{i+1}] containing t.
        let i = self.t.partition_point(|&x| x <= t).clamp(1, m - 1) - 1;
        let s = (t - self.t[i]) / (self.t[i + 1] - self.t[i]);
        let lerp = |v: &[f64]| v[i] + s * (v[i + 1] - v[i]);
        (lerp(&self.q), lerp(&self.qdot), lerp(&self.qddot))
    }
}

// ---------------------------------------------------------------------------------
// Pulses
// ---------------------------------------------------------------------------------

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

impl Pulse {
    /// A piecewise-linear acceleration through the nodes `(t_i, a_i)` (SI), zero
    /// before the first node and after the last, with `q(0) = q0`, `q̇(0) = v0`.
    /// Times must not be negative (the initial values are those at t = 0) and must
    /// not decrease; two equal consecutive times make a jump in the acceleration.
    pub fn piecewise_linear(t: &[f64], a: &[f64], q0: f64, v0: f64) -> Result<Pulse, ForcingError> {
        Pulse::piecewise_linear_in("", t, a, q0, v0)
    }

    fn piecewise_linear_in(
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
    /// `[start, start + duration]`, zero elsewhere; `q(0) = q0`, `q̇(0) = v0`.
    /// Its velocity change is `2 · peak · duration / π`.
    pub fn half_sine(
        start: f64,
        duration: f64,
        peak: f64,
        q0: f64,
        v0: f64,
    ) -> Result<Pulse, ForcingError> {
        for (k, v) in [
            ("start", start),
            ("duration", duration),
            ("peak", peak),
            ("q0", q0),
            ("v0", v0),
        ] {
            finite("", k, v)?;
        }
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
    #[allow(clippy::too_many_arguments, reason = "the trapezoid's own parameters")]
    pub fn trapezoid(
        start: f64,
        rise: f64,
        hold: f64,
        fall: f64,
        peak: f64,
        q0: f64,
        v0: f64,
    ) -> Result<Pulse, ForcingError> {
        for (k, v) in [
            ("start", start),
            ("rise", rise),
            ("hold", hold),
            ("fall", fall),
            ("peak", peak),
        ] {
            finite("", k, v)?;
        }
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

    /// The acceleration column `column` of a CSV table (dimension `dim / s²` for a
    /// coordinate of dimension `dim`) as a piecewise-linear pulse.
    pub fn from_csv(
        table: &CsvTable,
        column: &str,
        dim: Dim,
        q0: f64,
        v0: f64,
    ) -> Result<Pulse, ForcingError> {
        let a = table.require(column, dim / Dim::TIME.powi(2))?;
        table.check_increasing(false)?;
        Pulse::piecewise_linear_in(&table.source, table.times(), a, q0, v0)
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

// ---------------------------------------------------------------------------------
// CSV
// ---------------------------------------------------------------------------------

/// One CSV column, converted to SI.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvColumn {
    /// The name before the unit, e.g. `theta_2`.
    pub name: String,
    /// The unit as written, e.g. `deg/s`.
    pub unit: String,
    /// Its dimension.
    pub dim: Dim,
    /// Values in SI.
    pub values: Vec<f64>,
}

/// A CSV table with a header row of `name [unit]` cells; the first column is the
/// time `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvTable {
    /// The file name given to the reader (appears in every error).
    pub source: String,
    /// The columns, in file order (the first is `t`).
    pub columns: Vec<CsvColumn>,
    /// The 1-based line of each data row.
    pub lines: Vec<usize>,
    /// The 1-based line of the header.
    pub header_line: usize,
}

fn split_cells(line: &str) -> Vec<String> {
    line.split(',')
        .map(|c| {
            let c = c.trim();
            c.strip_prefix('"')
                .and_then(|c| c.strip_suffix('"'))
                .unwrap_or(c)
                .trim()
                .to_owned()
        })
        .collect()
}

fn header_cell(
    source: &str,
    line: usize,
    cell: &str,
) -> Result<(String, String, f64, Dim), ForcingError> {
    let err = |reason: String| {
        ForcingError::new(source, format!("column `{cell}`"), reason).at_line(line)
    };
    let Some(open) = cell.find('[') else {
        return Err(err(
            "missing unit: name every column with its unit in square brackets, e.g. `theta_2 [deg]`".into(),
        ));
    };
    let name = cell[..open].trim();
    let rest = &cell[open + 1..];
    let Some(close) = rest.find(']') else {
        return Err(err("unclosed `[` in the unit".into()));
    };
    if !rest[close + 1..].trim().is_empty() {
        return Err(err(format!(
            "text after the unit: `{}`",
            rest[close + 1..].trim()
        )));
    }
    let unit = rest[..close].trim();
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(err(
            "a column name must be letters, digits and `_` before the unit, e.g. `theta_2 [deg]`"
                .into(),
        ));
    }
    if unit.is_empty() {
        return Err(err(format!("empty unit: write e.g. `{name} [deg]`")));
    }
    let q =
        parse_quantity(&format!("1 {unit}")).map_err(|e| err(format!("bad unit `{unit}`: {e}")))?;
    Ok((name.to_owned(), unit.to_owned(), q.value, q.dim))
}

impl CsvTable {
    /// Parse CSV text; `source` names the file in errors.
    pub fn parse(text: &str, source: &str) -> Result<CsvTable, ForcingError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut rows = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((header_line, header)) = rows.next() else {
            return Err(ForcingError::new(
                source,
                "",
                "empty table: expected a header row such as `t [s], theta_2 [deg]`",
            ));
        };
        let mut columns = Vec::new();
        let mut factors = Vec::new();
        for cell in split_cells(header) {
            let (name, unit, factor, dim) = header_cell(source, header_line, &cell)?;
            if columns.iter().any(|c: &CsvColumn| c.name == name) {
                return Err(ForcingError::new(
                    source,
                    format!("column `{name}`"),
                    "appears twice in the header",
                )
                .at_line(header_line));
            }
            columns.push(CsvColumn {
                name,
                unit,
                dim,
                values: Vec::new(),
            });
            factors.push(factor);
        }
        match columns.first() {
            Some(c) if c.name == "t" && c.dim == Dim::TIME => {}
            Some(c) if c.name == "t" => {
                return Err(ForcingError::new(
                    source,
                    "column `t`",
                    format!(
                        "the time column has unit `{}`, which is not a time (write e.g. `t [s]` or `t [ms]`)",
                        c.unit
                    ),
                )
                .at_line(header_line));
            }
            _ => {
                return Err(ForcingError::new(
                    source,
                    format!("column `{}`", split_cells(header).first().map_or("", |s| s)),
                    "the first column must be the time, e.g. `t [s]` or `t [ms]`",
                )
                .at_line(header_line));
            }
        }
        let mut lines = Vec::new();
        for (line, row) in rows {
            let cells = split_cells(row);
            if cells.len() != columns.len() {
                return Err(ForcingError::new(
                    source,
                    "",
                    format!(
                        "{} cells in a row of a table with {} columns",
                        cells.len(),
                        columns.len()
                    ),
                )
                .at_line(line));
            }
            for ((cell, col), factor) in cells.iter().zip(columns.iter_mut()).zip(&factors) {
                let v: f64 = cell.parse().map_err(|_| {
                    ForcingError::new(
                        source,
                        format!("column `{}`", col.name),
                        format!("`{cell}` is not a number (the unit is in the header)"),
                    )
                    .at_line(line)
                })?;
                let v = v * factor;
                if !v.is_finite() {
                    return Err(ForcingError::new(
                        source,
                        format!("column `{}`", col.name),
                        format!("`{cell}` is not finite"),
                    )
                    .at_line(line));
                }
                col.values.push(v);
            }
            lines.push(line);
        }
        if lines.is_empty() {
            return Err(
                ForcingError::new(source, "", "the table has a header but no rows")
                    .at_line(header_line),
            );
        }
        Ok(CsvTable {
            source: source.to_owned(),
            columns,
            lines,
            header_line,
        })
    }

    /// Read and parse a CSV file; errors name the path.
    pub fn from_file(path: impl AsRef<Path>) -> Result<CsvTable, ForcingError> {
        let path = path.as_ref();
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ForcingError::new(&source, "", format!("cannot read: {e}")))?;
        CsvTable::parse(&text, &source)
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&CsvColumn> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// The times (s).
    pub fn times(&self) -> &[f64] {
        self.columns.first().map_or(&[], |c| &c.values)
    }

    fn names(&self) -> String {
        self.columns
            .iter()
            .map(|c| format!("`{}`", c.name))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The values of column `name`, which must have dimension `dim`.
    pub fn require(&self, name: &str, dim: Dim) -> Result<&[f64], ForcingError> {
        self.optional(name, dim)?.ok_or_else(|| {
            ForcingError::new(
                &self.source,
                format!("column `{name}`"),
                format!("no such column (the header has {})", self.names()),
            )
            .at_line(self.header_line)
        })
    }

    /// The values of column `name` if present; it must have dimension `dim`.
    pub fn optional(&self, name: &str, dim: Dim) -> Result<Option<&[f64]>, ForcingError> {
        match self.column(name) {
            None => Ok(None),
            Some(c) if c.dim == dim => Ok(Some(&c.values)),
            Some(c) => Err(ForcingError::new(
                &self.source,
                format!("column `{name}`"),
                format!(
                    "unit `{}` has dimension {}, expected {}",
                    c.unit,
                    crate::input::units::format_si(c.dim),
                    crate::input::units::format_si(dim)
                ),
            )
            .at_line(self.header_line)),
        }
    }

    /// Times must increase (strictly, or allowing one repeat for a jump).
    fn check_increasing(&self, strict: bool) -> Result<(), ForcingError> {
        let t = self.times();
        for (i, w) in t.windows(2).enumerate() {
            if w[1] < w[0] || (strict && w[1] == w[0]) {
                let line = self.lines.get(i + 1).copied().unwrap_or(self.header_line);
                return Err(ForcingError::new(
                    &self.source,
                    "column `t`",
                    format!(
                        "times must increase{}: {} s follows {} s",
                        if strict { " strictly" } else { "" },
                        w[1],
                        w[0]
                    ),
                )
                .at_line(line));
            }
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------
// The forcing set
// ---------------------------------------------------------------------------------

#[derive(Clone)]
struct Entry {
    label: String,
    prescription: std::sync::Arc<dyn Prescription>,
}

/// The prescribed coordinates of a model with `n` torso elements: coordinate index →
/// prescription. The rest are free. Cloning shares the prescriptions.
#[derive(Clone)]
pub struct Forcing {
    names: Vec<String>,
    entries: BTreeMap<usize, Entry>,
}

impl fmt::Debug for Forcing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_map()
            .entries(
                self.entries
                    .iter()
                    .map(|(k, e)| (self.names[*k].as_str(), e.label.as_str())),
            )
            .finish()
    }
}

impl Forcing {
    /// No coordinate prescribed, for `n` torso elements (3n + 9 coordinates).
    pub fn new(n: usize) -> Forcing {
        Forcing {
            names: coordinate_names(n),
            entries: BTreeMap::new(),
        }
    }

    /// Number of generalized coordinates.
    pub fn nq(&self) -> usize {
        self.names.len()
    }

    /// The coordinate names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Prescribe coordinate `k`. A coordinate out of range, or one already
    /// prescribed, is an error naming it.
    pub fn insert(&mut self, k: usize, p: Box<dyn Prescription>) -> Result<(), ForcingError> {
        self.insert_labelled(k, "prescribed", p)
    }

    /// As [`Forcing::insert`], with a label describing the prescription (its kind,
    /// its file) for [`Forcing::label`] and `Debug`.
    pub fn insert_labelled(
        &mut self,
        k: usize,
        label: impl Into<String>,
        p: Box<dyn Prescription>,
    ) -> Result<(), ForcingError> {
        let Some(name) = self.names.get(k) else {
            return Err(ForcingError::new(
                "",
                format!("coordinate {k}"),
                format!("out of range: the model has {} coordinates", self.nq()),
            ));
        };
        if self.entries.contains_key(&k) {
            return Err(ForcingError::new(
                "",
                name.clone(),
                "prescribed twice: each coordinate may have one prescription",
            ));
        }
        self.entries.insert(
            k,
            Entry {
                label: label.into(),
                prescription: std::sync::Arc::from(p),
            },
        );
        Ok(())
    }

    /// Prescribe the coordinate called `name` ([`coordinate_names`]).
    pub fn insert_named(
        &mut self,
        name: &str,
        p: Box<dyn Prescription>,
    ) -> Result<(), ForcingError> {
        match self.names.iter().position(|c| c == name) {
            Some(k) => self.insert(k, p),
            None => Err(ForcingError::new(
                "",
                name,
                format!(
                    "unknown coordinate (expected one of {})",
                    self.names.join(", ")
                ),
            )),
        }
    }

    /// At least one coordinate must be left free (MODEL.md §6).
    pub fn validate(&self) -> Result<(), ForcingError> {
        if self.entries.len() >= self.nq() {
            return Err(ForcingError::new(
                "",
                "forcing",
                format!(
                    "all {} coordinates are prescribed: at least one must be left free",
                    self.nq()
                ),
            ));
        }
        Ok(())
    }

    /// Number of prescribed coordinates.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no coordinate is prescribed (free motion).
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Whether coordinate `k` is prescribed.
    pub fn is_prescribed(&self, k: usize) -> bool {
        self.entries.contains_key(&k)
    }

    /// The prescription of coordinate `k`, if any.
    pub fn get(&self, k: usize) -> Option<&dyn Prescription> {
        self.entries.get(&k).map(|e| e.prescription.as_ref())
    }

    /// The label of coordinate `k`'s prescription, if any.
    pub fn label(&self, k: usize) -> Option<&str> {
        self.entries.get(&k).map(|e| e.label.as_str())
    }

    /// The prescribed coordinate indices, ascending.
    pub fn prescribed(&self) -> Vec<usize> {
        self.entries.keys().copied().collect()
    }

    /// The free coordinate indices, ascending.
    pub fn free(&self) -> Vec<usize> {
        (0..self.nq()).filter(|k| !self.is_prescribed(*k)).collect()
    }

    /// Every prescription with its coordinate index, ascending, as shared handles (for
    /// a running system that outlives the borrow of the forcing set).
    pub fn shared(&self) -> Vec<(usize, std::sync::Arc<dyn Prescription>)> {
        self.entries
            .iter()
            .map(|(k, e)| (*k, e.prescription.clone()))
            .collect()
    }

    /// Every prescription with its coordinate index, ascending.
    pub fn iter(&self) -> impl Iterator<Item = (usize, &dyn Prescription)> {
        self.entries
            .iter()
            .map(|(k, e)| (*k, e.prescription.as_ref()))
    }

    /// Write the prescribed `(q, q̇, q̈)` at time `t` into the state slices (free
    /// entries untouched). Allocates nothing.
    ///
    /// # Panics
    /// If a slice is shorter than [`Forcing::nq`] (a programming error).
    pub fn apply(&self, t: f64, q: &mut [f64], qdot: &mut [f64], qddot: &mut [f64]) {
        for (&k, e) in &self.entries {
            let (a, b, c) = e.prescription.at(t);
            q[k] = a;
            qdot[k] = b;
            qddot[k] = c;
        }
    }
}
