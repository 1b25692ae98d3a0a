//! Occupant parameters: the mass and geometry of the torso elements and head.
//!
//! Everything is stored in SI units (kg, m, kg·m², m/s²). Each body's principal
//! moments `i, j, k` are about its own body axes i (forward), j (right), k (down,
//! along the spine), docs/model.md §1. The seed's Chapter-8 occupant is converted here
//! from the primary factors of docs/model.md §1 (never from composite factors).

use crate::rng::SplitMix64;

/// One rigid body: mass and principal moments of inertia about its i, j, k axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Mass, kg.
    pub m: f64,
    /// Moment of inertia about the body i axis (forward), kg·m².
    pub i: f64,
    /// Moment of inertia about the body j axis (right), kg·m².
    pub j: f64,
    /// Moment of inertia about the body k axis (down), kg·m².
    pub k: f64,
}

/// The occupant: `n` torso elements (1 uppermost, n the pelvis/lowest) and a head
/// on a massless extensible neck.
#[derive(Clone, Debug, PartialEq)]
pub struct Occupant {
    /// Number of torso elements (n ≥ 1).
    pub n: usize,
    /// Torso elements 1..n (index 0 is element 1).
    pub torso: Vec<Body>,
    /// Spinal lengths l_1..l_n, m (index 0 is l_1).
    pub l: Vec<f64>,
    /// Joint offsets t_0..t_{n-1}, m: t_0 belongs to the neck–torso joint N-T,
    /// t_i (1 ≤ i ≤ n-1) to the joint between elements i and i+1. A joint lies
    /// t_j behind (−i direction) the CGs of the elements it joins.
    pub t: Vec<f64>,
    /// The head.
    pub head: Body,
    /// Head CG height above the neck–head joint N-H, along −k_h, m.
    pub r: f64,
    /// Head CG distance forward of N-H, along +i_h, m.
    pub d: f64,
    /// Gravitational acceleration along +Z (down), m/s².
    pub g: f64,
    /// Reference orientation `A0` of each body (torso 1..n, then the head; row-major),
    /// with `A = A_euler(psi, theta, phi) · A0` (docs/model.md §3). The identity unless
    /// a test re-anchors.
    pub anchors: Vec<[[f64; 3]; 3]>,
    /// The twist measure (docs/model.md §4): 1 = swing–twist twist, 0 = the seed's
    /// relative yaw `atan2(C12, C11)`; the formula is `atan2(C12 - w C21, C11 + w C22)`.
    pub twist_swing: f64,
}

/// The 3 × 3 identity.
pub const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// 1 in in metres (exact).
pub const INCH: f64 = 0.0254;
/// 1 slug in kilograms.
pub const SLUG: f64 = 14.593903;
/// 1 lbf in newtons.
pub const LBF: f64 = 4.4482216;
/// Standard gravity, m/s².
pub const G0: f64 = 9.80665;
/// 1 lbf·in·s² in kg·m², derived from the primary factors.
pub const LBF_IN_S2: f64 = LBF * INCH;

impl Occupant {
    /// Number of generalized coordinates N = 3n + 9.
    pub fn n_coords(&self) -> usize {
        3 * self.n + 9
    }

    /// Total mass of all bodies (torso and head), kg.
    pub fn total_mass(&self) -> f64 {
        self.torso.iter().map(|b| b.m).sum::<f64>() + self.head.m
    }

    /// All bodies in output order: torso 1..n, then the head.
    pub fn bodies(&self) -> Vec<&Body> {
        self.torso
            .iter()
            .chain(std::iter::once(&self.head))
            .collect()
    }

