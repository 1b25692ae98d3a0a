//! Test-derived joint characteristics: tabulated moment–deformation curves, and
//! bending-stop tables of moment against bending angle at several headings with a
//! heading-dependent onset (the form of ATB's joint-torque cards).
//!
//! A [`Curve`] is piecewise linear through its points and extends linearly beyond the
//! last one with the last slope; it starts at (0, 0) implicitly when its first point
//! is at a positive deformation. Its energy `∫₀^d M` is exact for the piecewise-linear
//! moment, so the law it defines is conservative. A signed deformation (twist, neck
//! length) uses the curve oddly: `M(-d) = -M(d)`.
//!
//! A [`HeadingTable`] interpolates linearly, and periodically, between headings: the
//! onset `f(Θ)` and the weight `w(Θ)` of the two neighbouring curves are piecewise
//! linear in Θ, and the stored energy is `V = (1 - w) E_a(R - f) + w E_b(R - f)`, whose
//! exact gradient the law applies (so it stays conservative between headings).

use std::f64::consts::TAU;

/// A piecewise-linear moment (or force) against deformation, for d ≥ 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Deformations, strictly increasing, the first ≥ 0.
    d: Vec<f64>,
    /// Moments at those deformations.
    m: Vec<f64>,
    /// Energy at each point, `∫₀^{d_i} M`.
    e: Vec<f64>,
}

/// Why a table was rejected.
#[derive(Clone, Debug, PartialEq)]
pub enum TableError {
    /// Fewer than one point, or deformation and moment lists of different lengths.
    Shape(String),
    /// Deformations not strictly increasing or negative.
    Order(String),
    /// A heading table's headings are not strictly increasing within one turn.
    Headings(String),
}

impl std::fmt::Display for TableError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TableError::Shape(s) | TableError::Order(s) | TableError::Headings(s) => f.write_str(s),
        }
    }
}

impl std::error::Error for TableError {}

impl Curve {
    /// The curve through `(deformation, moment)` points.
    pub fn new(deformation: &[f64], moment: &[f64]) -> Result<Self, TableError> {
        if deformation.is_empty() || deformation.len() != moment.len() {
            return Err(TableError::Shape(format!(
                "a curve needs as many moments as deformations (got {} and {})",
                deformation.len(),
                moment.len()
            )));
        }
        let (mut d, mut m) = (Vec::new(), Vec::new());
        if deformation[0] > 0.0 {
            d.push(0.0);
            m.push(0.0);
        }
        for (i, (&x, &y)) in deformation.iter().zip(moment).enumerate() {
            if !x.is_finite() || !y.is_finite() || x < 0.0 || (i > 0 && x <= deformation[i - 1]) {
                return Err(TableError::Order(format!(
                    "deformations must be finite, non-negative and strictly increasing (entry {i})"
                )));
            }
            d.push(x);
            m.push(y);
        }
        let mut e = vec![0.0; d.len()];
        // Energy below the first point (at d = 0 it is 0), then trapezoids.
        for i in 1..d.len() {
            e[i] = e[i - 1] + 0.5 * (m[i] + m[i - 1]) * (d[i] - d[i - 1]);
        }
        Ok(Curve { d, m, e })
    }

    fn segment(&self, x: f64) -> usize {
        // Index i of the segment [d_i, d_{i+1}] holding x (the last for x beyond it).
        match self.d.len() {
            1 => 0,
            n => self.d[..n - 1]
                .partition_point(|&di| di <= x)
                .saturating_sub(1)
                .min(n - 2),
        }
    }

    /// Moment at deformation `x ≥ 0` (and its slope), linear beyond the ends.
    pub fn moment(&self, x: f64) -> (f64, f64) {
        if self.d.len() == 1 {
            // A single point: a linear spring through it (and the origin).
            let k = if self.d[0] > 0.0 {
                self.m[0] / self.d[0]
            } else {
                0.0
            };
            return (k * x, k);
        }
        let i = self.segment(x);
        let k = (self.m[i + 1] - self.m[i]) / (self.d[i + 1] - self.d[i]);
        (self.m[i] + k * (x - self.d[i]), k)
    }

    /// Energy `∫₀^x M` for `x ≥ 0`.
    pub fn energy(&self, x: f64) -> f64 {
        if self.d.len() == 1 {
            let (m, _) = self.moment(x);
            return 0.5 * m * x;
        }
        let i = self.segment(x);
        let (m, _) = self.moment(x);
        self.e[i] + 0.5 * (self.m[i] + m) * (x - self.d[i])
    }

