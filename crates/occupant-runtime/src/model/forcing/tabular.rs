//! Tabulated prescriptions: nodal q, q̇, q̈, each linearly interpolated, held at
//! the end values outside the nodes.

use super::{ForcingError, Prescription};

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