    /// The seed's Chapter-8 50th-percentile male, n = 3 (docs/model.md §9), in SI.
    pub fn chapter8() -> Self {
        let body = |m_slug: f64, i: f64, j: f64, k: f64| Body {
            m: m_slug * SLUG,
            i: i * LBF_IN_S2,
            j: j * LBF_IN_S2,
            k: k * LBF_IN_S2,
        };
        Self {
            n: 3,
            torso: vec![
                body(1.383, 2.45, 1.81, 1.80),
                body(0.630, 0.673, 0.383, 0.822),
                body(0.795, 0.932, 0.568, 1.035),
            ],
            l: vec![11.33 * INCH, 5.17 * INCH, 6.5 * INCH],
            t: vec![4.6 * INCH; 3],
            head: body(0.490, 0.3672, 0.4420, 0.2210),
            r: 6.0 * INCH,
            d: 2.125 * INCH,
            g: G0,
            anchors: vec![IDENTITY; 4],
            twist_swing: 1.0,
        }
    }

    /// Plausible random parameters for property tests: masses 1–50 kg, moments
    /// 0.01–1 kg·m², lengths 0.05–0.4 m, offsets 0–0.15 m (independent per joint,
    /// so generally unequal), head offsets r, d in 0–0.15 m, g = 9.80665.
    pub fn random(n: usize, rng: &mut SplitMix64) -> Self {
        assert!(n >= 1, "need at least one torso element");
        let body = |rng: &mut SplitMix64| Body {
            m: rng.range(1.0, 50.0),
            i: rng.range(0.01, 1.0),
            j: rng.range(0.01, 1.0),
            k: rng.range(0.01, 1.0),
        };
        let torso = (0..n).map(|_| body(rng)).collect();
        let head = body(rng);
        let l = (0..n).map(|_| rng.range(0.05, 0.4)).collect();
        let t = (0..n).map(|_| rng.range(0.0, 0.15)).collect();
        Self {
            n,
            torso,
            l,
            t,
            head,
            r: rng.range(0.0, 0.15),
            d: rng.range(0.0, 0.15),
            g: G0,
            anchors: vec![IDENTITY; n + 1],
            twist_swing: 1.0,
        }
    }

    /// The same occupant with every body's reference orientation an independent
    /// random rotation ([`random_rotation`]).
    pub fn with_random_anchors(mut self, rng: &mut SplitMix64) -> Self {
        for a0 in &mut self.anchors {
            *a0 = random_rotation(rng);
        }
        self
    }

    /// Checks lengths of the parameter vectors; panics with a message if wrong.
    pub fn validate(&self) {
        assert!(self.n >= 1, "n must be at least 1");
        assert_eq!(self.torso.len(), self.n, "torso.len() != n");
        assert_eq!(self.l.len(), self.n, "l.len() != n");
        assert_eq!(self.t.len(), self.n, "t.len() != n (t_0..t_(n-1))");
        assert_eq!(self.anchors.len(), self.n + 1, "anchors.len() != n + 1");
    }
}

/// A uniformly distributed rotation matrix: the unit quaternion (w, x, y, z) of a point
/// drawn uniformly in the unit 4-ball (by rejection) and normalised, as the matrix of
/// the passive rotation (rows = the rotated axes).
pub fn random_rotation(rng: &mut SplitMix64) -> [[f64; 3]; 3] {
    let (w, x, y, z) = loop {
        let v = [0; 4].map(|_| rng.symmetric(1.0));
        let s: f64 = v.iter().map(|c| c * c).sum();
        if s > 1e-6 && s <= 1.0 {
            let r = s.sqrt();
            break (v[0] / r, v[1] / r, v[2] / r, v[3] / r);
        }
    };
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y + w * z),
            2.0 * (x * z - w * y),
        ],
        [
            2.0 * (x * y - w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z + w * x),
        ],
        [
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chapter8_si_values() {
        let o = Occupant::chapter8();
        o.validate();
        assert!((LBF_IN_S2 - 0.11298483).abs() < 1e-8);
        assert!((o.torso[0].m - 1.383 * 14.593903).abs() < 1e-12);
        assert!((o.l[0] - 0.287782).abs() < 1e-6);
        assert!((o.t[0] - 0.11684).abs() < 1e-12);
        assert!((o.head.i - 0.3672 * 0.11298483).abs() < 1e-8);
        assert_eq!(o.n_coords(), 18);
    }
}
