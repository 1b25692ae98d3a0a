//! The conservation figures eps_E, eps_P, eps_L of docs/model.md §8: the drift of the
//! total energy (with the dissipated energy added back), of the linear momentum and
//! of the angular momentum from their first sampled values, each divided by a scale:
//! |E(0)| for the energy (1 J when E(0) = 0), and for the momenta the sum of the
//! bodies' magnitudes at the current state (1 where that sum is 0).

use crate::kernel::{ParameterKey, Parameters};
use crate::model::orientation::M3;

/// Each body's mass and principal moments (torso 1..n, then the head), read from the
/// parameter block by key.
pub(super) fn body_inertias(p: &Parameters) -> Vec<(f64, [f64; 3])> {
    let n = p.layout().n_torso;
    let torso = (1..=n).map(|j| {
        let moments = [0, 1, 2].map(|axis| p.get(ParameterKey::TorsoInertia(j, axis)));
        (p.get(ParameterKey::TorsoMass(j)), moments)
    });
    let moments = [0, 1, 2].map(|axis| p.get(ParameterKey::HeadInertia(axis)));
    torso
        .chain(std::iter::once((p.get(ParameterKey::HeadMass), moments)))
        .collect()
}

/// The state one sample's figures need: the bodies' rotations and inertias, the kernel's
/// body outputs (CG positions, velocities, body angular velocities) and its
/// energy-momentum.
pub(super) struct Bodies<'a> {
    pub rotations: &'a [M3],
    pub inertias: &'a [(f64, [f64; 3])],
    pub pos: &'a [f64],
    pub vel: &'a [f64],
    pub om: &'a [f64],
}

/// The reference values of the figures, fixed by the first sample.
pub(super) struct Reference {
    pub e0: f64,
    pub p0: [f64; 6],
}

impl Bodies<'_> {
    /// Scales of the momentum figures: the sums over the bodies of |m v| and of
    /// |m r × v + A_bᵀ I ω|, per axis.
    fn momentum_scales(&self) -> ([f64; 3], [f64; 3]) {
        let (pos, vel, om) = (self.pos, self.vel, self.om);
        let mut p_scale = [0.0f64; 3];
        let mut l_scale = [0.0f64; 3];
        for (b, &(m, inertia)) in self.inertias.iter().enumerate() {
            let v = [vel[3 * b], vel[3 * b + 1], vel[3 * b + 2]];
            let rr = [pos[3 * b], pos[3 * b + 1], pos[3 * b + 2]];
            let a_b = &self.rotations[b];
            let iw = [0, 1, 2].map(|a| inertia[a] * om[3 * b + a]);
            // Spin A_bᵀ (I ω) in inertial components.
            let spin = [0, 1, 2].map(|c| (0..3).map(|r| a_b[r][c] * iw[r]).sum::<f64>());
            for a in 0..3 {
                p_scale[a] += (m * v[a]).abs();
                let (i, j) = ((a + 1) % 3, (a + 2) % 3);
                l_scale[a] += (m * (rr[i] * v[j] - rr[j] * v[i]) + spin[a]).abs();
            }
        }
        (p_scale, l_scale)
    }

    /// Energies then the figures, pushed onto `row`: kinetic, gravity, law energy,
    /// dissipated, eps_E, eps_P (3), eps_L (3). `em` is the kernel's
    /// `[T, V, P, L]`; the first call fixes `reference`.
    pub(super) fn push_figures(
        &self,
        em: &[f64; 8],
        (law_energy, dissipated): (f64, f64),
        reference: &mut Reference,
        row: &mut Vec<f64>,
    ) {
        let e = em[0] + em[1] + law_energy;
        if reference.e0.is_nan() {
            reference.e0 = e;
            reference.p0.copy_from_slice(&em[2..8]);
        }
        let (p_scale, l_scale) = self.momentum_scales();
        let denom = |s: f64| if s > 0.0 { s } else { 1.0 };
        let Reference { e0, p0 } = *reference;
        row.extend([em[0], em[1], law_energy, dissipated]);
        row.push((e + dissipated - e0).abs() / denom(e0.abs()));
        for a in 0..3 {
            row.push((em[2 + a] - p0[a]).abs() / denom(p_scale[a]));
        }
        for a in 0..3 {
            row.push((em[5 + a] - p0[3 + a]).abs() / denom(l_scale[a]));
        }
    }
}
