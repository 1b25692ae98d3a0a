//! Random valid states for property tests, deterministic from the RNG seed.
//!
//! Euler angles (inertial 3-2-1, docs/model.md §2) uniform in ±60° (so pitch stays
//! well away from the ±90° singularity); x1, y1, z1 uniform in ±1 m; the neck
//! vector (x, y, z) (torso-1 axes) from its spherical form with length in
//! [0.05, 0.15] m, bending R in [0°, 75°] (so z < 0: N-H above N-T, Z is down)
//! and heading Theta in ±180°. Rates: Euler-angle rates ±10 rad/s, xdot1,
//! ydot1, zdot1 ±3 m/s, neck rates ±1 m/s.

use crate::kinematics::{Seg, euler_index, n_coords, neck_index};
use crate::rng::SplitMix64;
use nalgebra::DVector;

/// A state (q, qdot) of the coordinates in docs/model.md §2 order.
#[derive(Clone, Debug)]
pub struct State {
    /// Generalized coordinates.
    pub q: DVector<f64>,
    /// Their rates.
    pub qdot: DVector<f64>,
}

/// Random configuration q for n torso elements.
pub fn random_q(n: usize, rng: &mut SplitMix64) -> DVector<f64> {
    let deg = std::f64::consts::PI / 180.0;
    let mut q = DVector::zeros(n_coords(n));
    for i in 0..3 {
        q[i] = rng.symmetric(1.0);
    }
    let segs = (1..=n).map(Seg::Torso).chain(std::iter::once(Seg::Head));
    for s in segs {
        let e = euler_index(n, s);
        for a in 0..3 {
            q[e + a] = rng.symmetric(60.0 * deg);
        }
    }
    let l = rng.range(0.05, 0.15);
    let r = rng.range(0.0, 75.0 * deg);
    let th = rng.symmetric(180.0 * deg);
    let nk = neck_index(n);
    q[nk] = l * r.sin() * th.cos();
    q[nk + 1] = l * r.sin() * th.sin();
    q[nk + 2] = -l * r.cos();
    q
}

/// Random rates qdot for n torso elements.
pub fn random_qdot(n: usize, rng: &mut SplitMix64) -> DVector<f64> {
    let nk = neck_index(n);
    DVector::from_fn(n_coords(n), |i, _| {
        if i < 3 {
            rng.symmetric(3.0)
        } else if i < nk {
            rng.symmetric(10.0)
        } else {
            rng.symmetric(1.0)
        }
    })
}

/// Random state (q, qdot).
pub fn random_state(n: usize, rng: &mut SplitMix64) -> State {
    let q = random_q(n, rng);
    let qdot = random_qdot(n, rng);
    State { q, qdot }
}