    /// Odd extension to signed deformations: `(M(x), energy(x))` with `M(-x) = -M(x)`.
    pub fn signed(&self, x: f64) -> (f64, f64) {
        let (m, _) = self.moment(x.abs());
        (m * x.signum(), self.energy(x.abs()))
    }
}

/// Bending-stop characteristics by heading: onset angle and moment curve (of the
/// deformation beyond the onset) at each tabulated heading.
#[derive(Clone, Debug, PartialEq)]
pub struct HeadingTable {
    /// Headings, rad, strictly increasing within one turn.
    headings: Vec<f64>,
    /// Onset (stop) angle at each heading, rad.
    onset: Vec<f64>,
    /// Moment curve at each heading.
    curves: Vec<Curve>,
}

/// One evaluation of a heading table at (R, Θ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadingEval {
    /// Deformation beyond the interpolated onset (≤ 0: no contact).
    pub deformation: f64,
    /// `∂V/∂R` (the moment on R).
    pub dv_dr: f64,
    /// `∂V/∂Θ`.
    pub dv_dtheta: f64,
    /// Stored energy V.
    pub energy: f64,
}

impl HeadingTable {
    /// A table from headings, onsets and one curve per heading.
    pub fn new(headings: &[f64], onset: &[f64], curves: Vec<Curve>) -> Result<Self, TableError> {
        if headings.is_empty() || headings.len() != onset.len() || headings.len() != curves.len() {
            return Err(TableError::Shape(format!(
                "a heading table needs one onset and one curve per heading (got {} headings, {} onsets, {} curves)",
                headings.len(),
                onset.len(),
                curves.len()
            )));
        }
        let ok = headings.windows(2).all(|w| w[1] > w[0])
            && headings
                .last()
                .zip(headings.first())
                .is_none_or(|(l, f)| l - f < TAU);
        if !ok || headings.iter().chain(onset).any(|x| !x.is_finite()) {
            return Err(TableError::Headings(
                "headings must be finite and strictly increasing within one turn".into(),
            ));
        }
        Ok(HeadingTable {
            headings: headings.to_vec(),
            onset: onset.to_vec(),
            curves,
        })
    }

    /// The neighbouring headings of Θ: indices (a, b), weight w of b and dw/dΘ.
    fn neighbours(&self, theta: f64) -> (usize, usize, f64, f64) {
        let n = self.headings.len();
        if n == 1 {
            return (0, 0, 0.0, 0.0);
        }
        let h0 = self.headings[0];
        let t = h0 + (theta - h0).rem_euclid(TAU); // in [h0, h0 + 2π)
        let a = self.headings.partition_point(|&h| h <= t) - 1;
        let (ha, hb, b) = if a + 1 < n {
            (self.headings[a], self.headings[a + 1], a + 1)
        } else {
            (self.headings[n - 1], h0 + TAU, 0)
        };
        let span = hb - ha;
        ((a), b, (t - ha) / span, 1.0 / span)
    }

    /// Onset angle f(Θ) and f'(Θ).
    pub fn onset(&self, theta: f64) -> (f64, f64) {
        let (a, b, w, dw) = self.neighbours(theta);
        let (fa, fb) = (self.onset[a], self.onset[b]);
        (fa + w * (fb - fa), dw * (fb - fa))
    }

    /// Energy and its partial derivatives at bending angle R and heading Θ.
    pub fn eval(&self, r: f64, theta: f64) -> HeadingEval {
        let (a, b, w, dw) = self.neighbours(theta);
        let (f, fp) = self.onset(theta);
        let delta = r - f;
        if delta <= 0.0 {
            return HeadingEval {
                deformation: delta,
                dv_dr: 0.0,
                dv_dtheta: 0.0,
                energy: 0.0,
            };
        }
        let (ma, _) = self.curves[a].moment(delta);
        let (mb, _) = self.curves[b].moment(delta);
        let (ea, eb) = (self.curves[a].energy(delta), self.curves[b].energy(delta));
        let dv_dr = (1.0 - w) * ma + w * mb;
        HeadingEval {
            deformation: delta,
            dv_dr,
            dv_dtheta: -fp * dv_dr + dw * (eb - ea),
            energy: (1.0 - w) * ea + w * eb,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve() -> Curve {
        Curve::new(&[0.05, 0.1, 0.3], &[10.0, 40.0, 200.0]).unwrap()
    }

    #[test]
    fn curve_passes_through_points_and_energy_integrates_moment() {
        let c = curve();
        for (d, m) in [(0.0, 0.0), (0.05, 10.0), (0.1, 40.0), (0.3, 200.0)] {
            assert!((c.moment(d).0 - m).abs() < 1e-12, "M({d})");
        }
        // Beyond the last point: the last slope (800 per unit).
        assert!((c.moment(0.4).0 - 280.0).abs() < 1e-9);
        // Energy: trapezoids, and dE/dd = M by central differences away from kinks.
        assert!((c.energy(0.1) - (0.5 * 10.0 * 0.05 + 0.5 * 50.0 * 0.05)).abs() < 1e-12);
        for x in [0.02, 0.07, 0.2, 0.35] {
            let h = 1e-6;
            let fd = (c.energy(x + h) - c.energy(x - h)) / (2.0 * h);
            assert!(
                (fd - c.moment(x).0).abs() < 1e-6 * c.moment(x).0.abs().max(1.0),
                "x = {x}"
            );
        }
        let (m, e) = c.signed(-0.2);
        assert!((m + c.moment(0.2).0).abs() < 1e-12 && (e - c.energy(0.2)).abs() < 1e-12);
    }

    #[test]
    fn bad_tables_are_errors() {
        assert!(Curve::new(&[], &[]).is_err());
        assert!(Curve::new(&[0.1, 0.1], &[1.0, 2.0]).is_err());
        assert!(Curve::new(&[-0.1], &[1.0]).is_err());
        assert!(Curve::new(&[0.1, 0.2], &[1.0]).is_err());
        assert!(HeadingTable::new(&[0.0, 1.0], &[0.5], vec![curve()]).is_err());
        assert!(HeadingTable::new(&[1.0, 0.5], &[0.5, 0.5], vec![curve(), curve()]).is_err());
    }

    #[test]
    fn heading_table_interpolates_onsets_and_is_conservative() {
        let h = [
            0.0,
            90f64.to_radians(),
            180f64.to_radians(),
            270f64.to_radians(),
        ];
        let onset = [1.0, 0.4, 0.3, 0.4];
        let curves = vec![
            Curve::new(&[0.1, 0.2], &[50.0, 150.0]).unwrap(),
            Curve::new(&[0.1], &[80.0]).unwrap(),
            curve(),
            Curve::new(&[0.1], &[80.0]).unwrap(),
        ];
        let t = HeadingTable::new(&h, &onset, curves).unwrap();
        for (th, f) in h.iter().zip(onset) {
            assert!((t.onset(*th).0 - f).abs() < 1e-12);
        }
        // Periodic: -90° is 270°, 359.9° is near 0°.
        assert!((t.onset(-90f64.to_radians()).0 - 0.4).abs() < 1e-12);
        assert!((t.onset(359.999f64.to_radians()).0 - 1.0).abs() < 1e-4);
        // Half-way between 0° and 90°.
        assert!((t.onset(45f64.to_radians()).0 - 0.7).abs() < 1e-12);
        // Gradient of V by central differences inside heading intervals.
        for (r, th) in [(1.1, 0.3), (0.6, 2.0), (0.5, 4.0), (0.9, -0.5)] {
            let e = t.eval(r, th);
            assert!(e.deformation > 0.0, "({r}, {th}) not in contact");
            let hh = 1e-6;
            let dr = (t.eval(r + hh, th).energy - t.eval(r - hh, th).energy) / (2.0 * hh);
            let dt = (t.eval(r, th + hh).energy - t.eval(r, th - hh).energy) / (2.0 * hh);
            assert!(
                (dr - e.dv_dr).abs() < 1e-5 * e.dv_dr.abs().max(1.0),
                "dV/dR at ({r}, {th})"
            );
            assert!(
                (dt - e.dv_dtheta).abs() < 1e-5 * e.dv_dtheta.abs().max(1.0),
                "dV/dTheta at ({r}, {th})"
            );
        }
        // Out of contact: nothing.
        assert_eq!(t.eval(0.2, 0.0).energy, 0.0);
    }
}
